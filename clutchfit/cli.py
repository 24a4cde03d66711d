"""Command line: a thin shell over the Python API (no numerics here)."""

from __future__ import annotations

import argparse
import sys
import traceback

from .errors import ClutchfitError

MODEL_CHOICES = ("A", "B", "C", "D", "E")


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # one line, exit 2
        self.exit(2, f"{self.prog}: error: {message}\n")


def _model_options(p, fit=False):
    p.add_argument("--friction", default="coulomb", help="none | coulomb | jenkins")
    p.add_argument("--no-inertia", action="store_true", help="massless internal nodes")
    p.add_argument(
        "--torque-at",
        default=None,
        help="output (transmitted, default) | input (driving point)",
    )
    p.add_argument(
        "--friction-storage", default="describing", help="describing (exact) | neglect (paper)"
    )
    p.add_argument(
        "--friction-law", default="constant", help="constant | centrifugal | centrifugal-torque"
    )


def _options(args) -> dict:
    out = {
        "friction": args.friction,
        "inertia": not args.no_inertia,
        "friction_storage": args.friction_storage,
        "friction_law": args.friction_law,
    }
    if args.torque_at is not None:
        out["torque_at"] = args.torque_at
    return out


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(
        prog="clutchfit",
        description="Identify dynamic models of automotive clutch dampers from rig data.",
    )
    parser.add_argument("--debug", action="store_true", help="show tracebacks")
    sub = parser.add_subparsers(dest="command", parser_class=_Parser, metavar="COMMAND")

    p = sub.add_parser("models", help="list models A–E with parameters and equations")
    p.add_argument("name", nargs="?", help="one model only")

    p = sub.add_parser("spectra", help="evaluate k′, k″, η, Δd, ψ over a grid")
    p.add_argument(
        "fit_file", nargs="?", metavar="FIT.json", help="take model and parameters from a fit file"
    )
    p.add_argument("--model", help="A | B | C | D | E (without FIT.json)")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="SI parameter value (repeatable); others take the model's defaults",
    )
    p.add_argument("--freq", default="1:200:400", help="Hz: START:STOP:COUNT[:log] or a,b,c")
    p.add_argument("--amplitude", default="1", help="deg: list or START:STOP:COUNT")
    p.add_argument("--convention", default="signed", help="signed | paper (|k″| as plotted)")
    p.add_argument("-o", "--output", required=True, help="CSV to write")
    p.add_argument("--plot", help="PNG to write")
    _model_options(p)

    from .fit.cli import add_fit_parser

    add_fit_parser(sub)

    p = sub.add_parser("simulate", help="time-domain steady loop of a fit to CSV")
    p.add_argument("fit_file", metavar="FIT.json")
    p.add_argument("--freq", type=float, required=True, help="Hz")
    p.add_argument("--amplitude", type=float, required=True, help="Θ, deg")
    p.add_argument("--mean", type=float, default=0.0, help="θm, deg")
    p.add_argument("--cycles", type=int, default=1)
    p.add_argument("--samples", type=int, default=1000, help="samples per cycle")
    p.add_argument("-o", "--output", required=True, help="CSV: time_s, angle_deg, torque_nm")
    p.add_argument("--plot", help="PNG of torque against angle")

    p = sub.add_parser("validate", help="compare a fit with measured loops (or a spectrum)")
    p.add_argument("fit_file", metavar="FIT.json")
    p.add_argument("data", metavar="DATA.csv")
    p.add_argument("--max-nrmse", type=float, default=None, help="default 0.05")
    p.add_argument("--max-area-error", type=float, default=None, help="default 0.05")
    p.add_argument("--max-storage-error", type=float, default=None, help="default 0.05")
    p.add_argument("--lowpass", type=float, metavar="HZ")
    p.add_argument("-o", "--output", help="CSV of the per-loop errors")
    p.add_argument("--plot", help="PNG overlaying measured and simulated loops")

    p = sub.add_parser("export", help="a fit to JSON, a CSV table, or an FMI 2.0 FMU")
    p.add_argument("fit_file", metavar="FIT.json")
    p.add_argument("--format", required=True, help="json | csv | fmu")
    p.add_argument("-o", "--output", required=True)
    p.add_argument("--freq", default="1:200:100:log", help="csv: Hz grid")
    p.add_argument("--amplitude", default=None, help="csv: deg (default: the fit's levels)")
    p.add_argument("--internal-step", type=float, default=1e-4, help="fmu: seconds")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")

    p = sub.add_parser("knot", help="the knot of the ψ(f) family: of a fit, or from Eq. 8")
    p.add_argument("fit_file", nargs="?", metavar="FIT.json", help="a fit with an amplitude law")
    p.add_argument("--model", help="without FIT.json: the model (e.g. D)")
    p.add_argument("--param", action="append", default=[], metavar="NAME=VALUE")
    p.add_argument("--parameter", default="k23", help="the amplitude-dependent parameter")
    p.add_argument("--knot", help="FREQ_HZ:PSI_NM")
    p.add_argument("--amplitudes", default="0.1,0.5,1,1.5", help="deg")
    p.add_argument("--theta-ref", type=float, default=1.0, metavar="DEG")
    p.add_argument("--friction", default="coulomb", help="none | coulomb | jenkins")
    p.add_argument(
        "--inertia",
        action="store_true",
        help="keep the internal inertias (the paper's §6.2 has none)",
    )
    p.add_argument("-o", "--output", help="CSV of the table")
    p.add_argument("--plot", help="PNG: ψ(f) per amplitude through the knot, and the law")

    from .rattle.cli import add_rattle_parsers

    add_rattle_parsers(sub)
    return parser


def _check_targets(*paths) -> None:
    """Refuse before any work when an output cannot be written (one line, exit 2)."""
    from ._files import check_writable

    for target in paths:
        if target:
            check_writable(target)


def _plot(kind: str, obj, path) -> None:
    """Draw ``clutchfit.plot.<kind>(obj)`` to ``path`` (matplotlib only when asked for)."""
    from . import plot

    plot.save_figure(getattr(plot, kind)(obj), path)
    print(f"wrote {path}")


def cmd_models(args) -> int:
    from .models import get_model
    from .models.library import FRICTION_PARAMS
    from .models.registry import ALL_MODELS

    names = [args.name] if args.name else list(ALL_MODELS)
    for name in names:
        m = get_model(name, friction="none")
        print(f"Model {m.name}: {m.network.structure}")
        print(f"  k̃(ω) = {m.formula}   (transmitted torque)")
        for prm in m.parameters:
            print(
                f"  {prm.name:<6} [{prm.unit}]  {prm.min:g} … {prm.max:g}  {prm.description}"
                f"  (default {prm.value:g})"
            )
        print()
    print("Friction element (--friction coulomb|jenkins|backlash), between nodes 1 and 3:")
    for prm in FRICTION_PARAMS.values():
        print(f"  {prm.name:<8} [{prm.unit}]  {prm.description}")
    return 0


def cmd_spectra(args) -> int:
    import numpy as np

    from ._files import atomic_write, check_writable
    from .models import get_model
    from .params import parse_assignments, parse_float, parse_grid
    from .spectra import spectra as compute_spectra

    source = None
    if args.fit_file:
        from .fit.result import load_fit

        source = load_fit(args.fit_file)
        model, values = source.model, dict(source.params)
    elif args.model:
        model = get_model(args.model, **_options(args))
        values = model.defaults()
    else:
        raise ClutchfitError("spectra needs FIT.json or --model")
    for name, text in parse_assignments(args.param, model.param_names).items():
        values[name] = parse_float(text, f"--param {name}")
    freq = parse_grid(args.freq, "--freq")
    amp = parse_grid(args.amplitude, "--amplitude")
    check_writable(args.output)
    if args.plot:
        check_writable(args.plot)
    result = compute_spectra(model, values, freq[:, None], amp[None, :], convention=args.convention)
    table = result.to_pandas().sort_values(["amplitude_deg", "frequency_hz"])
    origin = f"# fit: {args.fit_file}\n" if args.fit_file else ""
    header = (
        origin
        + f"# model: {model.name}\n# convention: {args.convention}\n"
        + "".join(f"# {k}: {v!r}\n" for k, v in values.items())
    )
    atomic_write(args.output, header + table.to_csv(index=False, float_format="%.10g"))
    print(f"wrote {args.output} ({len(table)} rows, {np.unique(amp).size} amplitude(s))")
    if args.plot:
        _plot("spectra_plot", result, args.plot)
    return 0


def cmd_simulate(args) -> int:
    from ._files import atomic_write
    from .fit.result import load_fit
    from .simulate import simulate_loop

    _check_targets(args.output, args.plot)
    fit = load_fit(args.fit_file)
    df = simulate_loop(
        fit,
        args.freq,
        args.amplitude,
        mean_deg=args.mean,
        cycles=args.cycles,
        samples_per_cycle=args.samples,
    )
    header = (
        f"# fit: {args.fit_file}\n# frequency_hz: {args.freq:g}\n"
        f"# amplitude_deg: {args.amplitude:g}\n# mean_deg: {args.mean:g}\n"
    )
    atomic_write(args.output, header + df.to_csv(index=False, float_format="%.10g"))
    print(f"wrote {args.output} ({len(df)} samples, {args.cycles} steady cycle(s))")
    if args.plot:
        _plot("loop_plot", df, args.plot)
    return 0


def cmd_validate(args) -> int:
    from ._files import atomic_write
    from .data import read_data
    from .errors import FitError
    from .fit.result import load_fit
    from .validate import validate

    _check_targets(args.output, args.plot)
    fit = load_fit(args.fit_file)
    data = read_data(args.data, lowpass_hz=args.lowpass)
    result = validate(
        fit,
        data,
        max_nrmse=args.max_nrmse,
        max_area_error=args.max_area_error,
        max_storage_error=args.max_storage_error,
    )
    print(result.text())
    if args.output:
        atomic_write(args.output, result.table.to_csv(index=False, float_format="%.8g"))
        print(f"wrote {args.output}")
    if args.plot and result.loops:
        from .plot import save_figure, validate_plot

        save_figure(validate_plot(result), args.plot)
        print(f"wrote {args.plot}")
    if not result.passed:
        raise FitError(
            f"{args.data}: the fit does not reproduce "
            f"{int((~result.table['passed']).sum())} of {len(result.table)} "
            f"{'loops' if result.kind == 'loops' else 'points'}"
        )
    return 0


def cmd_export(args) -> int:
    from ._files import check_writable
    from .export import export, load_checked
    from .params import parse_grid

    check_writable(args.output, force=args.force)
    fit = load_checked(args.fit_file)
    freq = parse_grid(args.freq, "--freq")
    amp = parse_grid(args.amplitude, "--amplitude") if args.amplitude else None
    out = export(
        fit,
        args.output,
        args.format,
        source=args.fit_file,
        freq_hz=freq,
        amplitude_deg=amp,
        internal_step=args.internal_step,
        force=args.force,
    )
    print(f"wrote {out}")
    return 0


def cmd_knot(args) -> int:
    from ._files import atomic_write
    from .fit.cli import parse_knot
    from .knot import knot_family, knot_report
    from .models import get_model
    from .params import parse_assignments, parse_float, parse_grid

    _check_targets(args.output, args.plot)
    if args.fit_file:
        from .fit.result import load_fit

        report = knot_report(load_fit(args.fit_file))
        print(report.text())
        if args.output:
            atomic_write(args.output, report.curves.to_csv(index=False, float_format="%.10g"))
            print(f"wrote {args.output}")
        if args.plot:
            from .plot import knot_plot, save_figure

            save_figure(knot_plot(report), args.plot)
            print(f"wrote {args.plot}")
        return 0
    if not args.model or not args.knot:
        raise ClutchfitError("knot needs FIT.json, or --model and --knot FREQ_HZ:PSI_NM")
    knot = parse_knot(args.knot)
    if not isinstance(knot, tuple):
        raise ClutchfitError("--knot: give FREQ_HZ:PSI_NM here")
    model = get_model(args.model, friction=args.friction, inertia=args.inertia)
    values = model.defaults()
    for name, text in parse_assignments(args.param, model.param_names).items():
        values[name] = parse_float(text, f"--param {name}")
    amps = parse_grid(args.amplitudes, "--amplitudes")
    table = knot_family(model, values, args.parameter, knot, amps, args.theta_ref)
    print(
        f"Model {model.name} ({model.network.structure}), knot {knot[0]:g} Hz, "
        f"ψk = {knot[1]:g} N·m, θref = {args.theta_ref:g}°"
    )
    print("  " + ", ".join(f"{k}={v:g}" for k, v in values.items() if k != args.parameter))
    print(table.to_string(index=False, float_format=lambda v: f"{v:.6g}"))
    if table[args.parameter].isna().any():
        print(f"NaN: no {args.parameter} puts that amplitude through the knot")
    if args.output:
        atomic_write(args.output, table.to_csv(index=False, float_format="%.10g"))
        print(f"wrote {args.output}")
    if args.plot:
        from .plot import knot_family_plot, save_figure

        save_figure(knot_family_plot(model, values, table, args.parameter, knot), args.plot)
        print(f"wrote {args.plot}")
    return 0


COMMANDS = {
    "models": cmd_models,
    "spectra": cmd_spectra,
    "knot": cmd_knot,
    "simulate": cmd_simulate,
    "validate": cmd_validate,
    "export": cmd_export,
}


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return 2
    from .fit.cli import FIT_COMMANDS
    from .rattle.cli import RATTLE_COMMANDS

    handler = {**COMMANDS, **FIT_COMMANDS, **RATTLE_COMMANDS}[args.command]
    try:
        return handler(args)
    except ClutchfitError as exc:
        if args.debug:
            traceback.print_exc()
        print(f"clutchfit: error: {exc}", file=sys.stderr)
        return exc.exit_status
    except BrokenPipeError:  # output piped into head & co.
        sys.stderr.close()
        return 0
    except KeyboardInterrupt:
        print("clutchfit: interrupted", file=sys.stderr)
        return 130
    except Exception as exc:  # a bug: still one line, the traceback on request
        if args.debug:
            raise
        print(
            f"clutchfit: internal error: {type(exc).__name__}: {exc}"
            " (run with --debug for the traceback)",
            file=sys.stderr,
        )
        return 1
