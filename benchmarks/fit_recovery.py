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


def baseline(model, data, starts, rng, box="data"):
    """Plain multi-start least squares from uniform random starts in a log box.

    ``box="data"``: clutchfit's data-scaled box (a strong baseline); ``"bounds"``: the
    parameters' physical bounds, what a plain multi-start without clutchfit would use.
    """
    free = model.param_names
    lo, hi = _fit_bounds(model, data, free, {})
    edges = []
    for n in free:
        if box == "data":
            hl, hh = st.heuristic_box(model, data, n)
            edges.append((math.log(max(hl, lo[n])), math.log(min(hh, hi[n]))))
        else:
            edges.append((math.log(lo[n]), math.log(hi[n])))
    box = np.array(edges)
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


def starts_for(p):
    if p == 0:
        return math.inf
    return 1 if p == 1 else math.ceil(math.log(0.01) / math.log(1 - p))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=20, help="truth sets per model")
    ap.add_argument("--models", default="ABCDE")
    ap.add_argument("--starts", type=int, default=64, help="starts (clutchfit and baseline)")
    ap.add_argument("--seed", type=int, default=2026)
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    print(
        f"{args.n} truth sets per model, 1 % noise, 3 amplitudes x 40 frequencies, "
        f"{args.starts} starts for clutchfit and for each baseline"
    )
    print("success = the global optimum (cost no worse than a fit started at the truth)")
    print("baseline 1: least_squares from random starts in clutchfit's data-scaled box")
    print("baseline 2: the same from random starts within the parameters' physical bounds")
    print(
        f"{'model':<6}{'cf ok':>7}{'cf med s':>10}{'b1 ok':>7}{'b1 med s':>10}"
        f"{'b1/start':>10}{'b1 n@99%':>10}{'b1 s@99%':>10}{'ratio':>8}"
        f"{'b2 ok':>7}{'b2/start':>10}{'b2 n@99%':>10}{'b2 s@99%':>10}{'ratio':>8}"
    )
    for name in args.models:
        model = cf.get_model(name)
        d0 = synthetic_spectrum(model, random_truth(name, rng), FREQ, AMPS, 0.01, 0)
        cf.fit(d0, model)  # warm-up: the NLP is built once per session
        ok, tcf = 0, []
        base = {"data": ([], [], []), "bounds": ([], [], [])}  # ok, time per fit, hits
        for i in range(args.n):
            truth = random_truth(name, rng)
            data = synthetic_spectrum(model, truth, FREQ, AMPS, noise=0.01, seed=1000 + i)
            ref = oracle_cost(model, data, truth)
            tol = 1e-6 * ref + 1e-12
            t = time.perf_counter()
            res = cf.fit(data, model, starts=args.starts)
            tcf.append(time.perf_counter() - t)
            ok += bool(res.success and res.metrics["cost"] <= ref + tol)
            for kind, (oks, times, hits) in base.items():
                costs, ts = baseline(model, data, args.starts, rng, box=kind)
                h = [c <= ref + tol for c in costs]
                oks.append(any(h))
                times.append(sum(ts))
                hits.extend(h)
        med = float(np.median(tcf))
        row = f"{name:<6}{ok / args.n:>7.0%}{med:>10.3f}"
        for kind in ("data", "bounds"):
            oks, times, hits = base[kind]
            p = float(np.mean(hits))
            need = starts_for(p)
            t99 = need * float(np.median(times)) / args.starts
            if kind == "data":
                row += f"{np.mean(oks):>7.0%}{np.median(times):>10.3f}"
            else:
                row += f"{np.mean(oks):>7.0%}"
            row += f"{p:>10.1%}{need:>10}{t99:>10.3f}{t99 / med:>7.1f}x"
        print(row, flush=True)


if __name__ == "__main__":
    main()
