"""Gear rattle: the 4-DOF gearbox of Gaillard & Singh (2000) §7 with a clutch model."""

from .gearbox import Gearbox
from .run import Harmonic, RattleRun, simulate_rattle

__all__ = ["Gearbox", "Harmonic", "RattleRun", "simulate_rattle"]
