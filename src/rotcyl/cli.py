"""The ``rotcyl`` command line: ``main(argv) -> int``.

Exit codes: 0 success; 2 user error (bad config, argument or output folder), printed
as one line without traceback; 1 a failed computation (e.g. the solver), also one line.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from rotcyl.parameters import (
    SYMBOL_TABLE,
    ConfigError,
    EngineConfig,
    load_config,
    preset_config,
    preset_names,
    preset_text,
)
from rotcyl.results import OutputError, SimulationResult


class Interrupted(KeyboardInterrupt):
    """A catchable termination signal (SIGTERM, SIGHUP) turned into an exception.

    Raised in the main thread by the handlers :func:`main` installs, so every output
    folder under construction is removed on the way out, as for Ctrl-C.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


def _raise_interrupted(signum: int, _frame: Any) -> None:
    raise Interrupted(signum)


@contextlib.contextmanager
def _signals_raise() -> Iterator[None]:
    """SIGTERM and SIGHUP raise :class:`Interrupted` while the block runs (main thread only)."""
    import threading

    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = {sig: signal.signal(sig, _raise_interrupted) for sig in (signal.SIGTERM, signal.SIGHUP)}
    try:
        yield
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)


@contextlib.contextmanager
def _output(
    args: argparse.Namespace, config: EngineConfig | None, inputs: Sequence[str] = ()
) -> Iterator[Path]:
    """The checked output folder of a command (refused before any computation).

    Yields the temporary folder to write into; on success ``config.toml`` (the resolved
    ``config``) and the manifest are added and the folder is moved into place.
    """
    from rotcyl.outdir import output_folder, plan_output, write_config_toml

    plan = plan_output(
        args.out,
        overwrite=args.overwrite,
        inputs=inputs,
        argv=["rotcyl", *args.argv],
        config_source=getattr(args, "config", None),
    )
    with output_folder(plan) as tmp:
        yield tmp
        if config is not None:
            write_config_toml(tmp, config)


def _load(args: argparse.Namespace) -> EngineConfig:
    """The command's config: CONFIG as a TOML file, or a shipped preset's name."""
    path = Path(args.config)
    if not path.exists() and args.config in preset_names():
        return preset_config(args.config, args.set)
    return load_config(path, args.set)


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit code 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _run_model(config: EngineConfig) -> SimulationResult:
    model = config.simulation.model
    if model == "rigid":
        from rotcyl.simulate import simulate_rigid

        return simulate_rigid(config)
    if model == "mbs":
        from rotcyl.mbs import simulate_mbs

        return simulate_mbs(config)
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic(config)
    raise ConfigError(f"simulation.model = {model!r} is invalid")  # pragma: no cover


def _cmd_simulate(args: argparse.Namespace) -> int:
    from rotcyl import plotting
    from rotcyl.results import summary, write_json, write_timeseries

    config = _load(args)
    if config.pneumatics is not None:
        return _simulate_pneumatic(config, args)
    with _output(args, config, [args.config]) as tmp:
        result = _run_model(config)
        write_timeseries(tmp / "timeseries.csv", result)
        write_json(tmp / "summary.json", summary(result))
        plotting.write_run_figures(result, tmp / "figures")
    residual = result.energy_balance_residual()
    print(
        f"{result.model} run of {config.simulation.t_end:g} s written to {args.out} "
        f"(energy balance residual {residual:.2e})"
    )
    return 0


def _pneumatic_cycle(result: SimulationResult, config: EngineConfig) -> dict[str, Any]:
    """summary.json's ``cycle``: the metrics of the last complete revolution, or why none."""
    from rotcyl.pneumatics.cycle import cycle_metrics

    pn, tank = config.pneumatics, config.tank
    assert pn is not None
    supply = tank.regulator_pressure if tank is not None else None
    try:
        metrics = cycle_metrics(result, pn, supply_pressure=supply)
    except ValueError as exc:
        return {"complete": False, "reason": f"no complete revolution in the run ({exc})"}
    return {"complete": True, **metrics.to_dict()}


def _simulate_pneumatic(config: EngineConfig, args: argparse.Namespace) -> int:
    """``rotcyl simulate`` of a config with ``[pneumatics]``: the coupled compressed-air run."""
    from rotcyl import plotting
    from rotcyl.pneumatics.run import forward_part, simulate_pneumatic
    from rotcyl.results import summary, write_json, write_timeseries

    assert config.pneumatics is not None
    out = args.out
    with _output(args, config, [args.config]) as tmp:
        result = simulate_pneumatic(config, config.pneumatics, config.tank)
        cycle = _pneumatic_cycle(forward_part(result), config)
        stalled = bool(result.solver.get("stalled"))
        extra = {"stalled": stalled, "cycle": cycle}
        if config.tank is not None:
            extra["depleted"] = bool(result.solver.get("depleted"))
        write_timeseries(tmp / "timeseries.csv", result)
        write_json(tmp / "summary.json", summary(result, extra))
        plotting.write_run_figures(result, tmp / "figures")
        plotting.write_pneumatic_figures(result, tmp / "figures")
    residual = result.energy_balance_residual()
    t_last = float(result.t[-1])
    print(
        f"{result.model} run of {t_last:g} s written to {out} "
        f"(energy balance residual {residual:.2e})"
    )
    if stalled:
        reason = result.solver.get("stall_reason", "the block speed fell to zero")
        print(f"stalled at t = {result.solver.get('stall_time'):g} s: {reason}")
    if cycle["complete"]:
        print(
            f"last revolution: {cycle['omega_mean']:.4g} rad/s, mean torque "
            f"{cycle['mean_torque']:.4g} N m, shaft power {cycle['shaft_power']:.4g} W, "
            f"air {cycle['free_air_consumption']:.4g} NL/min, "
            f"isothermal efficiency {cycle['isothermal_efficiency']:.3g}"
        )
    else:
        print("no complete revolution: no cycle metrics")
    return 0


def _refuse_pneumatics(config: EngineConfig, command: str) -> None:
    if config.pneumatics is not None:
        raise ConfigError(
            f"[pneumatics] is not supported by 'rotcyl {command}': allowed is a config "
            "without [pneumatics] and [tank] (run the compressed-air drive with 'rotcyl simulate')"
        )


def _require_pneumatics(config: EngineConfig, command: str, tank: bool = False) -> None:
    if config.pneumatics is None:
        raise ConfigError(
            f"'rotcyl {command}' needs a [pneumatics] section: allowed is a compressed-air "
            "config (see 'rotcyl show-config shop-air')"
        )
    if tank and config.tank is None:
        raise ConfigError(
            f"'rotcyl {command}' needs a [tank] section: allowed is a config with [pneumatics] "
            "and [tank] (see 'rotcyl show-config pneumobil')"
        )


def _run_drive_command(
    args: argparse.Namespace,
    command: str,
    write: Any,
    *,
    tank: bool = False,
    rigid: bool = True,
    **options: Any,
) -> int:
    """Load the config of a compressed-air command, write its outputs atomically, print its line.

    ``write(config, folder, **options)`` returns the command's summary with its ``message``.
    ``rigid``: the command's cycle analysis runs on the rigid model, so another
    ``simulation.model`` is refused rather than silently replaced.
    """
    config = _load(args)
    _require_pneumatics(config, command, tank=tank)
    if rigid and config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for 'rotcyl {command}': "
            "allowed is 'rigid' (its cycle analysis runs on the rigid model; "
            "'rotcyl simulate' runs the drive on the elastic model)"
        )
    with _output(args, config, [args.config]) as tmp:
        doc = write(config, tmp, **options)
    print(doc["message"])
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from rotcyl.pneumatics.opmap_output import write_map
    from rotcyl.ranges import parse_range

    speeds = parse_range(
        args.speeds, "--speeds", "block speeds in rad/s", "20:150:10", minimum_count=1, above=0.0
    )
    pressures = parse_range(
        args.pressures,
        "--pressures",
        "absolute supply pressures in Pa",
        "4e5:1e6:10",
        minimum_count=1,
        above=0.0,
    )
    if speeds.size * pressures.size > args.max_points:
        raise ConfigError(
            f"--speeds x --pressures is {speeds.size} x {pressures.size} = "
            f"{speeds.size * pressures.size} points: allowed are at most --max-points "
            f"{args.max_points} (raise it to run a larger map)"
        )
    return _run_drive_command(
        args,
        "map",
        write_map,
        speeds=speeds,
        pressures=pressures,
        workers=args.workers,
        tol=args.tol,
        progress=not args.no_progress,
    )


def _cmd_flywheel(args: argparse.Namespace) -> int:
    from rotcyl.pneumatics.flywheel_output import write_flywheel

    return _run_drive_command(args, "flywheel", write_flywheel, cs=args.cs, speed=args.speed)


def _cmd_tank(args: argparse.Namespace) -> int:
    from rotcyl.pneumatics.tank_run import write_tank

    return _run_drive_command(args, "tank", write_tank, tank=True, method=args.method)


def _cmd_starting_torque(args: argparse.Namespace) -> int:
    from rotcyl.pneumatics.starting import write_starting_torque

    return _run_drive_command(
        args,
        "starting-torque",
        write_starting_torque,
        rigid=False,
        pressure=args.pressure,
        points=args.points,
        closed=args.closed,
    )


def _cmd_compare(args: argparse.Namespace) -> int:
    from rotcyl.compare import run_compare

    config = _load(args)
    _refuse_pneumatics(config, "compare")
    with _output(args, config, [args.config]) as tmp:
        doc = run_compare(config, tmp)
    worst = doc["signals"]["omega_block"]["max_relative_difference"]
    print(
        f"rigid vs mbs written to {Path(args.out) / 'comparison.md'} "
        f"(block speed max relative difference {worst:.1e})"
    )
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    from rotcyl.report import run_paper

    with _output(args, preset_config("paper")) as tmp:
        run_paper(tmp)
    print(f"paper report written to {Path(args.out) / 'report.md'}")
    return 0


def _cmd_derive(args: argparse.Namespace) -> int:
    if args.model == "elastic":
        return _derive_elastic(args)
    if args.model == "pneumatic":
        return _derive_pneumatic(args)
    from rotcyl.numeric import load_derivation

    data = load_derivation()
    shown = data["latex"] if args.latex else data["text"]
    sections = [
        ("Kinetic energy of each body [J]", [k for k in shown if k.startswith("T_")]),
        ("Energies and generalised force", ["T", "V", "D", "Q"]),
        ("Reduced 1-DOF model", ["J", "dJ/dphi", "dV/dphi", "c"]),
        (
            "Equation of motion (Lagrange, 2nd kind): J phi'' + 1/2 J' phi'^2 + V' + c phi' = Q",
            ["equation of motion"],
        ),
    ]
    print("Rigid model, generalised coordinate phi (block angle), omega = phi', alpha = phi''.")
    print("Symbols:")
    for name, section, key, unit, meaning in SYMBOL_TABLE:
        source = "geometry.stroke / 4" if key == "crank_radius" else f"{section}.{key}"
        print(f"  {name:5s} = {source:28s} [{unit}]  {meaning}")
    _print_sections(shown, sections)
    return 0


def _print_sections(shown: dict[str, str], sections: list[tuple[str, list[str]]]) -> None:
    """Print derived expressions under titled headings, one ``key = expression`` each."""
    for title, keys in sections:
        print(f"\n== {title}")
        for key in keys:
            body = shown[key]
            print(f"{key} =\n{body}" if "\n" in body else f"{key} = {body}")


def _derive_elastic(args: argparse.Namespace) -> int:
    from rotcyl.elastic.coordinates import COORDINATES, PAPER_MAPPING
    from rotcyl.elastic.numeric import load_derivation
    from rotcyl.parameters import ELASTIC_SYMBOL_TABLE, SPRINGS

    data = load_derivation(SPRINGS)
    shown = data["latex"] if args.latex else data["text"]
    print(
        "Elastic model (the paper's full model, its Eqs. 9-11), every spring finite. "
        "A spring set to inf (rigid) removes its coordinate."
    )
    print("Generalised coordinates q (rates q', accelerations q''; plain symbols name_d, name_dd):")
    for name, column, unit, meaning, paper in COORDINATES:
        print(f"  {name:7s} [{unit}]  column {column:11s} paper {paper:5s} {meaning}")
    print("Paper symbols:")
    for paper, ours in PAPER_MAPPING:
        print(f"  {paper:7s} {ours}")
    print("Symbols:")
    for name, section, key, unit, meaning in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE):
        source = "geometry.stroke / 4" if key == "crank_radius" else f"{section}.{key}"
        print(f"  {name:5s} = {source:28s} [{unit}]  {meaning}")
    sections = [
        ("Kinetic energy of each body [J]", [k for k in shown if k.startswith("T_")]),
        (
            "Energies: T, gravity, elastic, Rayleigh dissipation D",
            ["T", "V_gravity", "V_elastic", "D"],
        ),
        ("Coordinates", ["q"]),
        ("Mass matrix M = d2T/dq'dq'", ["M"]),
        ("Coriolis and centrifugal terms C(q, q')", ["C"]),
        ("Damping matrix B = d2D/dq'dq'", ["B"]),
        ("Stiffness matrix K = J_d^T diag(k) J_d (K dq = dV_elastic/dq)", ["K"]),
        ("Deflection from the rigid configuration dq = q - q_rigid(phi)", ["dq"]),
        ("Gravity G = dV_gravity/dq", ["G"]),
        ("Generalised loads F", ["F"]),
        ("Equations of motion (Lagrange, 2nd kind)", ["equation of motion"]),
    ]
    _print_sections(shown, sections)
    return 0


def _derive_pneumatic(args: argparse.Namespace) -> int:
    from rotcyl.pneumatics.derive import (
        CONSTITUTIVE,
        PNEUMATIC_SYMBOLS,
        derive_pneumatic,
        pneumatic_text,
    )

    shown = pneumatic_text(derive_pneumatic(), latex=args.latex)
    print(
        "Compressed-air drive: two chambers on the rigid model; states phi, omega and per "
        "chamber the air mass m and temperature T."
    )
    print("Symbols:")
    for name, key, unit, meaning in PNEUMATIC_SYMBOLS:
        print(f"  {name:9s} = {key:40s} [{unit}]  {meaning}")
    sections = [
        (
            "Chamber volumes from the rod pin's stroke coordinate",
            ["s (rod pin along u)", "V1", "V2"],
        ),
        ("Their derivatives", ["dV1/dphi", "dV2/dphi"]),
        ("Generalised force by virtual work (= sum (p_i - p_a) dV_i/dphi)", ["Q_pneu"]),
        ("Mass balance of a chamber", ["dm/dt"]),
        ("Energy balance of a chamber, ideal gas (U = m c_v T)", ["dT/dt", "Vdot", "p"]),
    ]
    _print_sections(shown, sections)
    print(
        "\n== Coupled equation of motion\n"
        "J phi'' + 1/2 J' phi'^2 + V' + c phi' = Q + Q_pneu   (J, V, c, Q: 'rotcyl derive')"
    )
    print("\n== Constitutive laws")
    for title, text in CONSTITUTIVE:
        print(f"{title}: {text}")
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from rotcyl.elastic.modes import parse_speeds, write_modes

    speeds = parse_speeds(args.speeds) if args.speeds is not None else None
    config = _load(args)
    _refuse_pneumatics(config, "modes")
    with _output(args, config, [args.config]) as tmp:
        doc = write_modes(config, tmp, speeds)
    freqs = ", ".join(f"{m['frequency_hz']:.4g} Hz ({m['spring']})" for m in doc["modes"])
    print(
        f"modes at {doc['speed_rad_s']:g} rad/s: {freqs}; "
        f"{len(doc['critical_speeds'])} critical speeds; written to {args.out}"
    )
    return 0


def _cmd_presets(_args: argparse.Namespace) -> int:
    for name in preset_names():
        first = preset_text(name).splitlines()[0].lstrip("# ").strip()
        print(f"{name}\t{first}")
    return 0


def _cmd_show_config(args: argparse.Namespace) -> int:
    sys.stdout.write(preset_text(args.preset))
    return 0


def _add_run_arguments(
    p: argparse.ArgumentParser, config_help: str = "TOML configuration file"
) -> None:
    """CONFIG, --out and the repeatable --set of the commands that run a configuration."""
    p.add_argument("config", help=f"{config_help}, or a preset name (see 'rotcyl presets')")
    _add_out_arguments(p)
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value, e.g. initial.omega_block=30 (repeatable)",
    )


def _add_out_arguments(p: argparse.ArgumentParser) -> None:
    """--out and --overwrite (see the README's rules for output folders)."""
    p.add_argument(
        "--out",
        required=True,
        help="output folder: new, empty, or (with --overwrite) an earlier rotcyl output",
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an earlier rotcyl output in --out (never a folder with other files)",
    )


#: Default cap on the points of ``rotcyl map`` (``--max-points``): about 15 min on 2 cores.
MAX_MAP_POINTS = 2500


def _version() -> str:
    from rotcyl.results import version

    return version()


def _cpu_count() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except (AttributeError, OSError):  # pragma: no cover - not Linux
        return os.cpu_count() or 1


def _positive_int(option: str, low: int = 1, high: int = 4096) -> Any:
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            value = low - 1
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r} is invalid: allowed is an integer {low} <= n <= {high}"
            )
        return value

    return parse


def _bounded_float(option: str, low: float, high: float) -> Any:
    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            value = float("nan")
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(
                f"{option} {text!r} is invalid: allowed is a number {low:g} <= x <= {high:g}"
            )
        return value

    return parse


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``rotcyl``."""
    parser = _Parser(
        prog="rotcyl", description="The engine with rotating cylinders: models and the paper case."
    )
    parser.add_argument("--version", action="version", version=f"rotcyl {_version()}")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)

    p = sub.add_parser("simulate", help="one run: timeseries.csv, summary.json, figures/")
    _add_run_arguments(p)
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "compare", help="rigid vs multibody on one config: comparison.md/.json, figures/"
    )
    _add_run_arguments(p)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("paper", help="the paper case end to end: report.md, summary.json, figures/")
    _add_out_arguments(p)
    p.set_defaults(func=_cmd_paper)

    p = sub.add_parser("derive", help="print the derived energies and equation of motion")
    p.add_argument("--latex", action="store_true", help="print LaTeX instead of text")
    p.add_argument(
        "--model",
        choices=("rigid", "elastic", "pneumatic"),
        default="rigid",
        help="rigid 1-DOF model (default), the elastic model (M, C, B, K, G, F) or the "
        "compressed-air drive (volumes, torque, chamber balances)",
    )
    p.set_defaults(func=_cmd_derive)

    p = sub.add_parser(
        "modes",
        help="natural frequencies, damping, mode shapes and Campbell diagram of the elastic model",
    )
    _add_run_arguments(p, "TOML configuration file (at least one finite [stiffness])")
    p.add_argument(
        "--speeds",
        metavar="A:B:N",
        default=None,
        help="Campbell speed range: N block speeds from A to B [rad/s] "
        "(default 0 to past the first 1x critical speed)",
    )
    p.set_defaults(func=_cmd_modes)

    p = sub.add_parser(
        "map",
        help="operating map at constant speeds and supply pressures: map.csv, summary.json, figures/",
    )
    _add_run_arguments(p, "TOML configuration file with [pneumatics]")
    p.add_argument(
        "--speeds", required=True, metavar="A:B:N", help="N block speeds from A to B [rad/s], A > 0"
    )
    p.add_argument(
        "--pressures",
        required=True,
        metavar="A:B:N",
        help="N absolute supply pressures from A to B [Pa], each above ambient",
    )
    p.add_argument(
        "--workers",
        type=_positive_int("--workers", 1, _cpu_count()),
        default=None,
        help=f"parallel processes, at most the {_cpu_count()} CPU cores usable here "
        "(default: all of them)",
    )
    p.add_argument(
        "--max-points",
        type=_positive_int("--max-points", 1, 1_000_000),
        default=MAX_MAP_POINTS,
        help=f"refuse a map of more points than this (default {MAX_MAP_POINTS}, about "
        "0.3-0.7 s of CPU each)",
    )
    p.add_argument(
        "--tol",
        type=_bounded_float("--tol", 1e-9, 1e-1),
        default=1e-4,
        help="cyclic steady state: relative change between revolutions (default 1e-4)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")
    p.set_defaults(func=_cmd_map)

    p = sub.add_parser(
        "flywheel",
        help="flywheel for a speed-fluctuation coefficient Cs, verified by simulation",
    )
    _add_run_arguments(p, "TOML configuration file with [pneumatics]")
    p.add_argument(
        "--cs",
        required=True,
        type=_bounded_float("--cs", 1e-4, 0.5),
        help="target speed-fluctuation coefficient (w_max - w_min) / w_mean [-]",
    )
    p.add_argument(
        "--speed",
        type=_bounded_float("--speed", 1e-3, 1e4),
        default=None,
        help="operating block speed [rad/s] (default: the steady running speed under the load)",
    )
    p.set_defaults(func=_cmd_flywheel)

    p = sub.add_parser(
        "tank", help="run on the [tank] to depletion: run time, shaft work, exergy fraction"
    )
    _add_run_arguments(p, "TOML configuration file with [pneumatics] and [tank]")
    p.add_argument(
        "--method",
        choices=("averaged", "full"),
        default="averaged",
        help="cycle-averaged tank run (default, fast) or the full coupled simulation",
    )
    p.set_defaults(func=_cmd_tank)

    p = sub.add_parser(
        "starting-torque",
        help="static starting torque of the air against block angle: CSV, summary.json, figure",
    )
    _add_run_arguments(p, "TOML configuration file with [pneumatics]")
    p.add_argument(
        "--pressure",
        type=_bounded_float("--pressure", 1.0, 1e8),
        default=None,
        help="absolute supply pressure [Pa] (default pneumatics.supply_pressure)",
    )
    p.add_argument(
        "--points",
        type=_positive_int("--points", 8, 100000),
        default=721,
        help="block angles over one revolution (default 721)",
    )
    p.add_argument(
        "--closed",
        choices=("ambient", "isothermal"),
        default="ambient",
        help="pressure of a chamber with both ports shut (default ambient)",
    )
    p.set_defaults(func=_cmd_starting_torque)

    p = sub.add_parser("presets", help="list the shipped presets")
    p.set_defaults(func=_cmd_presets)

    p = sub.add_parser("show-config", help="print a shipped preset as TOML")
    p.add_argument("preset", help="preset name (see 'rotcyl presets')")
    p.set_defaults(func=_cmd_show_config)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    from rotcyl.mplconfig import matplotlib_config_dir

    matplotlib_config_dir()  # before any command's figures import Matplotlib
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        with _signals_raise():
            args = parser.parse_args(argv)
            args.argv = argv
            return int(args.func(args))
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"rotcyl: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)
    except (ConfigError, OutputError) as exc:
        print(f"rotcyl: error: {exc}", file=sys.stderr)
        return 2
    except RuntimeError as exc:
        print(f"rotcyl: failed: {exc}", file=sys.stderr)
        return 1
    except BrokenPipeError:  # output piped into e.g. `head`, which stopped reading
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
