"""``rotcyl compare``: the rigid and the multibody model on one config."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rotcyl.cli.arguments import PROGRESS, progress, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.library import api


def message(result: Any, args: argparse.Namespace) -> str:
    """``comparison written to OUT/comparison.md (...)``."""
    head, _, tail = result.message.partition(" (")
    return f"{head} written to {Path(args.out) / 'comparison.md'} ({tail}"


COMMANDS = (
    Study(
        "compare",
        help="rigid vs multibody on one config: comparison.md/.json, figures/",
        arguments=(*run_arguments(), PROGRESS),
        call=lambda args, config: api.compare(config, progress=progress(args)),
        message=message,
    ),
)
