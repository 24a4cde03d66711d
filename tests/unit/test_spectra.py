"""Derived spectra: the paper's §5.1 trends, the model-B resonance, units of the table."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import brentq
from scipy.signal import argrelextrema

import clutchfit as cf

F = np.geomspace(1, 200, 3000)


def extrema(y):
    return len(argrelextrema(y, np.greater)[0]), len(argrelextrema(y, np.less)[0])


def test_model_A_flat_storage_and_linear_energy():
    s = cf.spectra(cf.get_model("A", friction="none"), freq_hz=F, amplitude_deg=1.0)
    np.testing.assert_allclose(s.storage, 1163.0, rtol=1e-14)
    # Δd = π c13 ω Θ²: Δd / f is constant
    np.testing.assert_allclose(
        s.energy / F, np.pi * 0.5 * 2 * np.pi * np.radians(1) ** 2, rtol=1e-12
    )


def test_model_B_has_one_peak():
    for params in ({"k12": 1421.2, "c23": 20.0, "J2": 0.0}, None):
        m = cf.get_model("B", friction="none", torque_at="input")
        s = cf.spectra(m, params, freq_hz=F, amplitude_deg=1.0)
        assert extrema(s.energy) == (1, 0)


def test_model_B_resonance_sign_change_at_30_hz():
    """§5.3: J2 = 0.04 kg·m², k12 for 30 Hz: transmitted k″ changes sign (Δd = 0) at 30 Hz."""
    J2 = 0.04
    k12 = J2 * (2 * np.pi * 30.0) ** 2
    m = cf.get_model("B", friction="coulomb")
    p = {"k12": k12, "c23": 20.0, "J2": J2, "Tf": 2.865}

    def ve_loss(f):
        return cf.spectra(m, p, freq_hz=f, amplitude_deg=1.0).loss_viscoelastic[0]

    assert ve_loss(29.0) > 0 > ve_loss(31.0)
    assert brentq(ve_loss, 20, 40, xtol=1e-12) == pytest.approx(30.0, rel=1e-9)
    paper = cf.spectra(m, p, freq_hz=[29.0, 30.0, 31.0], amplitude_deg=1.0, convention="paper")
    # paper's |k″| convention: the visco-elastic Δd touches zero, friction remains
    assert paper.loss_viscoelastic[1] == pytest.approx(0, abs=1e-9 * k12)
    np.testing.assert_allclose(paper.psi[1], 4 * 2.865, rtol=1e-9)
    assert np.all(paper.loss_viscoelastic >= 0)


@pytest.mark.parametrize("name", ["D", "E"])
def test_models_D_and_E_two_peaks_and_a_valley(name):
    s = cf.spectra(
        cf.get_model(name, friction="none"), freq_hz=F, amplitude_deg=1.0, convention="paper"
    )
    assert extrema(s.energy) == (2, 1)
    peaks = F[argrelextrema(s.energy, np.greater)[0]]
    valley = F[argrelextrema(s.energy, np.less)[0]][0]
    assert peaks[0] < valley < peaks[1]


def test_table_units():
    m = cf.get_model("A")
    s = cf.spectra(m, freq_hz=[10.0], amplitude_deg=2.0)
    row = s.to_pandas().iloc[0]
    assert row.storage_stiffness_nm_per_deg == pytest.approx(1163.0 * np.pi / 180)
    theta = np.radians(2.0)
    kpp = 0.5 * 2 * np.pi * 10 + 4 * 2.865 / (np.pi * theta)
    assert row.loss_stiffness_nm_per_deg == pytest.approx(kpp * np.pi / 180)
    assert row.energy_per_cycle_nm_rad == pytest.approx(np.pi * kpp * theta**2)
    assert row.energy_per_amplitude_nm == pytest.approx(np.pi * kpp * theta)
    assert row.loss_factor == pytest.approx(kpp / 1163.0)
