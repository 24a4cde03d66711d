"""The Jenkins element: describing function against a directly computed loop."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.models.friction import describing_function, energy_per_cycle, play_operator


def first_harmonic(Tf, kf, amp, n=20000):
    """k′, k″ and loop area of the play-operator torque under θ = Θ cos t (second cycle)."""
    t = np.linspace(0, 4 * np.pi, 2 * n, endpoint=False)
    theta = amp * np.cos(t)
    torque, _ = play_operator(theta, Tf, kf)
    t2, th2, T2 = t[n:], theta[n:], torque[n:]
    k1 = 2 / (n * amp) * np.sum(T2 * np.cos(t2))
    k2 = -2 / (n * amp) * np.sum(T2 * np.sin(t2))
    dth = np.diff(np.append(th2, th2[0]))
    area = np.sum(0.5 * (T2 + np.roll(T2, -1)) * dth)
    return k1, k2, area


@pytest.mark.parametrize(
    "Tf, kf, amp",
    [(2.0, 2000.0, 0.01), (2.0, 2000.0, 0.0015), (0.5, 1e5, 0.02), (3.0, 1000.0, 0.0031)],
)
def test_describing_function_is_the_first_harmonic_of_the_play_operator(Tf, kf, amp):
    k1, k2, area = first_harmonic(Tf, kf, amp)
    d1, d2 = describing_function(Tf, kf, amp)
    assert d1 == pytest.approx(k1, rel=1e-5)
    assert d2 == pytest.approx(k2, rel=1e-5, abs=1e-9 * kf)
    # the paper's loop area 4 Tf (Θ − Tf/kf), and π k″ Θ²
    assert energy_per_cycle(Tf, kf, amp) == pytest.approx(area, rel=1e-6, abs=1e-12)
    assert np.pi * d2 * amp**2 == pytest.approx(energy_per_cycle(Tf, kf, amp), rel=1e-12)


def test_sticking_element_is_a_spring():
    k1, k2 = describing_function(2.0, 2000.0, 0.0009)  # Θ < Tf/kf = 0.001
    assert k1 == 2000.0 and k2 == 0.0


def test_coulomb_is_the_stiff_limit_of_jenkins():
    amp, Tf = 0.01, 2.0
    c1, c2 = describing_function(Tf, np.inf, amp)
    for kf in (1e6, 1e9):
        j1, j2 = describing_function(Tf, kf, amp)
        assert j2 == pytest.approx(c2, rel=10 * Tf / (kf * amp))
        # k′ vanishes like (16 / 3π) Tf^1.5 / (Θ^1.5 √kf): φ ≈ 2√u, φ − sin2φ/2 ≈ 2φ³/3
        asymptote = 16 / (3 * np.pi) * Tf**1.5 / (amp**1.5 * np.sqrt(kf))
        assert j1 == pytest.approx(asymptote, rel=5 * Tf / (kf * amp))
    assert c1 == 0.0 and c2 == pytest.approx(4 * Tf / (np.pi * amp), rel=1e-15)


def test_symbolic_describing_function_matches_numpy():
    m = cf.get_model("A", friction="jenkins")
    amps = np.array([0.0005, 0.001, 0.00101, 0.002, 0.01, 0.1])
    p = {"k13": 0.0, "c13": 0.0, "Tf": 2.0, "kf": 2000.0}
    got = cf.dynamic_stiffness(m, p, freq_hz=10.0, amplitude_deg=np.degrees(amps))
    d1, d2 = describing_function(2.0, 2000.0, amps)
    np.testing.assert_allclose(got.real, d1, rtol=1e-12)
    np.testing.assert_allclose(got.imag, d2, rtol=1e-12, atol=1e-12)


def test_small_yield_angle_series_branch_is_accurate():
    """φ < 0.01 uses a series for φ − sin(2φ)/2; compare with long double arithmetic."""
    m = cf.get_model("A", friction="jenkins")
    Tf, kf, amp = 1.0, 1e8, 0.02  # u = 5e-7, φ ≈ 1.4e-3
    got = cf.dynamic_stiffness(
        m, {"k13": 0, "c13": 0, "Tf": Tf, "kf": kf}, freq_hz=1.0, amplitude_deg=np.degrees(amp)
    )
    phi = np.longdouble(2) * np.arcsin(np.sqrt(np.longdouble(Tf / (kf * amp))))
    exact = kf / np.pi * (phi - np.sin(2 * phi) / 2)
    assert got.real[()] == pytest.approx(float(exact), rel=1e-9)


def test_paper_friction_energy_per_amplitude():
    """§5.3: Δd = 0.2 N·m·rad of dry friction at Θ = 1° is ψ = 11.46 N·m."""
    theta = np.radians(1.0)
    Tf = 0.2 / (4 * theta)  # Coulomb: Δd = 4 Tf Θ
    m = cf.get_model("B", friction="coulomb")
    s = cf.spectra(
        m,
        {"k12": 1421.2, "c23": 20.0, "J2": 0.04, "Tf": Tf},
        freq_hz=[1.0, 50.0],
        amplitude_deg=1.0,
    )
    psi_friction = np.pi * s.loss_friction * s.amplitude
    np.testing.assert_allclose(psi_friction, 11.46, rtol=5e-4)


def test_paper_neglect_of_friction_storage():
    p = {"k13": 1000.0, "c13": 0.0, "Tf": 2.0, "kf": 2000.0}
    exact = cf.dynamic_stiffness(cf.get_model("A", friction="jenkins"), p, 1.0, 0.2)
    paper = cf.dynamic_stiffness(
        cf.get_model("A", friction="jenkins", friction_storage="neglect"), p, 1.0, 0.2
    )
    assert paper.real == pytest.approx(1000.0, rel=1e-14)
    assert exact.real > 1000.0
    assert paper.imag == pytest.approx(exact.imag, rel=1e-14)


def test_centrifugal_slip_torque_paper_form():
    """Tf(ω) = Tf0 + μf m R Θ² ω² / 2 (paper §6.1, m = 0.2 kg, μf = 0.35, R = 0.1 m)."""
    m = cf.get_model("A", friction="coulomb", friction_law="centrifugal")
    c = 0.35 * 0.2 * 0.1
    f, a = np.array([10.0, 50.0, 100.0]), np.radians(1.0)
    k = cf.dynamic_stiffness(m, {"k13": 0, "c13": 0, "Tf": 1.0, "muf_m_R": c}, f, np.degrees(a))
    w = 2 * np.pi * f
    Tf = 1.0 + c * a**2 * w**2 / 2
    np.testing.assert_allclose(np.pi * k.imag * a**2, 4 * Tf * a, rtol=1e-12)
