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
    text = preset_text(args.preset)
    if args.units:
        from rotcyl.config.units import toml_in_units  # pint, only when asked for

        text = toml_in_units(text, [u for u in args.units.split(",") if u.strip()])
    sys.stdout.write(text)
    return 0


COMMANDS = (
    Command("presets", help="list the shipped presets", action=list_presets),
    Command(
        "show-config",
        help="print a shipped preset as TOML",
        arguments=(
            arg("preset", help="preset name (see 'rotcyl presets')"),
            arg(
                "--units",
                metavar="U1,U2",
                help="write each value in the first of these units of its dimension, "
                "e.g. bar,mm,rpm,degC,deg (the text reads back to the same config)",
            ),
        ),
        action=show_config,
    ),
)
