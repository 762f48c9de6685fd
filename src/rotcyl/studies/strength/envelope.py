"""The safe operating envelope: the parts checked over speed x supply pressure.

Each grid point is the steady cycle at its constant block speed and supply pressure (as a
point of ``rotcyl map``), and every part of ``[parts]`` is checked over it
(:func:`rotcyl.studies.strength.study.evaluate`). A point keeps the smallest safety factor
of all parts and which part and check give it, the shortest rolling-bearing life and each
part's own smallest factor. The figure draws the factor over the map with the contour of
the stated margin (inside it, every part holds the margin) and marks the limiting part of
each point. Without ``[pneumatics]`` the envelope is over speed alone (the block held at
each speed, as ``rotcyl losses``).

The points run in a process pool as the map's do (:mod:`rotcyl.studies.map_point`: one
compiled rigid model per process, forked where the platform can); ``workers=1`` runs them
in this process, with the same numbers.
"""

from __future__ import annotations

import math
import os
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError, SolverError
from rotcyl.results import Saveable

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class EnvelopePoint:
    """The parts at one grid point.

    Attributes
    ----------
    speed : float
        Block speed [rad/s].
    supply_pressure : float or None
        Absolute supply pressure [Pa] (None without an air drive).
    status : {"ok", "not_converged", "failed"}
        As a map point's.
    min_safety_factor : float
        The smallest safety factor of all parts [-] (NaN when failed).
    limiting_part, limiting_check : str
        The part and the factor that give it.
    shortest_life_hours : float
        The shortest rolling-bearing life [h] (NaN without one).
    life_part : str
        Its bearing.
    part_factors : dict of str to float
        Each part's smallest factor [-].
    reason : str
        Why the point failed or did not converge.
    """

    speed: float
    supply_pressure: float | None
    status: str
    min_safety_factor: float
    limiting_part: str
    limiting_check: str
    shortest_life_hours: float
    life_part: str
    part_factors: dict[str, float] = field(default_factory=dict)
    reason: str = ""


def _point(config: EngineConfig, speed: float, pressure: float | None, rigid: Any = None) -> EnvelopePoint:
    """One grid point (a failed steady cycle is a failed point)."""
    from rotcyl.studies.strength.revolution import (
        constant_speed_revolution,
        from_steady_cycle,
    )
    from rotcyl.studies.strength.study import evaluate

    try:
        if pressure is None:
            rev = constant_speed_revolution(config, speed)
        else:
            from rotcyl.coupled.cycle import steady_cycle
            from rotcyl.coupled.engine import PneumaticEngine

            pn = config.require_pneumatics("strength_envelope()")
            point = config.with_drive(pn.model_copy(update={"supply_pressure": float(pressure)}))
            engine = PneumaticEngine(point, rigid=rigid)
            steady = steady_cycle(point, speed, engine=engine)
            rev = from_steady_cycle(point, steady)
        report = evaluate(rev)
    except RuntimeError as exc:  # a SolverError too
        return EnvelopePoint(speed, pressure, "failed", math.nan, "", "", math.nan, "",
                             reason=" ".join(str(exc).split()) or type(exc).__name__)
    weakest, life = report.weakest, report.shortest_life
    factors = {c.part: c.safety_factor for c in report.checks if c.safety_factor is not None}
    return EnvelopePoint(
        speed=speed,
        supply_pressure=pressure,
        status="ok" if rev.converged else "not_converged",
        min_safety_factor=math.nan if weakest is None else float(weakest.safety_factor or math.nan),
        limiting_part="" if weakest is None else weakest.part,
        limiting_check="" if weakest is None else weakest.limited_by,
        shortest_life_hours=math.nan if life is None else float(life.life_hours or math.nan),
        life_part="" if life is None else life.part,
        part_factors=factors,
        reason="" if rev.converged else f"no cyclic steady state in {rev.cycles} revolutions",
    )


def _task(task: tuple[EngineConfig, int, float, float | None]) -> tuple[int, EnvelopePoint]:
    """One point in a pool process (the process's compiled rigid model)."""
    from rotcyl.studies.map.point import _worker_solver

    config, k, speed, pressure = task
    return k, _point(config, speed, pressure, _worker_solver(config).rigid)


@dataclass(frozen=True)
class StrengthEnvelope(Saveable):
    """The parts over speed x supply pressure: the result of :func:`strength_envelope`.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration.
    speeds : ndarray
        Block speeds [rad/s].
    pressures : ndarray or None
        Absolute supply pressures [Pa] (None: over speed alone).
    margin : float
        The margin whose contour is drawn [-].
    points : tuple of EnvelopePoint
        Pressure-major: ``points[i * len(speeds) + j]`` at ``pressures[i]``, ``speeds[j]``.
    workers : int
        Processes used.
    wall_time : float
        Wall time [s].
    """

    config: EngineConfig = field(repr=False)
    speeds: FloatArray
    pressures: FloatArray | None
    margin: float
    points: tuple[EnvelopePoint, ...] = field(repr=False)
    workers: int = 1
    wall_time: float = 0.0

    @property
    def shape(self) -> tuple[int, int]:
        """(pressures, speeds) of the grid (1 pressure row without an air drive)."""
        return (1 if self.pressures is None else self.pressures.size, self.speeds.size)

    def values(self, name: str) -> FloatArray:
        """An :class:`EnvelopePoint` number on the grid, shape :attr:`shape`."""
        return np.array([getattr(p, name) for p in self.points], dtype=float).reshape(self.shape)

    def labels(self) -> np.ndarray:
        """The limiting part of each point on the grid (``""`` when failed)."""
        return np.array([p.limiting_part for p in self.points], dtype=object).reshape(self.shape)

    @property
    def safe_fraction(self) -> float:
        """The fraction of the computed points whose parts all hold the margin [-]."""
        ok = [p for p in self.points if p.status != "failed"]
        if not ok:
            return 0.0
        return sum(p.min_safety_factor >= self.margin for p in ok) / len(ok)

    @property
    def message(self) -> str:
        """The one line ``rotcyl strength --speeds ... --pressures ...`` prints."""
        done = [p for p in self.points if p.status != "failed"]
        if not done:
            return f"strength envelope: all {len(self.points)} points failed"
        worst = min(done, key=lambda p: p.min_safety_factor)
        where = f"{worst.speed:.4g} rad/s"
        if worst.supply_pressure is not None:
            where += f", {worst.supply_pressure / 1e5:.3g} bar"
        return (
            f"strength envelope of {len(self.points)} points: {100 * self.safe_fraction:.0f} % "
            f"hold the margin {self.margin:g}; lowest safety factor {worst.min_safety_factor:.3g} "
            f"({worst.limiting_part}, {worst.limiting_check}) at {where}"
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        from rotcyl.studies.strength.files_grid import envelope_summary

        return envelope_summary(self)

    def to_pandas(self) -> pandas.DataFrame:
        """``envelope.csv`` as a DataFrame; units in ``attrs["units"]``."""
        from rotcyl.studies.strength.files_grid import envelope_frame

        return envelope_frame(self)

    def plot(self) -> Figure:
        """The figure ``figures/envelope.png``."""
        from rotcyl.studies.strength.figures import plot_envelope

        return plot_envelope(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``envelope.csv``, ``summary.json`` and ``figures/envelope.png``."""
        from rotcyl.studies.strength.files_grid import write_envelope

        write_envelope(self, Path(folder), figures)


def _check_margin(margin: float) -> float:
    if isinstance(margin, bool) or not isinstance(margin, int | float) or not (
        math.isfinite(margin) and margin > 0.0
    ):
        raise ConfigError(f"margin = {quote(margin)} is invalid: allowed is a safety factor > 0")
    return float(margin)


def _precheck(config: EngineConfig, speed: float) -> None:
    """Raise any ConfigError of the parts before the grid (on a cheap constant-speed revolution)."""
    from rotcyl.studies.strength.revolution import constant_speed_revolution
    from rotcyl.studies.strength.study import evaluate

    evaluate(constant_speed_revolution(config, speed, points=16))


def strength_envelope(
    config: EngineConfig,
    speeds: ArrayLike,
    pressures: ArrayLike | None = None,
    *,
    margin: float = 1.5,
    workers: int | None = None,
) -> StrengthEnvelope:
    """The parts checked at every speed (and supply pressure) of a grid.

    Parameters
    ----------
    config : EngineConfig
        With ``[parts]``; ``simulation.model = "rigid"``.
    speeds : array_like
        Block speeds > 0 [rad/s].
    pressures : array_like, optional
        Absolute supply pressures [Pa] (needs ``[pneumatics]``); None: the config's own
        supply (or, without an air drive, the speeds alone).
    margin : float
        The safety factor whose contour is drawn [-].
    workers : int, optional
        Processes (default one per CPU core; 1: in this process).

    Raises
    ------
    ConfigError
        A bad argument, or a config without ``[parts]``.
    SolverError
        When every point failed.
    """
    from rotcyl.studies.map.point import _is_integer, check_pressures, check_speeds
    from rotcyl.studies.strength.study import require_parts

    require_parts(config)
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {quote(config.simulation.model)} is invalid for "
            "strength_envelope(): allowed is 'rigid'"
        )
    margin = _check_margin(margin)
    speed_values = check_speeds(speeds)
    if workers is not None and not (_is_integer(workers) and workers >= 1):
        raise ConfigError(f"workers = {quote(workers)} is invalid: allowed is an integer >= 1")
    if config.pneumatics is None:
        if pressures is not None:
            raise ConfigError(
                "pressures are invalid without [pneumatics]: allowed is a config with an air "
                "drive, or speeds alone"
            )
        pressure_values = None
        tasks: list[tuple[float, float | None]] = [(float(w), None) for w in speed_values]
    else:
        config = config.constant_supply()
        given = [config.pneumatics.supply_pressure] if pressures is None else pressures
        pressure_values = check_pressures(config.pneumatics, given)
        tasks = [(float(w), float(p)) for p in pressure_values for w in speed_values]
    used = 1 if pressure_values is None else min(workers or os.cpu_count() or 1, len(tasks))
    start = time.perf_counter()
    _precheck(config, speed_values[0])
    if used == 1:
        rigid = None
        if pressure_values is not None:
            from rotcyl.rigid.numeric import RigidModel

            rigid = RigidModel(config)
        points = [_point(config, w, p, rigid) for w, p in tasks]
    else:
        points = _pool(config, tasks, used)
    if all(p.status == "failed" for p in points):
        raise SolverError(
            f"strength envelope failed: all {len(points)} points failed; first: {points[0].reason}"
        )
    return StrengthEnvelope(
        config=config,
        speeds=speed_values,
        pressures=None if pressure_values is None else np.asarray(pressure_values, dtype=float),
        margin=margin,
        points=tuple(points),
        workers=used,
        wall_time=time.perf_counter() - start,
    )


def _pool(
    config: EngineConfig, tasks: Sequence[tuple[float, float | None]], workers: int
) -> list[EnvelopePoint]:
    """The points in a process pool (the map's start method and worker set-up)."""
    from rotcyl.studies.map.point import _start_worker, worker_pool

    results: list[EnvelopePoint | None] = [None] * len(tasks)
    with worker_pool(workers, _start_worker, (config,)) as pool:
        jobs = [(config, k, w, p) for k, (w, p) in enumerate(tasks)]
        for k, point in pool.imap_unordered(_task, jobs):
            results[k] = point
    return [r for r in results if r is not None]
