"""One point of the operating map: its result (:class:`MapPoint`) and its solver.

:class:`PointSolver` holds one config's compiled rigid model and solves grid points,
each the cyclic steady state at a constant block speed and supply pressure (see
:mod:`rotcyl.studies.map.study`); the pool workers of the map keep one per process
(:func:`_start_worker`, :func:`_solve_task`). :func:`check_speeds` and
:func:`check_pressures` validate the grid.
"""

from __future__ import annotations

import contextlib
import ctypes
import functools
import math
import multiprocessing
import multiprocessing.pool
import os
import signal
import sys
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from pydantic import ValidationError

from rotcyl.config.air import Pneumatics
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.cycle import CycleMetrics, balance_residuals, steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.errors import ConfigError
from rotcyl.rigid.numeric import FloatArray, RigidModel

Status = Literal["ok", "not_converged", "failed"]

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
    "mechanical_efficiency": "mechanical_efficiency",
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

    def prepare(self) -> None:
        """Load the compiled air kernel into this process now, if the config's runs use it
        (``simulation.kernel``), and its compiled BDF stepper if they run on it
        (``simulation.method = "BDF"``); processes forked from this one then have them loaded.

        What fails here is left to the points, which fail with their reason as in
        :meth:`solve` (a process that could not load it loads it again in its first point).
        """
        try:
            engine = PneumaticEngine(self.config.constant_supply(), rigid=self.rigid)
            if engine.kernel == "compiled":
                air = engine.compiled_air()
                if self.config.simulation.method == "BDF":
                    air.load_stepper()
        except RuntimeError:
            return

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
        # the point's drive, validated again; a [tank] is ignored (constant supply)
        point = self.config.with_drive(pn)
        try:
            engine = PneumaticEngine(point, rigid=self.rigid)
            sc = steady_cycle(point, float(speed), tol=tol, max_cycles=max_cycles, engine=engine)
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
    quiet_worker()
    _worker_solver(config)


def quiet_worker() -> None:
    """Pool initializer of any study's workers: Ctrl-C ignored (the parent decides; a
    worker's KeyboardInterrupt would print its traceback), SIGTERM and SIGHUP fatal, and
    SIGTERM when the parent dies (:func:`_start_worker`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    _die_with_parent()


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


@contextlib.contextmanager
def worker_pool(
    processes: int, initializer: Callable[..., None], initargs: tuple[Any, ...] = ()
) -> Iterator[multiprocessing.pool.Pool]:
    """A process pool (:data:`START_METHOD`), closed when the block ends.

    Any exception in the block, an interruption included, terminates the workers at once
    (they hold no state worth keeping); in either case they are waited for, so none is
    left behind.
    """
    pool = multiprocessing.get_context(START_METHOD).Pool(
        processes=processes, initializer=initializer, initargs=initargs
    )
    try:
        yield pool
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()


def _solve_task(task: tuple[EngineConfig, int, float, float, float, int]) -> tuple[int, MapPoint]:
    """One point in a pool process: ``(index, point)``."""
    config, k, speed, supply_pressure, tol, max_cycles = task
    return k, _worker_solver(config).solve(speed, supply_pressure, tol, max_cycles)
