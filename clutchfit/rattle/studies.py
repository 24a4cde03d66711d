"""The paper's rattle studies (Tables 2 and 3) and rattle maps over speed and torque.

Table 2: 750 rpm, one 300 N·m harmonic at 25, 50, 75 or 100 Hz (orders 1–4 of the firing
frequency), clutches static, A and D. Table 3: the same speed with a multi-harmonic engine
torque (:data:`MULTI_HARMONIC`). The clutches are the study clutches of
:mod:`clutchfit.rattle.clutches`.

A rattle map runs one independent simulation per (speed, torque) point: serially, or as
tasks on a Dask cluster (``dask.distributed``) with identical results, since every task is
the same deterministic computation.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from .. import units
from ..errors import OptionError
from .gearbox import Gearbox
from .run import Harmonic, simulate_rattle

COLUMNS = [
    "clutch",
    "frequency_hz",
    "rel_disp_deg",
    "energy_nm_rad",
    "max_rel_gear_acc_m_s2",
    "rattle",
    "impacts_per_s",
]
STUDY_RPM = 750.0
STUDY_AMPLITUDE = 300.0
# Table 3: the paper does not give its multi-harmonic torque; a four-cylinder idle gas
# torque falls with order, and its first firing order is taken at half the single-harmonic
# study's 300 N·m: 150, 75, 40, 20 N·m at 25, 50, 75, 100 Hz, in phase.
MULTI_HARMONIC = (Harmonic(1, 150.0), Harmonic(2, 75.0), Harmonic(3, 40.0), Harmonic(4, 20.0))

# Gaillard & Singh (2000), Tables 2 and 3 (their own, unpublished gearbox)
PAPER_TABLE2 = pd.DataFrame(
    {
        "clutch": ["A"] * 4 + ["D"] * 4 + ["static"] * 4,
        "frequency_hz": [25.0, 50.0, 75.0, 100.0] * 3,
        "rel_disp_deg": [0.1175, 0.1230, 0.0820, 0.0843, 0.0870, 0.0649, 0.0360, 0.0290]
        + [0.1569, 0.2684, 0.2434, 0.4153],
        "energy_nm_rad": [0.27, 0.576, 0.560, 0.789, 0.209, 0.315, 0.264, 0.283]
        + [0.32, 1.06, 1.44, 3.206],
        "max_rel_gear_acc_m_s2": [0.058, 0.265, 0.089, 0.090, 0.021, 0.061, 0.0, 0.0]
        + [0.100, 0.185, 0.353, 0.200],
        "rattle": [True] * 6 + [False, False] + [True] * 4,
    }
)
PAPER_TABLE3 = pd.DataFrame(
    {
        "clutch": ["A", "static"],
        "rel_disp_deg": [0.0743, 0.0929],
        "energy_nm_rad": [0.135, 0.156],
        "max_rel_gear_acc_m_s2": [0.2387, 0.387],
    }
)


def _row(clutch, freq, run) -> dict:
    m = run.metrics
    return {
        "clutch": clutch,
        "frequency_hz": freq,
        "rel_disp_deg": m["rel_disp_deg"],
        "energy_nm_rad": m["energy_nm_rad"],
        "max_rel_gear_acc_m_s2": m["max_rel_gear_acc_m_s2"],
        "rattle": m["rattle"],
        "impacts_per_s": m["impacts_per_s"],
    }


def table2(gearbox: Gearbox | None = None, clutches=("static", "A", "D"), **run) -> pd.DataFrame:
    """Table 2: single 300 N·m harmonic at 25, 50, 75, 100 Hz for each clutch."""
    gb = gearbox or Gearbox()
    rows = []
    f_fire = units.rpm_to_hz(STUDY_RPM) * gb.cylinders / 2.0
    for c in clutches:
        for order in (1, 2, 3, 4):
            r = simulate_rattle(c, STUDY_RPM, [Harmonic(order, STUDY_AMPLITUDE)], gearbox=gb, **run)
            rows.append(_row(r.clutch, order * f_fire, r))
    return pd.DataFrame(rows, columns=COLUMNS)


def table3(gearbox: Gearbox | None = None, clutches=("static", "A", "D"), **run) -> pd.DataFrame:
    """Table 3: the multi-harmonic engine torque; ``frequency_hz`` is the fundamental."""
    gb = gearbox or Gearbox()
    f_fire = units.rpm_to_hz(STUDY_RPM) * gb.cylinders / 2.0
    rows = []
    for c in clutches:
        r = simulate_rattle(c, STUDY_RPM, MULTI_HARMONIC, gearbox=gb, **run)
        rows.append(_row(r.clutch, f_fire, r))
    return pd.DataFrame(rows, columns=COLUMNS)


STUDIES = {"table2": table2, "table3": table3}


# -- rattle maps ----------------------------------------------------------------------------
MAP_COLUMNS = [
    "rpm",
    "torque_nm",
    "rel_disp_deg",
    "energy_nm_rad",
    "max_rel_gear_acc_m_s2",
    "rattle",
    "impacts_per_s",
]


def map_point(clutch, rpm, torque, order, gearbox, run) -> dict:
    """One point of a rattle map (a picklable task for Dask; a fit travels as its dict)."""
    if isinstance(clutch, dict):
        from ..fit.result import FitResult

        clutch = FitResult.from_dict(clutch)
    r = simulate_rattle(clutch, rpm, [Harmonic(order, torque)], gearbox=gearbox, **run)
    m = r.metrics
    return {"rpm": float(rpm), "torque_nm": float(torque), **{k: m[k] for k in MAP_COLUMNS[2:]}}


def rattle_map(
    clutch,
    rpm,
    torque,
    order: float = 1.0,
    gearbox: Gearbox | None = None,
    client=None,
    progress: bool = False,
    transient: float = 0.5,
    duration: float = 0.5,
) -> pd.DataFrame:
    """Rattle metrics over a grid of engine speeds (rpm) and harmonic amplitudes (N·m).

    Parameters
    ----------
    clutch : study clutch name, fit, or fit file path
    rpm, torque : sequences
        Grid axes; every pair is one task.
    order : float
        The harmonic's order of the firing frequency.
    client : dask.distributed.Client, optional
        Run the tasks on this cluster; None runs them here, one after the other.
    progress : bool
        Show a progress bar (Dask's for a cluster).
    """
    from ..fit.result import FitResult, load_fit

    gb = gearbox or Gearbox()
    rpm = [float(x) for x in np.atleast_1d(rpm)]
    torque = [float(x) for x in np.atleast_1d(torque)]
    if not rpm or not torque or min(rpm) <= 0:
        raise OptionError("a rattle map needs speeds > 0 rpm and at least one torque")
    if isinstance(clutch, str) and clutch.lower() not in ("static", "a", "d"):
        clutch = load_fit(clutch)
    if not isinstance(clutch, (str, FitResult)):
        raise OptionError("rattle map: the clutch is a study name or a fit")
    if isinstance(clutch, FitResult):
        clutch = clutch.to_dict()
    run = {"transient": transient, "duration": duration}
    points = [(n, t) for n in rpm for t in torque]
    if client is None:
        rows = []
        for i, (n, t) in enumerate(points):
            rows.append(map_point(clutch, n, t, order, gb, run))
            if progress:
                _bar(i + 1, len(points))
        if progress:
            _bar_end()
    else:
        futures = client.map(
            map_point,
            [clutch] * len(points),
            [p[0] for p in points],
            [p[1] for p in points],
            [order] * len(points),
            [gb] * len(points),
            [run] * len(points),
            pure=False,
        )
        if progress:
            from distributed import as_completed

            for i, _ in enumerate(as_completed(futures)):
                _bar(i + 1, len(points))
            _bar_end()
        rows = client.gather(futures)
    return pd.DataFrame(rows, columns=MAP_COLUMNS)


def _bar_end() -> None:
    import sys

    sys.stderr.write("\n")
    sys.stderr.flush()


def _bar(done: int, total: int) -> None:
    import sys

    width = 30
    filled = int(width * done / total)
    sys.stderr.write(f"\r[{'#' * filled}{'.' * (width - filled)}] {done}/{total}")
    sys.stderr.flush()


def local_client(workers: int | None = None):
    """A Dask LocalCluster on loopback (processes, one thread each) and its client."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:  # pragma: no cover
        raise OptionError(
            "rattle-map on Dask needs dask.distributed: pip install distributed"
        ) from None
    cluster = LocalCluster(
        n_workers=workers,
        threads_per_worker=1,
        host="127.0.0.1",
        dashboard_address=None,
        processes=True,
    )
    return Client(cluster), cluster
