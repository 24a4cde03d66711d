"""Initial values from the data and a seeded global screening of the parameter space.

The screening draws a scrambled Sobol sequence in a box of log-parameters sized from the
data (stiffness levels, frequency range, amplitudes), and profiles out the parameters the
model is linear in: a common scale of all springs, dashpots and inertias (the network's
stiffness is homogeneous of degree one in them) and the slip-torque coefficients of the
friction element (its describing function is linear in Tf at fixed yield angle Tf/kf).
Each candidate's linear parameters come from a small non-negative least-squares problem,
so the sampled dimension drops by up to two. The best distinct candidates start IPOPT.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from scipy.stats import qmc

LINEAR_FRICTION = ("Tf", "muf_m_R", "muf_m_R2")


def data_scales(data):
    """Stiffness level (N·m/rad) and frequency range (rad/s) of a spectrum."""
    kpp = data.loss if data.loss_kind == "loss" else data.loss * data.storage
    mag = np.hypot(data.storage, kpp)
    mag = mag[mag > 0]
    k0 = float(np.median(mag)) if mag.size else 1.0
    return k0, float(data.omega.min()), float(data.omega.max())


def heuristic_box(model, data, name: str) -> tuple[float, float]:
    """A generous (lo, hi) range for one parameter, from the data's scales."""
    k0, wmin, wmax = data_scales(data)
    prm = model.parameter(name)
    amin, amax = float(data.amplitude.min()), float(data.amplitude.max())
    if name == "Tf":
        return k0 * amin * 1e-4, k0 * amax * 2
    if name == "kf":
        return k0 * 0.1, k0 * 1e4
    if name.startswith("muf"):
        return 1e-3 * k0 / (wmax**2), 10 * k0 / (wmax**2 * amin)
    if prm.unit == "N·m/rad":
        return k0 / 100, k0 * 100
    if prm.unit == "N·m·s/rad":
        return k0 / (100 * wmax), 100 * k0 / wmin
    if prm.unit == "kg·m²":
        return k0 / (10 * wmax) ** 2, k0 / (wmin / 3) ** 2
    if prm.unit == "rad":
        return amin / 20, amax * 2
    return prm.min if prm.min > 0 else 1e-6, prm.max


def _nnls_many(A, b):
    """Non-negative LS for many small problems: A (M, n, q), b (M, n) -> (coef, cost)."""
    M, _, q = A.shape
    best_c = np.zeros((M, q))
    best_f = np.full(M, np.inf)
    for r in range(1, q + 1):
        for subset in itertools.combinations(range(q), r):
            As = A[:, :, subset]
            G = np.einsum("mni,mnj->mij", As, As) + 1e-300 * np.eye(r)
            h = np.einsum("mni,mn->mi", As, b)
            try:
                c = np.linalg.solve(G, h[..., None])[..., 0]
            except np.linalg.LinAlgError:
                c = np.stack([np.linalg.lstsq(G[m], h[m], rcond=None)[0] for m in range(M)])
            ok = np.all(c >= 0, axis=1)
            res = b - np.einsum("mni,mi->mn", As, c)
            f = np.einsum("mn,mn->m", res, res)
            better = ok & (f < best_f)
            full = np.zeros((M, q))
            full[:, subset] = c
            best_c[better] = full[better]
            best_f[better] = f[better]
    return best_c, best_f


# Interchangeable branches: the network is the same with these groups swapped. The
# screening keeps one ordering (the first group's dashpot the smaller), which halves the
# space it has to cover; the fit reports the same canonical order.
SYMMETRIES = {"E": (("k12", "c23", "J2"), ("k14", "c43", "J4"))}


def _mirror(model, sampled, z):
    groups = SYMMETRIES.get(model.name)
    if not groups or not all(n in sampled for g in groups for n in g if n in model.param_names):
        return z
    a = [sampled.index(n) for n in groups[0] if n in sampled]
    b = [sampled.index(n) for n in groups[1] if n in sampled]
    swap = z[:, a[1]] > z[:, b[1]]
    z = z.copy()
    za, zb = z[swap][:, a], z[swap][:, b]
    rows = np.flatnonzero(swap)
    z[np.ix_(rows, a)] = zb
    z[np.ix_(rows, b)] = za
    return z


def screen(model, data, free, fixed, lo, hi, ws, wl, seed, n_starts, n_samples=None):
    """Candidate starting points (dicts of SI values), best first, and how many were screened.

    ``free``: names of free parameters; ``fixed``: dict of fixed values; ``lo``/``hi``:
    dicts of bounds (SI, > 0) for the free ones.
    """
    opts = model.options
    names = model.param_names
    # the network is homogeneous of degree one in its springs, dashpots and inertias
    homogeneous = ("N·m/rad", "N·m·s/rad", "kg·m²")
    elements = [
        p.name
        for p in model.parameters
        if p.name not in ("Tf", "kf", *LINEAR_FRICTION) and p.unit in homogeneous
    ]
    if any(
        p.unit not in homogeneous
        for p in model.parameters
        if p.name not in ("Tf", "kf", *LINEAR_FRICTION)
    ):
        elements = []  # e.g. a transition angle: no common scale
    scale_ok = all(n in free or fixed.get(n, 0.0) == 0.0 for n in elements)
    linear = []
    if opts.friction == "coulomb" or (
        opts.friction == "jenkins" and opts.friction_law == "constant"
    ):
        linear = [n for n in LINEAR_FRICTION if n in free]
    yield_angle = opts.friction == "jenkins" and "Tf" in linear and "kf" in free
    sampled = [n for n in free if n not in linear and not (yield_angle and n == "kf")]

    box_lo, box_hi = [], []
    for n in sampled:
        hl, hh = heuristic_box(model, data, n)
        box_lo.append(math.log(max(hl, lo[n])))
        box_hi.append(math.log(min(hh, hi[n])))
    if yield_angle:
        amin, amax = float(data.amplitude.min()), float(data.amplitude.max())
        box_lo.append(math.log(amin / 30))
        box_hi.append(math.log(2 * amax))
    box_lo, box_hi = np.array(box_lo), np.array(box_hi)
    box_hi = np.maximum(box_hi, box_lo)
    d = len(box_lo)

    if d:
        if n_samples is None:
            n_samples = int(min(4096, 2 ** math.ceil(math.log2(max(64, 192 * d)))))
        u = qmc.Sobol(d, scramble=True, seed=np.random.default_rng(seed)).random(n_samples)
        z = box_lo + u * (box_hi - box_lo)
    else:
        n_samples = 1
        z = np.zeros((1, 0))
    M = z.shape[0]
    z = _mirror(model, sampled, z)

    def base_values():
        vals = np.empty((len(names), M))
        for j, n in enumerate(names):
            if n in sampled:
                vals[j] = np.exp(z[:, sampled.index(n)])
            elif n in fixed:
                vals[j] = fixed[n]
            else:
                vals[j] = 0.0
        if yield_angle:
            vals[names.index("kf")] = 1.0 / np.exp(z[:, -1])  # Tf = 1 -> kf = 1/xy
        return vals

    def run(vals):
        out = model.numpy_function(
            data.omega[None, None, :], data.amplitude[None, None, :], vals[:, :, None]
        )
        a = [o[0] for o in out]
        ve = (a[2], a[3]) if opts.torque_at == "input" else (a[0], a[1])
        return ve, (a[4], a[5])

    ys, yl, ws_, wl_ = data.storage, data.loss, ws, wl
    if data.loss_kind == "eta":  # screen on k'' = eta * k'
        yl = data.loss * data.storage
        wl_ = wl / np.maximum(np.abs(data.storage), 1e-300)

    vals = base_values()
    for n in linear:
        vals[names.index(n)] = 0.0
    (ve_s, ve_l), (f_s, f_l) = run(vals)
    columns_s, columns_l = [], []
    off_s, off_l = f_s.copy(), f_l.copy()  # friction from fixed friction parameters
    if scale_ok:
        columns_s.append(ve_s)
        columns_l.append(ve_l)
    else:
        off_s, off_l = off_s + ve_s, off_l + ve_l
    for n in linear:
        v = vals.copy()
        v[names.index(n)] = 1.0
        _, (g_s, g_l) = run(v)
        columns_s.append(g_s - f_s)
        columns_l.append(g_l - f_l)
    b = np.concatenate([(ys - off_s) * ws_, (yl - off_l) * wl_], axis=1)
    if columns_s:
        A = np.stack(
            [np.concatenate([cs * ws_, cl * wl_], axis=1) for cs, cl in zip(columns_s, columns_l)],
            axis=2,
        )
        A = np.where(np.isfinite(A), A, 0.0)
        coef, cost = _nnls_many(A, np.where(np.isfinite(b), b, 0.0))
    else:
        coef = np.zeros((M, 0))
        cost = np.einsum("mn,mn->m", b, b)
    cost = np.where(np.isfinite(cost), cost, np.inf)

    # candidate parameter values
    cand = vals.copy()
    k = 0
    if scale_ok:
        s = np.maximum(coef[:, 0], 1e-300)
        for n in elements:
            if n in free:
                cand[names.index(n)] *= s
        k = 1
    for i, n in enumerate(linear):
        cand[names.index(n)] = coef[:, k + i]
    if yield_angle:
        cand[names.index("kf")] = cand[names.index("Tf")] / np.exp(z[:, -1])
    for n in free:
        j = names.index(n)
        cand[j] = np.clip(np.where(cand[j] > 0, cand[j], lo[n]), lo[n], hi[n])

    order = np.argsort(cost)
    span = np.where(box_hi > box_lo, box_hi - box_lo, 1.0)
    chosen: list[int] = []
    for m in order:
        if not np.isfinite(cost[m]):
            break
        if all(np.linalg.norm((z[m] - z[c]) / span) > 0.05 * math.sqrt(max(d, 1)) for c in chosen):
            chosen.append(int(m))
        if len(chosen) >= n_starts:
            break
    starts = [{n: float(cand[names.index(n), m]) for n in free} for m in chosen]
    return starts, M
