"""The standard test every model passes: its derived stiffness equals the closed form.

Oracles are written here independently of the package: DESIGN §1.2 / Table 1 of the
paper for A, B, C and E, and the paper's real-valued Eq. (5a, 5b) for model D.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import clutchfit as cf

RTOL = 1e-10


def closed_form(name, p, w):
    """Transmitted complex stiffness of the paper's models (numpy complex)."""
    j = 1j
    if name == "A":
        return p["k13"] + j * w * p["c13"]
    if name == "B":
        return j * w * p["c23"] * p["k12"] / (p["k12"] - p["J2"] * w**2 + j * w * p["c23"])
    if name == "C":
        return (
            p["k12"]
            * (p["k23"] + j * w * p["c23"])
            / (p["k12"] + p["k23"] - p["J2"] * w**2 + j * w * p["c23"])
        )
    if name == "D":  # Eq. (5a) and (5b), real forms
        c12, k23, c23, J2 = p["c12"], p["k23"], p["c23"], p["J2"]
        den = (k23 - J2 * w**2) ** 2 + w**2 * (c12 + c23) ** 2
        k1 = c12 * w * (k23 * (c12 + c23) * w - (k23 - J2 * w**2) * c23 * w) / den
        k2 = c12 * w * (k23 * (k23 - J2 * w**2) + w**2 * c23 * (c12 + c23)) / den
        return k1 + j * k2
    if name == "E":
        b1 = closed_form("B", {"k12": p["k12"], "c23": p["c23"], "J2": p["J2"]}, w)
        b2 = closed_form("B", {"k12": p["k14"], "c23": p["c43"], "J2": p["J4"]}, w)
        return b1 + b2
    raise KeyError(name)


def positive(lo_exp, hi_exp):
    return st.floats(min_value=lo_exp, max_value=hi_exp).map(lambda e: 10.0**e)


PARAM_STRATEGY = {
    "k": positive(1, 5),  # N·m/rad
    "c": positive(-2, 3),  # N·m·s/rad
    "J": positive(-5, -1),  # kg·m²
}


def params_strategy(model):
    return st.fixed_dictionaries({n: PARAM_STRATEGY[n[0]] for n in model.param_names})


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_transmitted_stiffness_equals_closed_form(name, data):
    model = cf.get_model(name, friction="none")
    p = data.draw(params_strategy(model))
    f = data.draw(st.lists(positive(-1, 3), min_size=1, max_size=8))
    got = cf.dynamic_stiffness(model, p, freq_hz=f)
    want = closed_form(name, p, 2 * np.pi * np.asarray(f))
    np.testing.assert_allclose(got, want, rtol=RTOL, atol=1e-12 * np.max(np.abs(want)))


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
@settings(max_examples=60, deadline=None)
@given(data=st.data())
def test_driving_point_loss_is_a_dissipation(name, data):
    """Driving-point k″ ≥ 0 for every positive parameter set (with friction too)."""
    model = cf.get_model(name, friction="jenkins", torque_at="input")
    p = data.draw(params_strategy(cf.get_model(name, friction="none")))
    p["Tf"] = data.draw(positive(-2, 1))
    p["kf"] = data.draw(positive(2, 6))
    f = np.geomspace(0.1, 1000, 50)
    amp = data.draw(positive(-2, 0.5))
    s = cf.spectra(model, p, freq_hz=f, amplitude_deg=amp)
    scale = np.max(np.abs(s.storage) + np.abs(s.loss))
    assert np.all(s.loss >= -1e-12 * scale)


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_without_inertia_transmitted_equals_driving_point(name):
    model = cf.get_model(name, friction="none", inertia=False)
    f = np.geomspace(0.1, 1000, 30)
    parts = model.evaluate(2 * np.pi * f, 0.01, model.param_vector(model.defaults()))
    np.testing.assert_allclose(parts["transmitted"], parts["driving"], rtol=1e-12)
    assert not np.allclose(parts["transmitted"], 0)
