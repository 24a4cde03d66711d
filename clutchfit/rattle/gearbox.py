"""The gearbox of the rattle studies: a documented passenger-car parameter set, in neutral.

Gaillard & Singh (2000) do not publish their gearbox values, so every value below is a
choice, with its reasoning. The setting is the classic idle (neutral) rattle case: engine at
idle speed, gearbox in neutral, the clutch engaged and working in its soft first stage, the
input shaft driving an unloaded loose gear whose only load is its drag. SI units throughout
(the CLI and JSON files take the same SI names).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field, fields, replace
from pathlib import Path

from ..errors import InputError, OptionError, unknown


def _p(value, unit, why):
    return field(default=value, metadata={"unit": unit, "why": why})


@dataclass(frozen=True)
class Gearbox:
    """Inertias, shaft, mesh, drag and engine of the 4-DOF rattle model (SI)."""

    J1: float = _p(
        0.35,
        "kg·m²",
        "flywheel (single-mass flywheels of 1.6–2.0 l engines: 0.15–0.25 kg·m²) with the"
        " clutch cover, crankshaft, pulley and the rotating share of rods and pistons",
    )
    J2: float = _p(
        0.004,
        "kg·m²",
        "clutch hub and disc output side with the input shaft's own inertia; passenger-car"
        " driven discs are 2–6e-3 kg·m²",
    )
    J3: float = _p(
        0.006,
        "kg·m²",
        "input gear with the countershaft cluster referred to the input shaft (neutral: every"
        " fixed gear turns)",
    )
    J4: float = _p(
        5.0e-4,
        "kg·m²",
        "the loose (idler) gear that rattles: a 90 mm gear of 15 mm face width is ~5e-4 kg·m²",
    )
    k_shaft: float = _p(
        1.0e4,
        "N·m/rad",
        "input-shaft torsional stiffness between hub spline and input gear (25 mm shaft,"
        " ~200 mm long: GJ/L ≈ 1.5e4; the spline's compliance brings it near 1e4)",
    )
    c_shaft: float = _p(
        1.0,
        "N·m·s/rad",
        "input-shaft damping (structural, spline friction, oil): about 10 % of critical for"
        " its mode between J2 and J3 (~330 Hz)",
    )
    r3: float = _p(0.030, "m", "base radius of the input (driving) gear")
    r4: float = _p(0.045, "m", "base radius of the loose (driven) gear: ratio 1.5")
    k_mesh: float = _p(
        2.0e8,
        "N/m",
        "mean mesh stiffness along the line of action: ~1.4e7 N/m per mm of face width (ISO"
        " 6336 c_γ ≈ 14 N/(mm·µm)) times 15 mm",
    )
    c_mesh: float = _p(
        600.0,
        "N·s/m",
        "mesh damping in contact only: about 5 % of critical for the two gears' mesh mode",
    )
    backlash: float = _p(
        1.0e-4,
        "m",
        "total circumferential backlash along the line of action (0.05–0.2 mm is usual)",
    )
    drag3: float = _p(
        0.5,
        "N·m",
        "drag torque on the input side (countershaft bearings, oil churning) at idle speed",
    )
    drag4: float = _p(
        0.022,
        "N·m",
        "drag torque on the loose gear: needle bearing, oil film and churning of warm oil"
        " (0.01–0.1 N·m on passenger-car idler gears; cold oil is higher). With J4 it sets"
        " the rattle threshold: the gear leaves its flank when the input gear decelerates"
        " faster than (r4/r3)·drag4/J4 = 66 rad/s²",
    )
    cdrag3: float = _p(
        2.0e-3, "N·m·s/rad", "speed-proportional part of the input-side drag (oil viscous)"
    )
    cdrag4: float = _p(
        2.0e-5, "N·m·s/rad", "speed-proportional part of the loose-gear drag (oil viscous)"
    )
    cylinders: int = _p(
        4, "-", "four-stroke four-cylinder: the firing frequency is 2 × the crank speed"
    )
    mean_torque: float | None = _p(
        None,
        "N·m",
        "mean engine torque Tem; default: the drag at the set speed, so the mean speed holds",
    )
    parallel_stiffness: float = _p(
        0.0,
        "N·m/rad",
        "for a clutch model without static stiffness (B, D, E): 0 passes the mean torque"
        " from flywheel to hub as a constant (mean-free: the network carries only the"
        " fluctuation); > 0 puts a spring of this stiffness in parallel to carry it",
    )
    coulomb_stiffness: float = _p(
        5.0e4,
        "N·m/rad",
        "stick stiffness given to a rigid (Coulomb) friction element in the time domain",
    )

    def describe(self) -> list[tuple[str, object, str, str]]:
        """(name, value, unit, reasoning) for every parameter."""
        return [
            (f.name, getattr(self, f.name), f.metadata["unit"], f.metadata["why"])
            for f in fields(self)
        ]

    def updated(self, changes: dict, source: str = "--set") -> Gearbox:
        """A copy with some values changed; unknown names fail with a suggestion."""
        names = [f.name for f in fields(self)]
        clean = {}
        for k, v in changes.items():
            if k not in names:
                raise unknown(f"gearbox parameter ({source})", k, names)
            if k == "mean_torque" and v is None:
                clean[k] = None
                continue
            try:
                val = float(v)
            except (TypeError, ValueError):
                raise OptionError(
                    f"{source}: gearbox parameter {k} needs a number, got {v!r}"
                ) from None
            if k == "cylinders":
                if val != int(val) or val < 1:
                    raise OptionError(f"{source}: cylinders must be a positive integer")
                val = int(val)
            elif k != "mean_torque" and not val >= 0.0:
                raise OptionError(f"{source}: gearbox parameter {k} must be >= 0, got {v!r}")
            clean[k] = val
        out = replace(self, **clean)
        for k in ("J1", "J2", "J3", "J4", "r3", "r4", "k_mesh", "k_shaft"):
            if getattr(out, k) <= 0:
                raise OptionError(f"{source}: gearbox parameter {k} must be > 0")
        return out

    def to_dict(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, path) -> Gearbox:
        """Defaults overridden by a JSON object of SI values (``{"J1": 0.25, ...}``)."""
        path = Path(path)
        try:
            data = json.loads(path.read_text())
        except FileNotFoundError:
            raise InputError("no such file", path) from None
        except json.JSONDecodeError as exc:
            raise InputError(f"not JSON: {exc.msg}", path, exc.lineno, exc.colno) from None
        if not isinstance(data, dict):
            raise InputError("a gearbox file is a JSON object of SI values", path)
        data.pop("_comment", None)
        return cls().updated(data, source=str(path))


def mean_drag(gb: Gearbox, omega: float) -> float:
    """The gearbox drag at crank speed ``omega`` (rad/s) referred to the input shaft (N·m)."""
    ratio = gb.r3 / gb.r4  # loose-gear speed per input-shaft speed
    return gb.drag3 + gb.cdrag3 * omega + (gb.drag4 + gb.cdrag4 * omega * ratio) * ratio
