"""What the shared writers and figures read of a run: the :class:`Sampled` protocol.

:class:`rotcyl.results.SimulationResult` is one (every model returns it); typing the
writers and figures of :mod:`rotcyl.output` against this protocol keeps them below the
result types that call them.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig


class Sampled(Protocol):
    """One run sampled on a uniform time grid (see :class:`rotcyl.results.SimulationResult`).

    Attributes
    ----------
    model : str
        The model that made it (``"rigid"``, ``"mbs"``, ``"rigid-pneumatic"``, ...).
    config : EngineConfig
        The resolved configuration of the run.
    t : ndarray
        Sample times [s].
    columns : mapping of str to ndarray
        The columns by name (SI units, radians).
    solver : dict
        Solver facts.
    """

    @property
    def model(self) -> str: ...

    @property
    def config(self) -> EngineConfig: ...

    @property
    def t(self) -> FloatArray: ...

    @property
    def columns(self) -> Mapping[str, FloatArray]: ...

    @property
    def solver(self) -> dict[str, Any]: ...

    @property
    def column_names(self) -> list[str]:
        """The columns, in ``timeseries.csv`` order."""
        ...

    def __getitem__(self, name: str) -> FloatArray:
        """The column ``name``."""
        ...
