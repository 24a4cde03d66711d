"""Gear rattle: the 4-DOF gearbox of Gaillard & Singh (2000) §7 with a clutch model."""

from .gearbox import Gearbox
from .run import Harmonic, RattleRun, simulate_rattle
from .studies import rattle_map, table2, table3

__all__ = ["Gearbox", "Harmonic", "RattleRun", "rattle_map", "simulate_rattle", "table2", "table3"]
