"""The ``fit`` command: argument parsing and printing only, the work is in the API."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import ClutchfitError, FitError, OptionError

MODELS = ("A", "B", "C", "D", "E")


def add_fit_parser(sub) -> None:
    p = sub.add_parser("fit", help="fit a model to spectrum or loop data (the main job)")
    p.add_argument("data", metavar="DATA.csv", help="spectrum or loop file")
    p.add_argument("--model", default="E", help="A | B | C | D | E | static | all (A–E; default E)")
    p.add_argument(
        "-o",
        "--output",
        help="fit file (default fits/<data-stem>_<model>.json); with --model all, a folder",
    )
    p.add_argument("--plot", metavar="PNG", help="figure of data vs model with residuals")
    p.add_argument("--seed", type=int, default=0, help="seed of the global search (default 0)")
    p.add_argument("--starts", type=int, default=64, help="starts of the global search")
    p.add_argument(
        "--fix",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="hold a parameter at an SI value (repeatable), e.g. --fix J4=0",
    )
    p.add_argument(
        "--bound",
        action="append",
        default=[],
        metavar="NAME=MIN:MAX",
        help="SI bounds for a parameter (repeatable), e.g. --bound c23=0.1:10",
    )
    p.add_argument("--hessian", default="exact", help="exact | gauss-newton")
    p.add_argument(
        "--amplitude-dependent",
        metavar="NAME",
        help="one parameter that depends on the amplitude (e.g. k23)",
    )
    p.add_argument(
        "--amplitude-law",
        default="free",
        help="free (a value per amplitude level, default) | power (q_ref·p^β)",
    )
    p.add_argument(
        "--theta-ref",
        type=float,
        default=1.0,
        metavar="DEG",
        help="reference amplitude θref of p = Θ/θref (default 1°)",
    )
    p.add_argument(
        "--knot",
        default="none",
        help="none (default) | free | FREQ_HZ:PSI_NM (fixed knot of the ψ curves)",
    )
    p.add_argument(
        "--max-iter",
        type=int,
        default=None,
        help="IPOPT iteration limit of the final solve (default 300)",
    )
    p.add_argument("--force", action="store_true", help="overwrite an existing fit file")
    p.add_argument(
        "--keep-failed",
        action="store_true",
        help="write a fit that did not converge (marked success: false)",
    )
    p.add_argument("--quiet", action="store_true", help="print the ranking/summary only")
    p.add_argument(
        "--lowpass",
        type=float,
        metavar="HZ",
        help="loop files: zero-phase low-pass filter before the features (paper: 400)",
    )
    p.add_argument(
        "--features-out",
        metavar="CSV",
        help="loop files: write the extracted spectrum (one row per loop)",
    )
    from ..cli import _model_options

    _model_options(p)


def _parse_fix(items, names):
    from ..params import parse_assignments, parse_float

    return {n: parse_float(v, f"--fix {n}") for n, v in parse_assignments(items, names).items()}


def _parse_bounds(items, names):
    from ..params import parse_assignments, parse_float

    out = {}
    for n, v in parse_assignments(items, names, what="parameter").items():
        lo, sep, hi = v.partition(":")
        if not sep:
            raise OptionError(f"--bound {n}: expected MIN:MAX, got {v!r}")
        out[n] = (parse_float(lo, f"--bound {n}"), parse_float(hi, f"--bound {n}"))
    return out


def parse_knot(text):
    """``none`` | ``free`` | ``55:28.1`` -> None, "free" or (55.0, 28.1)."""
    from ..params import parse_float

    t = str(text).strip().lower()
    if t in ("none", ""):
        return None
    if t == "free":
        return "free"
    f, sep, psi = t.partition(":")
    if not sep:
        raise OptionError(f"--knot: expected none, free or FREQ_HZ:PSI_NM, got {text!r}")
    return (parse_float(f, "--knot frequency"), parse_float(psi, "--knot psi"))


def _progress(stream=sys.stderr):
    t0 = time.perf_counter()

    def report(done, total, cost):
        if time.perf_counter() - t0 > 1.0:
            print(f"  polish {done}/{total}: cost {cost:.6g}", file=stream)

    return report


def cmd_fit(args) -> int:
    from .._files import check_writable
    from ..cli import _options
    from ..data import read_data
    from ..models import get_model
    from .core import fit

    name = "static" if args.model.lower() == "static" else args.model.upper()
    if name != "ALL" and name not in (*MODELS, "static"):
        from ..errors import unknown

        raise unknown("model", args.model, (*MODELS, "static", "all"))
    models = list(MODELS) if name == "ALL" else [name]
    data = read_data(args.data, lowpass_hz=args.lowpass)
    if hasattr(data, "to_spectrum"):
        if args.features_out:
            from .._files import atomic_write

            check_writable(args.features_out, force=args.force)
            atomic_write(
                args.features_out,
                data.features_table().to_csv(index=False, float_format="%.10g"),
                force=args.force,
            )
            print(f"wrote {args.features_out} ({len(data.loops)} loops)")
        data = data.to_spectrum()
    elif args.features_out:
        raise OptionError("--features-out applies to loop files (a time_s column)")
    opts = _options(args)
    if "torque_at" not in opts:
        opts["torque_at"] = data.torque_at or "output"
    built = {n: get_model(n, **opts) for n in models}
    all_names = sorted({p for m in built.values() for p in m.param_names})
    fix_all = _parse_fix(args.fix, all_names)
    knot = parse_knot(args.knot)
    if args.amplitude_dependent and args.amplitude_dependent not in all_names:
        from ..errors import unknown

        raise unknown("parameter for --amplitude-dependent", args.amplitude_dependent, all_names)
    bounds_all = _parse_bounds(args.bound, all_names)
    stem = Path(args.data).stem
    if name == "ALL":
        folder = Path(args.output) if args.output else Path("fits")
        targets = {n: folder / f"{stem}_{n}.json" for n in models}
    else:
        targets = {name: Path(args.output) if args.output else Path("fits") / f"{stem}_{name}.json"}
    for t in targets.values():
        t.parent.mkdir(parents=True, exist_ok=True)
        check_writable(t, force=args.force)
    if args.plot:
        Path(args.plot).parent.mkdir(parents=True, exist_ok=True)
        check_writable(args.plot)

    results = {}
    for n, m in built.items():
        fix = {k: v for k, v in fix_all.items() if k in m.param_names}
        bounds = {k: v for k, v in bounds_all.items() if k in m.param_names}
        if len(models) > 1:
            print(f"fitting model {n} ...", file=sys.stderr)
        try:
            res = fit(
                data,
                m,
                amplitude_dependent=(
                    args.amplitude_dependent if args.amplitude_dependent in m.param_names else None
                ),
                amplitude_law=args.amplitude_law,
                theta_ref_deg=args.theta_ref,
                knot=knot,
                fix=fix,
                bounds=bounds,
                starts=args.starts,
                seed=args.seed,
                hessian=args.hessian,
                progress=_progress(),
                ipopt_options={"max_iter": args.max_iter} if args.max_iter else None,
            )
        except ClutchfitError:
            raise
        results[n] = res
        if not args.quiet:
            print(res.fit_report())
            print()
        if res.success or args.keep_failed:
            res.to_json(targets[n], force=args.force)
            print(f"wrote {targets[n]}" + ("" if res.success else " (success: false)"))
        else:
            print(
                f"model {n}: fit did not converge ({res.message}); nothing written", file=sys.stderr
            )
    if len(results) > 1:
        ranked = sorted(results.items(), key=lambda kv: (not kv[1].success, kv[1].metrics["bic"]))
        print("\nRanking by BIC (lower is better):")
        print(
            f"  {'rank':<5}{'model':<7}{'BIC':>12}{'AIC':>12}{'rms k′':>10}{'rms loss':>10}"
            f"{'free':>6}  converged"
        )
        for i, (n, r) in enumerate(ranked, start=1):
            print(
                f"  {i:<5}{n:<7}{r.metrics['bic']:>12.2f}{r.metrics['aic']:>12.2f}"
                f"{r.metrics['rms_storage']:>10.4g}{r.metrics['rms_loss']:>10.4g}"
                f"{r.metrics['n_free']:>6}  {'yes' if r.success else 'NO'}"
            )
        best = ranked[0][0]
        print(f"Best: model {best}")
    else:
        best = models[0]
    if args.plot and results[best].success:
        from ..plot import fit_plot, save_figure

        save_figure(fit_plot(results[best], data), args.plot)
        print(f"wrote {args.plot}")
    failed = [n for n, r in results.items() if not r.success]
    if failed:
        raise FitError(
            f"fit did not converge for model(s) {', '.join(failed)}: "
            + "; ".join(results[n].message for n in failed)
        )
    return 0


FIT_COMMANDS = {"fit": cmd_fit}
