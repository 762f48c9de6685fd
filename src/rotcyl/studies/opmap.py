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
``if __name__ == "__main__":`` guard works too. A worker uses nothing of the parent but
the config it is handed. Elsewhere they are spawned. The points are computed by the same
code in whichever process, so a parallel map equals the sequential one (``workers=1``:
in this process, no pool) to the last bit.

:func:`operating_map` returns an :class:`OperatingMap`, the result object: its
``to_pandas()`` is the ``map.csv`` table, ``plot()`` a figure of it, ``summary`` and
``message`` the ``summary.json`` document and the line ``rotcyl map`` prints, and
``save(folder)`` / ``write_into(folder)`` write ``map.csv``, ``summary.json`` and
``figures/`` (see :mod:`rotcyl.output.map` and
:mod:`rotcyl.output.map_figures`) without computing anything again.
"""

from __future__ import annotations

import ctypes
import functools
import math
import multiprocessing
import os
import signal
import sys
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, TextIO

import numpy as np
from numpy.typing import ArrayLike
from pydantic import ValidationError

from rotcyl.air.config import Pneumatics
from rotcyl.coupled.cycle import CycleMetrics, balance_residuals, steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.parameters import ConfigError, EngineConfig
from rotcyl.progress import Progress
from rotcyl.results import Saveable
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.rigid.simulate import SolverError

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

Status = Literal["ok", "not_converged", "failed"]

#: Figures :meth:`OperatingMap.plot` draws, by ``kind``.
PLOT_KINDS: tuple[str, ...] = ("torque", "power", "efficiency")

#: Start method of the worker processes (see the module docstring).
START_METHOD = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"

#: ``map.csv`` column of each :class:`~rotcyl.coupled.cycle.CycleMetrics` field shown
#: (per revolution). The speed fluctuation is left out: it is 0 at a prescribed speed.
METRIC_COLUMNS: dict[str, str] = {
    "mean_torque_nm": "mean_torque",
    "shaft_power_w": "shaft_power",
    "indicated_work_j": "indicated_work",
    "shaft_work_j": "shaft_work",
    "air_mass_per_cycle_kg": "air_mass",
    "free_air_consumption_nl_min": "free_air_consumption",
    "exergy_efficiency": "exergy_efficiency",
    "isothermal_efficiency": "isothermal_efficiency",
}

#: ``map.csv`` column of each balance residual of a point's last revolution (see
#: :func:`rotcyl.coupled.cycle.balance_residuals`).
RESIDUAL_COLUMNS: tuple[str, ...] = (
    "energy_balance_residual",
    "mass_balance_residual",
    "air_energy_residual",
)

#: Columns of ``map.csv``, in order: the grid point, its status, the cycle metrics, the
#: balance residuals, why the efficiencies are empty (``nan``) if they are, and the reason
#: of a failed or not converged point.
CSV_COLUMNS: tuple[str, ...] = (
    *("speed_rad_s", "speed_rpm", "supply_pressure_pa", "status", "cycles", "cyclic_change"),
    *METRIC_COLUMNS,
    *RESIDUAL_COLUMNS,
    "efficiency_reason",
    "reason",
)


@dataclass(frozen=True)
class MapPoint:
    """The cyclic steady state at one grid point.

    Attributes
    ----------
    speed : float
        Prescribed block speed [rad/s].
    supply_pressure : float
        Absolute supply pressure [Pa].
    status : {"ok", "not_converged", "failed"}
        See the module docstring.
    cycles : int
        Revolutions integrated (0 when failed).
    cyclic_change : float
        Relative change of indicated work and air mass over the last revolution [-]
        (NaN when failed).
    metrics : CycleMetrics or None
        Metrics of the last revolution; None when failed.
    reason : str
        Why the point failed or did not converge; empty when ok.
    residuals : dict
        Balance residuals of the last revolution [-] (:data:`RESIDUAL_COLUMNS`; empty
        when failed).
    """

    speed: float
    supply_pressure: float
    status: Status
    cycles: int
    cyclic_change: float
    metrics: CycleMetrics | None
    reason: str = ""
    residuals: dict[str, float] = field(default_factory=dict)

    def value(self, name: str) -> float:
        """A :class:`CycleMetrics` field or a residual by name (NaN when failed or None)."""
        if name in RESIDUAL_COLUMNS:
            return float(self.residuals.get(name, float("nan")))
        value = None if self.metrics is None else getattr(self.metrics, name)
        return float("nan") if value is None else float(value)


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
        """The ``summary.json`` document (:func:`rotcyl.output.map.map_summary`)."""
        from rotcyl.output.map import map_summary

        return map_summary(self)

    @property
    def message(self) -> str:
        """The one line ``rotcyl map`` prints (:func:`rotcyl.output.map.map_message`)."""
        from rotcyl.output.map import map_message

        return map_message(self)

    def to_pandas(self) -> pandas.DataFrame:
        """The ``map.csv`` table: one row per point, indexed by (supply pressure, speed).

        The index levels are ``supply_pressure_pa`` [Pa] and ``speed_rad_s`` [rad/s]
        (pressure-major, as the points); the columns are the other ``map.csv`` columns
        (:data:`CSV_COLUMNS`) with the same values (NaN where the CSV has ``nan``, empty
        text where it has an empty field). Units are in ``df.attrs["units"]``.
        """
        from rotcyl.output.map import map_frame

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
        from rotcyl.output import map_figures as opmap_figures

        draw = {
            "torque": opmap_figures.plot_torque_speed,
            "power": opmap_figures.plot_power_speed,
            "efficiency": opmap_figures.plot_efficiency_map,
        }[kind]
        return draw(self)

    def write_into(self, folder: Path) -> None:
        """Write ``map.csv``, ``figures/`` and ``summary.json`` (the files of ``rotcyl map``)
        into the existing ``folder``."""
        from rotcyl.output.map import map_csv
        from rotcyl.output.map_figures import write_map_figures
        from rotcyl.results import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / "map.csv", map_csv(self))
        write_map_figures(self, folder / "figures")
        write_json(folder / "summary.json", self.summary)


# --------------------------------------------------------------------------- validation


def _is_real(value: object) -> bool:
    """A real number that is not a bool."""
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _is_integer(value: object) -> bool:
    """An integer that is not a bool."""
    return isinstance(value, int | np.integer) and not isinstance(value, bool | np.bool_)


def _floats(name: str, values: ArrayLike, allowed: str) -> FloatArray:
    """``values`` as a 1-d float array, or a ConfigError naming ``name``."""
    try:
        out = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise ConfigError(f"{name} = {values!r} is invalid: {allowed}") from None
    if out.ndim != 1 or out.size == 0:
        raise ConfigError(f"{name} = {values!r} is invalid: {allowed}")
    return out


def _supply_pressure_limit() -> float:
    """Upper bound of ``pneumatics.supply_pressure`` as its field declares it [Pa]."""
    for item in Pneumatics.model_fields["supply_pressure"].metadata:
        bound = getattr(item, "le", None)
        if bound is not None:
            return float(bound)
    return math.inf


def check_pressures(pneumatics: Pneumatics, pressures: ArrayLike) -> FloatArray:
    """Check supply pressures against what ``[pneumatics]`` allows.

    Each pressure must exceed ``ambient_pressure`` and stay within the field's bound;
    each is then re-validated as a whole section (``model_copy`` would skip the
    validators).

    Parameters
    ----------
    pneumatics : Pneumatics
        The drive.
    pressures : array_like
        Absolute supply pressures [Pa].

    Returns
    -------
    ndarray
        The pressures as floats [Pa].

    Raises
    ------
    ConfigError
        One line naming ``pressures`` (and the index of the first bad value), the value
        and what is allowed.
    """
    ambient, limit = pneumatics.ambient_pressure, _supply_pressure_limit()
    allowed = (
        f"allowed are absolute supply pressures with pneumatics.ambient_pressure = "
        f"{ambient:g} Pa < p <= {limit:g} Pa"
    )
    values = _floats("pressures", pressures, f"{allowed}, at least one, in a sequence")
    data = pneumatics.model_dump()
    for i, p in enumerate(values):
        if not (math.isfinite(p) and ambient < p <= limit):
            raise ConfigError(f"pressures[{i}] = {p:g} Pa is invalid: {allowed}")
        try:
            Pneumatics.model_validate({**data, "supply_pressure": float(p)})
        except ValidationError as exc:
            reason = str(exc.errors()[0]["msg"]).removeprefix("Value error, ")
            raise ConfigError(f"pressures[{i}] = {p:g} Pa is invalid: {reason}") from None
    return values


def check_speeds(speeds: ArrayLike) -> FloatArray:
    """Check block speeds: finite and > 0 [rad/s].

    Raises
    ------
    ConfigError
        One line naming ``speeds`` (and the index of the first bad value), the value and
        what is allowed.
    """
    allowed = "allowed are block speeds > 0 rad/s"
    values = _floats("speeds", speeds, f"{allowed}, at least one, in a sequence")
    for i, w in enumerate(values):
        if not (math.isfinite(w) and w > 0.0):
            raise ConfigError(f"speeds[{i}] = {w:g} rad/s is invalid: {allowed}")
    return values


# --------------------------------------------------------------------------- one point


class PointSolver:
    """Solves grid points of one config, reusing its compiled rigid model.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, solver settings and ``[pneumatics]``.
    rigid : RigidModel, optional
        The compiled rigid model of ``config`` (compiled here if omitted).
    """

    def __init__(self, config: EngineConfig, rigid: RigidModel | None = None) -> None:
        if config.pneumatics is None:
            raise ConfigError("the operating map needs a [pneumatics] section")
        self.config = config
        self.pneumatics: Pneumatics = config.pneumatics
        self.rigid = rigid if rigid is not None else RigidModel(config)

    def solve(self, speed: float, supply_pressure: float, tol: float, max_cycles: int) -> MapPoint:
        """The cyclic steady state at one point (a failed solve becomes a failed point).

        Parameters
        ----------
        speed : float
            Block speed [rad/s].
        supply_pressure : float
            Absolute supply pressure [Pa], already checked (:func:`check_pressures`).
        tol : float
            Cyclic steady-state tolerance [-].
        max_cycles : int
            Revolutions at most.

        Returns
        -------
        MapPoint
        """
        pn = self.pneumatics.model_copy(update={"supply_pressure": float(supply_pressure)})
        try:
            engine = PneumaticEngine(self.config, pn, rigid=self.rigid)
            sc = steady_cycle(
                self.config, pn, float(speed), tol=tol, max_cycles=max_cycles, engine=engine
            )
        except RuntimeError as exc:
            return MapPoint(
                speed=float(speed),
                supply_pressure=float(supply_pressure),
                status="failed",
                cycles=0,
                cyclic_change=float("nan"),
                metrics=None,
                reason=" ".join(str(exc).split()) or type(exc).__name__,
            )
        reason = ""
        if not sc.converged:
            reason = (
                f"no cyclic steady state in {sc.cycles} revolutions: change {sc.change:.2e} "
                f"> tolerance {tol:g}"
            )
        return MapPoint(
            speed=float(speed),
            supply_pressure=float(supply_pressure),
            status="ok" if sc.converged else "not_converged",
            cycles=sc.cycles,
            cyclic_change=float(sc.change),
            metrics=sc.metrics,
            reason=reason,
            residuals=balance_residuals(sc.result),
        )


@functools.lru_cache(maxsize=1)
def _worker_solver(config: EngineConfig) -> PointSolver:
    """The PointSolver of a pool process (a memo of the frozen config: built once)."""
    return PointSolver(config)


def _start_worker(config: EngineConfig) -> None:
    """Pool initializer: signals as a worker needs them, then compile the rigid model once.

    A worker ignores Ctrl-C (the terminal sends SIGINT to the whole process group; the
    parent decides and terminates the pool), dies on SIGTERM and SIGHUP (what
    ``Pool.terminate`` sends; a forked worker would otherwise inherit the parent's
    handlers) and, on Linux, is sent SIGTERM when its parent dies, so no worker is left
    orphaned even if the parent is killed outright.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    _die_with_parent()
    _worker_solver(config)


def _die_with_parent() -> None:
    """Ask Linux to send this process SIGTERM when its parent exits (a no-op elsewhere)."""
    if not sys.platform.startswith("linux"):
        return
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGTERM, 0, 0, 0)  # PR_SET_PDEATHSIG = 1
    except (OSError, AttributeError):  # pragma: no cover - no prctl
        return
    if os.getppid() == 1:  # the parent died before the request took hold
        os._exit(1)


def _solve_task(task: tuple[EngineConfig, int, float, float, float, int]) -> tuple[int, MapPoint]:
    """One point in a pool process: ``(index, point)``."""
    config, k, speed, supply_pressure, tol, max_cycles = task
    return k, _worker_solver(config).solve(speed, supply_pressure, tol, max_cycles)


# --------------------------------------------------------------------------- the map


def operating_map(
    config: EngineConfig,
    speeds: ArrayLike,
    pressures: ArrayLike,
    *,
    workers: int | None = None,
    tol: float = 1e-4,
    max_cycles: int = 40,
    progress: bool = False,
    stream: TextIO | None = None,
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
    progress : bool
        Draw a progress line on ``stream``.
    stream : text stream, optional
        Where the progress goes; default ``sys.stderr``.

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
    bar = Progress(len(tasks), stream, enabled=progress)
    start = time.perf_counter()
    if used == 1:
        solver = PointSolver(config)
        points = []
        for w, p in tasks:
            points.append(solver.solve(w, p, tol, max_cycles))
            bar.update(len(points))
    else:
        points = _run_pool(config, tasks, used, tol, max_cycles, bar)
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
    bar: Progress,
) -> list[MapPoint]:
    """The points of ``tasks`` in a process pool, in the order of ``tasks``.

    Any exception here, an interruption included, terminates the workers at once (they
    hold no state worth keeping) and waits for them, so none is left behind.
    """
    results: list[MapPoint | None] = [None] * len(tasks)
    pool = multiprocessing.get_context(START_METHOD).Pool(
        processes=workers, initializer=_start_worker, initargs=(config,)
    )
    try:
        jobs = [(config, k, w, p, tol, max_cycles) for k, (w, p) in enumerate(tasks)]
        for done, (k, point) in enumerate(pool.imap_unordered(_solve_task, jobs), start=1):
            results[k] = point
            bar.update(done)
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()
    return [r for r in results if r is not None]
