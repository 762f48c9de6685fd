"""``rotcyl presets`` and ``rotcyl show-config``: the shipped presets."""

from __future__ import annotations

import argparse
import sys

from rotcyl.cli.arguments import arg
from rotcyl.cli.command import Command
from rotcyl.cli.library import preset_names, preset_text


def list_presets(_args: argparse.Namespace) -> int:
    for name in preset_names():
        first = preset_text(name).splitlines()[0].lstrip("# ").strip()
        print(f"{name}\t{first}")
    return 0


def show_config(args: argparse.Namespace) -> int:
    sys.stdout.write(preset_text(args.preset))
    return 0


COMMANDS = (
    Command("presets", help="list the shipped presets", action=list_presets),
    Command(
        "show-config",
        help="print a shipped preset as TOML",
        arguments=(arg("preset", help="preset name (see 'rotcyl presets')"),),
        action=show_config,
    ),
)
