"""``rotcyl losses``: each friction couple's loss over a revolution."""

from __future__ import annotations

from rotcyl.cli.arguments import arg, positive_int, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "losses",
        help="each friction couple's loss over a revolution at the operating point: CSV, "
        "summary.json, figure",
        arguments=(
            *run_arguments("TOML configuration file with [friction]"),
            arg(
                "--points",
                type=positive_int("--points", 8, 1000000),
                default=720,
                help="block angles over the revolution (default 720)",
            ),
        ),
        call=lambda args, config: api.losses(config, points=args.points),
        flags=("points",),
    ),
)
