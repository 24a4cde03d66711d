"""Recovery and speed of ``clutchfit.fit`` against a plain multi-start least-squares baseline.

For each model: random truth sets within physical ranges (stiffness 5–50 N·m/deg, corner
and resonance frequencies inside the 1–200 Hz band, slip torque 0.5–5 N·m), 1 % noise,
3 amplitudes × 40 frequencies. Per model it prints

* clutchfit: success rate (the global optimum reached, i.e. a cost no worse than a fit
  started at the truth) and median time per fit (default settings, after import);
* baseline: ``scipy.optimize.least_squares`` (trf, bounds, log parameters) from the same
  number of uniformly random starts in the same log box, best kept: success rate, median
  time, per-start success rate, the starts it would need for 99 % reliability and its time
  at that reliability; and the speed ratio at equal reliability.

Run: ``python benchmarks/fit_recovery.py [--n 20] [--models ABCDE]``.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np
from scipy.optimize import least_squares

import clutchfit as cf
from clutchfit.data.synthetic import random_parameters, synthetic_spectrum
from clutchfit.fit import start as st
from clutchfit.fit.core import _fit_bounds, default_weights

FREQ = np.geomspace(1, 200, 40)
AMPS = [0.1, 0.5, 1.5]


random_truth = random_parameters


def oracle_cost(model, data, truth) -> float:
    """Cost of a fit started at the truth (the global optimum, or a point near it)."""
    res = cf.fit(data, model, starts=1, start=truth)
    return res.metrics["cost"]


def baseline(model, data, starts, rng):
    """Plain multi-start least squares: uniform random starts in the same log box."""
    free = model.param_names
    lo, hi = _fit_bounds(model, data, free, {})
    box = []
    for n in free:
        hl, hh = st.heuristic_box(model, data, n)
        box.append((math.log(max(hl, lo[n])), math.log(min(hh, hi[n]))))
    box = np.array(box)
    ws, wl = default_weights(data)
    f = model.numpy_function
    sensor = (2, 3) if model.options.torque_at == "input" else (0, 1)

    def resid(x):
        out = f(data.omega[None, :], data.amplitude[None, :], np.exp(x)[:, None])
        ks = out[sensor[0]][0] + out[4][0]
        kl = out[sensor[1]][0] + out[5][0]
        r = np.concatenate([(ks - data.storage) * ws, (kl - data.loss) * wl])
        return np.where(np.isfinite(r), r, 1e6)

    lb = np.log([lo[n] for n in free])
    ub = np.log([hi[n] for n in free])
    costs, times = [], []
    for _ in range(starts):
        x0 = np.clip(box[:, 0] + rng.random(len(free)) * (box[:, 1] - box[:, 0]), lb, ub)
        t = time.perf_counter()
        sol = least_squares(resid, x0, bounds=(lb, ub), method="trf", x_scale="jac", max_nfev=2000)
        times.append(time.perf_counter() - t)
        costs.append(float(sol.cost))
    return costs, times


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20, help="truth sets per model")
    ap.add_argument("--models", default="ABCDE")
    ap.add_argument("--starts", type=int, default=8, help="starts of the baseline (and clutchfit)")
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print(
        f"{args.n} truth sets per model, 1 % noise, 3 amplitudes x 40 frequencies, "
        f"{args.starts} starts each"
    )
    header = (
        f"{'model':<6}{'cf ok':>7}{'cf median s':>13}{'base ok':>9}{'base median s':>15}"
        f"{'per-start':>11}{'starts@99%':>12}{'base s@99%':>12}{'speed-up@99%':>14}"
    )
    print(header)
    for name in args.models:
        model = cf.get_model(name)
        # warm-up: build the NLP once (not timed, as after import in a session)
        d0 = synthetic_spectrum(model, random_truth(name, rng), FREQ, AMPS, 0.01, 0)
        cf.fit(d0, model)
        ok, tcf, bok, tb, per_start = 0, [], 0, [], []
        for i in range(args.n):
            truth = random_truth(name, rng)
            data = synthetic_spectrum(model, truth, FREQ, AMPS, noise=0.01, seed=1000 + i)
            ref = oracle_cost(model, data, truth)
            tol = 1e-6 * ref + 1e-12
            t = time.perf_counter()
            res = cf.fit(data, model, starts=args.starts)
            tcf.append(time.perf_counter() - t)
            ok += bool(res.success and res.metrics["cost"] <= ref + tol)
            costs, times = baseline(model, data, args.starts, rng)
            tb.append(sum(times))
            hits = [c <= ref + tol for c in costs]
            bok += any(hits)
            per_start.extend(hits)
        p = float(np.mean(per_start))
        need = (
            math.inf if p == 0 else (1 if p == 1 else math.ceil(math.log(0.01) / math.log(1 - p)))
        )
        t_start = float(np.median(tb)) / args.starts
        t99 = need * t_start
        ratio = t99 / float(np.median(tcf))
        print(
            f"{name:<6}{ok / args.n:>7.0%}{np.median(tcf):>13.3f}{bok / args.n:>9.0%}"
            f"{np.median(tb):>15.3f}{p:>11.1%}{need:>12}{t99:>12.3f}{ratio:>13.1f}x"
        )


if __name__ == "__main__":
    main()
