"""Helpers shared by the tests (data files, grids, truth sets)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
FREQ = np.geomspace(1.0, 200.0, 40)
AMPS = [0.1, 0.5, 1.5]

# Well-conditioned truth sets: every parameter leaves a mark in 1–200 Hz.
TRUTH = {
    "A": {"k13": 1163.0, "c13": 0.5, "Tf": 2.865},
    "B": {"k12": 1421.2, "c23": 20.0, "J2": 0.04, "Tf": 2.865},
    "C": {"k12": 2000.0, "k23": 2000.0, "c23": 5.0, "J2": 0.005, "Tf": 2.0},
    "D": {"c12": 15.0, "k23": 1200.0, "c23": 0.5, "J2": 0.02, "Tf": 2.865},
    "E": {"k12": 1000.0, "c23": 5.0, "J2": 0.004, "k14": 800.0, "c43": 60.0, "J4": 0.01, "Tf": 2.0},
}


def write_spectrum_csv(path, spec, header="# torque_at: output\n"):
    path.write_text(header + spec.to_pandas().to_csv(index=False), encoding="utf-8")
    return path
