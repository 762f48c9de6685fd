"""``rotcyl pv-compare``: a measured indicator record against the simulated p-V loop."""

from __future__ import annotations

from rotcyl.cli.arguments import arg, bounded_float, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api

COMMANDS = (
    Study(
        "pv-compare",
        help="a measured indicator record against the simulated p-V loop: CSV, summary.json, "
        "figure",
        arguments=(
            *run_arguments("TOML configuration file with [pneumatics]"),
            arg(
                "--measured",
                required=True,
                metavar="FILE.csv",
                help="measured (angle or volume, pressure) of one chamber over one cycle, units "
                "in the header",
            ),
            arg(
                "--speed",
                type=bounded_float("--speed", 1e-6, 1e5),
                default=None,
                help="block speed of the measurement [rad/s] (default: a free run of the config)",
            ),
            arg(
                "--chamber",
                type=int,
                choices=(1, 2),
                default=1,
                help="the chamber of the record (default 1)",
            ),
        ),
        inputs=("config", "measured"),
        call=lambda args, config: api.pv_compare(
            config, args.measured, speed=args.speed, chamber=args.chamber
        ),
        flags=("speed", "chamber"),
    ),
)
