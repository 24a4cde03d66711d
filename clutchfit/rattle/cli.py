"""The ``rattle`` and ``rattle-map`` commands (argparse only; the work is in the API)."""

from __future__ import annotations


def add_rattle_parsers(sub) -> None:
    p = sub.add_parser("rattle", help="gear rattle in the 4-DOF gearbox with a clutch")
    p.add_argument("--clutch", default="static", help="FIT.json, or a study clutch: static | A | D")
    p.add_argument("--rpm", type=float, default=750.0, help="engine speed (rpm)")
    p.add_argument(
        "--harmonic",
        action="append",
        default=[],
        metavar="ORDER:NM[:PHASE_DEG]",
        help="engine-torque harmonic of the firing frequency (repeatable); default 2:300",
    )
    p.add_argument("--study", help="table2 | table3: the paper's studies (static, A, D)")
    _gearbox_options(p)
    p.add_argument("--transient", type=float, default=1.0, help="s before the window")
    p.add_argument("--duration", type=float, default=1.0, help="s of the measured window")
    p.add_argument("--step", type=float, default=None, help="time step, s (default: auto)")
    p.add_argument("-o", "--output", help="CSV: time histories (a run) or the table (a study)")
    p.add_argument("--plot", help="PNG: time histories (a run) or bars (a study)")

    p = sub.add_parser("rattle-map", help="rattle over engine speed × torque, on Dask")
    p.add_argument("--clutch", default="static", help="FIT.json, or static | A | D")
    p.add_argument("--rpm", default="600:3000:25", help="START:STOP:COUNT or a,b,c")
    p.add_argument("--torque", default="50:400:8", help="N·m: START:STOP:COUNT or a,b,c")
    p.add_argument("--order", type=float, default=1.0, help="harmonic order of firing (1)")
    _gearbox_options(p)
    p.add_argument("--transient", type=float, default=0.5, help="s before each window")
    p.add_argument("--duration", type=float, default=0.5, help="s of each window")
    p.add_argument("--scheduler", metavar="ADDRESS", help="an existing Dask scheduler")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers")
    p.add_argument("--serial", action="store_true", help="no Dask: one point after another")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("-o", "--output", required=True, help="CSV of the map")
    p.add_argument("--plot", help="PNG: the rattle metric over speed and torque")
    p.add_argument("--metric", default="impacts_per_s", help="metric to plot")


def _gearbox_options(p) -> None:
    p.add_argument("--gearbox", metavar="FILE.json", help="gearbox values (SI) over defaults")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="NAME=VALUE",
        help="one gearbox value, SI (repeatable); see --show-gearbox",
    )
    p.add_argument("--show-gearbox", action="store_true", help="print the gearbox and exit")


def _gearbox(args):
    from ..params import parse_assignments
    from .gearbox import Gearbox

    gb = Gearbox.from_json(args.gearbox) if args.gearbox else Gearbox()
    names = [n for n, *_ in gb.describe()]
    if args.set:
        gb = gb.updated(parse_assignments(args.set, names, "gearbox parameter"))
    return gb


def _show(gb) -> int:
    for name, value, unit, why in gb.describe():
        print(f"{name:<19} {value!s:>10} {unit:<10} {why}")
    return 0


def cmd_rattle(args) -> int:
    from .._files import atomic_write
    from ..cli import _check_targets, _plot
    from ..errors import OptionError
    from . import studies
    from .run import simulate_rattle

    gb = _gearbox(args)
    if args.show_gearbox:
        return _show(gb)
    _check_targets(args.output, args.plot)
    run = {"transient": args.transient, "duration": args.duration, "h": args.step}
    if args.study:
        if args.study not in studies.STUDIES:
            from ..errors import unknown

            raise unknown("study", args.study, list(studies.STUDIES))
        if args.harmonic:
            raise OptionError("--study fixes the engine torque: drop --harmonic")
        table = studies.STUDIES[args.study](gearbox=gb, **run)
        print(table.to_string(index=False, float_format=lambda v: f"{v:.4g}"))
        if args.output:
            atomic_write(args.output, table.to_csv(index=False, float_format="%.8g"))
            print(f"wrote {args.output}")
        if args.plot:
            _plot("rattle_study_plot", table, args.plot)
        return 0
    res = simulate_rattle(args.clutch, args.rpm, args.harmonic or ["2:300"], gearbox=gb, **run)
    for k, v in res.metrics.items():
        print(f"{k:<22} {v:.6g}" if not isinstance(v, bool) else f"{k:<22} {v}")
    if res.info["unconverged_steps"]:
        print(f"note: {res.info['unconverged_steps']} steps did not converge: use a smaller --step")
    if res.info["halves_differ"] > 0.01:
        print(
            f"note: the window's halves differ by {100 * res.info['halves_differ']:.1f} % in"
            " amplitude: lengthen --transient for a steady state"
        )
    if args.output:
        head = "".join(f"# {k}: {v}\n" for k, v in res.metrics.items())
        head += f"# clutch: {args.clutch}\n# rpm: {args.rpm:g}\n"
        head += "# harmonics: " + " ".join(args.harmonic or ["2:300"]) + "\n"
        df = res.to_pandas()
        atomic_write(args.output, head + df.to_csv(index=False, float_format="%.9g"))
        print(f"wrote {args.output} ({len(df)} samples)")
    if args.plot:
        _plot("rattle_plot", res, args.plot)
    return 0


def cmd_rattle_map(args) -> int:
    from .._files import atomic_write
    from ..cli import _check_targets
    from ..errors import OptionError
    from ..params import parse_grid
    from .studies import MAP_COLUMNS, local_client, rattle_map

    gb = _gearbox(args)
    if args.show_gearbox:
        return _show(gb)
    if args.metric not in MAP_COLUMNS[2:]:
        from ..errors import unknown

        raise unknown("map metric", args.metric, MAP_COLUMNS[2:])
    _check_targets(args.output, args.plot)
    rpm = parse_grid(args.rpm, "--rpm")
    torque = parse_grid(args.torque, "--torque")
    if args.workers is not None and args.workers < 1:
        raise OptionError("--workers must be >= 1")
    client = cluster = None
    opts = {"transient": args.transient, "duration": args.duration}
    try:
        if not args.serial:
            if args.scheduler:
                from distributed import Client

                try:
                    client = Client(args.scheduler, timeout="10s")
                except OSError as exc:
                    raise OptionError(
                        f"--scheduler {args.scheduler}: cannot connect ({exc})"
                    ) from None
            else:
                client, cluster = local_client(args.workers)
        table = rattle_map(
            args.clutch,
            rpm,
            torque,
            order=args.order,
            gearbox=gb,
            client=client,
            progress=not args.no_progress,
            **opts,
        )
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    atomic_write(args.output, table.to_csv(index=False, float_format="%.8g"))
    quiet = int((~table["rattle"].astype(bool)).sum())
    print(f"wrote {args.output} ({len(table)} points, {len(table) - quiet} rattle)")
    if args.plot:
        from .. import plot

        plot.save_figure(plot.rattle_map_plot(table, args.metric), args.plot)
        print(f"wrote {args.plot}")
    return 0


RATTLE_COMMANDS = {"rattle": cmd_rattle, "rattle-map": cmd_rattle_map}
