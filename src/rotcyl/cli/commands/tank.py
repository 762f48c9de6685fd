"""``rotcyl tank``: a run on the [tank] to depletion."""

from __future__ import annotations

from rotcyl.cli.arguments import PROGRESS, arg, progress, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "tank",
        help="run on the [tank] to depletion: run time, shaft work, exergy fraction",
        arguments=(
            *run_arguments("TOML configuration file with [pneumatics] and [tank]"),
            arg(
                "--method",
                choices=("averaged", "full"),
                default="averaged",
                help="cycle-averaged tank run (default, fast) or the full coupled simulation",
            ),
            PROGRESS,
        ),
        call=lambda args, config: api.tank_run(
            config, method=args.method, progress=progress(args)
        ),
        flags=("method",),
    ),
)
