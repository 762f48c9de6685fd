"""``rotcyl range CONFIG --profile FILE | --speed V --out DIR``: how far the vehicle goes.

The command calls :func:`rotcyl.range` (``api.range_study``) and saves its folder; the
``config.toml`` written is the result's own config (with the controller the study tuned
when the config has none), so ``rotcyl simulate`` on it runs the same vehicle and loop.
"""

from __future__ import annotations

import argparse

from rotcyl.cli.arguments import OUT, PROGRESS, arg, bounded_float, positive_int, progress
from rotcyl.cli.command import Command, load_config, output_folder
from rotcyl.cli.library import ConfigError, api, folder


def range_(args: argparse.Namespace) -> int:
    """Run the range study into ``--out``; print its line."""
    if args.profile is not None and args.speed is not None:
        raise ConfigError("--profile and --speed are both given: allowed is one of them")
    config = load_config(args)
    inputs = [args.config] + ([args.profile] if args.profile else [])
    with output_folder(args, None, inputs) as tmp:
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
            progress=progress(args),
        )
        result.write_into(tmp, figures=not args.no_figures)
        folder.write_config_toml(tmp, result.config)
    print(f"{result.message}; written to {args.out}")
    return 0


COMMANDS = (
    Command(
        "range",
        help="distance and time on the tank while following a speed profile (vehicle + "
        "controller): range.csv, summary.json, figures/",
        arguments=(
            arg(
                "config",
                help="TOML configuration file with [pneumatics], [tank] and [vehicle], or a "
                "preset name (see 'rotcyl presets')",
            ),
            *OUT,
            arg(
                "--set",
                action="append",
                default=[],
                metavar="KEY=VALUE",
                help="override one config value, e.g. vehicle.mass=150 (repeatable)",
            ),
            arg("--profile", help="CSV of time and vehicle speed (units in the header)"),
            arg("--speed", type=float, help="constant set speed [m/s]"),
            arg("--tolerance", type=float, help="speed band [m/s] (default 2 mph)"),
            arg(
                "--grace",
                type=float,
                help="time after the start and each step before the band counts [s]",
            ),
            arg(
                "--method",
                choices=("auto", "averaged", "full"),
                default="auto",
                help="averaged engine, every revolution, or the averaged one where it holds "
                "(default)",
            ),
            arg("--max-time", type=bounded_float("--max-time", 1e-6, 1e7), help="longest run [s]"),
            arg(
                "--output-dt",
                type=bounded_float("--output-dt", 1e-6, 1e4),
                help="sampling of the full run [s]",
            ),
            arg("--no-repeat", dest="repeat", action="store_false", help="run the profile file once"),
            arg(
                "--workers",
                type=positive_int("--workers", 1, 4096),
                help="processes for the averaged engine's table",
            ),
            PROGRESS,
        ),
        action=range_,
        flags=("profile", "speed", "tolerance", "grace", "method", "max_time", "output_dt"),
    ),
)
