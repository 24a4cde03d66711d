"""``clutchfit.fit``: fit a model to a spectrum from defaults (no start values needed)."""

from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import stats

from .. import units
from ..data import Spectrum, read_data
from ..errors import InputError, OptionError, unknown
from ..models import Model, get_model
from . import start as st
from .explore import batched_lm
from .nlp import HESSIANS, Layout, get_problem
from .result import FitResult

SUCCESS_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# Starts whose explored cost is within this of the best count as having reached it.
AGREE_RTOL = 1e-3
FIT_OPTIONS = ("fix", "bounds", "starts", "seed", "hessian", "samples", "progress")


def default_weights(data: Spectrum):
    """Residual weights 1/σ: from ``_std`` columns, else relative to the data.

    Relative: σ = max(|y|, 1 % of the RMS of that quantity), so that points near a sign
    change (resonance with the transmitted torque) do not dominate.
    """

    def rel(y):
        floor = 0.01 * float(np.sqrt(np.mean(y**2))) or 1.0
        return 1.0 / np.maximum(np.abs(y), floor)

    ws = 1.0 / data.storage_std if data.storage_std is not None else rel(data.storage)
    wl = 1.0 / data.loss_std if data.loss_std is not None else rel(data.loss)
    return ws, wl


def _as_data(data) -> Spectrum:
    if isinstance(data, Spectrum):
        return data
    if isinstance(data, str | Path):
        d = read_data(data)
        if not isinstance(d, Spectrum):
            d = d.to_spectrum()
        return d
    if hasattr(data, "to_spectrum"):
        return data.to_spectrum()
    raise OptionError(f"data must be a Spectrum or a path, got {type(data).__name__}")


def _fit_bounds(model: Model, data: Spectrum, free, bounds):
    lo, hi = {}, {}
    for n in free:
        prm = model.parameter(n)
        hl, _ = st.heuristic_box(model, data, n)
        lo[n] = prm.min if prm.min > 0 else hl * 1e-4
        hi[n] = prm.max
        if n in bounds:
            b_lo, b_hi = bounds[n]
            if not (0 < b_lo < b_hi):
                raise OptionError(f"bound for {n}: need 0 < min < max, got {b_lo}:{b_hi}")
            lo[n], hi[n] = float(b_lo), float(b_hi)
    return lo, hi


def _canonical(model: Model, params: dict, free, bounds) -> dict:
    """Model E's two Maxwell branches are interchangeable: order them by c23 <= c43."""
    if model.name != "E" or any(n in bounds for n in ("k12", "c23", "J2", "k14", "c43", "J4")):
        return params
    a, b = ("k12", "c23", "J2"), ("k14", "c43", "J4")
    if params["c23"] <= params["c43"]:
        return params
    if any((x in free) != (y in free) for x, y in zip(a, b) if x in params):
        return params
    out = dict(params)
    for x, y in zip(a, b):
        if x in params:
            out[x], out[y] = params[y], params[x]
    return out


def fit(
    data,
    model="E",
    *,
    friction="coulomb",
    inertia=True,
    torque_at=None,
    friction_storage="describing",
    friction_law="constant",
    fix=None,
    bounds=None,
    starts=64,
    seed=0,
    hessian="exact",
    samples=None,
    start=None,
    explore_points=48,
    explore_iterations=40,
    ipopt_options=None,
    progress=None,
) -> FitResult:
    """Fit a clutch model to a measured spectrum.

    Parameters
    ----------
    data : Spectrum or path
        Spectrum (or loop) data; see :func:`clutchfit.read_data`.
    model : str or Model
        ``"A"`` … ``"E"`` (options below apply) or a :class:`~clutchfit.Model`.
    friction, inertia, torque_at, friction_storage, friction_law
        Model options (:func:`clutchfit.get_model`); ``torque_at`` defaults to the
        file's ``torque_at`` metadata, else ``"output"``.
    fix : dict, optional
        ``{name: SI value}`` held fixed.
    bounds : dict, optional
        ``{name: (min, max)}`` in SI.
    starts : int
        Number of starts, the best distinct points of a seeded Sobol screening of the
        log-parameter box (see :mod:`clutchfit.fit.start`).
    seed : int
        Seed of the screening; the same seed gives the same result.
    hessian : {"exact", "gauss-newton"}
    start : dict, optional
        SI values to start from (first start; the screening gives the others). Not needed:
        the default is a global search from the data alone.
    samples : int, optional
        Size of the Sobol screening (default from the number of free parameters).
    explore_points, explore_iterations : int
        All starts are improved together by a batched Levenberg–Marquardt on about
        ``explore_points`` points (spread over frequency per amplitude; 0: all points) for
        ``explore_iterations`` iterations; the best distinct minima are then polished by
        IPOPT on all points.
    ipopt_options : dict, optional
        Extra IPOPT options (``{"tol": 1e-8}``), for experts.
    progress : callable, optional
        ``progress(done, total, cost)`` after each start.
    """
    t0 = time.perf_counter()
    data = _as_data(data)
    if hessian not in HESSIANS:
        raise unknown("hessian", hessian, HESSIANS)
    if isinstance(model, Model):
        m = model
    else:
        ta = torque_at or data.torque_at or "output"
        m = get_model(
            model,
            friction=friction,
            inertia=inertia,
            torque_at=ta,
            friction_storage=friction_storage,
            friction_law=friction_law,
        )
    fix = dict(fix or {})
    bounds = dict(bounds or {})
    for n in list(fix) + list(bounds):
        if n not in m.param_names:
            raise unknown(f"parameter of model {m.name}", n, m.param_names)
    if not isinstance(starts, int) or starts < 1:
        raise OptionError(f"starts must be a whole number >= 1, got {starts!r}")
    free = [n for n in m.param_names if n not in fix]
    if data.n_residuals <= len(free):
        raise InputError(
            f"{data.n_points} points give {data.n_residuals} residuals, not more than the "
            f"{len(free)} free parameters of model {m.name}",
            data.path,
        )
    lo, hi = _fit_bounds(m, data, free, bounds)
    for n, v in fix.items():
        if v < 0 or not math.isfinite(v):
            raise OptionError(f"fixed value of {n} must be finite and >= 0, got {v}")

    rows = []
    fixed_names = [n for n in m.param_names if n in fix]
    for n in m.param_names:
        rows.append(("fixed", fixed_names.index(n)) if n in fix else ("free", free.index(n)))
    layout = Layout(rows=tuple(rows), n_x=len(free), n_fixed=len(fixed_names))
    ipopt_opts = tuple(sorted((ipopt_options or {}).items()))
    problem = get_problem(m, layout, data.n_points, data.loss_kind, hessian, ipopt_opts)
    ws, wl = default_weights(data)
    p = problem.pack(
        data.omega, data.amplitude, data.storage, data.loss, ws, wl, [fix[n] for n in fixed_names]
    )
    lbx = np.log([lo[n] for n in free])
    ubx = np.log([hi[n] for n in free])

    candidates, screened = [], 0
    if start is not None:
        bad = [n for n in free if n not in start]
        if bad:
            raise OptionError(f"start needs a value for every free parameter; missing {bad}")
        candidates.append({n: float(start[n]) for n in free})
    if len(candidates) < starts:
        more, screened = st.screen(
            m, data, free, fix, lo, hi, ws, wl, seed, starts - len(candidates), samples
        )
        candidates += more
    # stage 1: explore every start at once (batched Levenberg–Marquardt on a subsample)
    sub = _subsample(data, explore_points)
    sub = np.arange(data.n_points) if sub is None else sub
    fixed_vals = np.array([fix[n] for n in fixed_names], float)
    pts = (
        data.omega[sub],
        data.amplitude[sub],
        data.storage[sub],
        data.loss[sub],
        ws[sub],
        wl[sub],
        fixed_vals,
        data.loss_kind,
        None,
    )
    X0 = np.array([np.clip(np.log([c[n] for n in free]), lbx, ubx) for c in candidates])
    X, costs = batched_lm(m, layout, pts, X0, lbx, ubx, iterations=explore_iterations)
    order = np.argsort(costs)
    f_lead = float(costs[order[0]])
    at_best = int(np.sum(costs <= f_lead * (1 + AGREE_RTOL) + 1e-12))
    # stage 2: polish the best distinct minima on all the data with IPOPT (exact Hessian)
    polish = []
    for i in order:
        if not np.isfinite(costs[i]) or costs[i] > 1.1 * f_lead + 1e-12 or len(polish) >= 3:
            break
        if all(np.max(np.abs(X[i] - q)) > 1e-2 for q in polish):
            polish.append(X[i])
    if not polish:
        polish = [X[order[0]]]
    finals = []
    for k, x0 in enumerate(polish):
        x, f, s_ = problem.solve(x0, p, lbx, ubx)
        finals.append((f, x, s_))
        if progress is not None:
            progress(k + 1, len(polish), f)
    ok = _converged(finals)
    best = min(ok or finals, key=lambda r: r[0])
    f_best, x_best, s_best = best
    success = bool(ok)
    message = "" if success else f"IPOPT did not converge: {s_best['return_status']}"

    values = dict(fix)
    values.update({n: float(math.exp(x_best[i])) for i, n in enumerate(free)})
    values = {n: values[n] for n in m.param_names}
    values = _canonical(m, values, free, bounds)
    x_best = np.log([values[n] for n in free])

    # uncertainty: Gauss–Newton covariance in log space, mapped to SI
    r = np.asarray(problem.residual(x_best, p)).ravel()
    J = np.asarray(problem.jacobian(x_best, p))
    n_res, k = r.size, len(free)
    dof = max(n_res - k, 1)
    rss = float(r @ r)
    s2 = rss / dof
    notes = []
    try:
        cov_log = s2 * np.linalg.pinv(J.T @ J, rcond=1e-13)
    except np.linalg.LinAlgError:  # pragma: no cover
        cov_log = np.full((k, k), np.nan)
    val = np.array([values[n] for n in free])
    cov = cov_log * np.outer(val, val)
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    tq = float(stats.t.ppf(0.975, dof))
    stderr = {n: float(se[i]) for i, n in enumerate(free)}
    ci95 = {n: (float(val[i] - tq * se[i]), float(val[i] + tq * se[i])) for i, n in enumerate(free)}
    ident = {}
    for i, n in enumerate(free):
        reasons = []
        if not np.isfinite(se[i]) or se[i] > abs(val[i]):
            reasons.append("relative standard error above 100 %")
        if x_best[i] <= lbx[i] + 1e-6 or x_best[i] >= ubx[i] - 1e-6:
            reasons.append("at a bound")
        ident[n] = not reasons
        if reasons:
            notes.append(f"{n}: " + " and ".join(reasons))
    rs, rl = r[: data.n_points], r[data.n_points :]
    metrics = {
        "cost": 0.5 * rss,
        "n_residuals": n_res,
        "n_free": k,
        "dof": dof,
        "rms_storage": float(np.sqrt(np.mean(rs**2))),
        "rms_loss": float(np.sqrt(np.mean(rl**2))),
        "residual_variance": s2,
        "aic": float(n_res * math.log(max(rss, 1e-300) / n_res) + 2 * k),
        "bic": float(n_res * math.log(max(rss, 1e-300) / n_res) + k * math.log(n_res)),
        "loss_quantity": data.loss_source,
        "weights": "std columns" if data.storage_std is not None else "relative",
    }
    solver = {
        "name": "ipopt",
        "hessian": hessian,
        "status": s_best["return_status"],
        "success": success,
        "iterations": int(s_best.get("iter_count", -1)),
        "starts": len(candidates),
        "starts_at_best": at_best,
        "polished": len(finals),
        "screened": screened,
        "seed": seed,
        "time_s": time.perf_counter() - t0,
    }
    from .. import __version__

    return FitResult(
        model=m,
        params=values,
        free=free,
        stderr=stderr,
        ci95=ci95,
        correlation=pd.DataFrame(corr, index=free, columns=free),
        identifiable=ident,
        notes=notes,
        metrics=metrics,
        solver=solver,
        options={
            "friction": m.options.friction,
            "inertia": m.options.inertia,
            "torque_at": m.options.torque_at,
            "friction_storage": m.options.friction_storage,
            "friction_law": m.options.friction_law,
            "fix": fix,
            "bounds": {n: list(b) for n, b in bounds.items()},
        },
        data={
            "path": data.path,
            "name": Path(data.path).name if data.path else None,
            "sha256": data.sha256 or _hash_arrays(data),
            "n_points": data.n_points,
            "amplitudes_deg": sorted(
                {round(float(a), 9) for a in units.rad_to_deg(data.amplitude)}
            ),
        },
        success=success,
        message=message,
        version=__version__,
    )


def _converged(runs):
    return [r for r in runs if r[2]["return_status"] in SUCCESS_STATUS and math.isfinite(r[0])]


def _subsample(data: Spectrum, n_target: int):
    """Indices of about ``n_target`` points spread over frequency within each amplitude."""
    if n_target <= 0 or data.n_points <= n_target * 1.25:
        return None
    step = int(math.ceil(data.n_points / n_target))
    idx = []
    for level in np.unique(np.round(data.amplitude, 12)):
        rows = np.flatnonzero(np.isclose(data.amplitude, level, rtol=1e-9, atol=0))
        rows = rows[np.argsort(data.omega[rows])]
        idx.extend(rows[::step].tolist())
    return np.array(sorted(idx))


def _hash_arrays(data: Spectrum) -> str:
    h = hashlib.sha256()
    for a in (data.omega, data.amplitude, data.storage, data.loss):
        h.update(np.ascontiguousarray(a, float).tobytes())
    return h.hexdigest()
