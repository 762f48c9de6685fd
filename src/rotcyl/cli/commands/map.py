"""``rotcyl map``: the operating map at constant speeds and supply pressures."""

from __future__ import annotations

import argparse

from rotcyl.cli.arguments import (
    PROGRESS,
    arg,
    bounded_float,
    cpu_count,
    positive_int,
    progress,
    run_arguments,
    workers,
)
from rotcyl.cli.command import Study, Values, written_to
from rotcyl.cli.library import ConfigError, api

#: Default cap on the points of ``rotcyl map`` (``--max-points``): about 15 min on 2 cores.
MAX_MAP_POINTS = 2500


def check(args: argparse.Namespace) -> Values:
    """``--speeds`` and ``--pressures`` as arrays, their product within ``--max-points``."""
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
    return {"speeds": speeds, "pressures": pressures}


def call(args: argparse.Namespace, config: object) -> object:
    return api.operating_map(
        config,
        args.speeds,
        args.pressures,
        workers=args.workers,
        tol=args.tol,
        progress=progress(args),
    )


COMMANDS = (
    Study(
        "map",
        help="operating map at constant speeds and supply pressures: map.csv, summary.json, "
        "figures/",
        arguments=(
            *run_arguments("TOML configuration file with [pneumatics]"),
            arg(
                "--speeds",
                required=True,
                metavar="A:B:N",
                help="N block speeds from A to B [rad/s], A > 0",
            ),
            arg(
                "--pressures",
                required=True,
                metavar="A:B:N",
                help="N absolute supply pressures from A to B [Pa], each above ambient",
            ),
            workers(
                cpu_count(),
                help=f"parallel processes, at most the {cpu_count()} CPU cores usable here "
                "(default: all of them)",
                default=None,
            ),
            arg(
                "--max-points",
                type=positive_int("--max-points", 1, 1_000_000),
                default=MAX_MAP_POINTS,
                help=f"refuse a map of more points than this (default {MAX_MAP_POINTS}, about "
                "0.3-0.7 s of CPU each)",
            ),
            arg(
                "--tol",
                type=bounded_float("--tol", 1e-9, 1e-1),
                default=1e-4,
                help="cyclic steady state: relative change between revolutions (default 1e-4)",
            ),
            PROGRESS,
        ),
        check=check,
        call=call,
        message=written_to,
        flags=("speeds", "pressures", "workers", "tol"),
    ),
)
