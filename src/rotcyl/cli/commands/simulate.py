"""``rotcyl simulate``: one run of a config, its files and the outcome in a line or three."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from rotcyl.cli.arguments import PROGRESS, progress, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.commands.export import FORMAT
from rotcyl.cli.library import api

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.results import Run


def message(run: Run, args: argparse.Namespace) -> str:
    """The lines ``rotcyl simulate`` prints: the run's message, with the folder it went to."""
    return run.describe(f" written to {args.out}")


COMMANDS = (
    Study(
        "simulate",
        help="one run: timeseries.csv, summary.json, figures/",
        arguments=(*run_arguments(), PROGRESS, FORMAT),
        call=lambda args, config: api.simulate(config, progress=progress(args)),
        message=message,
        save=lambda args: {"format": args.format},
    ),
)
