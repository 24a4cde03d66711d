r"""The knot of the ψ(f) family: reports on fits and amplitude families without data.

A fitted clutch with an amplitude law gives a ψ(f) curve per amplitude,
:math:`\psi = \pi\Theta k''(\omega, \Theta)`. :func:`knot_report` tabulates them, finds
where neighbouring curves actually cross and states the fitted (or imposed) knot.
:func:`knot_family` answers the paper's question of §6.2 without data: which value of one
parameter puts each amplitude through a given knot — Eq. (8) in closed form for inertialess
model D with Coulomb friction and k23, a bracketed root of
:math:`\pi\Theta k''(\omega_k, \Theta; q) = \psi_k` otherwise.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass

import numpy as np
import pandas as pd
from scipy.optimize import brentq

from . import units
from .errors import OptionError, unknown
from .models import Model
from .models.amplitude import AmplitudeWarning, knot_k23, psi_crossings


@dataclass
class KnotReport:
    """ψ(f) per amplitude of a fit, the knot and the actual crossings."""

    model: str
    knot: dict | None
    law: dict | None
    table: pd.DataFrame  # frequency_hz, amplitude_deg, energy_per_amplitude_nm
    crossings: list  # [(freq_hz, psi_nm)]

    def to_pandas(self) -> pd.DataFrame:
        return self.table.copy()

    def text(self) -> str:
        lines = [f"Model {self.model}"]
        if self.knot:
            k = self.knot
            kind = "fixed" if k.get("fixed") else "fitted"
            extra = ""
            if "freq_hz_stderr" in k:
                extra = f" (± {k['freq_hz_stderr']:.3g} Hz, ± {k['psi_nm_stderr']:.3g} N·m)"
            lines.append(f"knot ({kind}): {k['freq_hz']:.6g} Hz, ψk = {k['psi_nm']:.6g} N·m{extra}")
        else:
            lines.append("knot: none imposed")
        if self.law:
            lines.append(
                f"amplitude law: {self.law['parameter']} {self.law['law']}, "
                f"θref = {self.law['theta_ref_deg']:g}°"
            )
            for a, v in self.law["values"].items():
                lines.append(f"  Θ = {a:>6}°: {self.law['parameter']} = {v:.6g}")
            if self.law["law"] == "power":
                lines.append(f"  q_ref = {self.law['value_ref']:.6g}, β = {self.law['beta']:.6g}")
        wide = self.table.pivot(
            index="frequency_hz", columns="amplitude_deg", values="energy_per_amplitude_nm"
        )
        lines.append("ψ (N·m) by frequency (rows, Hz) and amplitude (columns, deg):")
        lines.append(wide.to_string(float_format=lambda v: f"{v:9.4g}"))
        if self.crossings:
            lines.append("fitted curves of neighbouring amplitudes cross at:")
            for f, p in self.crossings:
                lines.append(f"  {f:.5g} Hz, ψ = {p:.5g} N·m")
        else:
            lines.append("fitted curves of neighbouring amplitudes do not cross in this range")
        return "\n".join(lines)


def knot_report(fit, freq_hz=None, n_table=12) -> KnotReport:
    """The ψ(f) family of a fit at its data's amplitudes, its knot and crossings."""
    levels = np.array(fit.data.get("amplitudes_deg") or [1.0], float)
    if freq_hz is None:
        lo, hi = 1.0, 200.0
        if fit.knot:
            lo, hi = min(lo, fit.knot["freq_hz"] / 4), max(hi, fit.knot["freq_hz"] * 4)
        freq_hz = np.geomspace(lo, hi, 600)
    freq_hz = np.asarray(freq_hz, float)
    f, a = np.meshgrid(freq_hz, levels)
    omega = units.hz_to_rad_s(f.ravel())
    amp = units.deg_to_rad(a.ravel())
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AmplitudeWarning)  # evaluated on the levels
        k = fit.model.evaluate(omega, amp, fit.param_matrix(amp))["total"]
    psi = np.pi * k.imag * amp
    crossings = psi_crossings(f.ravel(), amp, psi)
    idx = np.unique(np.linspace(0, freq_hz.size - 1, n_table).round().astype(int))
    sel = np.isin(np.tile(np.arange(freq_hz.size), levels.size), idx)
    table = pd.DataFrame(
        {
            "frequency_hz": f.ravel()[sel],
            "amplitude_deg": a.ravel()[sel],
            "energy_per_amplitude_nm": psi[sel],
        }
    )
    full = pd.DataFrame(
        {"frequency_hz": f.ravel(), "amplitude_deg": a.ravel(), "energy_per_amplitude_nm": psi}
    )
    rep = KnotReport(fit.model.name, fit.knot, fit.amplitude_dependent, table, crossings)
    rep.curves = full
    return rep


def knot_family(
    model: Model, params: dict, parameter: str, knot, amplitudes_deg, theta_ref_deg: float = 1.0
) -> pd.DataFrame:
    """Values of ``parameter`` that put each amplitude's ψ(f) through ``knot``.

    ``knot`` is ``(freq_hz, psi_nm)``. Returns a table ``amplitude_deg, p, <parameter>,
    method`` (``"Eq. 8"`` for inertialess model D with Coulomb friction and k23, else
    ``"root"``); NaN where no value puts that amplitude through the knot.
    """
    if parameter not in model.param_names:
        raise unknown(f"parameter of model {model.name}", parameter, model.param_names)
    fk, pk = (float(v) for v in knot)
    if fk <= 0 or pk <= 0:
        raise OptionError("the knot needs a frequency > 0 Hz and ψk > 0 N·m")
    wk = float(units.hz_to_rad_s(fk))
    amps = units.deg_to_rad(np.asarray(amplitudes_deg, float))
    theta_ref = float(units.deg_to_rad(theta_ref_deg))
    closed = (
        model.name == "D"
        and parameter == "k23"
        and not model.options.inertia
        and model.options.friction == "coulomb"
        and model.options.friction_law == "constant"
    )
    rows = []
    for a in amps:
        if closed:
            v = float(knot_k23(params["c12"], params["c23"], params["Tf"], wk, pk, a, theta_ref))
            method = "Eq. 8"
        else:
            v, method = _root(model, params, parameter, wk, pk, a), "root"
        rows.append(
            {
                "amplitude_deg": float(units.rad_to_deg(a)),
                "p": a / theta_ref,
                parameter: v,
                "method": method,
            }
        )
    return pd.DataFrame(rows)


def _root(model, params, parameter, wk, pk, amp):
    prm = model.parameter(parameter)
    lo = max(prm.min, 1e-9)
    grid = np.geomspace(lo, prm.max, 400)
    P = np.repeat(model.param_vector(params)[:, None], grid.size, axis=1)
    P[model.param_names.index(parameter)] = grid
    k = model.evaluate(np.full(grid.size, wk), np.full(grid.size, amp), P)["total"]
    g = np.pi * amp * k.imag - pk
    sign = np.flatnonzero(np.sign(g[:-1]) * np.sign(g[1:]) < 0)
    if sign.size == 0:
        return math.nan
    ref = math.log(params.get(parameter, grid[grid.size // 2]) or grid[grid.size // 2])
    i = min(sign, key=lambda j: abs(math.log(grid[j]) - ref))

    def h(lv):
        Pv = model.param_vector({**params, parameter: math.exp(lv)})
        kk = model.evaluate(np.array([wk]), np.array([amp]), Pv)["total"][0]
        return math.pi * amp * kk.imag - pk

    return math.exp(brentq(h, math.log(grid[i]), math.log(grid[i + 1]), xtol=1e-14))
