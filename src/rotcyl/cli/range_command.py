"""``rotcyl range CONFIG --profile FILE | --speed V --out DIR``: how far the vehicle goes on its tank.

The command parses, calls :func:`rotcyl.api.range_study`, saves the result into ``--out``
(the rules of :mod:`rotcyl.output.folder`: refused before any computation when the folder
may not be written) and prints one line. Wire it into a parser with::

    p = sub.add_parser("range", help=range_command.HELP)
    range_command.add_arguments(p)
    p.set_defaults(func=range_command.run)

A library message that names a Python argument (``speed = -1 is invalid ...``) is shown
in the command line's words (``--speed -1 is invalid ...``, :data:`FLAGS`).
"""

from __future__ import annotations

import argparse
import re
from pathlib import Path

from rotcyl.parameters import ConfigError, preset_names

#: One line for the command table.
HELP = "distance and time on the tank while following a speed profile (vehicle + controller)"
#: The Python arguments of range() that are options here, as the library's messages name them.
FLAGS = ("profile", "speed", "tolerance", "grace", "method", "max_time", "output_dt", "workers")


def add_arguments(p: argparse.ArgumentParser) -> None:
    """CONFIG, the profile, the study's options, --out/--overwrite/--no-figures, --set."""
    p.add_argument(
        "config",
        help="TOML configuration file with [pneumatics], [tank] and [vehicle], or a preset "
        "name (see 'rotcyl presets')",
    )
    what = p.add_mutually_exclusive_group()
    what.add_argument("--profile", help="CSV of time and vehicle speed (units in the header)")
    what.add_argument("--speed", type=float, help="constant set speed [m/s]")
    p.add_argument("--tolerance", type=float, help="speed band [m/s] (default 2 mph)")
    p.add_argument(
        "--grace", type=float, help="time after the start and each step before the band counts [s]"
    )
    p.add_argument(
        "--method",
        choices=("auto", "averaged", "full"),
        default="auto",
        help="averaged engine, every revolution, or the averaged one where it holds (default)",
    )
    p.add_argument("--max-time", dest="max_time", type=float, help="longest run [s]")
    p.add_argument("--output-dt", dest="output_dt", type=float, help="sampling of the full run [s]")
    p.add_argument(
        "--no-repeat", dest="repeat", action="store_false", help="run the profile file once"
    )
    p.add_argument("--workers", type=int, help="processes for the averaged engine's table")
    p.add_argument(
        "--out", required=True, help="output folder: new, empty, or an earlier rotcyl output"
    )
    p.add_argument(
        "--overwrite",
        action="store_true",
        help="replace an earlier rotcyl output in --out (never a folder with other files)",
    )
    p.add_argument("--no-figures", action="store_true", help="write no figures")
    p.add_argument(
        "--set",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="override one config value, e.g. vehicle.mass=150 (repeatable)",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar on stderr")


def _config(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from rotcyl.parameters import load_config, preset_config

    path = Path(args.config)
    if not path.exists() and args.config in preset_names():
        return preset_config(args.config, args.set)
    return load_config(path, args.set)


def as_flags(message: str) -> str:
    """``speed = -1 ...`` -> ``--speed -1 ...`` (a message that starts with an argument)."""
    pattern = re.compile(rf"^({'|'.join(FLAGS)}) = ")
    return pattern.sub(lambda m: f"--{m[1].replace('_', '-')} ", message, count=1)


def run(args: argparse.Namespace) -> int:
    """Run ``rotcyl range``; returns the exit code (errors raise, for the caller to print)."""
    from rotcyl import api
    from rotcyl.output.folder import output_folder, plan_output, write_config_toml

    config = _config(args)
    inputs = [args.config] + ([args.profile] if args.profile else [])
    plan = plan_output(
        args.out,
        option="--out",
        overwrite=args.overwrite,
        inputs=inputs,
        argv=["rotcyl", *getattr(args, "argv", ["range"])],
        config_source=args.config,
        figures=not args.no_figures,
    )
    try:
        with output_folder(plan) as tmp:
            result = api.range_study(
                config,
                args.profile,
                args.speed,
                tolerance=args.tolerance,
                grace=args.grace,
                method=args.method,
                max_time=args.max_time,
                output_dt=args.output_dt,
                repeat=args.repeat,
                workers=args.workers,
                progress=not args.no_progress,
            )
            result.write_into(tmp, figures=not args.no_figures)
            write_config_toml(tmp, result.config)
    except ConfigError as exc:
        raise ConfigError(as_flags(str(exc))) from None
    print(f"{result.message}; written to {args.out}")
    return 0
