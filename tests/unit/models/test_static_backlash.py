"""The static two-stage clutch and the backlash friction element: both views agree."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.models.friction import (
    backlash_jenkins_torque,
    describing_function,
    describing_function_backlash,
)
from clutchfit.models.network import two_stage_torque
from clutchfit.simulate import harmonic_balance


@pytest.mark.parametrize("amp_deg", [1.0, 2.9, 3.1, 6.0, 12.0])
def test_static_describing_function_is_the_harmonic_balance(amp_deg):
    m = cf.get_model("static", friction="jenkins")
    p = m.defaults() | {"Tf": 2.0, "kf": 2e4}
    k = cf.dynamic_stiffness(m, p, 10.0, amp_deg)
    hb = harmonic_balance(m, p, 10.0, amp_deg, samples_per_cycle=8000)
    assert hb.real == pytest.approx(k.real, rel=1e-5)
    assert hb.imag == pytest.approx(k.imag, rel=1e-5)


def test_static_clutch_is_rate_independent_and_a_clearance_is_k1_zero():
    m = cf.get_model("static", friction="none")
    p = {"k1": 0.0, "k2": 1000.0, "theta_t": 0.01}
    k = cf.dynamic_stiffness(m, p, [1.0, 100.0], 0.5)  # Θ < θt: inside the clearance
    np.testing.assert_allclose(k, 0.0, atol=1e-12)
    theta = np.array([-0.03, -0.01, 0.0, 0.005, 0.02])
    np.testing.assert_allclose(
        two_stage_torque(theta, 0.0, 1000.0, 0.01), [-20.0, 0.0, 0.0, 0.0, 10.0]
    )
    k_big = cf.dynamic_stiffness(m, p, [1.0, 100.0], 60.0)
    assert k_big[0] == k_big[1] and 0 < k_big[0].real < 1000.0


@pytest.mark.parametrize(
    "Tf, kf, gap, amp",
    [(2.0, 2000.0, 0.002, 0.01), (1.0, 5e4, 0.004, 0.02), (2.0, 2000.0, 0.003, 0.0035)],
)
def test_backlash_describing_function_is_the_first_harmonic(Tf, kf, gap, amp):
    n = 20000
    t = np.linspace(0, 4 * np.pi, 2 * n, endpoint=False)
    torque, _ = backlash_jenkins_torque(amp * np.cos(t), Tf, kf, gap)
    k1 = 2 / (n * amp) * np.sum(torque[n:] * np.cos(t[n:]))
    k2 = -2 / (n * amp) * np.sum(torque[n:] * np.sin(t[n:]))
    d1, d2 = describing_function_backlash(Tf, kf, gap, amp)
    assert d1 == pytest.approx(k1, rel=1e-5)
    assert d2 == pytest.approx(k2, rel=1e-5, abs=1e-9 * kf)
    # the loop area: the slip width shrinks by the gap
    assert np.pi * d2 * amp**2 == pytest.approx(4 * Tf * max(amp - Tf / kf - gap, 0), rel=1e-12)


def test_backlash_without_gap_is_jenkins():
    for amp in (0.0005, 0.002, 0.01):
        np.testing.assert_allclose(
            describing_function_backlash(2.0, 2000.0, 0.0, amp),
            describing_function(2.0, 2000.0, amp),
            rtol=1e-9,
            atol=1e-9,
        )


def test_backlash_model_time_and_frequency_views():
    m = cf.get_model("A", friction="backlash")
    p = {"k13": 100.0, "c13": 0.1, "Tf": 2.0, "kf": 2000.0, "gap": 0.002}
    f, a_deg = 5.0, float(np.degrees(0.01))
    hb = harmonic_balance(m, p, f, a_deg, samples_per_cycle=8000)
    k = cf.dynamic_stiffness(m, p, f, a_deg)
    assert hb.real == pytest.approx(k.real, rel=1e-5)
    assert hb.imag == pytest.approx(k.imag, rel=1e-5)
