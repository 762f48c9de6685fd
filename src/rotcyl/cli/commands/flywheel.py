"""``rotcyl flywheel``: the flywheel for a speed-fluctuation coefficient, verified by a run."""

from __future__ import annotations

from rotcyl.cli.arguments import PROGRESS, arg, bounded_float, progress, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "flywheel",
        help="flywheel for a speed-fluctuation coefficient Cs, verified by simulation",
        arguments=(
            *run_arguments("TOML configuration file with [pneumatics]"),
            arg(
                "--cs",
                required=True,
                type=bounded_float("--cs", 1e-4, 0.5),
                help="target speed-fluctuation coefficient (w_max - w_min) / w_mean [-]",
            ),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-3, 1e4),
                default=None,
                help="operating block speed [rad/s] (default: the steady running speed under "
                "the load)",
            ),
            PROGRESS,
        ),
        call=lambda args, config: api.flywheel(
            config, args.cs, args.speed, progress=progress(args)
        ),
        flags=("cs", "speed"),
    ),
)
