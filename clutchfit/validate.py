"""Validation of a fit in the time domain against measured loops.

Each measured loop's angle history drives the fitted model (from rest, the same path, see
:func:`clutchfit.simulate.simulate_path`); over the loop's steady cycles the simulated and
measured torques are compared: torque NRMSE (RMS difference over the measured torque's
standard deviation), loop-area error and storage-stiffness error (relative). A spectrum file
is compared point by point (k′ and the loss quantity, relative).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import units
from .data.loops import LoopSet, _harmonic
from .data.spectrum import Spectrum
from .simulate import simulate_path

THRESHOLDS = {"max_nrmse": 0.05, "max_area_error": 0.05, "max_storage_error": 0.05}


@dataclass
class Validation:
    """Per-loop (or per-point) errors, thresholds and the verdict."""

    table: pd.DataFrame
    thresholds: dict
    kind: str
    loops: list | None = None  # (loop, simulated torque) for plotting
    translational: bool = False

    @property
    def passed(self) -> bool:
        return bool(self.table["passed"].all())

    def to_pandas(self) -> pd.DataFrame:
        return self.table.copy()

    def text(self) -> str:
        t = self.table.to_string(index=False, float_format=lambda v: f"{v:.4g}")
        n_bad = int((~self.table["passed"]).sum())
        verdict = "PASSED" if self.passed else f"FAILED ({n_bad} of {len(self.table)})"
        lim = ", ".join(f"{k} {v:g}" for k, v in self.thresholds.items())
        return f"{t}\nvalidation {verdict}; thresholds: {lim}"


def validate(fit, data, **thresholds) -> Validation:
    """Compare a fit with measured loops (LoopSet) or a spectrum; see the module text."""
    th = dict(THRESHOLDS)
    for k, v in thresholds.items():
        if v is not None:
            th[k] = float(v)
    if isinstance(data, LoopSet):
        return _validate_loops(fit, data, th)
    if isinstance(data, Spectrum):
        return _validate_spectrum(fit, data, th)
    raise TypeError("validate needs a LoopSet or a Spectrum")


def _validate_loops(fit, loops: LoopSet, th) -> Validation:
    rows, pairs = [], []
    for lp in loops.loops:
        sim = simulate_path(fit, None, lp.time, lp.angle, amplitude=lp.amplitude)
        s = lp.steady
        t, ang, meas, simu = lp.time[s], lp.angle[s], lp.torque[s], sim[s]
        w = float(units.hz_to_rad_s(lp.freq_hz))
        nrmse = float(np.sqrt(np.mean((simu - meas) ** 2)) / np.std(meas))
        _, a_th = _harmonic(t, ang, w)
        _, a_sim = _harmonic(t, simu, w)
        ks = (a_sim / a_th).real
        km = lp.features["storage_si"]
        ang_c = np.append(ang, ang[0])
        sim_c = np.append(simu, simu[0])
        area_sim = float(np.sum(0.5 * (sim_c[1:] + sim_c[:-1]) * np.diff(ang_c)))
        area_sim /= lp.features["cycles"]
        area_meas = lp.features["energy_per_cycle_si"]
        area_err = abs(area_sim - area_meas) / max(abs(area_meas), 1e-300)
        k_err = abs(ks - km) / max(abs(km), 1e-300)
        ok = (
            nrmse <= th["max_nrmse"]
            and area_err <= th["max_area_error"]
            and (k_err <= th["max_storage_error"])
        )
        rows.append(
            {
                "loop_id": lp.loop_id,
                "frequency_hz": lp.freq_hz,
                "amplitude_si": lp.amplitude,
                "nrmse": nrmse,
                "area_error": area_err,
                "storage_error": k_err,
                "passed": ok,
            }
        )
        pairs.append((lp, sim))
    return Validation(pd.DataFrame(rows), th, "loops", pairs, loops.translational)


def _validate_spectrum(fit, data: Spectrum, th) -> Validation:
    pred = fit.predict(data)
    es = np.abs(pred["storage"] - data.storage) / np.maximum(np.abs(data.storage), 1e-300)
    el = np.abs(pred["loss"] - data.loss) / np.maximum(np.abs(data.loss), 1e-300)
    ok = (es <= th["max_storage_error"]) & (el <= th["max_area_error"])
    table = pd.DataFrame(
        {
            "frequency_hz": data.freq_hz,
            "amplitude_si": data.amplitude,
            "storage_error": es,
            "loss_error": el,
            "passed": ok,
        }
    )
    return Validation(
        table, {k: th[k] for k in ("max_storage_error", "max_area_error")}, "spectrum"
    )
