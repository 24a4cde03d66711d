"""Export: the schema of every fit, the CSV table, and the FMU checked in FMPy."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_spectrum
from clutchfit.errors import ClutchfitError
from clutchfit.export import schema_errors
from clutchfit.simulate import loop_area, simulate

from ..helpers import ROOT

SHIPPED = sorted((ROOT / "fits").glob("*.json"))


@pytest.mark.parametrize("path", SHIPPED, ids=[p.stem for p in SHIPPED])
def test_shipped_fits_match_the_schema(path):
    assert schema_errors(json.loads(path.read_text(encoding="utf-8"))) == []


def test_schema_rejects_broken_files(run_cli, tmp_path):
    d = json.loads((ROOT / "fits" / "paper_clutch_spectrum_E.json").read_text())
    d["parameters"]["k12"].pop("unit")
    assert any("unit" in e for e in schema_errors(d))
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(d))
    r = run_cli("export", bad, "--format", "json", "-o", tmp_path / "out.json")
    assert r.status == 2 and "does not match the fit schema" in r.err
    assert len(r.err.strip().splitlines()) == 1 and not (tmp_path / "out.json").exists()
    for text, msg in [
        ("{}", "schema is None"),
        ('{"schema": "clutchfit.fit/1"}', "missing key"),
        ('{"schema": "clutchfit.fit/0"}', "schema is"),
        ("not json", "not JSON"),
    ]:
        bad.write_text(text)
        r = run_cli("export", bad, "--format", "csv", "-o", tmp_path / "out.csv")
        assert r.status == 2 and msg in r.err and len(r.err.strip().splitlines()) == 1


def test_csv_equals_dynamic_stiffness(run_cli, tmp_path):
    src = ROOT / "fits" / "knot_spectrum_D.json"  # an amplitude law and a knot
    out = tmp_path / "k.csv"
    r = run_cli("export", src, "--format", "csv", "-o", out, "--freq", "1:200:25:log")
    assert r.status == 0, r
    header = out.read_text().splitlines()[:3]
    assert header[1] == "# fit: knot_spectrum_D.json" and header[2].startswith("# fit_sha256: ")
    df = pd.read_csv(out, comment="#")
    fit = cf.load_fit(src)
    assert sorted(df.amplitude_deg.unique()) == fit.data["amplitudes_deg"]
    k = cf.dynamic_stiffness(fit, freq_hz=df.frequency_hz, amplitude_deg=df.amplitude_deg)
    np.testing.assert_allclose(df.storage_stiffness_nm_per_deg, k.real * np.pi / 180, rtol=1e-9)
    np.testing.assert_allclose(df.loss_stiffness_nm_per_deg, k.imag * np.pi / 180, rtol=1e-9)
    theta = np.radians(df.amplitude_deg)
    np.testing.assert_allclose(df.energy_per_cycle_nm_rad, np.pi * k.imag * theta**2, rtol=1e-9)


def test_json_export_of_amplitude_law_and_knot(run_cli, tmp_path):
    out = tmp_path / "k.json"
    r = run_cli("export", ROOT / "fits" / "knot_spectrum_D.json", "--format", "json", "-o", out)
    assert r.status == 0
    d = json.loads(out.read_text())
    assert d["amplitude_dependent"]["parameter"] == "k23" and d["knot"]["fixed"] is False
    assert schema_errors(d) == []


CASES = [
    ("A", "coulomb"),
    ("B", "jenkins"),
    ("C", "jenkins"),
    ("D", "jenkins"),
    ("E", "jenkins"),
    ("E", "coulomb"),
    ("C", "backlash"),
    ("static", "jenkins"),
]


@pytest.mark.parametrize("name, friction", CASES)
def test_fmu_validates_and_reproduces_simulate_loop(name, friction, tmp_path):
    model = cf.get_model(name, friction=friction)
    truth = model.defaults() | ({"gap": 1e-3} if friction == "backlash" else {})
    if name == "static":
        truth |= {"Tf": 2.0, "kf": 2e4}
    data = synthetic_spectrum(
        model, truth, np.geomspace(1, 200, 30), [0.5, 1.0, 6.0], noise=0.01, seed=2
    )
    fit = cf.fit(data, model, starts=8)
    assert fit.success
    f, spc = 20.0, 1000
    dt = 1 / (f * spc)
    path = cf.export.export(fit, tmp_path / "clutch.fmu", "fmu", internal_step=dt)
    assert validate_fmu(str(path)) == []
    loop = simulate(fit, None, f, 1.0, 3.0, samples_per_cycle=spc)
    cycles = max(loop.cycles_run, 3) + 1
    t = np.arange(cycles * spc + 1) * dt
    amp, mean = np.radians(1.0), np.radians(3.0)
    sig = np.array(
        list(
            zip(
                t,
                mean + amp * np.cos(2 * np.pi * f * t),
                -amp * 2 * np.pi * f * np.sin(2 * np.pi * f * t),
            )
        ),
        dtype=[("time", float), ("phi", float), ("w", float)],
    )
    res = simulate_fmu(
        str(path),
        start_time=0,
        stop_time=t[-1],
        step_size=dt,
        output_interval=dt,
        input=sig,
        output=["tau", "phi"],
    )
    tau, phi = res["tau"][-spc - 1 : -1], res["phi"][-spc - 1 : -1]
    ph, tq = np.append(phi, phi[0]), np.append(tau, tau[0])
    area = np.sum(0.5 * (tq[1:] + tq[:-1]) * np.diff(ph))
    assert area == pytest.approx(loop_area(loop), rel=1e-3)
    assert np.sqrt(np.mean(tau**2)) == pytest.approx(np.sqrt(np.mean(loop.torque**2)), rel=1e-3)


def test_fmu_contents_and_missing_compiler(tmp_path, monkeypatch):
    import zipfile

    fit = cf.load_fit(ROOT / "fits" / "paper_clutch_spectrum_E.json")
    path = cf.export.export(fit, tmp_path / "e.fmu", "fmu")
    names = zipfile.ZipFile(path).namelist()
    assert "modelDescription.xml" in names and "binaries/linux64/clutchfit_E.so" in names
    assert {"sources/clutch.c", "sources/setup.c", "sources/fmi2Functions.h"} <= set(names)
    xml = zipfile.ZipFile(path).read("modelDescription.xml").decode()
    for var in ('name="phi"', 'name="w"', 'name="tau"', 'name="internal_step"', 'name="J4"'):
        assert var in xml
    assert f'start="{fit.params["k12"]!r}"' in xml
    import shutil

    monkeypatch.setattr(shutil, "which", lambda name: None)
    with pytest.raises(ClutchfitError, match="no C compiler found"):
        cf.export.export(fit, tmp_path / "f.fmu", "fmu")
    assert not (tmp_path / "f.fmu").exists()
