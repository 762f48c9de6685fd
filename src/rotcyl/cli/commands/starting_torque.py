"""``rotcyl starting-torque``: the static starting torque of the air against block angle."""

from __future__ import annotations

from rotcyl.cli.arguments import arg, bounded_float, positive_int, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "starting-torque",
        help="static starting torque of the air against block angle: CSV, summary.json, figure",
        arguments=(
            *run_arguments("TOML configuration file with [pneumatics]"),
            arg(
                "--pressure",
                type=bounded_float("--pressure", 1.0, 1e8),
                default=None,
                help="absolute supply pressure [Pa] (default pneumatics.supply_pressure)",
            ),
            arg(
                "--points",
                type=positive_int("--points", 8, 100000),
                default=721,
                help="block angles over one revolution (default 721)",
            ),
            arg(
                "--closed",
                choices=("ambient", "isothermal"),
                default="ambient",
                help="pressure of a chamber with both ports shut (default ambient)",
            ),
        ),
        call=lambda args, config: api.starting_torque(
            config, pressure=args.pressure, points=args.points, closed=args.closed
        ),
        flags=("pressure", "points", "closed"),
    ),
)
