"""Unit conversions: the only place where degrees, Hz and N·m/deg meet SI.

Inside clutchfit every quantity is SI: rad, rad/s, N·m, N·m/rad, N·m·s/rad, kg·m².
Degrees, Hz and N·m/deg are display and file units. Every conversion between the two
goes through this module, so that no other module multiplies by ``pi / 180``.
"""

from __future__ import annotations

import math

import numpy as np

RAD_PER_DEG = math.pi / 180.0
DEG_PER_RAD = 180.0 / math.pi
TWO_PI = 2.0 * math.pi


def deg_to_rad(x):
    """Angle in degrees -> rad (scalars stay scalars, arrays pass through numpy)."""
    return np.multiply(x, RAD_PER_DEG)


def rad_to_deg(x):
    """Angle in rad -> degrees."""
    return np.multiply(x, DEG_PER_RAD)


def hz_to_rad_s(f):
    """Frequency in Hz -> angular frequency in rad/s."""
    return np.multiply(f, TWO_PI)


def rad_s_to_hz(w):
    """Angular frequency in rad/s -> Hz."""
    return np.divide(w, TWO_PI)


def m_to_um(x):
    """Length: metres to micrometres (mesh deflections for display)."""
    return np.asarray(x, float) * 1e6


def rpm_to_rad_s(n):
    """Speed: revolutions per minute to rad/s."""
    return (
        np.asarray(n, float) * (2.0 * np.pi / 60.0)
        if np.ndim(n)
        else float(n) * (2.0 * np.pi / 60.0)
    )


def rpm_to_hz(n):
    """Speed: revolutions per minute to revolutions per second (Hz)."""
    return np.asarray(n, float) / 60.0 if np.ndim(n) else float(n) / 60.0


def per_deg_to_per_rad(k):
    """Stiffness in N·m/deg -> N·m/rad."""
    return np.multiply(k, DEG_PER_RAD)


def per_rad_to_per_deg(k):
    """Stiffness in N·m/rad -> N·m/deg."""
    return np.multiply(k, RAD_PER_DEG)


# Column suffixes of the data files (DESIGN §2.1, §2.2): quantity -> {suffix: factor to SI}.
# A value in the file times the factor is the SI value. Rotational and translational rigs
# share the core: a translational file's SI unit (m, N, N/m) simply stands where rad, N·m
# and N·m/rad stand.
COLUMN_UNITS: dict[str, dict[str, float]] = {
    "frequency": {"hz": TWO_PI, "rad_s": 1.0},
    "amplitude": {"deg": RAD_PER_DEG, "rad": 1.0, "m": 1.0, "mm": 1e-3},
    "mean": {"deg": RAD_PER_DEG, "rad": 1.0, "m": 1.0, "mm": 1e-3},
    "storage_stiffness": {"nm_per_deg": DEG_PER_RAD, "nm_per_rad": 1.0, "n_per_m": 1.0},
    "loss_stiffness": {"nm_per_deg": DEG_PER_RAD, "nm_per_rad": 1.0, "n_per_m": 1.0},
    "energy_per_cycle": {"nm_rad": 1.0, "j": 1.0},
    "energy_per_amplitude": {"nm": 1.0, "n": 1.0},
    "loss_factor": {"": 1.0},
    "time": {"s": 1.0},
    "angle": {"deg": RAD_PER_DEG, "rad": 1.0},
    "displacement": {"m": 1.0, "mm": 1e-3},
    "torque": {"nm": 1.0},
    "force": {"n": 1.0, "kn": 1e3},
}

# What a file unit is called when printed.
DISPLAY_UNITS = {
    "frequency": ("Hz", 1.0 / TWO_PI),
    "amplitude": ("deg", DEG_PER_RAD),
    "mean": ("deg", DEG_PER_RAD),
    "storage_stiffness": ("N·m/deg", RAD_PER_DEG),
    "loss_stiffness": ("N·m/deg", RAD_PER_DEG),
    "energy_per_cycle": ("N·m·rad", 1.0),
    "energy_per_amplitude": ("N·m", 1.0),
    "loss_factor": ("-", 1.0),
}


def split_column(name: str) -> tuple[str, str, float, bool] | None:
    """Parse a data column name into ``(quantity, suffix, factor_to_si, is_std)``.

    ``storage_stiffness_nm_per_deg_std`` -> ``("storage_stiffness", "nm_per_deg", 57.29..., True)``.
    Returns ``None`` for a name that is not a known quantity column.
    """
    is_std = name.endswith("_std")
    base = name[:-4] if is_std else name
    for quantity, suffixes in COLUMN_UNITS.items():
        if base == quantity and "" in suffixes:
            return quantity, "", suffixes[""], is_std
        for suffix, factor in suffixes.items():
            if suffix and base == f"{quantity}_{suffix}":
                return quantity, suffix, factor, is_std
    return None


def to_display(quantity: str, si_value):
    """SI value of a spectrum quantity -> (value in file/display units, unit label)."""
    label, factor = DISPLAY_UNITS[quantity]
    return np.asarray(si_value, dtype=float) * factor, label


# Units of model parameters, by the kind of element they belong to (SI) and their
# display form (the paper reports stiffness in N·m/deg).
PARAM_DISPLAY = {
    "N·m/rad": ("N·m/deg", RAD_PER_DEG),
    "N·m·s/rad": ("N·m·s/deg", RAD_PER_DEG),
    "kg·m²": ("kg·m²", 1.0),
    "N·m": ("N·m", 1.0),
    "Hz": ("Hz", 1.0),
}


def param_to_display(value: float, unit: str) -> tuple[float, str]:
    """A parameter value in SI -> (value, unit) in display units (N·m/deg, ...)."""
    label, factor = PARAM_DISPLAY.get(unit, (unit, 1.0))
    return value * factor, label


# A translational rig (force against displacement) uses the same core: its SI units stand
# where the rotational ones do.
TRANSLATIONAL = {
    "N·m/rad": "N/m",
    "N·m·s/rad": "N·s/m",
    "kg·m²": "kg",
    "N·m": "N",
    "rad": "m",
    "kg·m": "kg",
    "kg·m²/rad": "kg",
}


def unit_label(unit: str, kind: str = "rotational") -> str:
    """The SI unit label of a parameter for a rotational or translational rig."""
    return TRANSLATIONAL.get(unit, unit) if kind == "translational" else unit
