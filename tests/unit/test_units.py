"""Unit conversions and column names (the one module that converts)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from clutchfit import units


def test_conversions_round_trip():
    x = np.array([0.1, 1.0, 90.0])
    np.testing.assert_allclose(units.rad_to_deg(units.deg_to_rad(x)), x, rtol=1e-15)
    assert units.deg_to_rad(180.0) == pytest.approx(math.pi, rel=1e-15)
    assert units.hz_to_rad_s(1.0) == pytest.approx(2 * math.pi, rel=1e-15)
    # 20.3 N·m/deg is 1163.1 N·m/rad
    assert units.per_deg_to_per_rad(20.3) == pytest.approx(20.3 * 180 / math.pi, rel=1e-15)
    assert units.per_rad_to_per_deg(units.per_deg_to_per_rad(20.3)) == pytest.approx(20.3)


@pytest.mark.parametrize(
    "name, expected",
    [
        ("storage_stiffness_nm_per_deg", ("storage_stiffness", "nm_per_deg", 180 / math.pi, False)),
        ("storage_stiffness_nm_per_rad_std", ("storage_stiffness", "nm_per_rad", 1.0, True)),
        ("amplitude_deg", ("amplitude", "deg", math.pi / 180, False)),
        ("energy_per_cycle_nm_rad", ("energy_per_cycle", "nm_rad", 1.0, False)),
        ("loss_factor", ("loss_factor", "", 1.0, False)),
        ("frequency_hz", ("frequency", "hz", 2 * math.pi, False)),
        ("displacement_m", ("displacement", "m", 1.0, False)),
        ("stiffness", None),
    ],
)
def test_split_column(name, expected):
    got = units.split_column(name)
    if expected is None:
        assert got is None
    else:
        assert got[:2] == expected[:2] and got[3] == expected[3]
        assert got[2] == pytest.approx(expected[2], rel=1e-15)
