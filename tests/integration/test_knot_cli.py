"""The knot on the command line: fit the shipped knot dataset, report, Eq. 8 without data."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_spectrum
from clutchfit.models.amplitude import knot_k23

from ..helpers import ROOT, write_spectrum_csv

DATA = ROOT / "datasets" / "knot_spectrum.csv"


def test_free_knot_fit_recovers_the_generating_knot(run_cli, tmp_path):
    out = tmp_path / "knot.json"
    r = run_cli(
        "fit",
        DATA,
        "--model",
        "D",
        "--no-inertia",
        "--amplitude-dependent",
        "k23",
        "--knot",
        "free",
        "-o",
        out,
    )
    assert r.status == 0, r
    assert "[[Knot]]" in r.out and "[[Amplitude law]] k23: free" in r.out
    d = json.loads(out.read_text())
    k = d["knot"]
    # generated with the knot at 55 Hz, 28.1 N·m (datasets/make_datasets.py)
    assert abs(k["freq_hz"] - 55.0) < 3.5 * k["freq_hz_stderr"]
    assert abs(k["psi_nm"] - 28.1) < 3.5 * k["psi_nm_stderr"]
    assert k["max_relative_miss"] < 1e-8
    fit = cf.load_fit(out)
    levels = np.array(d["data"]["amplitudes_deg"])
    kk = cf.dynamic_stiffness(fit, freq_hz=k["freq_hz"], amplitude_deg=levels)
    np.testing.assert_allclose(np.pi * kk.imag * np.radians(levels), k["psi_nm"], rtol=1e-8)
    # and k23(p) is the generating one (Eq. 8 at the true c12, c23, Tf)
    truth = knot_k23(15.0, 0.5, 2.865, 2 * np.pi * 55.0, 28.1, np.radians(levels), np.radians(1.0))
    got = np.array(list(d["amplitude_dependent"]["values"].values()))
    se = np.array(list(d["amplitude_dependent"]["stderr"].values()))
    assert np.all(np.abs(got - truth) < 3.5 * se)


def test_knot_report_of_a_fit(run_cli, tmp_path):
    png, csv = tmp_path / "k.png", tmp_path / "k.csv"
    r = run_cli("knot", ROOT / "fits" / "knot_spectrum_D.json", "--plot", png, "-o", csv)
    assert r.status == 0, r
    assert "knot (fitted): 55" in r.out and "amplitude law: k23 free" in r.out
    assert "fitted curves of neighbouring amplitudes cross at" in r.out
    df = pd.read_csv(csv)
    assert set(df.amplitude_deg) == {0.1, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5}
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_knot_from_eq8_without_data(run_cli, tmp_path):
    out = tmp_path / "family.csv"
    r = run_cli(
        "knot",
        "--model",
        "D",
        "--param",
        "c12=15",
        "--param",
        "c23=0.5",
        "--param",
        "Tf=2.865",
        "--knot",
        "55:28.1",
        "--amplitudes",
        "0.1,0.5,1,1.5",
        "-o",
        out,
    )
    assert r.status == 0, r
    df = pd.read_csv(out)
    want = knot_k23(
        15.0, 0.5, 2.865, 2 * np.pi * 55, 28.1, np.radians([0.1, 0.5, 1, 1.5]), np.radians(1.0)
    )
    np.testing.assert_allclose(df.k23, want, rtol=1e-9)
    assert (df.method == "Eq. 8").all()


@pytest.mark.parametrize(
    "args, message",
    [
        (["--amplitude-dependent", "nosuch"], "unknown parameter for --amplitude-dependent"),
        (["--amplitude-dependent", "k23", "--knot", "500:28.1"], "outside the data"),
        (["--amplitude-dependent", "k23", "--knot", "55"], "FREQ_HZ:PSI_NM"),
        (["--amplitude-dependent", "k23", "--amplitude-law", "cubic"], "unknown amplitude law"),
    ],
)
def test_bad_amplitude_usage(run_cli, tmp_path, args, message):
    r = run_cli("fit", DATA, "--model", "D", "--no-inertia", *args, "-o", tmp_path / "x.json")
    assert r.status == 2, r
    assert len(r.err.strip().splitlines()) == 1 and message in r.err
    assert not (tmp_path / "x.json").exists()


def test_single_amplitude_file_with_free_knot(run_cli, tmp_path):
    m = cf.get_model("D", inertia=False)
    p = write_spectrum_csv(
        tmp_path / "one.csv", synthetic_spectrum(m, m.defaults(), np.geomspace(1, 200, 30), [1.0])
    )
    r = run_cli(
        "fit", p, "--model", "D", "--no-inertia", "--knot", "free", "-o", tmp_path / "x.json"
    )
    assert r.status == 2 and "a knot needs at least 2 amplitude levels" in r.err
    assert str(p) in r.err and len(r.err.strip().splitlines()) == 1
