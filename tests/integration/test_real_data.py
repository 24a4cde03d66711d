"""The shipped real friction-damper loops: conversion, features, the shipped fit."""

from __future__ import annotations

import numpy as np

import clutchfit as cf
from clutchfit.validate import validate

from ..helpers import ROOT

DATA = ROOT / "datasets" / "friction_damper_loops.csv"


def test_features_of_the_measured_loops():
    loops = cf.read_data(DATA)
    assert loops.translational and len(loops.loops) == 10
    f = loops.features_table()
    # the tests' nominal amplitudes are 0.5, 1 and 1.5 in; the 1 Hz, 1.5 in test stops short
    nominal = np.array([0.5, 1.0, 1.5, 0.5, 1.0, 1.5, 0.5, 1.0, 1.5, 0.5]) * 0.0254
    ok = f.loop_id != "1Hz_1.5in"
    np.testing.assert_allclose(f.amplitude_m[ok], nominal[ok], rtol=0.01)
    np.testing.assert_allclose(f.frequency_hz, [0.25] * 3 + [0.5] * 3 + [1.0] * 3 + [2.0])
    # dry friction: the energy per cycle grows about linearly with the amplitude
    psi = f.energy_per_amplitude_n
    assert psi.min() > 2e4 and psi.max() < 4e4


def test_shipped_static_fit_reproduces_the_loop_energy():
    fit = cf.load_fit(ROOT / "fits" / "friction_damper_loops_static.json")
    assert fit.success and fit.model.name == "static"
    v = validate(fit, cf.read_data(DATA)).table
    # numbers quoted in datasets/README.md
    assert v.area_error.median() < 0.05
    assert v.nrmse.median() < 0.3
