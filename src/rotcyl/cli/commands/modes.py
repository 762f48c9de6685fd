"""``rotcyl modes``: natural frequencies, damping, mode shapes and the Campbell diagram."""

from __future__ import annotations

import argparse

from rotcyl.cli.arguments import PROGRESS, arg, progress, run_arguments
from rotcyl.cli.command import Study, Values, written_to
from rotcyl.cli.library import api


def check(args: argparse.Namespace) -> Values:
    from rotcyl.cli.ranges import parse_speeds

    return {"speeds": parse_speeds(args.speeds) if args.speeds is not None else None}


COMMANDS = (
    Study(
        "modes",
        help="natural frequencies, damping, mode shapes and Campbell diagram of the elastic model",
        arguments=(
            *run_arguments("TOML configuration file (at least one finite [stiffness])"),
            arg(
                "--speeds",
                metavar="A:B:N",
                default=None,
                help="Campbell speed range: N block speeds from A to B [rad/s] "
                "(default 0 to past the first 1x critical speed)",
            ),
            PROGRESS,
        ),
        check=check,
        call=lambda args, config: api.modes(config, args.speeds, progress=progress(args)),
        message=written_to,
        flags=("speeds",),
    ),
)
