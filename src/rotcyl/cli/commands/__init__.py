"""The commands of ``rotcyl``, one module per command or family, in the order of ``--help``.

Each module declares ``COMMANDS``, a tuple of :class:`rotcyl.cli.command.Command` (or
:class:`~rotcyl.cli.command.Study`); :data:`MODULES` lists the modules. A module imports
only the light parts of the command line at start-up: what it runs is reached through
:mod:`rotcyl.cli.library` when the command runs.
"""

from __future__ import annotations

import functools
import importlib

from rotcyl.cli.command import Command

#: The command modules under ``rotcyl.cli.commands``, in the order ``rotcyl --help`` lists them.
MODULES = (
    "simulate",
    "compare",
    "paper",
    "derive",
    "modes",
    "map",
    "flywheel",
    "tank",
    "starting_torque",
    "design",
    "app",
    "animate",
    "slider_crank",
    "balance",
    "losses",
    "pv_compare",
    "export",
    "identify",
    "strength",
    "range",
    "presets",
)


@functools.cache
def commands() -> tuple[Command, ...]:
    """Every command, in the order of :data:`MODULES` (each name once)."""
    found: list[Command] = []
    for module in MODULES:
        found.extend(importlib.import_module(f"{__name__}.{module}").COMMANDS)
    names = [c.name for c in found]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:  # pragma: no cover - a declaration error, caught by the tests
        raise RuntimeError(f"rotcyl commands declared twice: {duplicates}")
    return tuple(found)
