"""``rotcyl paper``: the paper case end to end (no CONFIG: the paper's own)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

from rotcyl.cli.arguments import OUT, PROGRESS, progress
from rotcyl.cli.command import Study
from rotcyl.cli.library import api, parameters


def message(_result: Any, args: argparse.Namespace) -> str:
    out = Path(args.out)
    return f"paper report written to {out / 'report.md'} and {out / 'report.html'}"


COMMANDS = (
    Study(
        "paper",
        help="the paper case end to end: report.md, summary.json, figures/",
        arguments=(*OUT, PROGRESS),
        load=lambda _args: parameters.preset_config("paper"),  # written as config.toml
        inputs=(),
        call=lambda args, _config: api.paper(progress=progress(args)),
        message=message,
    ),
)
