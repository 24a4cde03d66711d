"""Synthetic spectra from a model with known parameters (tests, benchmarks, datasets)."""

from __future__ import annotations

import numpy as np

from .. import units
from .spectrum import Spectrum


def synthetic_spectrum(
    model, params, freq_hz, amplitude_deg, noise=0.0, seed=0, loss="loss", metadata=None
) -> Spectrum:
    """Spectrum of ``model`` at every (frequency, amplitude) pair, with relative noise.

    ``noise`` is the relative standard deviation of independent Gaussian errors on k′ and
    on the loss quantity. ``loss`` chooses the quantity held: ``"loss"`` (k″) or ``"eta"``.
    """
    f, a = np.meshgrid(np.asarray(freq_hz, float), np.asarray(amplitude_deg, float))
    omega = units.hz_to_rad_s(f.ravel())
    amp = units.deg_to_rad(a.ravel())
    k = model.evaluate(omega, amp, model.param_vector(params))["total"]
    rng = np.random.default_rng(seed)
    storage = k.real * (1 + noise * rng.standard_normal(omega.size))
    q = k.imag if loss == "loss" else k.imag / k.real
    q = q * (1 + noise * rng.standard_normal(omega.size))
    md = {"torque_at": model.options.torque_at}
    md.update(metadata or {})
    return Spectrum(
        omega=omega,
        amplitude=amp,
        storage=storage,
        loss=q,
        loss_kind=loss,
        loss_source="loss_stiffness" if loss == "loss" else "loss_factor",
        metadata=md,
    )
