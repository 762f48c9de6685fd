"""The ``rotcyl`` command line: ``main(argv) -> int``.

Exit codes: 0 success; 2 user error (bad config, argument or output folder), printed
as one line without traceback; 1 a failed computation (e.g. the solver), also one line.

Longer than 400 lines: build_parser binds each sub-command to its ``_cmd_*`` handler
(``set_defaults(func=...)``) and :func:`main` runs those handlers under one signal and
exit-code policy, so a separate parser module would have to import the handlers back from
here.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import re
import signal
import sys
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

from rotcyl import api
from rotcyl.cli.derive import cmd_derive
from rotcyl.parameters import (
    ConfigError,
    EngineConfig,
    load_config,
    preset_config,
    preset_names,
    preset_text,
)
from rotcyl.results import OutputError, Run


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
    from rotcyl.output.folder import output_folder, plan_output, write_config_toml

    plan = plan_output(
        args.out,
        option="--out",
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


def _simulate_message(run: Run, out: str) -> str:
    """The lines ``rotcyl simulate`` prints: the run, and for the air drive its outcome."""
    lines = [
        f"{run.model} run of {float(run.t[-1]):g} s written to {out} "
        f"(energy balance residual {run.energy_balance_residual():.2e})"
    ]
    if run.config.pneumatics is None:
        return lines[0]
    if run.outcome.stalled:
        reason = run.outcome.stall_reason or "the block speed fell to zero"
        lines.append(f"stalled at t = {run.outcome.stall_time:g} s: {reason}")
    cycle = run.summary["cycle"]
    if cycle["complete"]:
        efficiency = cycle.get("exergy_efficiency")
        shown = (
            f"exergy efficiency {efficiency:.3g}"
            if efficiency is not None
            else f"no efficiency ({cycle.get('efficiency_reason') or 'not steady'})"
        )
        lines.append(
            f"last revolution: {cycle['omega_mean']:.4g} rad/s, mean torque "
            f"{cycle['mean_torque']:.4g} N m, shaft power {cycle['shaft_power']:.4g} W, "
            f"air {cycle['free_air_consumption']:.4g} NL/min, {shown}"
        )
    else:
        lines.append("no complete revolution: no cycle metrics")
    return "\n".join(lines)


def _cmd_simulate(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        run = api.simulate(config, progress=not args.no_progress)
        run.write_into(tmp)
    print(_simulate_message(run, args.out))
    return 0


def _cmd_map(args: argparse.Namespace) -> int:
    from rotcyl.cli.ranges import parse_range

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
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.operating_map(
            config,
            speeds,
            pressures,
            workers=args.workers,
            tol=args.tol,
            progress=not args.no_progress,
        )
        result.write_into(tmp)
    print(result.message)
    return 0


def _cmd_flywheel(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.flywheel(config, args.cs, args.speed, progress=not args.no_progress)
        result.write_into(tmp)
    print(result.message)
    return 0


def _cmd_tank(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.tank_run(config, method=args.method, progress=not args.no_progress)
        result.write_into(tmp)
    print(result.message)
    return 0


def _cmd_starting_torque(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.starting_torque(
            config, pressure=args.pressure, points=args.points, closed=args.closed
        )
        result.write_into(tmp)
    print(result.message)
    return 0


def _cmd_pv_compare(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config, args.measured]) as tmp:
        result = api.pv_compare(config, args.measured, speed=args.speed, chamber=args.chamber)
        result.write_into(tmp)
    print(result.message)
    return 0


def _cmd_compare(args: argparse.Namespace) -> int:
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.compare(config, progress=not args.no_progress)
        result.write_into(tmp)
    head, _, tail = result.message.partition(" (")
    print(f"{head} written to {Path(args.out) / 'comparison.md'} ({tail}")
    return 0


def _cmd_paper(args: argparse.Namespace) -> int:
    with _output(args, preset_config("paper")) as tmp:
        result = api.paper(progress=not args.no_progress)
        result.write_into(tmp)
    print(f"paper report written to {Path(args.out) / 'report.md'}")
    return 0


def _cmd_modes(args: argparse.Namespace) -> int:
    from rotcyl.cli.ranges import parse_speeds

    speeds = parse_speeds(args.speeds) if args.speeds is not None else None
    config = _load(args)
    with _output(args, config, [args.config]) as tmp:
        result = api.modes(config, speeds, progress=not args.no_progress)
        result.write_into(tmp)
    print(f"{result.message}; written to {args.out}")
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


def _add_progress_argument(p: argparse.ArgumentParser) -> None:
    """--no-progress of the long commands (the bar is drawn only when stderr is a terminal)."""
    p.add_argument(
        "--no-progress",
        action="store_true",
        help="no progress bar on stderr (it is drawn only when stderr is a terminal)",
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
    _add_progress_argument(p)
    p.set_defaults(func=_cmd_simulate)

    p = sub.add_parser(
        "compare", help="rigid vs multibody on one config: comparison.md/.json, figures/"
    )
    _add_run_arguments(p)
    _add_progress_argument(p)
    p.set_defaults(func=_cmd_compare)

    p = sub.add_parser("paper", help="the paper case end to end: report.md, summary.json, figures/")
    _add_out_arguments(p)
    _add_progress_argument(p)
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
    p.set_defaults(func=cmd_derive)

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
    _add_progress_argument(p)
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
    _add_progress_argument(p)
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
    _add_progress_argument(p)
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
    _add_progress_argument(p)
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

    p = sub.add_parser(
        "pv-compare",
        help="a measured indicator record against the simulated p-V loop: CSV, summary.json, figure",
    )
    _add_run_arguments(p, "TOML configuration file with [pneumatics]")
    p.add_argument(
        "--measured",
        required=True,
        metavar="FILE.csv",
        help="measured (angle or volume, pressure) of one chamber over one cycle, units in the header",
    )
    p.add_argument(
        "--speed",
        type=_bounded_float("--speed", 1e-6, 1e5),
        default=None,
        help="block speed of the measurement [rad/s] (default: a free run of the config)",
    )
    p.add_argument(
        "--chamber",
        type=int,
        choices=(1, 2),
        default=1,
        help="the chamber of the record (default 1)",
    )
    p.set_defaults(func=_cmd_pv_compare)

    p = sub.add_parser("presets", help="list the shipped presets")
    p.set_defaults(func=_cmd_presets)

    p = sub.add_parser("show-config", help="print a shipped preset as TOML")
    p.add_argument("preset", help="preset name (see 'rotcyl presets')")
    p.set_defaults(func=_cmd_show_config)
    return parser


#: The Python parameter of each command's option, as the library's messages name them.
FLAGS: dict[str, tuple[str, ...]] = {
    "map": ("speeds", "pressures", "workers", "tol"),
    "flywheel": ("cs", "speed"),
    "tank": ("method",),
    "starting-torque": ("pressure", "points", "closed"),
    "pv-compare": ("speed", "chamber"),
    "modes": ("speeds",),
}


def as_flags(message: str, command: str | None) -> str:
    """A library message in the command line's words: ``tol = 0.0 ...`` -> ``--tol 0.0 ...``.

    Only a message that starts with one of the command's parameters is changed (an
    element index such as ``speeds[1]`` is kept).
    """
    if message.startswith("override "):  # a config override is a --set item here
        return "--set " + message[len("override ") :].replace(
            "one override per value", "one --set per value"
        )
    names = FLAGS.get(command or "", ())
    if not names:
        return message
    pattern = re.compile(rf"^({'|'.join(names)})(\[\d+\])? = ")
    return pattern.sub(lambda m: f"--{m[1]}{m[2] or ''} ", message, count=1)


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; returns the exit code."""
    from rotcyl.output.mplconfig import matplotlib_config_dir

    matplotlib_config_dir()  # before any command's figures import Matplotlib
    parser = build_parser()
    argv = list(sys.argv[1:] if argv is None else argv)
    command = None
    try:
        with _signals_raise():
            args = parser.parse_args(argv)
            args.argv = argv
            command = args.command
            return int(args.func(args))
    except KeyboardInterrupt as exc:
        signum = getattr(exc, "signum", signal.SIGINT)
        print(f"rotcyl: interrupted by {signal.Signals(signum).name}", file=sys.stderr)
        return 128 + int(signum)
    except ConfigError as exc:
        print(f"rotcyl: error: {as_flags(str(exc), command)}", file=sys.stderr)
        return 2
    except OutputError as exc:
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
