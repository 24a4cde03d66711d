"""Synthetic spectra from a model with known parameters (tests, benchmarks, datasets)."""

from __future__ import annotations

import math

import numpy as np

from .. import units
from .spectrum import Spectrum


def synthetic_spectrum(
    model,
    params,
    freq_hz,
    amplitude_deg,
    noise=0.0,
    seed=0,
    loss="loss",
    metadata=None,
    amplitude_law=None,
) -> Spectrum:
    """Spectrum of ``model`` at every (frequency, amplitude) pair, with relative noise.

    ``noise`` is the relative standard deviation of independent Gaussian errors on k′ and
    on the loss quantity. ``loss`` chooses the quantity held: ``"loss"`` (k″) or ``"eta"``.
    ``amplitude_law`` (:class:`~clutchfit.models.amplitude.AmplitudeLaw`) makes one
    parameter depend on the amplitude.
    """
    f, a = np.meshgrid(np.asarray(freq_hz, float), np.asarray(amplitude_deg, float))
    omega = units.hz_to_rad_s(f.ravel())
    amp = units.deg_to_rad(a.ravel())
    P = model.param_vector(params)
    if amplitude_law is not None:
        P = np.repeat(P[:, None], amp.size, axis=1)
        P[model.param_names.index(amplitude_law.parameter)] = amplitude_law.at(amp, warn=False)
    k = model.evaluate(omega, amp, P)["total"]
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


def _lu(rng, lo, hi):
    return float(math.exp(rng.uniform(math.log(lo), math.log(hi))))


def random_parameters(name: str, rng) -> dict:
    """Random parameters of model ``name`` (with Coulomb friction) in physical ranges.

    Stiffnesses 300–3000 N·m/rad (5–50 N·m/deg); dashpots and inertias through the corner
    frequency k/(2πc) and resonance √(k/J)/(2π) they put inside a 1–200 Hz band (so that
    a spectrum over that band can identify them); slip torque 0.5–5 N·m. Model E's two
    branches are a "fast" one (corner 20–150 Hz) and a "slow" one (1–10 Hz), the ordering
    the fit reports (c23 ≤ c43).
    """
    w = units.hz_to_rad_s

    def k():
        return _lu(rng, 300, 3000)

    tf = _lu(rng, 0.5, 5.0)
    if name == "A":
        k13 = k()
        return {"k13": k13, "c13": _lu(rng, 0.05, 1.0) * k13 / w(100), "Tf": tf}
    if name == "B":
        k12 = k()
        return {
            "k12": k12,
            "c23": k12 / w(_lu(rng, 2, 100)),
            "J2": k12 / w(_lu(rng, 20, 150)) ** 2,
            "Tf": tf,
        }
    if name == "C":
        k12, k23 = k(), k()
        return {
            "k12": k12,
            "k23": k23,
            "c23": k23 / w(_lu(rng, 2, 100)),
            "J2": (k12 + k23) / w(_lu(rng, 20, 150)) ** 2,
            "Tf": tf,
        }
    if name == "D":
        k23 = k()
        c12 = k23 / w(_lu(rng, 2, 50))
        return {
            "c12": c12,
            "k23": k23,
            "c23": c12 * _lu(rng, 0.01, 0.3),
            "J2": k23 / w(_lu(rng, 20, 150)) ** 2,
            "Tf": tf,
        }
    if name == "E":
        k12, k14 = k(), k()
        return {
            "k12": k12,
            "c23": k12 / w(_lu(rng, 20, 150)),
            "J2": k12 / w(_lu(rng, 30, 150)) ** 2,
            "k14": k14,
            "c43": k14 / w(_lu(rng, 1, 10)),
            "J4": k14 / w(_lu(rng, 30, 150)) ** 2,
            "Tf": tf,
        }
    raise KeyError(name)


def synthetic_loops(
    model,
    params,
    conditions,
    steady_cycles=6,
    ramp_cycles=2,
    samples_per_cycle=200,
    noise=0.0,
    seed=0,
):
    """A loop-file table (``loop_id, time_s, angle_deg, torque_nm``) of a model on the rig.

    ``conditions``: ``[(freq_hz, amplitude_deg, mean_deg), ...]``. Each loop ramps its
    amplitude in and out over ``ramp_cycles`` (raised cosine) around ``steady_cycles``,
    starts from rest, and gets Gaussian torque noise of relative size ``noise`` (of the
    torque's standard deviation).
    """
    import pandas as pd

    from ..simulate import simulate_path

    rng = np.random.default_rng(seed)
    frames = []
    for i, (f, a_deg, m_deg) in enumerate(conditions, start=1):
        n_cyc = steady_cycles + 2 * ramp_cycles
        t = np.arange(n_cyc * samples_per_cycle + 1) / (f * samples_per_cycle)
        env = np.ones_like(t)
        tr = ramp_cycles / f
        if ramp_cycles:
            up = t < tr
            env[up] = 0.5 - 0.5 * np.cos(np.pi * t[up] / tr)
            down = t > t[-1] - tr
            env[down] = 0.5 - 0.5 * np.cos(np.pi * (t[-1] - t[down]) / tr)
        amp = float(units.deg_to_rad(a_deg))
        theta = float(units.deg_to_rad(m_deg)) + amp * env * np.cos(units.hz_to_rad_s(f) * t)
        torque = simulate_path(model, params, t, theta, amplitude=amp)
        torque = torque + noise * np.std(torque) * rng.standard_normal(t.size)
        frames.append(
            pd.DataFrame(
                {
                    "loop_id": i,
                    "time_s": t,
                    "angle_deg": units.rad_to_deg(theta),
                    "torque_nm": torque,
                }
            )
        )
    return pd.concat(frames, ignore_index=True)
