r"""Loop files (time series of angle and torque) and their features (DESIGN §2.2).

Per loop: the excitation frequency (given, or from the angle's spectrum refined by a
least-squares sine fit), the steady cycles (the ramp-in and ramp-out of the amplitude are
dropped: whole cycles whose angle amplitude is within ``steady_tol`` of the largest), an
optional zero-phase low-pass filter, and then over whole steady cycles the first harmonics

.. math:: \theta(t) \approx \theta_m + \mathrm{Re}(\hat\theta e^{i\omega t}),\quad
          T(t) \approx T_m + \mathrm{Re}(\hat T e^{i\omega t}),\quad
          k' + i k'' = \hat T/\hat\theta,

the loop area :math:`\Delta_d = \oint T\,d\theta` per cycle and :math:`\psi = \Delta_d/\Theta`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
from scipy.optimize import minimize_scalar
from scipy.signal import butter, sosfiltfilt

from .. import units
from ..errors import InputError, OptionError
from .spectrum import Spectrum
from .table import Table, read_table

ANGLE = ("angle", "displacement")
TORQUE = ("torque", "force")


@dataclass
class MeasuredLoop:
    """One loop: SI samples and, once analysed, its steady cycles and features."""

    loop_id: str
    time: np.ndarray
    angle: np.ndarray
    torque: np.ndarray
    first_row: int
    freq_hz: float | None = None
    amplitude: float | None = None
    mean: float | None = None
    steady: slice | None = None
    features: dict = field(default_factory=dict)


@dataclass
class LoopSet:
    """The loops of one file and the spectrum of their features."""

    loops: list
    path: str
    sha256: str
    metadata: dict
    translational: bool = False

    def features(self) -> pd.DataFrame:
        rows = [{"loop_id": lp.loop_id, **lp.features} for lp in self.loops]
        return pd.DataFrame(rows)

    def to_spectrum(self) -> Spectrum:
        f = self.features()
        amp = f["amplitude_si"].to_numpy()
        md = dict(self.metadata)
        md.setdefault("torque_at", md.get("torque_at", "output"))
        md["source"] = "loop features"
        if self.translational:
            md["kind"] = "translational"
        return Spectrum(
            omega=units.hz_to_rad_s(f["frequency_hz"].to_numpy()),
            amplitude=amp,
            storage=f["storage_si"].to_numpy(),
            loss=f["energy_per_cycle_si"].to_numpy() / (np.pi * amp**2),
            loss_kind="loss",
            loss_source="energy_per_cycle",
            mean=f["mean_si"].to_numpy(),
            loop_id=f["loop_id"].to_numpy(dtype=str),
            metadata=md,
            path=self.path,
            sha256=self.sha256,
        )

    def features_table(self) -> pd.DataFrame:
        """Features in file units (the spectrum format, plus loop_id and cycles)."""
        f = self.features()
        if self.translational:
            return pd.DataFrame(
                {
                    "loop_id": f.loop_id,
                    "frequency_hz": f.frequency_hz,
                    "amplitude_m": f.amplitude_si,
                    "mean_m": f.mean_si,
                    "storage_stiffness_n_per_m": f.storage_si,
                    "loss_stiffness_n_per_m": f.loss_si,
                    "energy_per_cycle_j": f.energy_per_cycle_si,
                    "energy_per_amplitude_n": f.energy_per_cycle_si / f.amplitude_si,
                    "cycles": f.cycles,
                }
            )
        return pd.DataFrame(
            {
                "loop_id": f.loop_id,
                "frequency_hz": f.frequency_hz,
                "amplitude_deg": units.rad_to_deg(f.amplitude_si),
                "mean_deg": units.rad_to_deg(f.mean_si),
                "storage_stiffness_nm_per_deg": units.per_rad_to_per_deg(f.storage_si),
                "loss_stiffness_nm_per_deg": units.per_rad_to_per_deg(f.loss_si),
                "energy_per_cycle_nm_rad": f.energy_per_cycle_si,
                "energy_per_amplitude_nm": f.energy_per_cycle_si / f.amplitude_si,
                "cycles": f.cycles,
            }
        )


def _column(table: Table, names, required=True):
    for q in names:
        for c in table.columns:
            parsed = units.split_column(c)
            if parsed and parsed[0] == q and not parsed[3]:
                return c, parsed[2], q
    if required:
        example = {"angle": "angle_deg", "torque": "torque_nm"}[names[0]]
        raise InputError(
            f"missing column for {names[0]} (e.g. {example!r})", table.path, column=example
        )
    return None


def estimate_frequency(t, x) -> float:
    """Excitation frequency (Hz) of a sampled signal: FFT peak, refined by a sine fit."""
    x = x - np.mean(x)
    dt = float(np.median(np.diff(t)))
    n = 1 << int(math.ceil(math.log2(max(len(x), 16)))) + 2
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x)), n))
    freqs = np.fft.rfftfreq(n, dt)
    k = int(np.argmax(spec[1:]) + 1)
    f0 = freqs[k]
    df = freqs[1] - freqs[0]

    def rss(f):  # residual of the best sine of frequency f
        w = float(units.hz_to_rad_s(f))
        basis = np.column_stack([np.cos(w * t), np.sin(w * t), np.ones_like(t)])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        r = x - basis @ coef
        return float(r @ r)

    res = minimize_scalar(
        rss,
        bounds=(max(f0 - 2 * df, df / 2), f0 + 2 * df),
        method="bounded",
        options={"xatol": 1e-9 * max(f0, 1.0)},
    )
    return float(res.x)


def _harmonic(t, y, w):
    """(mean, complex amplitude) of y over t for the e^{iωt} convention."""
    c, s = np.cos(w * t), np.sin(w * t)
    basis = np.column_stack([np.ones_like(t), c, s])
    coef, *_ = np.linalg.lstsq(basis, y, rcond=None)
    return coef[0], coef[1] - 1j * coef[2]


def analyse(loop: MeasuredLoop, table: Table, steady_tol=0.03, lowpass_hz=None):
    t, th, tq = loop.time, loop.angle, loop.torque
    where = dict(path=table.path, row=loop.first_row)
    if np.ptp(th) <= 1e-12 * max(1.0, np.max(np.abs(th))):
        raise InputError(f"loop {loop.loop_id}: the angle is constant, no loop to analyse", **where)
    if lowpass_hz is not None:
        fs = 1.0 / float(np.median(np.diff(t)))
        if not 0 < lowpass_hz < fs / 2:
            raise OptionError(
                f"--lowpass {lowpass_hz:g} Hz must be between 0 and the Nyquist "
                f"frequency {fs / 2:g} Hz of the file"
            )
        sos = butter(4, lowpass_hz, fs=fs, output="sos")
        if len(t) > 30:
            th, tq = sosfiltfilt(sos, th), sosfiltfilt(sos, tq)
    given = loop.freq_hz
    f = given or estimate_frequency(t, th)
    for attempt in range(3):
        i0, i1, ncyc = _steady_cycles(loop, t, th, f, steady_tol, where)
        if given or attempt == 2:
            break
        # re-estimate on the steady cycles alone: the ramps bias a whole-record estimate
        f_new = estimate_frequency(t[i0:i1], th[i0:i1])
        if abs(f_new - f) <= 1e-9 * f:
            break
        f = f_new
    w = float(units.hz_to_rad_s(f))
    ts, ths, tqs = t[i0:i1], th[i0:i1], tq[i0:i1]
    m_th, a_th = _harmonic(ts, ths, w)
    m_tq, a_tq = _harmonic(ts, tqs, w)
    k = a_tq / a_th
    amp = abs(a_th)
    th_c = np.append(ths, ths[0])
    tq_c = np.append(tqs, tqs[0])
    area = float(np.sum(0.5 * (tq_c[1:] + tq_c[:-1]) * np.diff(th_c))) / ncyc
    loop.freq_hz, loop.amplitude, loop.mean = f, amp, m_th
    loop.steady = slice(i0, i1)
    loop.features = {
        "frequency_hz": f,
        "amplitude_si": amp,
        "mean_si": float(m_th),
        "storage_si": float(k.real),
        "loss_si": float(k.imag),
        "energy_per_cycle_si": area,
        "cycles": int(ncyc),
        "mean_torque_si": float(m_tq),
    }
    return loop


def _steady_cycles(loop, t, th, f, steady_tol, where):
    """(first sample, end sample, cycles) of the longest run of steady whole cycles."""
    w = float(units.hz_to_rad_s(f))
    period = 1.0 / f
    _, a_all = _harmonic(t, th, w)
    t0 = t[0] + ((-np.angle(a_all)) / w) % period  # first time of phase 0 (angle max)
    n_cyc = int(math.floor((t[-1] - t0) / period + 1e-9))
    if n_cyc < 1:
        raise InputError(f"loop {loop.loop_id}: no whole cycle of {f:g} Hz in the record", **where)
    edges = t0 + period * np.arange(n_cyc + 1)
    idx = np.searchsorted(t, edges)
    amps = np.array(
        [
            0.5 * np.ptp(th[idx[k] : idx[k + 1]]) if idx[k + 1] > idx[k] + 2 else 0.0
            for k in range(n_cyc)
        ]
    )
    good = amps >= (1 - steady_tol) * amps.max()
    best, run, span = 0, 0, (0, 0)
    for k in range(n_cyc):
        run = run + 1 if good[k] else 0
        if run > best:
            best, span = run, (k - run + 1, k + 1)
    i0, i1 = int(idx[span[0]]), int(idx[span[1]])
    if i1 - i0 < 8:
        raise InputError(f"loop {loop.loop_id}: no whole steady cycle (too few samples)", **where)
    return i0, i1, span[1] - span[0]


def read_loops(path, table: Table | None = None, lowpass_hz=None, steady_tol=0.03) -> LoopSet:
    """Read a loop file (one or many loops by ``loop_id``) and extract features."""
    table = table if table is not None else read_table(path)
    tname = "time_s"
    aname, afac, aq = _column(table, ANGLE)
    qname, qfac, qq = _column(table, TORQUE)
    if (aq == "displacement") != (qq == "force"):
        raise InputError(
            f"mix of rotational and translational columns ({aname}, {qname})",
            table.path,
            column=qname,
        )
    t = table.numeric(tname)
    th = table.numeric(aname) * afac
    tq = table.numeric(qname) * qfac
    ids = (
        table.frame["loop_id"].astype(str).to_numpy()
        if "loop_id" in table.columns
        else np.full(t.size, "1")
    )
    fcol = "frequency_hz" if "frequency_hz" in table.columns else None
    fvals = table.numeric(fcol) if fcol else None
    loops = []
    for lid in dict.fromkeys(ids):
        rows = np.flatnonzero(ids == lid)
        tt = t[rows]
        bad = np.flatnonzero(np.diff(tt) <= 0)
        if bad.size:
            r = rows[bad[0] + 1]
            raise InputError(
                f"time does not increase (loop {lid}, line {table.lines[r]})",
                table.path,
                table.where(r),
                tname,
            )
        if rows.size < 16:
            raise InputError(
                f"loop {lid} has {rows.size} samples; too few for a cycle",
                table.path,
                table.where(rows[0]),
            )
        f_given = float(fvals[rows[0]]) if fvals is not None else None
        if f_given is not None and f_given <= 0:
            raise InputError("frequency must be > 0", table.path, table.where(rows[0]), fcol)
        lp = MeasuredLoop(str(lid), tt, th[rows], tq[rows], table.where(rows[0]), f_given)
        loops.append(analyse(lp, table, steady_tol=steady_tol, lowpass_hz=lowpass_hz))
    return LoopSet(
        loops,
        str(Path(table.path)),
        table.sha256,
        dict(table.metadata),
        translational=aq == "displacement",
    )
