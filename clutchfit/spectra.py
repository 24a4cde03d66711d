r"""Evaluation of a model with parameter values: dynamic stiffness and derived spectra.

With :math:`\tilde k = k' + i k''` at the sensor and harmonic amplitude :math:`\Theta`,

.. math:: \eta = k''/k', \qquad \Delta_d = \pi k''\Theta^2, \qquad \psi = \Delta_d/\Theta,

where :math:`k''` includes the friction element, so that
:math:`\Delta_d = \pi k''_{ve}\Theta^2 + 4T_f(\Theta - T_f/k_f)`. The paper plots
:math:`|k''_{ve}|` (``convention="paper"``); clutchfit's default is the signed value.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from . import units
from .errors import OptionError, unknown
from .models import Model, get_model

CONVENTIONS = ("signed", "paper")


def _resolve(fit_or_model, params):
    """(model, params dict) from a Model, a model name, or a fit result / fit file."""
    if isinstance(fit_or_model, str) and fit_or_model.upper() in (
        "A",
        "B",
        "C",
        "D",
        "E",
        "STATIC",
    ):
        model = get_model(fit_or_model)
        return model, (params if params is not None else model.defaults()), None
    if isinstance(fit_or_model, Model):
        if params is None:
            params = fit_or_model.defaults()
        return fit_or_model, params, None
    if hasattr(fit_or_model, "model") and hasattr(fit_or_model, "params"):
        fit = fit_or_model
        return fit.model, (params if params is not None else fit.params), fit
    # a path to a fit file
    from .fit.result import load_fit

    fit = load_fit(fit_or_model)
    return fit.model, (params if params is not None else fit.params), fit


def _points(model: Model, freq_hz, amplitude_deg):
    freq_hz = np.asarray(freq_hz, float)
    if amplitude_deg is None:
        if model.options.friction != "none":
            raise OptionError(
                f"model {model.name} has friction ({model.options.friction}):"
                " its stiffness depends on the amplitude; give amplitude_deg"
            )
        amplitude_deg = 1.0
    amp = np.asarray(amplitude_deg, float)
    shape = np.broadcast_shapes(freq_hz.shape, amp.shape)
    f = np.broadcast_to(freq_hz, shape)
    a = np.broadcast_to(amp, shape)
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise OptionError("frequencies must be finite and > 0 Hz")
    if np.any(~np.isfinite(a)) or np.any(a <= 0):
        raise OptionError("amplitudes must be finite and > 0 deg")
    return shape, units.hz_to_rad_s(f).ravel(), units.deg_to_rad(a).ravel()


def _parts(fit_or_model, params, freq_hz, amplitude_deg):
    model, params, fit = _resolve(fit_or_model, params)
    shape, omega, amp = _points(model, freq_hz, amplitude_deg)
    if fit is not None and hasattr(fit, "param_matrix"):
        P = fit.param_matrix(amp, params)
    else:
        P = model.param_vector(params)
    return model, shape, omega, amp, model.evaluate(omega, amp, P)


def dynamic_stiffness(fit_or_model, params=None, freq_hz=1.0, amplitude_deg=None):
    """Complex dynamic stiffness k′ + i k″ at the sensor, N·m/rad.

    Parameters
    ----------
    fit_or_model : Model, str, FitResult or path
        A registry model (``get_model("D")``), a model name (defaults used), or a fit.
    params : dict, optional
        SI values keyed by the paper's names; default the model's or the fit's.
    freq_hz : array_like
        Frequencies in Hz.
    amplitude_deg : array_like, optional
        Excitation amplitudes Θ in degrees (needed with friction); broadcast against
        ``freq_hz`` (pass ``f[:, None]`` and ``a[None, :]`` for a grid).
    """
    _, shape, _, _, parts = _parts(fit_or_model, params, freq_hz, amplitude_deg)
    return parts["total"].reshape(shape)


@dataclass
class Spectra:
    """Derived spectra at a set of points, SI.

    Attributes are flat arrays over the points: ``freq_hz``, ``amplitude`` (rad),
    ``storage`` and ``loss`` (N·m/rad), ``loss_viscoelastic``, ``loss_friction``, ``eta``,
    ``energy`` (Δd, N·m·rad) and ``psi`` (N·m).
    """

    model: str
    convention: str
    freq_hz: np.ndarray
    amplitude: np.ndarray
    storage: np.ndarray
    loss: np.ndarray
    loss_viscoelastic: np.ndarray
    loss_friction: np.ndarray

    @property
    def eta(self) -> np.ndarray:
        return self.loss / self.storage

    @property
    def energy(self) -> np.ndarray:
        return np.pi * self.loss * self.amplitude**2

    @property
    def psi(self) -> np.ndarray:
        return self.energy / self.amplitude

    def to_pandas(self) -> pd.DataFrame:
        """Table in the file units of the spectrum format (N·m/deg, N·m·rad, N·m)."""
        return pd.DataFrame(
            {
                "frequency_hz": self.freq_hz,
                "amplitude_deg": units.rad_to_deg(self.amplitude),
                "storage_stiffness_nm_per_deg": units.per_rad_to_per_deg(self.storage),
                "loss_stiffness_nm_per_deg": units.per_rad_to_per_deg(self.loss),
                "loss_factor": self.eta,
                "energy_per_cycle_nm_rad": self.energy,
                "energy_per_amplitude_nm": self.psi,
            }
        )


def spectra(fit_or_model, params=None, freq_hz=1.0, amplitude_deg=None, convention="signed"):
    """k′, k″, η, Δd and ψ over the given points; see :func:`dynamic_stiffness`.

    ``convention="paper"`` takes the absolute value of the visco-elastic loss stiffness
    (the paper's figures, where model B's Δd touches zero at resonance); ``"signed"``
    keeps the sign (a true dissipation only for the driving-point torque).
    """
    if convention not in CONVENTIONS:
        raise unknown("convention", convention, CONVENTIONS)
    model, shape, omega, amp, parts = _parts(fit_or_model, params, freq_hz, amplitude_deg)
    ve = parts["viscoelastic"].imag
    if convention == "paper":
        ve = np.abs(ve)
    fri = parts["friction"].imag
    return Spectra(
        model=model.name,
        convention=convention,
        freq_hz=units.rad_s_to_hz(omega),
        amplitude=amp,
        storage=parts["total"].real,
        loss=ve + fri,
        loss_viscoelastic=ve,
        loss_friction=fri,
    )
