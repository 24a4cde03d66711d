"""Loop files: features, fit from loops, validate, simulate; bad loop files."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_loops
from clutchfit.simulate import first_harmonic, simulate

CONDITIONS = [(f, a, 3.0) for f in (5.0, 20.0, 50.0, 100.0, 150.0) for a in (0.3, 1.0)]


@pytest.fixture(scope="module")
def loop_file(tmp_path_factory):
    m = cf.get_model("C", friction="jenkins")
    df = synthetic_loops(m, m.defaults(), CONDITIONS, noise=0.01, seed=1)
    path = tmp_path_factory.mktemp("loops") / "loops.csv"
    path.write_text("# torque_at: output\n" + df.to_csv(index=False), encoding="utf-8")
    return path


def test_features_match_the_frequency_view(loop_file):
    """Ramps dropped, frequency estimated, first harmonics over whole steady cycles."""
    m = cf.get_model("C", friction="jenkins")
    loops = cf.read_data(loop_file)
    ft = loops.features_table()
    assert len(ft) == 10 and (ft.cycles == 6).all()
    np.testing.assert_allclose(ft.frequency_hz, [c[0] for c in CONDITIONS], rtol=1e-6)
    np.testing.assert_allclose(ft.amplitude_deg, [c[1] for c in CONDITIONS], rtol=2e-3)
    np.testing.assert_allclose(ft.mean_deg, 3.0, rtol=2e-3)
    k = cf.dynamic_stiffness(m, m.defaults(), ft.frequency_hz, ft.amplitude_deg)
    np.testing.assert_allclose(ft.storage_stiffness_nm_per_deg, k.real * np.pi / 180, rtol=0.01)


def test_fit_from_loops_recovers_parameters(loop_file, run_cli, tmp_path):
    out, feats = tmp_path / "c.json", tmp_path / "features.csv"
    r = run_cli(
        "fit",
        loop_file,
        "--model",
        "C",
        "--friction",
        "jenkins",
        "-o",
        out,
        "--features-out",
        feats,
        "--quiet",
        "--lowpass",
        "400",
    )
    assert r.status == 0, r
    truth = cf.get_model("C", friction="jenkins").defaults()
    d = json.loads(out.read_text())
    for name in ("k12", "k23", "c23", "J2", "Tf"):
        p = d["parameters"][name]
        assert abs(p["value"] - truth[name]) < 4 * p["stderr"] + 0.02 * truth[name], name
    f = pd.read_csv(feats)
    assert list(f.columns[:3]) == ["loop_id", "frequency_hz", "amplitude_deg"]
    spec = cf.read_data(feats)  # the features file is itself a spectrum file
    assert spec.n_points == 10


def test_lowpass_keeps_the_features(loop_file, tmp_path):
    """The paper's 400 Hz low-pass: a zero-phase filter leaves loops well below it alone."""
    raw = cf.read_data(loop_file).features_table()
    filtered = cf.read_data(loop_file, lowpass_hz=400.0).features_table()
    low = raw.frequency_hz <= 50
    for col in ("storage_stiffness_nm_per_deg", "energy_per_cycle_nm_rad"):
        np.testing.assert_allclose(filtered[col][low], raw[col][low], rtol=5e-3)
    with pytest.raises(cf.OptionError, match="Nyquist"):
        cf.read_data(loop_file, lowpass_hz=1e6)


def test_validate_passes_own_model_and_fails_wrong_one(loop_file, run_cli, tmp_path):
    good, bad = tmp_path / "good.json", tmp_path / "bad.json"
    assert (
        run_cli(
            "fit", loop_file, "--model", "C", "--friction", "jenkins", "-o", good, "--quiet"
        ).status
        == 0
    )
    assert run_cli("fit", loop_file, "--model", "A", "-o", bad, "--quiet").status == 0
    png, csv = tmp_path / "v.png", tmp_path / "v.csv"
    r = run_cli("validate", good, loop_file, "--plot", png, "-o", csv)
    assert r.status == 0, r
    assert "validation PASSED" in r.out and png.stat().st_size > 10_000
    table = pd.read_csv(csv)
    assert (table.nrmse < 0.03).all()
    r = run_cli("validate", bad, loop_file)
    assert r.status == 1 and "validation FAILED" in r.out
    assert "does not reproduce" in r.err


def test_simulate_cli(run_cli, tmp_path, loop_file):
    fit = tmp_path / "c.json"
    run_cli("fit", loop_file, "--model", "C", "--friction", "jenkins", "-o", fit, "--quiet")
    out = tmp_path / "loop.csv"
    r = run_cli(
        "simulate",
        fit,
        "--freq",
        "50",
        "--amplitude",
        "1",
        "--mean",
        "3",
        "-o",
        out,
        "--plot",
        tmp_path / "loop.png",
    )
    assert r.status == 0, r
    df = pd.read_csv(out, comment="#")
    res = cf.load_fit(fit)
    loop = simulate(res, None, 50.0, 1.0, 3.0)
    np.testing.assert_allclose(df.torque_nm, loop.torque, rtol=1e-9)
    k1, k2, _ = first_harmonic(loop)
    k = cf.dynamic_stiffness(res, freq_hz=50.0, amplitude_deg=1.0)
    assert k1 == pytest.approx(k.real, rel=2e-4) and k2 == pytest.approx(k.imag, rel=2e-4)


def _loop_csv(tmp_path, t, angle, torque=None, name="bad.csv"):
    df = pd.DataFrame({"time_s": t, "angle_deg": angle})
    if torque is not None:
        df["torque_nm"] = torque
    p = tmp_path / name
    p.write_text(df.to_csv(index=False))
    return p


@pytest.mark.parametrize(
    "case, message",
    [
        ("nonmonotone", "time does not increase"),
        ("short", "no whole cycle"),
        ("constant", "the angle is constant"),
        ("notorque", "missing column for torque"),
    ],
)
def test_bad_loop_files(run_cli, tmp_path, case, message):
    t = np.linspace(0, 1, 400)
    angle = np.cos(2 * np.pi * 5 * t)
    torque = 20 * angle
    if case == "nonmonotone":
        t = t.copy()
        t[200] = t[198]
    elif case == "short":
        t = np.linspace(0, 0.05, 400)
        angle = np.cos(2 * np.pi * 5 * t)
    elif case == "constant":
        angle = np.full_like(t, 2.0)
    p = _loop_csv(tmp_path, t, angle, None if case == "notorque" else torque)
    r = run_cli("fit", p, "--model", "A", "-o", tmp_path / "x.json")
    assert r.status == 2, r
    lines = r.err.strip().splitlines()
    assert len(lines) == 1 and message in lines[0] and str(p) in lines[0]
    assert not (tmp_path / "x.json").exists()


def test_validate_against_a_spectrum(run_cli):
    from ..helpers import ROOT

    fit, data = (
        ROOT / "fits" / "paper_clutch_spectrum_E.json",
        ROOT / "datasets" / ("paper_clutch_spectrum.csv"),
    )
    r = run_cli("validate", fit, data)
    assert r.status == 0 and "validation PASSED" in r.out  # 1 % noise, 5 % thresholds
    r = run_cli("validate", fit, data, "--max-storage-error", "0.001")
    assert r.status == 1 and "does not reproduce" in r.err
