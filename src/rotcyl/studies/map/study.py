"""Operating map: the cyclic steady state over a grid of block speed × supply pressure.

Each grid point (ω, p_s) holds the engine at the constant block speed ω, as on a
speed-controlled dynamometer, until cyclic steady state
(:func:`rotcyl.coupled.cycle.steady_cycle`) and keeps the metrics of the last
revolution: mean torque, shaft power, air use, exergy efficiency (and the isothermal
one, see :mod:`rotcyl.coupled.cycle`), with the balance residuals of that revolution
(mechanical energy, air mass, first law of the chambers). The supply pressure
of a point replaces ``pneumatics.supply_pressure``; everything else (valve, paths, heat
transfer, loads) is the config's. A ``[tank]`` is ignored: every point is fed at its
constant supply pressure.

Each point is one of::

    status          numbers                          meaning
    ok              the last revolution's            converged within ``tol``
    not_converged   the last revolution's (flagged)  ``max_cycles`` ran out first
    failed          NaN, with the solver's reason    the integration failed

The points are independent and run in a process pool, one process per CPU core by
default. Each process compiles the rigid model once (in the pool's initializer) and builds
a :class:`~rotcyl.coupled.engine.PneumaticEngine` per point (its state scales depend
on the supply pressure; CoolProp states do not pickle, so engines never cross processes).
Processes are forked where the platform can (Linux): a forked worker starts in ~0.3 s
against ~1.5 s for a spawned one (a fresh interpreter importing NumPy and SciPy), and it
does not re-import the caller's ``__main__``, so a script without an
``if __name__ == "__main__":`` guard works too. Before forking, the compiled kernel is
loaded once in this process, so that the workers inherit it instead of each loading it
again (about 0.5 s of CPU a worker); a worker uses nothing else of the parent but the
config it is handed. Elsewhere they are spawned. The points are computed by the same
code in whichever process, so a parallel map equals the sequential one (``workers=1``:
in this process, no pool) to the last bit.

:func:`operating_map` returns an :class:`OperatingMap`, the result object: its
``to_pandas()`` is the ``map.csv`` table, ``plot()`` a figure of it, ``summary`` and
``message`` the ``summary.json`` document and the line ``rotcyl map`` prints, and
``save(folder)`` / ``write_into(folder)`` write ``map.csv``, ``summary.json`` and
``figures/`` (see :mod:`rotcyl.studies.map.files` and
:mod:`rotcyl.studies.map.figures`) without computing anything again.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError, SolverError
from rotcyl.progress import ProgressFn
from rotcyl.results import Saveable
from rotcyl.rigid.numeric import FloatArray
from rotcyl.studies.map.point import (
    CSV_COLUMNS,
    METRIC_COLUMNS,
    RESIDUAL_COLUMNS,
    START_METHOD,
    MapPoint,
    PointSolver,
    Status,
    _is_integer,
    _is_real,
    _solve_task,
    _start_worker,
    check_pressures,
    check_speeds,
    worker_pool,
)

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

__all__ = [
    "CSV_COLUMNS",
    "METRIC_COLUMNS",
    "PLOT_KINDS",
    "RESIDUAL_COLUMNS",
    "START_METHOD",
    "MapPoint",
    "OperatingMap",
    "PointSolver",
    "Status",
    "check_pressures",
    "check_speeds",
    "operating_map",
]

#: Figures :meth:`OperatingMap.plot` draws, by ``kind``.
PLOT_KINDS: tuple[str, ...] = ("torque", "power", "efficiency")


@dataclass(frozen=True)
class OperatingMap(Saveable):
    """Cyclic steady states over speed × supply pressure: the result of :func:`operating_map`.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration of the map (its ``pneumatics.supply_pressure`` is
        replaced point by point by ``pressures``).
    speeds : ndarray
        Block speeds, shape (n_speeds,) [rad/s].
    pressures : ndarray
        Absolute supply pressures, shape (n_pressures,) [Pa].
    points : tuple of MapPoint
        Pressure-major: ``points[i * n_speeds + j]`` is at ``pressures[i]``, ``speeds[j]``.
    tolerance : float
        Cyclic steady-state tolerance [-].
    max_cycles : int
        Revolutions allowed per point.
    workers : int
        Processes used (1: in-process, no pool).
    wall_time : float
        Wall time of the computation [s].
    """

    config: EngineConfig
    speeds: FloatArray
    pressures: FloatArray
    points: tuple[MapPoint, ...]
    tolerance: float
    max_cycles: int
    workers: int
    wall_time: float

    def point(self, i_pressure: int, i_speed: int) -> MapPoint:
        """The point at ``pressures[i_pressure]`` and ``speeds[i_speed]``."""
        return self.points[i_pressure * self.speeds.size + i_speed]

    def values(self, name: str) -> FloatArray:
        """A :class:`CycleMetrics` field over the grid, shape (n_pressures, n_speeds), NaN where failed."""
        return np.array([p.value(name) for p in self.points]).reshape(
            self.pressures.size, self.speeds.size
        )

    def count(self, status: Status) -> int:
        """Number of points with ``status``."""
        return sum(p.status == status for p in self.points)

    def worst_residuals(self) -> dict[str, float | None]:
        """The largest of each balance residual over the points that did not fail [-]."""
        out: dict[str, float | None] = {}
        for name in RESIDUAL_COLUMNS:
            values = [p.residuals[name] for p in self.points if name in p.residuals]
            out[name] = max(values) if values else None
        return out

    # ------------------------------------------------------------------ the views

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document (:func:`rotcyl.studies.map.files.map_summary`)."""
        from rotcyl.studies.map.files import map_summary

        return map_summary(self)

    @property
    def message(self) -> str:
        """The one line ``rotcyl map`` prints (:func:`rotcyl.studies.map.files.map_message`)."""
        from rotcyl.studies.map.files import map_message

        return map_message(self)

    def to_pandas(self) -> pandas.DataFrame:
        """The ``map.csv`` table: one row per point, indexed by (supply pressure, speed).

        The index levels are ``supply_pressure_pa`` [Pa] and ``speed_rad_s`` [rad/s]
        (pressure-major, as the points); the columns are the other ``map.csv`` columns
        (:data:`CSV_COLUMNS`) with the same values (NaN where the CSV has ``nan``, empty
        text where it has an empty field). Units are in ``df.attrs["units"]``.
        """
        from rotcyl.studies.map.files import map_frame

        return map_frame(self)

    def plot(self, kind: str = "torque") -> Figure:
        """A figure of the map; no pyplot state.

        Parameters
        ----------
        kind : {"torque", "power", "efficiency"}
            Mean shaft torque [N m] or shaft power [W] against block speed [rad/s], one
            curve per supply pressure (``torque_speed.png``, ``power_speed.png``), or the
            exergy efficiency over speed × pressure (``efficiency_map.png``).

        Raises
        ------
        ConfigError
            An unknown ``kind`` (one line).
        """
        if kind not in PLOT_KINDS:
            raise ConfigError(
                f"kind = {kind!r} is invalid: allowed are " + ", ".join(map(repr, PLOT_KINDS))
            )
        from rotcyl.studies.map import figures as opmap_figures

        draw = {
            "torque": opmap_figures.plot_torque_speed,
            "power": opmap_figures.plot_power_speed,
            "efficiency": opmap_figures.plot_efficiency_map,
        }[kind]
        return draw(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``map.csv``, ``figures/`` and ``summary.json`` (the files of ``rotcyl map``)
        into the existing ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic
        from rotcyl.studies.map.files import map_csv

        folder = Path(folder)
        write_text_atomic(folder / "map.csv", map_csv(self))
        if figures:
            from rotcyl.studies.map.figures import write_map_figures

            write_map_figures(self, folder / "figures")
        write_json(folder / "summary.json", self.summary)


# --------------------------------------------------------------------------- the map


def operating_map(
    config: EngineConfig,
    speeds: ArrayLike,
    pressures: ArrayLike,
    *,
    workers: int | None = None,
    tol: float = 1e-4,
    max_cycles: int = 40,
    progress: ProgressFn | None = None,
) -> OperatingMap:
    """Cyclic steady states over every pair of speed and supply pressure.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``; solver method and tolerances from ``[simulation]``.
    speeds : array_like
        Block speeds, all > 0 [rad/s].
    pressures : array_like
        Absolute supply pressures, all > ``pneumatics.ambient_pressure`` [Pa].
    workers : int, optional
        Processes; default ``os.cpu_count()``, at most one per point. 1 runs in this
        process (no pool).
    tol : float
        Cyclic steady state: relative change between revolutions [-].
    max_cycles : int
        Revolutions per point at most; a point that runs out is ``not_converged``.
    progress : callable, optional
        Handed the fraction of the points done [-] after each point
        (:mod:`rotcyl.progress`); default None, silent.

    Returns
    -------
    OperatingMap

    Raises
    ------
    ConfigError
        For a config without ``[pneumatics]``, a bad speed, pressure, tolerance or
        worker count (one line).
    SolverError
        When every point failed (the reason of the first).
    """
    if config.pneumatics is None:
        raise ConfigError("the operating map needs a [pneumatics] section")
    speed_values = check_speeds(speeds)
    pressure_values = check_pressures(config.pneumatics, pressures)
    if not (_is_real(tol) and math.isfinite(tol) and tol > 0.0):
        raise ConfigError(f"tol = {tol!r} is invalid: allowed is a relative change > 0")
    if not (_is_integer(max_cycles) and max_cycles >= 1):
        raise ConfigError(f"max_cycles = {max_cycles!r} is invalid: allowed is an integer >= 1")
    if workers is not None and not (_is_integer(workers) and workers >= 1):
        raise ConfigError(f"workers = {workers!r} is invalid: allowed is an integer >= 1")
    tol, max_cycles = float(tol), int(max_cycles)
    workers = None if workers is None else int(workers)
    tasks = [(float(w), float(p)) for p in pressure_values for w in speed_values]
    used = min(workers or os.cpu_count() or 1, len(tasks))
    start = time.perf_counter()
    if used == 1:
        solver = PointSolver(config)
        points = []
        for w, p in tasks:
            points.append(solver.solve(w, p, tol, max_cycles))
            if progress is not None:
                progress(len(points) / len(tasks))
    else:
        points = _run_pool(config, tasks, used, tol, max_cycles, progress)
    wall = time.perf_counter() - start
    if all(p.status == "failed" for p in points):
        raise SolverError(
            f"operating map failed: all {len(points)} points failed; first: {points[0].reason}"
        )
    return OperatingMap(
        config=config,
        speeds=speed_values,
        pressures=pressure_values,
        points=tuple(points),
        tolerance=tol,
        max_cycles=max_cycles,
        workers=used,
        wall_time=wall,
    )


def _run_pool(
    config: EngineConfig,
    tasks: Sequence[tuple[float, float]],
    workers: int,
    tol: float,
    max_cycles: int,
    progress: ProgressFn | None,
) -> list[MapPoint]:
    """The points of ``tasks`` in a process pool, in the order of ``tasks``.

    Any exception here, an interruption included, terminates the workers at once and
    waits for them (:func:`~rotcyl.studies.map.point.worker_pool`).
    """
    results: list[MapPoint | None] = [None] * len(tasks)
    if START_METHOD == "fork":
        # the compiled kernel loaded once, here, not once per worker: the forked workers
        # inherit it (numba's machine code, loaded or compiled, in this process's memory)
        PointSolver(config).prepare()
    with worker_pool(workers, _start_worker, (config,)) as pool:
        jobs = [(config, k, w, p, tol, max_cycles) for k, (w, p) in enumerate(tasks)]
        for done, (k, point) in enumerate(pool.imap_unordered(_solve_task, jobs), start=1):
            results[k] = point
            if progress is not None:
                progress(done / len(tasks))
    return [r for r in results if r is not None]
