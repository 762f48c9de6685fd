"""Every name the command line takes from the rest of rotcyl, in one place.

The command line parses, calls :mod:`rotcyl.api`, saves and prints; what it needs beyond
the API (the config reader, the output-folder rules, the derivation tables) is named
here, so a module that moves in the package is followed by one edit in this file.

Only the light names are imported at start-up (``rotcyl presets``, ``--help`` and a
refused argument never load the models, SciPy or pydantic); every other module is a
:class:`LazyModule`, imported when one of its names is first used, so ``api.simulate``
is looked up at call time (and a test may replace it).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

from rotcyl.config.text import preset_names, preset_text, quote
from rotcyl.errors import ConfigError, OutputError

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl import api
    from rotcyl.app import page as app_page_module
    from rotcyl.arrays import FloatArray  # noqa: F401 - the type of arrays, re-exported
    from rotcyl.config import parameters
    from rotcyl.coupled import derive as pneumatic_derivation
    from rotcyl.elastic import coordinates as elastic_coordinates
    from rotcyl.elastic import numeric as elastic_numeric
    from rotcyl.output import animation_files, folder, mplconfig, writers
    from rotcyl.rigid import numeric as rigid_numeric
else:

    class LazyModule:
        """A module imported when one of its names is first used."""

        def __init__(self, name: str) -> None:
            self._name = name

        def __getattr__(self, attr: str) -> Any:
            return getattr(importlib.import_module(self._name), attr)

    api = LazyModule("rotcyl.api")
    parameters = LazyModule("rotcyl.config.parameters")
    writers = LazyModule("rotcyl.output.writers")
    app_page_module = LazyModule("rotcyl.app.page")
    folder = LazyModule("rotcyl.output.folder")
    animation_files = LazyModule("rotcyl.output.animation_files")
    mplconfig = LazyModule("rotcyl.output.mplconfig")
    rigid_numeric = LazyModule("rotcyl.rigid.numeric")
    elastic_numeric = LazyModule("rotcyl.elastic.numeric")
    elastic_coordinates = LazyModule("rotcyl.elastic.coordinates")
    pneumatic_derivation = LazyModule("rotcyl.coupled.derive")

__all__ = [
    "ConfigError",
    "OutputError",
    "animation_files",
    "api",
    "app_page_module",
    "elastic_coordinates",
    "elastic_numeric",
    "folder",
    "is_output_error",
    "mplconfig",
    "parameters",
    "pneumatic_derivation",
    "preset_names",
    "preset_text",
    "quote",
    "rigid_numeric",
    "writers",
]


def is_output_error(exc: BaseException) -> bool:
    """``exc`` is an :class:`~rotcyl.errors.OutputError` (a user error, exit code 2)."""
    return isinstance(exc, OutputError)
