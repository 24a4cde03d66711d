"""Limit cases between models (DESIGN §1.2) and the network against a second method."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf

W_HZ = np.geomspace(0.5, 500, 60)


def k(model, params, f=W_HZ):
    return cf.dynamic_stiffness(model, params, freq_hz=f)


def test_D_tends_to_A_as_c12_grows():
    D = cf.get_model("D", friction="none", inertia=False)
    A = cf.get_model("A", friction="none")
    a = k(A, {"k13": 1200.0, "c13": 0.8})
    errors = []
    for c12 in (1e4, 1e6, 1e8):
        d = k(D, {"c12": c12, "k23": 1200.0, "c23": 0.8})
        errors.append(np.max(np.abs(d - a) / np.abs(a)))
    # the relative difference is |k23 + iωc23| / (ω c12): 3.8e-6 at 0.5 Hz for c12 = 1e8
    assert errors[-1] < 5e-6
    assert errors[0] / errors[1] == pytest.approx(100, rel=0.05)
    assert errors[1] / errors[2] == pytest.approx(100, rel=0.05)


def test_D_without_c23_is_B_with_renamed_parameters():
    D = cf.get_model("D", friction="none")
    B = cf.get_model("B", friction="none")
    d = k(D, {"c12": 15.0, "k23": 1200.0, "c23": 0.0, "J2": 0.02})
    b = k(B, {"k12": 1200.0, "c23": 15.0, "J2": 0.02})
    np.testing.assert_allclose(d, b, rtol=1e-12)


def test_E_is_the_sum_of_two_B():
    E = cf.get_model("E", friction="none")
    B = cf.get_model("B", friction="none")
    p = {"k12": 600.0, "c23": 1.5, "J2": 2e-4, "k14": 900.0, "c43": 30.0, "J4": 3e-3}
    b1 = k(B, {"k12": 600.0, "c23": 1.5, "J2": 2e-4})
    b2 = k(B, {"k12": 900.0, "c23": 30.0, "J2": 3e-3})
    np.testing.assert_allclose(k(E, p), b1 + b2, rtol=1e-12)


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_condensed_network_equals_full_nodal_solve(name):
    """Second method: solve (K + iωC − ω²M) θ = τ on all nodes with numpy, θ1 = 1, θ3 = 0."""
    for torque_at in ("output", "input"):
        model = cf.get_model(name, friction="none", torque_at=torque_at)
        p = model.defaults()
        net = model.network
        K, C, M = net.matrices(p)
        got = k(model, p)
        want = []
        for f in W_HZ:
            w = 2 * np.pi * f
            Z = K + 1j * w * C - w**2 * M
            inner = list(range(2, Z.shape[0]))
            theta = np.zeros(Z.shape[0], complex)
            theta[0] = 1.0
            if inner:
                theta[inner] = np.linalg.solve(Z[np.ix_(inner, inner)], -Z[inner, 0])
            tau = Z @ theta  # external torques on the nodes
            want.append(tau[0] if torque_at == "input" else -tau[1])
        np.testing.assert_allclose(got, np.array(want), rtol=1e-10)
