"""Amplitude laws and the knot (paper §6.2): Eq. 8 as the oracle of the NLP."""

from __future__ import annotations

import json
import warnings

import numpy as np
import pytest
from scipy.signal import argrelextrema

import clutchfit as cf
from clutchfit.data.synthetic import synthetic_spectrum
from clutchfit.errors import InputError, OptionError
from clutchfit.knot import knot_family
from clutchfit.models.amplitude import AmplitudeLaw, AmplitudeWarning, knot_k23

FREQ = np.geomspace(1.0, 200.0, 40)
AMPS = np.array([0.1, 0.25, 0.5, 1.0, 1.5])
TH_REF = np.radians(1.0)
TRUE = {"c12": 15.0, "c23": 0.5, "Tf": 2.865}
FK, PK = 55.0, 28.1


def eq8(c12, c23, tf, amps_deg, fk=FK, pk=PK):
    return knot_k23(c12, c23, tf, 2 * np.pi * fk, pk, np.radians(amps_deg), TH_REF)


@pytest.fixture(scope="module")
def model():
    return cf.get_model("D", friction="coulomb", inertia=False)


@pytest.fixture(scope="module")
def knot_data(model):
    law = AmplitudeLaw(
        "k23",
        "free",
        TH_REF,
        levels=np.radians(AMPS),
        values=eq8(TRUE["c12"], TRUE["c23"], TRUE["Tf"], AMPS),
    )
    return synthetic_spectrum(
        model, {**TRUE, "k23": 1000.0}, FREQ, AMPS, noise=0.01, seed=5, amplitude_law=law
    )


def psi_at(fit, freq_hz, amp_deg):
    k = cf.dynamic_stiffness(fit, freq_hz=freq_hz, amplitude_deg=amp_deg)
    return np.pi * k.imag * np.radians(amp_deg)


def test_fixed_knot_k23_equals_eq8(model, knot_data):
    res = cf.fit(knot_data, model, amplitude_dependent="k23", knot=(FK, PK))
    assert res.success
    want = eq8(res.params["c12"], res.params["c23"], res.params["Tf"], AMPS)
    got = np.array([res.estimates[f"k23@{a:g}°"] for a in AMPS])
    np.testing.assert_allclose(got, want, rtol=1e-6)
    np.testing.assert_allclose(psi_at(res, FK, AMPS), PK, rtol=1e-8)


def test_free_knot_recovers_truth_within_uncertainty(model, knot_data):
    res = cf.fit(knot_data, model, amplitude_dependent="k23", knot="free")
    assert res.success and res.knot["fixed"] is False
    truth = {**TRUE, "knot_omega": 2 * np.pi * FK, "knot_psi": PK}
    truth.update({f"k23@{a:g}°": v for a, v in zip(AMPS, eq8(**_args(TRUE), amps_deg=AMPS))})
    for name, v in truth.items():
        assert abs(res.estimates[name] - v) < 3.5 * res.stderr[name], name
    assert res.knot["freq_hz"] == pytest.approx(FK, abs=3.5 * res.knot["freq_hz_stderr"])
    np.testing.assert_allclose(
        psi_at(res, res.knot["freq_hz"], AMPS), res.knot["psi_nm"], rtol=1e-8
    )
    # the k23 the paper predicts: falling with amplitude
    assert np.all(np.diff([res.estimates[f"k23@{a:g}°"] for a in AMPS]) < 0)


def _args(p):
    return {"c12": p["c12"], "c23": p["c23"], "tf": p["Tf"]}


@pytest.mark.parametrize(
    "parameter, base, fk",
    [
        ("c12", {"c12": 5.0, "k23": 10000.0, "c23": 0.5, "Tf": 2.865}, 10.0),
        ("c23", {"c12": 15.0, "k23": 900.0, "c23": 0.5, "Tf": 2.865}, 55.0),
    ],
)
def test_other_parameters_through_the_knot(model, parameter, base, fk):
    """§6.2: c12 or c23 amplitude dependent instead; both must fall with amplitude."""
    pk = float(cf.spectra(model, base, fk, 1.0).psi[0])  # the base set is the p = 1 curve
    fam = knot_family(model, base, parameter, (fk, pk), AMPS)
    assert np.all(np.diff(fam[parameter]) < 0)
    assert fam.method.eq("root").all() and fam[parameter].notna().all()
    law = AmplitudeLaw(
        parameter, "free", TH_REF, levels=np.radians(AMPS), values=fam[parameter].to_numpy()
    )
    data = synthetic_spectrum(model, base, FREQ, AMPS, noise=0.01, seed=9, amplitude_law=law)
    res = cf.fit(data, model, amplitude_dependent=parameter, knot="free")
    assert res.success
    np.testing.assert_allclose(
        psi_at(res, res.knot["freq_hz"], AMPS), res.knot["psi_nm"], rtol=1e-8
    )
    assert res.knot["freq_hz"] == pytest.approx(fk, rel=0.02)
    assert res.knot["psi_nm"] == pytest.approx(pk, rel=0.01)
    got = np.array([res.estimates[f"{parameter}@{a:g}°"] for a in AMPS])
    np.testing.assert_allclose(got, fam[parameter], rtol=0.05)


def test_root_finder_matches_eq8(model):
    base = {**TRUE, "k23": 900.0}
    closed = knot_family(model, base, "k23", (FK, PK), AMPS)
    assert closed.method.eq("Eq. 8").all()
    with_j = cf.get_model("D", friction="coulomb")  # J2 = 0: the same network, by root
    rooted = knot_family(with_j, {**base, "J2": 0.0}, "k23", (FK, PK), AMPS)
    assert rooted.method.eq("root").all()
    np.testing.assert_allclose(rooted.k23, closed.k23, rtol=1e-9)


def test_power_law_recovered(model):
    law = AmplitudeLaw("k23", "power", TH_REF, value_ref=900.0, beta=-0.8)
    data = synthetic_spectrum(
        model, {**TRUE, "k23": 900.0}, FREQ, AMPS, noise=0.01, seed=4, amplitude_law=law
    )
    res = cf.fit(data, model, amplitude_dependent="k23", amplitude_law="power")
    assert res.success
    assert abs(res.estimates["k23_ref"] - 900.0) < 3.5 * res.stderr["k23_ref"]
    assert abs(res.estimates["k23_beta"] + 0.8) < 3.5 * res.stderr["k23_beta"]
    assert res.params["k23"] == pytest.approx(res.estimates["k23_ref"])


def test_json_round_trip_and_interpolation(model, knot_data, tmp_path):
    res = cf.fit(knot_data, model, amplitude_dependent="k23", knot="free")
    path = res.to_json(tmp_path / "k.json")
    d = json.loads(path.read_text())
    ad = d["amplitude_dependent"]
    assert ad["parameter"] == "k23" and ad["law"] == "free" and ad["theta_ref_deg"] == 1.0
    assert set(ad["values"]) == {f"{a:.10g}" for a in AMPS}
    assert d["knot"]["fixed"] is False and d["knot"]["freq_hz"] == res.knot["freq_hz"]
    back = cf.load_fit(path)
    np.testing.assert_array_equal(psi_at(back, 30.0, AMPS), psi_at(res, 30.0, AMPS))
    # between levels: interpolated in log p, and it says so
    with pytest.warns(AmplitudeWarning, match="interpolated"):
        k_mid = cf.dynamic_stiffness(back, freq_hz=30.0, amplitude_deg=0.75)
    k1 = back.amplitude_law.values[2]
    k2 = back.amplitude_law.values[3]
    want = np.exp(np.interp(np.log(0.75), np.log([0.5, 1.0]), np.log([k1, k2])))
    p = {**back.params, "k23": want}
    np.testing.assert_allclose(k_mid, cf.dynamic_stiffness(model, p, 30.0, 0.75), rtol=1e-12)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        cf.dynamic_stiffness(back, freq_hz=30.0, amplitude_deg=1.0)  # on a level: silent


def test_bad_amplitude_options(model, knot_data):
    with pytest.raises(OptionError, match="unknown parameter of model D for amplitude"):
        cf.fit(knot_data, model, amplitude_dependent="nosuch")
    with pytest.raises(OptionError, match="outside the data"):
        cf.fit(knot_data, model, amplitude_dependent="k23", knot=(500.0, 28.1))
    one = synthetic_spectrum(model, {**TRUE, "k23": 900.0}, FREQ, [1.0])
    with pytest.raises(InputError, match="a knot needs at least 2 amplitude levels"):
        cf.fit(one, model, knot="free")
    with pytest.raises(OptionError, match="unknown amplitude law"):
        cf.fit(knot_data, model, amplitude_dependent="k23", amplitude_law="linear")


def test_fig11_centrifugal_friction_makes_a_psi_minimum():
    """§6.1: model B plus Tf(ω) = μf m R Θ²ω²/2 (m = 0.2 kg, μf = 0.35, R = 0.1 m)."""
    f = np.geomspace(1, 200, 2000)
    b = {"k12": 1421.2, "c23": 20.0, "J2": 0.0}
    ve = cf.spectra(cf.get_model("B", friction="none"), b, f, 1.0).psi
    m = cf.get_model("B", friction="coulomb", friction_law="centrifugal")
    fr = cf.spectra(
        m, {"k12": 1e-9, "c23": 1e-9, "J2": 0.0, "Tf": 0.0, "muf_m_R": 0.35 * 0.2 * 0.1}, f, 1.0
    ).psi
    both = cf.spectra(m, {**b, "Tf": 0.0, "muf_m_R": 0.35 * 0.2 * 0.1}, f, 1.0).psi
    assert len(argrelextrema(ve, np.less)[0]) == 0  # (a) one peak, no minimum
    assert np.all(np.diff(fr) > 0)  # (b) friction alone rises with ω²
    minima = f[argrelextrema(both, np.less)[0]]  # (c) together: a minimum
    assert len(minima) == 1 and 50 < minima[0] < 200
    np.testing.assert_allclose(both, ve + fr, rtol=1e-9)


def test_fit_centrifugal_friction_coefficient():
    m = cf.get_model("B", friction="coulomb", friction_law="centrifugal")
    truth = {"k12": 1421.2, "c23": 20.0, "J2": 0.01, "Tf": 1.0, "muf_m_R": 0.007}
    data = synthetic_spectrum(m, truth, FREQ, [0.5, 1.0, 1.5], noise=0.01, seed=2)
    res = cf.fit(data, m)
    assert res.success
    for n, v in truth.items():
        assert abs(res.params[n] - v) < 4 * res.stderr[n], n
