r"""Amplitude dependence of one model parameter, and the knot of the ψ(f) family (§6.2).

With :math:`p = \Theta/\theta_{ref}`, one parameter :math:`q` of a model may depend on the
amplitude, either

* ``free``: one value per amplitude level of the data, interpolated linearly in
  :math:`(\log p, \log q)` between levels (and extrapolated the same way beyond them), or
* ``power``: :math:`q(p) = q_{ref}\,p^{\beta}`.

The measured ψ(f) curves of different amplitudes cross at one knot :math:`(\omega_k, \psi_k)`.
For inertialess model D with Coulomb friction the paper (Eq. 8) gives the k23 that puts every
amplitude through the knot:

.. math:: k_{23}(p) = \sqrt{\frac{D - Bp}{Ap - C}},\quad
          A = \pi\theta_{ref} c_{12}\omega_k,\;
          B = \pi\theta_{ref} c_{12} c_{23}(c_{12}+c_{23})\omega_k^3,\;
          C = \psi_k - 4T_f,\; D = (\psi_k - 4T_f)(c_{12}+c_{23})^2\omega_k^2.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .. import units

LAWS = ("free", "power")


class AmplitudeWarning(UserWarning):
    """An amplitude-dependent parameter was interpolated or extrapolated between levels."""


@dataclass
class AmplitudeLaw:
    """The amplitude law of one parameter (SI values, amplitudes in rad)."""

    parameter: str
    law: str
    theta_ref: float
    levels: np.ndarray = field(default_factory=lambda: np.zeros(0))
    values: np.ndarray = field(default_factory=lambda: np.zeros(0))
    value_ref: float | None = None
    beta: float | None = None

    def at(self, amp, warn: bool = True) -> np.ndarray:
        """Parameter values at amplitudes ``amp`` (rad)."""
        amp = np.asarray(amp, float)
        if self.law == "power":
            return self.value_ref * (amp / self.theta_ref) ** self.beta
        lp = np.log(self.levels / self.theta_ref)
        lq = np.log(self.values)
        x = np.log(amp / self.theta_ref)
        on_level = np.isclose(amp[..., None], self.levels, rtol=1e-9, atol=0).any(axis=-1)
        if warn and not np.all(on_level):
            outside = (x < lp.min() - 1e-12) | (x > lp.max() + 1e-12)
            how = "extrapolated" if np.any(outside) else "interpolated"
            warnings.warn(
                f"{self.parameter} is {how} in log p between the fitted amplitude levels "
                f"{', '.join(f'{v:g}' for v in units.rad_to_deg(self.levels))}°",
                AmplitudeWarning,
                stacklevel=3,
            )
        if lp.size == 1:
            return np.full(amp.shape, float(self.values[0]))
        slope_lo = (lq[1] - lq[0]) / (lp[1] - lp[0])
        slope_hi = (lq[-1] - lq[-2]) / (lp[-1] - lp[-2])
        y = np.interp(x, lp, lq)
        y = np.where(x < lp[0], lq[0] + slope_lo * (x - lp[0]), y)
        y = np.where(x > lp[-1], lq[-1] + slope_hi * (x - lp[-1]), y)
        nearest = np.argmin(np.abs(amp[..., None] - self.levels), axis=-1)
        return np.where(on_level, self.values[nearest], np.exp(y))

    def reference_value(self) -> float:
        """The value at p = 1 (Θ = θref)."""
        return float(self.at(np.array([self.theta_ref]), warn=False)[0])

    def to_dict(self, stderr: dict | None = None) -> dict:
        out = {
            "parameter": self.parameter,
            "law": self.law,
            "theta_ref_deg": float(units.rad_to_deg(self.theta_ref)),
            "values": {
                f"{float(units.rad_to_deg(a)):.10g}": float(v)
                for a, v in zip(self.levels, self.values)
            },
        }
        if self.law == "power":
            out["value_ref"] = self.value_ref
            out["beta"] = self.beta
        if stderr is not None:
            out["stderr"] = stderr
        return out

    @classmethod
    def from_dict(cls, d: dict) -> AmplitudeLaw:
        items = sorted((float(k), float(v)) for k, v in d["values"].items())
        levels = units.deg_to_rad(np.array([a for a, _ in items]))
        values = np.array([v for _, v in items])
        if d["law"] not in LAWS:
            raise ValueError(f"unknown amplitude law {d['law']!r}")
        return cls(
            parameter=d["parameter"],
            law=d["law"],
            theta_ref=float(units.deg_to_rad(float(d["theta_ref_deg"]))),
            levels=levels,
            values=values,
            value_ref=d.get("value_ref"),
            beta=d.get("beta"),
        )


def knot_k23(c12, c23, Tf, omega_k, psi_k, amp, theta_ref):
    """Eq. (8): k23 that puts inertialess model D (Coulomb) through the knot at ``amp``."""
    p = np.asarray(amp, float) / theta_ref
    A = math.pi * theta_ref * c12 * omega_k
    B = math.pi * theta_ref * c12 * c23 * (c12 + c23) * omega_k**3
    C = psi_k - 4 * Tf
    D = (psi_k - 4 * Tf) * (c12 + c23) ** 2 * omega_k**2
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.sqrt((D - B * p) / (A * p - C))


def psi_crossings(freq_hz, amplitude, psi):
    """Where measured or fitted ψ(f) curves of neighbouring amplitudes cross.

    Returns a list of ``(freq_hz, psi)``, one per sign change of the difference of two
    neighbouring amplitude levels' curves (linear interpolation in log f).
    """
    freq_hz, amplitude, psi = (np.asarray(a, float) for a in (freq_hz, amplitude, psi))
    levels = np.unique(np.round(amplitude, 12))
    curves = []
    for a in levels:
        sel = np.isclose(amplitude, a, rtol=1e-9, atol=0)
        order = np.argsort(freq_hz[sel])
        curves.append((np.log(freq_hz[sel][order]), psi[sel][order]))
    out = []
    for (x1, y1), (x2, y2) in zip(curves[:-1], curves[1:]):
        lo, hi = max(x1.min(), x2.min()), min(x1.max(), x2.max())
        if hi <= lo:
            continue
        grid = np.linspace(lo, hi, 400)
        d = np.interp(grid, x1, y1) - np.interp(grid, x2, y2)
        for i in np.flatnonzero(np.sign(d[:-1]) * np.sign(d[1:]) < 0):
            t = d[i] / (d[i] - d[i + 1])
            g = grid[i] + t * (grid[i + 1] - grid[i])
            out.append((float(np.exp(g)), float(np.interp(g, x1, y1))))
    return out
