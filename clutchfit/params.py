"""Named, bounded parameter records (lmfit style) and parameter sets with provenance."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from .errors import OptionError, unknown


@dataclass(frozen=True)
class Parameter:
    """One model parameter, SI.

    Attributes
    ----------
    name : str
        The paper's name (``k12``, ``c23``, ``J2``, ``Tf``, ...).
    value : float
        Default or fitted value in SI units.
    min, max : float
        Physical bounds (``min`` may be 0 for inertias and friction).
    vary : bool
        Whether a fit may change it.
    unit : str
        SI unit label.
    description : str
        One line.
    """

    name: str
    value: float
    min: float
    max: float
    unit: str
    description: str
    vary: bool = True

    def with_value(self, value: float) -> Parameter:
        return replace(self, value=float(value))


@dataclass
class ParameterSet:
    """Values keyed by parameter name (SI floats) plus where they came from."""

    values: dict[str, float]
    source: str = "user"
    notes: dict[str, str] = field(default_factory=dict)

    def __getitem__(self, key: str) -> float:
        return self.values[key]

    def as_dict(self) -> dict[str, float]:
        return dict(self.values)


def parse_assignments(items, valid, what="parameter") -> dict[str, str]:
    """Parse ``["c12=15", "k23=1200"]`` into a dict, checking names against ``valid``."""
    out: dict[str, str] = {}
    for item in items or []:
        if "=" not in item:
            raise OptionError(f"expected NAME=VALUE for {what}, got {item!r}")
        name, _, value = item.partition("=")
        name = name.strip()
        if name not in valid:
            raise unknown(what, name, valid)
        out[name] = value.strip()
    return out


def parse_float(text: str, what: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise OptionError(f"{what}: {text!r} is not a number") from None
    if not math.isfinite(value):
        raise OptionError(f"{what}: {text!r} is not finite")
    return value


def parse_grid(text: str, what: str):
    """``"1:200:400"`` (linear), ``"1:200:400:log"`` (geometric) or ``"0.1,0.5,1.5"``."""
    import numpy as np

    text = str(text).strip()
    if ":" in text:
        parts = text.split(":")
        spacing = "lin"
        if len(parts) == 4:
            spacing = parts.pop().strip().lower()
            if spacing not in ("lin", "log"):
                raise OptionError(f"{what}: spacing {spacing!r} must be 'lin' or 'log'")
        if len(parts) != 3:
            raise OptionError(f"{what}: expected START:STOP:COUNT[:log], got {text!r}")
        start, stop = parse_float(parts[0], what), parse_float(parts[1], what)
        try:
            count = int(parts[2])
        except ValueError:
            raise OptionError(f"{what}: count {parts[2]!r} is not a whole number") from None
        if count < 1 or count > 1_000_000:
            raise OptionError(f"{what}: count must be 1..1000000, got {count}")
        if spacing == "log":
            if start <= 0 or stop <= 0:
                raise OptionError(f"{what}: a log grid needs positive ends")
            return np.geomspace(start, stop, count)
        return np.linspace(start, stop, count)
    values = [parse_float(v, what) for v in text.split(",") if v.strip()]
    if not values:
        raise OptionError(f"{what}: no values in {text!r}")
    return np.array(values)
