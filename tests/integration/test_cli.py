"""The command line as a user runs it: output files, exit status, one-line errors."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_spectrum

from ..helpers import AMPS, FREQ, ROOT, TRUTH, write_spectrum_csv


def test_models_lists_structures_parameters_and_formulas(run_cli):
    r = run_cli("models")
    assert r.status == 0
    for name in cf.MODEL_NAMES:
        assert f"Model {name}:" in r.out
    assert "iωc23·k12 / (k12 − J2ω² + iωc23)" in r.out
    assert "c43" in r.out and "[N·m·s/rad]" in r.out and "kf" in r.out


def test_spectra_writes_csv_and_png(run_cli, tmp_path):
    out, png = tmp_path / "out.csv", tmp_path / "out.png"
    r = run_cli(
        "spectra",
        "--model",
        "D",
        "--param",
        "c12=15",
        "--param",
        "k23=1200",
        "--freq",
        "1:200:400",
        "--amplitude",
        "0.1,0.5,1.5",
        "-o",
        out,
        "--plot",
        png,
    )
    assert r.status == 0, r
    df = pd.read_csv(out, comment="#")
    assert len(df) == 1200
    assert list(df.columns) == [
        "frequency_hz",
        "amplitude_deg",
        "storage_stiffness_nm_per_deg",
        "loss_stiffness_nm_per_deg",
        "loss_factor",
        "energy_per_cycle_nm_rad",
        "energy_per_amplitude_nm",
    ]
    m = cf.get_model("D")
    p = m.defaults() | {"c12": 15.0, "k23": 1200.0}
    row = df.iloc[123]
    k = cf.dynamic_stiffness(m, p, row.frequency_hz, row.amplitude_deg)
    assert row.storage_stiffness_nm_per_deg == pytest.approx(k.real * np.pi / 180, rel=1e-9)
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


@pytest.mark.parametrize(
    "args, message",
    [
        (["spectra", "--model", "Q", "-o", "{tmp}/x.csv"], "unknown model 'Q'"),
        (
            ["spectra", "--model", "D", "--param", "c13=1", "-o", "{tmp}/x.csv"],
            "unknown parameter 'c13'",
        ),
        (["spectra", "--model", "D", "--param", "c12=abc", "-o", "{tmp}/x.csv"], "is not a number"),
        (["spectra", "--model", "D", "--freq", "1:2", "-o", "{tmp}/x.csv"], "START:STOP:COUNT"),
        (["spectra", "--model", "D", "--freq", "0:10:5", "-o", "{tmp}/x.csv"], "> 0 Hz"),
        (["spectra", "--model", "D", "--friction", "dry", "-o", "{tmp}/x.csv"], "friction"),
        (["fit", "{tmp}/missing.csv"], "no such file"),
        (["fit", "{data}", "--model", "F", "-o", "{tmp}/x.json"], "unknown model 'F'"),
        (["fit", "{data}", "--fix", "J9=0", "-o", "{tmp}/x.json"], "unknown parameter 'J9'"),
        (["fit", "{data}", "--bound", "c23=1", "-o", "{tmp}/x.json"], "expected MIN:MAX"),
        (["fit", "{data}", "--torque-at", "middle", "-o", "{tmp}/x.json"], "torque_at"),
        (["fit", "{bad}", "-o", "{tmp}/x.json"], "row 2, column 'storage_stiffness_nm_per_deg'"),
    ],
)
def test_bad_usage_one_line_exit_2_no_file(run_cli, tmp_path, spectrum_file, args, message):
    bad = tmp_path / "bad.csv"
    bad.write_text(
        "frequency_hz,amplitude_deg,storage_stiffness_nm_per_deg,loss_factor\n1,1,1,1\n2,1,oops,1\n"
    )
    fmt = {"tmp": tmp_path, "data": spectrum_file, "bad": bad}
    r = run_cli(*[a.format(**fmt) for a in args])
    assert r.status == 2, r
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and "Traceback" not in r.err
    assert not (tmp_path / "x.csv").exists() and not (tmp_path / "x.json").exists()


def test_fit_writes_json_and_refuses_to_overwrite(run_cli, tmp_path, spectrum_file):
    out, png = tmp_path / "fit.json", tmp_path / "fit.png"
    r = run_cli("fit", spectrum_file, "--model", "D", "-o", out, "--plot", png)
    assert r.status == 0, r
    assert "[[Parameters]]" in r.out and "N·m/deg" in r.out and "95 % interval" in r.out
    d = json.loads(out.read_text())
    assert d["schema"] == "clutchfit.fit/1" and d["model"] == "D" and d["success"] is True
    for key in (
        "options",
        "parameters",
        "metrics",
        "solver",
        "data",
        "clutchfit_version",
        "created",
    ):
        assert key in d
    assert set(d["parameters"]["c12"]) >= {"value", "unit", "stderr", "ci95", "fixed"}
    assert d["solver"]["starts_at_best"] >= 1 and d["data"]["sha256"]
    truth = cf.get_model("D").defaults()
    assert d["parameters"]["k23"]["value"] == pytest.approx(truth["k23"], rel=0.03)
    assert png.stat().st_size > 10_000
    before = out.read_bytes()
    again = run_cli("fit", spectrum_file, "--model", "D", "-o", out)
    assert again.status == 2 and "exists; use --force" in again.err
    assert out.read_bytes() == before


def test_failed_fit_exit_1_and_nothing_written(run_cli, tmp_path, spectrum_file):
    out = tmp_path / "f.json"
    r = run_cli("fit", spectrum_file, "--model", "E", "--max-iter", "1", "-o", out)
    assert r.status == 1 and "did not converge" in r.err and not out.exists()
    r = run_cli("fit", spectrum_file, "--model", "E", "--max-iter", "1", "-o", out, "--keep-failed")
    assert r.status == 1 and json.loads(out.read_text())["success"] is False


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_model_all_ranks_the_generating_model_first(run_cli, tmp_path, name):
    model = cf.get_model(name)
    data = write_spectrum_csv(
        tmp_path / f"clean_{name}.csv",
        synthetic_spectrum(model, TRUTH[name], FREQ, AMPS, noise=0.0),
    )
    r = run_cli("fit", data, "--model", "all", "-o", tmp_path / "fits", "--quiet")
    assert r.status == 0, r
    assert f"Best: model {name}" in r.out
    assert len(list((tmp_path / "fits").glob("*.json"))) == 5


def test_python_dash_m_and_help():
    r = subprocess.run(
        [sys.executable, "-m", "clutchfit", "--help"],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    assert r.returncode == 0 and "fit" in r.stdout and "spectra" in r.stdout
