"""Registry, options, parameter specs, and that the CasADi graph is built once."""

from __future__ import annotations

import numpy as np
import pytest

import clutchfit as cf
from clutchfit.errors import OptionError

EXPECTED = {
    "A": ["k13", "c13"],
    "B": ["k12", "c23", "J2"],
    "C": ["k12", "k23", "c23", "J2"],
    "D": ["c12", "k23", "c23", "J2"],
    "E": ["k12", "c23", "J2", "k14", "c43", "J4"],
}


@pytest.mark.parametrize("name", cf.MODEL_NAMES)
def test_parameter_names_units_bounds(name):
    m = cf.get_model(name, friction="none")
    assert m.param_names == EXPECTED[name]
    for p in m.parameters:
        assert p.unit in ("N·m/rad", "N·m·s/rad", "kg·m²")
        assert p.min <= p.value <= p.max and p.description
    assert cf.get_model(name).param_names == [*EXPECTED[name], "Tf"]
    assert cf.get_model(name, friction="jenkins").param_names[-2:] == ["Tf", "kf"]
    no_j = [n for n in EXPECTED[name] if not n.startswith("J")]
    assert cf.get_model(name, friction="none", inertia=False).param_names == no_j


def test_unknown_names_fail_with_suggestions():
    with pytest.raises(OptionError, match=r"unknown model 'F'.*valid: A, B, C, D, E"):
        cf.get_model("F")
    with pytest.raises(OptionError, match=r"did you mean 'coulomb'"):
        cf.get_model("A", friction="coulomb2")
    with pytest.raises(OptionError, match=r"did you mean 'torque_at'"):
        cf.get_model("A", torque_a="input")
    with pytest.raises(OptionError, match="did you mean 'k12'"):
        cf.dynamic_stiffness(cf.get_model("B"), {"k21": 1, "c23": 1, "J2": 0, "Tf": 1}, 1.0, 1.0)


def test_friction_needs_amplitude():
    with pytest.raises(OptionError, match="amplitude"):
        cf.dynamic_stiffness(cf.get_model("A"), freq_hz=[1.0])


def test_casadi_function_built_once_and_reused():
    m1, m2 = cf.get_model("E"), cf.get_model("E")
    assert m1.function is m2.function
    assert m1.numpy_function is m2.numpy_function
    assert cf.get_model("E", friction="jenkins").function is not m1.function


def test_many_frequencies_without_rebuilding():
    m = cf.get_model("E")
    f = np.linspace(1, 500, 10_000)
    before = m.function
    k = cf.dynamic_stiffness(m, freq_hz=f, amplitude_deg=1.0)
    assert k.shape == (10_000,) and m.function is before
    # the numpy translation and CasADi's own evaluation agree
    out = m.function(2 * np.pi * f[None, :], np.radians(1.0), m.param_vector(m.defaults()))
    casadi_k = [np.asarray(o).ravel() for o in out]
    np.testing.assert_allclose(k.real, casadi_k[0] + casadi_k[4], rtol=1e-13)
    np.testing.assert_allclose(k.imag, casadi_k[1] + casadi_k[5], rtol=1e-13)
