"""``clutchfit.fit``: fit a model to a spectrum from defaults (no start values needed)."""

from __future__ import annotations

import hashlib
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import linalg, stats

from .. import units
from ..data import Spectrum, read_data
from ..errors import InputError, OptionError, unknown
from ..models import Model, get_model
from ..models.amplitude import LAWS, AmplitudeLaw, psi_crossings
from . import start as st
from .explore import batched_lm
from .nlp import HESSIANS, Layout, get_problem, level_vector
from .result import FitResult

SUCCESS_STATUS = ("Solve_Succeeded", "Solved_To_Acceptable_Level")
# Starts whose explored cost is within this of the best count as having reached it.
AGREE_RTOL = 1e-3
BETA_BOUND = 10.0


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
    names = ("k12", "c23", "J2", "k14", "c43", "J4")
    if model.name != "E" or any(n in bounds for n in names):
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


def _level_index(data: Spectrum):
    levels = data.amplitude_levels
    idx = np.array([int(np.argmin(np.abs(levels - a))) for a in data.amplitude])
    return levels, idx


def _measured_psi(data: Spectrum) -> np.ndarray:
    kpp = data.loss if data.loss_kind == "loss" else data.loss * data.storage
    return np.pi * kpp * data.amplitude


def initial_knot(data: Spectrum) -> tuple[float, float]:
    """(ωk rad/s, ψk N·m) from where the measured ψ curves cross (median of crossings);
    without a crossing, where the spread of ψ over the amplitudes is smallest."""
    psi = _measured_psi(data)
    f = data.freq_hz
    cross = psi_crossings(f, data.amplitude, psi)
    if cross:
        fk = float(np.exp(np.median([np.log(c[0]) for c in cross])))
        pk = float(np.median([c[1] for c in cross]))
    else:
        levels, idx = _level_index(data)
        grid = np.geomspace(f.min(), f.max(), 200)
        curves = []
        for lv in range(levels.size):
            sel = idx == lv
            o = np.argsort(f[sel])
            curves.append(np.interp(np.log(grid), np.log(f[sel][o]), psi[sel][o]))
        curves = np.array(curves)
        spread = np.std(curves, axis=0) / np.maximum(np.abs(np.mean(curves, axis=0)), 1e-300)
        i = int(np.argmin(spread))
        fk, pk = float(grid[i]), float(np.mean(curves[:, i]))
    return float(units.hz_to_rad_s(fk)), pk


def _parse_knot(knot, data):
    """None, "free" or (freq_hz, psi_nm) -> (mode, (ωk, ψk) or None)."""
    if knot is None or knot == "none":
        return None, None
    if knot == "free":
        return "free", None
    try:
        fk, pk = (float(v) for v in knot)
    except (TypeError, ValueError):
        raise OptionError(f"knot must be None, 'free' or (freq_hz, psi_nm), got {knot!r}") from None
    f = data.freq_hz
    if not (f.min() <= fk <= f.max()):
        raise OptionError(
            f"knot frequency {fk:g} Hz is outside the data ({f.min():g}–{f.max():g} Hz)"
        )
    if not pk > 0:
        raise OptionError(f"knot level ψk must be > 0 N·m, got {pk:g}")
    return "fixed", (float(units.hz_to_rad_s(fk)), pk)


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
    amplitude_dependent=None,
    amplitude_law="free",
    theta_ref_deg=1.0,
    knot=None,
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
    amplitude_dependent : str, optional
        One parameter that depends on the amplitude p = Θ/θref.
    amplitude_law : {"free", "power"}
        ``free``: one value per amplitude level of the data; ``power``: q_ref · p^β.
    theta_ref_deg : float
        θref in degrees (default 1°).
    knot : None, "free" or (freq_hz, psi_nm)
        Force every amplitude's ψ(f) through one knot: free (decision variables, started
        where the measured curves cross) or fixed.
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
        ``progress(done, total, cost)`` after each polished start.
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
    fix = {k: float(v) for k, v in (fix or {}).items()}
    bounds = dict(bounds or {})
    for n in list(fix) + list(bounds):
        if n not in m.param_names:
            raise unknown(f"parameter of model {m.name}", n, m.param_names)
    for n, v in fix.items():
        if v < 0 or not math.isfinite(v):
            raise OptionError(f"fixed value of {n} must be finite and >= 0, got {v}")
    if not isinstance(starts, int) or starts < 1:
        raise OptionError(f"starts must be a whole number >= 1, got {starts!r}")
    amp_dep = amplitude_dependent
    levels, level_idx = _level_index(data)
    if amp_dep is not None:
        if amp_dep not in m.param_names:
            raise unknown(
                f"parameter of model {m.name} for amplitude dependence", amp_dep, m.param_names
            )
        if amp_dep in fix:
            raise OptionError(f"{amp_dep} cannot be both fixed and amplitude dependent")
        if amplitude_law not in LAWS:
            raise unknown("amplitude law", amplitude_law, LAWS)
        if levels.size < 2:
            raise InputError(
                f"an amplitude-dependent {amp_dep} needs at least 2 amplitude levels; the data "
                f"have {levels.size}",
                data.path,
                column="amplitude",
            )
    if not (isinstance(theta_ref_deg, int | float) and theta_ref_deg > 0):
        raise OptionError(f"theta_ref must be > 0 deg, got {theta_ref_deg!r}")
    theta_ref = float(units.deg_to_rad(theta_ref_deg))
    knot_mode, knot_fixed = _parse_knot(knot, data)
    if knot_mode is not None and levels.size < 2:
        raise InputError(
            f"a knot needs at least 2 amplitude levels; the data have {levels.size}",
            data.path,
            column="amplitude",
        )
    if knot_mode is not None and data.loss_kind != "loss":
        raise OptionError("a knot needs loss data as k″, Δd or ψ (not η)")

    # -- decision variables ----------------------------------------------------------------
    base_free = [n for n in m.param_names if n not in fix]
    fixed_names = [n for n in m.param_names if n in fix]
    lo, hi = _fit_bounds(m, data, base_free, bounds)
    x_names, x_units, rows, lbx, ubx, linear = [], [], [], [], [], []

    def add(name, unit, lower, upper, is_linear=False):
        x_names.append(name)
        x_units.append(unit)
        lbx.append(lower)
        ubx.append(upper)
        if is_linear:
            linear.append(len(x_names) - 1)
        return len(x_names) - 1

    deg_levels = units.rad_to_deg(levels)
    for n in m.param_names:
        unit = m.parameter(n).unit
        if n in fix:
            rows.append(("fixed", fixed_names.index(n)))
        elif n == amp_dep and amplitude_law == "free":
            refs = tuple(
                add(f"{n}@{d:g}°", unit, math.log(lo[n]), math.log(hi[n])) for d in deg_levels
            )
            rows.append(("levels", refs))
        elif n == amp_dep:
            k_ref = add(f"{n}_ref", unit, math.log(lo[n]), math.log(hi[n]))
            k_beta = add(f"{n}_beta", "-", -BETA_BOUND, BETA_BOUND, True)
            rows.append(("power", (k_ref, k_beta)))
        else:
            rows.append(("free", add(n, unit, math.log(lo[n]), math.log(hi[n]))))
    n_model_x = len(x_names)
    if knot_mode == "free":
        psi_abs = np.abs(_measured_psi(data))
        add("knot_omega", "rad/s", math.log(data.omega.min()), math.log(data.omega.max()))
        add(
            "knot_psi",
            "N·m",
            math.log(max(psi_abs.min(), 1e-12) / 10),
            math.log(psi_abs.max() * 10),
        )
    lbx, ubx = np.array(lbx), np.array(ubx)
    if data.n_residuals <= len(x_names) - (levels.size if knot_mode else 0):
        raise InputError(
            f"{data.n_points} points give {data.n_residuals} residuals, not more than the "
            f"{len(x_names)} free parameters of model {m.name}",
            data.path,
        )
    common = dict(
        level_index=tuple(int(i) for i in level_idx),
        levels=tuple(float(a) for a in levels),
        theta_ref=theta_ref,
    )
    layout = Layout(
        rows=tuple(rows), n_x=len(x_names), n_fixed=len(fixed_names), knot=knot_mode, **common
    )
    explore_layout = Layout(rows=tuple(rows), n_x=n_model_x, n_fixed=len(fixed_names), **common)
    base_rows = tuple(
        ("fixed", fixed_names.index(n)) if n in fix else ("free", base_free.index(n))
        for n in m.param_names
    )
    base_layout = Layout(rows=base_rows, n_x=len(base_free), n_fixed=len(fixed_names), **common)

    ipopt_opts = tuple(sorted((ipopt_options or {}).items()))
    problem = get_problem(m, layout, data.n_points, data.loss_kind, hessian, ipopt_opts)
    ws, wl = default_weights(data)
    fixed_vals = np.array([fix[n] for n in fixed_names], float)
    p = problem.pack(
        data.omega, data.amplitude, data.storage, data.loss, ws, wl, fixed_vals, knot_fixed or ()
    )

    # -- stage 0: screening of the amplitude-independent model -------------------------------
    candidates, screened = [], 0
    if start is not None:
        bad = [n for n in base_free if n not in start]
        if bad:
            raise OptionError(f"start needs a value for every free parameter; missing {bad}")
        candidates.append({n: float(start[n]) for n in base_free})
    if len(candidates) < starts:
        more, screened = st.screen(
            m, data, base_free, fix, lo, hi, ws, wl, seed, starts - len(candidates), samples
        )
        candidates += more

    # -- stage 1: explore every start at once (batched Levenberg–Marquardt, subsample) -------
    sub = _subsample(data, explore_points)
    sub = np.arange(data.n_points) if sub is None else sub
    pts = (
        data.omega[sub],
        data.amplitude[sub],
        data.storage[sub],
        data.loss[sub],
        ws[sub],
        wl[sub],
        fixed_vals,
        data.loss_kind,
    )
    blo = np.log([lo[n] for n in base_free])
    bhi = np.log([hi[n] for n in base_free])
    X0 = np.array([np.clip(np.log([c[n] for n in base_free]), blo, bhi) for c in candidates])
    sub_layout = Layout(
        rows=base_rows,
        n_x=len(base_free),
        n_fixed=len(fixed_names),
        level_index=tuple(int(i) for i in level_idx[sub]),
        levels=common["levels"],
        theta_ref=theta_ref,
    )
    X, costs = batched_lm(m, sub_layout, pts, X0, blo, bhi, iterations=explore_iterations)
    if amp_dep is not None:  # expand to the amplitude law and explore again
        Xf = np.zeros((X.shape[0], n_model_x))
        for (kind, ref), n in zip(rows, m.param_names):
            if n in fix:
                continue
            v = X[:, base_free.index(n)]
            if kind == "free":
                Xf[:, ref] = v
            elif kind == "levels":
                Xf[:, list(ref)] = v[:, None]
            else:
                Xf[:, ref[0]], Xf[:, ref[1]] = v, 0.0
        sub_full = Layout(
            rows=tuple(rows),
            n_x=n_model_x,
            n_fixed=len(fixed_names),
            level_index=sub_layout.level_index,
            levels=common["levels"],
            theta_ref=theta_ref,
        )
        X, costs = batched_lm(
            m, sub_full, pts, Xf, lbx[:n_model_x], ubx[:n_model_x], iterations=explore_iterations
        )
    del explore_layout, base_layout
    order = np.argsort(costs)
    f_lead = float(costs[order[0]])
    at_best = int(np.sum(costs <= f_lead * (1 + AGREE_RTOL) + 1e-12))

    # -- stage 2: polish the best distinct minima on all the data with IPOPT ----------------
    polish = []
    for i in order:
        if not np.isfinite(costs[i]) or costs[i] > 1.1 * f_lead + 1e-12 or len(polish) >= 3:
            break
        if all(np.max(np.abs(X[i] - q)) > 1e-2 for q in polish):
            polish.append(X[i])
    if not polish:
        polish = [X[order[0]]]
    if knot_mode == "free":
        knots = _knot_candidates(m, layout, polish[0], fixed_vals, data)
        polish = [
            np.concatenate([x0, np.clip(np.log(kn), lbx[-2:], ubx[-2:])])
            for x0 in polish[:2]
            for kn in knots
        ]
    finals = []
    for k, x0 in enumerate(polish):
        x, f, s_ = problem.solve(np.clip(x0, lbx, ubx), p, lbx, ubx)
        finals.append((f, x, s_))
        if progress is not None:
            progress(k + 1, len(polish), f)
    ok = _converged(finals)
    f_best, x_best, s_best = min(ok or finals, key=lambda r: r[0])
    success = bool(ok)
    message = "" if success else f"IPOPT did not converge: {s_best['return_status']}"

    # -- values --------------------------------------------------------------------------
    lin = set(linear)
    est = {
        n: (float(x_best[i]) if i in lin else float(math.exp(x_best[i])))
        for i, n in enumerate(x_names)
    }
    law = None
    if amp_dep is not None:
        kind, ref = rows[m.param_names.index(amp_dep)]
        if kind == "levels":
            law = AmplitudeLaw(
                amp_dep,
                "free",
                theta_ref,
                levels=np.array(levels),
                values=np.array([est[x_names[k]] for k in ref]),
            )
        else:
            law = AmplitudeLaw(
                amp_dep,
                "power",
                theta_ref,
                levels=np.array(levels),
                values=np.zeros(0),
                value_ref=est[x_names[ref[0]]],
                beta=est[x_names[ref[1]]],
            )
            law.values = law.at(levels, warn=False)
    values = dict(fix)
    for n in m.param_names:
        if n in fix:
            continue
        values[n] = law.reference_value() if n == amp_dep else est[n]
    values = {n: values[n] for n in m.param_names}
    if amp_dep is None and knot_mode is None:
        values = _canonical(m, values, base_free, bounds)
        est = {n: values[n] for n in x_names}
        x_best = np.log([values[n] for n in x_names])

    # -- uncertainty: Gauss–Newton covariance (projected on the constraints) ---------------
    r = np.asarray(problem.residual(x_best, p)).ravel()
    J = np.asarray(problem.jacobian(x_best, p))
    n_res, k = r.size, len(x_names)
    A = np.asarray(problem.constraints(x_best, p)[1]) if problem.n_g else np.zeros((0, k))
    Z = linalg.null_space(A) if problem.n_g and np.all(np.isfinite(A)) else np.eye(k)
    k_eff = Z.shape[1]
    dof = max(n_res - k_eff, 1)
    rss = float(r @ r)
    s2 = rss / dof
    H = Z.T @ J.T @ J @ Z
    try:
        if not np.all(np.isfinite(H)):
            raise np.linalg.LinAlgError("non-finite Jacobian")
        cov_x = s2 * Z @ np.linalg.pinv(H, rcond=1e-13) @ Z.T
    except np.linalg.LinAlgError:
        cov_x = np.full((k, k), np.nan)
    scale = np.array([1.0 if i in lin else est[n] for i, n in enumerate(x_names)])
    cov = cov_x * np.outer(scale, scale)
    se = np.sqrt(np.clip(np.diag(cov), 0, None))
    with np.errstate(invalid="ignore", divide="ignore"):
        corr = cov / np.outer(se, se)
    tq = float(stats.t.ppf(0.975, dof))
    val = np.array([est[n] for n in x_names])
    stderr = {n: float(se[i]) for i, n in enumerate(x_names)}
    ci95 = {
        n: (float(val[i] - tq * se[i]), float(val[i] + tq * se[i])) for i, n in enumerate(x_names)
    }
    ident, notes = {}, []
    for i, n in enumerate(x_names):
        reasons = []
        if not np.isfinite(se[i]) or (i not in lin and se[i] > abs(val[i])):
            reasons.append("relative standard error above 100 %")
        if x_best[i] <= lbx[i] + 1e-6 or x_best[i] >= ubx[i] - 1e-6:
            reasons.append("at a bound")
        ident[n] = not reasons
        if reasons:
            notes.append(f"{n}: " + " and ".join(reasons))
    if law is not None and law.law == "free":
        law_stderr = {f"{d:.10g}": stderr[f"{amp_dep}@{d:g}°"] for d in deg_levels}
    elif law is not None:
        law_stderr = {"value_ref": stderr[f"{amp_dep}_ref"], "beta": stderr[f"{amp_dep}_beta"]}
    else:
        law_stderr = None
    knot_out = None
    if knot_mode is not None:
        wk, pk = (est["knot_omega"], est["knot_psi"]) if knot_mode == "free" else knot_fixed
        knot_out = {
            "freq_hz": float(units.rad_s_to_hz(wk)),
            "psi_nm": float(pk),
            "fixed": knot_mode == "fixed",
        }
        if knot_mode == "free":
            knot_out["freq_hz_stderr"] = float(units.rad_s_to_hz(stderr["knot_omega"]))
            knot_out["psi_nm_stderr"] = stderr["knot_psi"]
        g = np.asarray(problem.constraints(x_best, p)[0]).ravel()
        knot_out["max_relative_miss"] = float(np.max(np.abs(g)))

    kind = data.metadata.get("kind", "rotational")
    rs, rl = r[: data.n_points], r[data.n_points :]
    metrics = {
        "cost": 0.5 * rss,
        "n_residuals": n_res,
        "n_free": k_eff,
        "dof": dof,
        "rms_storage": float(np.sqrt(np.mean(rs**2))),
        "rms_loss": float(np.sqrt(np.mean(rl**2))),
        "residual_variance": s2,
        "aic": float(n_res * math.log(max(rss, 1e-300) / n_res) + 2 * k_eff),
        "bic": float(n_res * math.log(max(rss, 1e-300) / n_res) + k_eff * math.log(n_res)),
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
        free=list(x_names),
        stderr=stderr,
        ci95=ci95,
        correlation=pd.DataFrame(corr, index=x_names, columns=x_names),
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
            "kind": kind,
            "amplitudes_deg": sorted({round(float(a), 9) for a in deg_levels}),
        },
        success=success,
        message=message,
        version=__version__,
        estimates=est,
        units={n: units.unit_label(u, kind) for n, u in zip(x_names, x_units)},
        amplitude_law=law,
        amplitude_stderr=law_stderr,
        knot=knot_out,
    )


def _knot_candidates(m, layout, x, fixed, data, n=3):
    """Start values (ωk, ψk) for a free knot: where the explored (unconstrained) ψ curves
    of all amplitudes are closest together, relative spread, best ``n`` local minima; the
    crossing of the measured curves is added as one more."""
    grid = np.geomspace(data.omega.min(), data.omega.max(), 300)
    curves = []
    for lv, a in enumerate(layout.levels):
        P = np.asarray(level_vector(layout, x, fixed, lv), float).ravel()
        k = m.evaluate(grid, np.full(grid.size, a), P)["total"]
        curves.append(np.pi * a * k.imag)
    curves = np.array(curves)
    mean = np.mean(curves, axis=0)
    spread = np.std(curves, axis=0) / np.maximum(np.abs(mean), 1e-300)
    interior = [
        i
        for i in range(1, grid.size - 1)
        if spread[i] <= spread[i - 1] and spread[i] <= spread[i + 1]
    ]
    interior.sort(key=lambda i: spread[i])
    out = [(float(grid[i]), float(abs(mean[i]))) for i in interior[:n]]
    out.append(initial_knot(data))
    return out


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
