"""Drive the compiled BDF stepper of :mod:`rotcyl.coupled.implicit_bdf` on the air kernel.

:func:`solve_bdf` allocates the stepper's work arrays, runs its step loop (machine code, in
the generated air module of :mod:`rotcyl.coupled.air_module`) and turns its status codes
into one-line :class:`~rotcyl.errors.SolverError` messages. It is what
:meth:`rotcyl.coupled.engine.CoupledEngine.integrate` runs for ``method = "BDF"`` on the
compiled kernel, in place of ``solve_ivp``, with the same result: the samples of
``t_eval`` up to the end or the first terminal event, the event and its state.

The loop pauses (returns to Python, then resumes with the same solver state, so the steps
do not depend on the pauses):

* after the first step past each ``t_end / PROGRESS_PIECES`` when progress is shown;
* every :data:`PAUSE_STEPS` steps, so that a signal (Ctrl-C, SIGTERM) is acted on within
  a fraction of a second;
* when an event's value needs Python: the gas-range check of CoolProp air, asked only
  where some air is colder than the highest condensing temperature (``slow_event``). If
  that event then changes sign, its root is found here, by ``scipy.optimize.brentq`` on
  the stepper's dense output (as ``solve_ivp`` does), with the other events of the step.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass
from types import ModuleType
from typing import Any

import numpy as np
from scipy.optimize import brentq

from rotcyl.arrays import FloatArray
from rotcyl.coupled import implicit_bdf as bdf
from rotcyl.errors import SolverError
from rotcyl.progress import ProgressFn

#: Steps between pauses of the compiled loop [-] (a few tens of milliseconds).
PAUSE_STEPS = 5000
#: Pieces of a run between progress reports [-].
PROGRESS_PIECES = 50
#: Newton's tolerance [-]: the iteration stops when its estimated error is below this
#: fraction of the step's error tolerance (the RMS norm scaled by atol + rtol |y|).
#: scipy's BDF takes min(0.03, rtol^0.5), which at the rtol = 1e-7 of the air presets is
#: 3e-4 and makes every step iterate three times; 0.03 at every rtol leaves the global
#: error as it was (measured on the pneumobil run at rtol 1e-6..1e-8, against rtol 1e-11:
#: 2.7e-6 against scipy's 3.4e-6 at 1e-7) with 1.7 right-hand sides a step instead of
#: 2.7 (``tests/coupled/test_bdf_stepper.py``).
NEWTON_TOL = 0.03
FAILED = "the compiled BDF stepper failed"  #: how a failure's message starts (not solve_ivp)
#: The smallest rtol scipy accepts (``validate_tol``: 100 machine epsilons) [-].
RTOL_FLOOR = 100.0 * float(np.finfo(float).eps)

#: ``slow_event(k, t, z)``: the value of event ``k`` at the scaled state ``z`` [-].
SlowEvent = Callable[[int, float, FloatArray], float]


@dataclass(frozen=True)
class BdfSolution:
    """A compiled BDF run at its sample times (as ``solve_ivp``'s result, scaled state).

    Attributes
    ----------
    t : ndarray
        The samples of ``t_eval`` reached [s].
    z : ndarray
        The states there, shape (n, samples).
    event : int
        Index of the event that ended the run, -1 if none did.
    t_event : float
        Its time [s] (NaN without one).
    z_event : ndarray or None
        Its state.
    nfev, njev, nlu, nsteps : int
        Right-hand sides, Jacobians, LU factorisations, accepted steps [-].
    wall : float
        Wall time of the stepping [s].
    """

    t: FloatArray
    z: FloatArray
    event: int
    t_event: float
    z_event: FloatArray | None
    nfev: int
    njev: int
    nlu: int
    nsteps: int
    wall: float


def _state(z: FloatArray) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in z) + "]"


class _Run:
    """The stepper's arrays of one run (see :func:`solve_bdf`)."""

    def __init__(self, module: ModuleType, n: int, n_events: int, m: int) -> None:
        self.module = module
        self.d = np.zeros((bdf.MAX_ORDER + 3, n))
        self.jac = np.zeros((n, n))
        self.lu = np.zeros((n, n))
        self.piv = np.zeros(n, dtype=np.int64)
        self.y = np.zeros(n)
        self.info = np.zeros(bdf.INFO_SIZE)
        self.g = np.zeros(n_events)
        self.g_new = np.zeros(n_events)
        self.g_work = np.zeros(n_events)
        self.out = np.full((n, m), np.nan)
        self.y_event = np.zeros(n)
        self.work = np.zeros((7, n))

    def dense(self, t: float) -> FloatArray:
        """The state at ``t`` within the last step, from the dense output."""
        out = np.empty(self.y.size)
        self.module.bdf_dense(t, self.d, self.info, out)
        return out


def solve_bdf(
    module: ModuleType,
    z0: FloatArray,
    t_span: tuple[float, float],
    t_eval: FloatArray,
    args: tuple[Any, ...],
    directions: FloatArray,
    rtol: float,
    atol: float,
    *,
    max_step: float = math.inf,
    first_step: float | None = None,
    progress: ProgressFn | None = None,
    slow_event: SlowEvent | None = None,
    scipy_newton: bool = False,
    dynamic: np.ndarray | None = None,
) -> BdfSolution:
    """Integrate with the compiled BDF from ``t_span[0]`` until ``t_span[1]`` or an event.

    Parameters
    ----------
    module : module
        The generated air module (the stepper's functions and hooks).
    z0 : ndarray
        Initial (scaled) state.
    t_span : (float, float)
        Start and end time [s], forward.
    t_eval : ndarray
        Sample times in ``t_span``, increasing [s].
    args : tuple
        The hooks' arguments (:data:`rotcyl.coupled.air_module.STEPPER_HOOKS`).
    directions : ndarray
        Each event's direction (-1 falling, +1 rising, 0 either); every event is terminal.
    rtol, atol : float
        Tolerances [-, state units] (rtol raised to 100 eps, as scipy does).
    max_step, first_step : float, optional
        As ``solve_ivp``'s [s].
    progress : callable, optional
        Handed the simulated fraction of ``t_span[1]`` [-] after each piece.
    slow_event : callable, optional
        The value of an event the compiled hooks leave NaN; required when one may.
    scipy_newton : bool
        False (default): Newton's iteration as :data:`NEWTON_TOL` and
        :func:`rotcyl.coupled.implicit_bdf._newton` (``memory``) say. True: scipy's test
        and tolerance, so that the run is ``solve_ivp(method="BDF")``'s step for step, to
        rounding (the tests' check of the stepper).
    dynamic : ndarray, optional
        The Jacobian's columns that may be non-zero (default all): the Newton iteration
        factorises the block of the iteration matrix on them only (the others are the
        identity's columns; :func:`rotcyl.coupled.implicit_bdf._iteration_solve`).

    Raises
    ------
    SolverError
        A step below 10 ulp of t (the solver cannot go on), a non-finite initial state,
        an event whose root the dense output does not bracket, or an event value NaN
        without ``slow_event``.
    ValueError
        ``max_step`` not positive, ``first_step`` outside (0, span], or an empty span.
    """
    t0, t_bound = float(t_span[0]), float(t_span[1])
    z0 = np.ascontiguousarray(z0, dtype=float)
    t_eval = np.ascontiguousarray(t_eval, dtype=float)
    directions = np.ascontiguousarray(directions, dtype=float)
    if not t_bound > t0:
        raise ValueError(f"t_span = {t_span!r} is invalid: the compiled BDF runs forward only")
    if not max_step > 0.0:
        raise ValueError("`max_step` must be positive.")
    if first_step is not None and not 0.0 < first_step <= t_bound - t0:
        raise ValueError("`first_step` must be positive and not exceed the interval.")
    if not np.all(np.isfinite(z0)):
        raise SolverError(f"{FAILED}: non-finite initial state {_state(z0)} (method BDF)")
    run = _Run(module, z0.size, directions.size, t_eval.size)
    n = z0.size
    dyn = np.arange(n, dtype=np.int64) if dynamic is None else np.asarray(dynamic, dtype=np.int64)
    dyn = np.ascontiguousarray(np.unique(dyn))
    rest = np.ascontiguousarray(np.setdiff1d(np.arange(n, dtype=np.int64), dyn))
    rtol = max(float(rtol), RTOL_FLOOR)
    atol = float(atol)
    coef = np.vstack(module.bdf_coefficients())
    start = time.perf_counter()
    module.bdf_start(
        t0, z0, t_bound, args, rtol, atol, float(max_step),
        0.0 if first_step is None else float(first_step),
        run.d, run.jac, run.info, run.g, run.work,
    )  # fmt: skip
    run.y[:] = z0
    if not scipy_newton:
        run.info[bdf.NEWTON_TOL] = max(10.0 * bdf.EPS / rtol, NEWTON_TOL)
    if np.any(np.isnan(run.g)):
        run.g[:] = _filled(run.g, t0, z0, slow_event)
    pieces = 1 if progress is None else PROGRESS_PIECES
    piece = 1
    status = bdf.RUNNING
    while status == bdf.RUNNING:
        t_pause = t_bound if piece >= pieces else t0 + (t_bound - t0) * piece / pieces
        status = module.bdf_advance(
            t_bound, t_pause, PAUSE_STEPS, args, rtol, atol, float(max_step), coef,
            not scipy_newton, dyn, rest, run.d, run.jac, run.lu, run.piv, run.y, run.info, run.g,
            run.g_new, run.g_work, directions, t_eval, run.out, run.y_event, run.work,
        )  # fmt: skip
        if status == bdf.NEED_EVENTS:
            status = _after_slow_step(run, args, directions, t_bound, t_eval, slow_event)
        if status == bdf.RUNNING and progress is not None:
            t_now = float(run.info[bdf.T_NOW])
            progress(min(t_now / t_bound, 1.0))
            piece = max(piece + 1, int((t_now - t0) / (t_bound - t0) * pieces) + 1)
    wall = time.perf_counter() - start
    info = run.info
    if status == bdf.STEP_TOO_SMALL:
        raise SolverError(
            f"{FAILED}: Required step size is less than spacing between numbers at t = "
            f"{info[bdf.T_NOW]:.9g} s, state {_state(run.d[0])} (method BDF)"
        )
    if status == bdf.ROOT_FAILED:
        raise SolverError(
            f"{FAILED}: event {int(info[bdf.I_EVENT])} changed sign between the steps at "
            f"t = {info[bdf.T_OLD]:.9g} and {info[bdf.T_NOW]:.9g} s but not on the dense "
            "output (method BDF)"
        )
    k = int(info[bdf.I_OUT])
    event = int(info[bdf.I_EVENT]) if status == bdf.EVENT else -1
    return BdfSolution(
        t=t_eval[:k].copy(),
        z=run.out[:, :k].copy(),
        event=event,
        t_event=float(info[bdf.T_EVENT]) if event >= 0 else math.nan,
        z_event=run.y_event.copy() if event >= 0 else None,
        nfev=int(info[bdf.NFEV]),
        njev=int(info[bdf.NJEV]),
        nlu=int(info[bdf.NLU]),
        nsteps=int(info[bdf.N_STEPS]),
        wall=wall,
    )


def _filled(g: FloatArray, t: float, z: FloatArray, slow_event: SlowEvent | None) -> FloatArray:
    """``g`` with each NaN replaced by ``slow_event``'s value at ``(t, z)``."""
    out = g.copy()
    for k in np.flatnonzero(np.isnan(g)):
        if slow_event is None:
            raise SolverError(
                f"{FAILED}: event {k} has no value at t = {t:.9g} s (method BDF)"
            )
        out[k] = float(slow_event(int(k), t, z))
    return out


def _active(g: FloatArray, g_new: FloatArray, directions: FloatArray) -> np.ndarray:
    """Events whose sign changes in their direction (``solve_ivp``'s ``find_active_events``)."""
    up = (g <= 0) & (g_new >= 0)
    down = (g >= 0) & (g_new <= 0)
    either = up | down
    mask = up & (directions > 0) | down & (directions < 0) | either & (directions == 0)
    return np.flatnonzero(mask)


def _after_slow_step(
    run: _Run,
    args: tuple[Any, ...],
    directions: FloatArray,
    t_bound: float,
    t_eval: FloatArray,
    slow_event: SlowEvent | None,
) -> int:
    """Finish a step whose events needed Python; the status, as ``bdf_after_step``'s."""
    info = run.info
    t_old, t_new = float(info[bdf.T_OLD]), float(info[bdf.T_NOW])
    slow = np.isnan(run.g_new)
    run.g_new[:] = _filled(run.g_new, t_new, run.y, slow_event)
    active = _active(run.g, run.g_new, directions)
    if not np.any(slow[active]):  # the compiled loop locates the others itself
        return int(
            run.module.bdf_after_step(
                t_bound, args, run.d, info, run.g, run.g_new, run.g_work, directions, t_eval,
                run.out, run.y_event, run.work,
            )
        )  # fmt: skip
    g_tmp = np.zeros(run.g.size)

    def value(k: int, t: float) -> float:
        z = run.dense(t)
        run.module.ode_events(t, z, args, g_tmp)
        v = float(g_tmp[k])
        return float(slow_event(k, t, z)) if math.isnan(v) and slow_event else v  # type: ignore[misc]

    roots = []
    for k in active:
        try:
            roots.append(brentq(lambda t, k=int(k): value(k, t), t_old, t_new,
                                xtol=bdf.ROOT_TOL, rtol=bdf.ROOT_TOL))  # fmt: skip
        except ValueError as exc:
            raise SolverError(
                f"{FAILED}: event {int(k)} changed sign between the steps at t = "
                f"{t_old:.9g} and {t_new:.9g} s but not on the dense output ({exc}; method "
                "BDF)"
            ) from exc
    run.g[:] = run.g_new
    first = int(np.argmin(roots))
    t_end = float(roots[first])
    info[bdf.I_EVENT] = float(active[first])
    info[bdf.T_EVENT] = t_end
    run.y_event[:] = run.dense(t_end)
    i_out = int(info[bdf.I_OUT])
    while i_out < t_eval.size and t_eval[i_out] <= t_end:
        run.out[:, i_out] = run.dense(float(t_eval[i_out]))
        i_out += 1
    info[bdf.I_OUT] = float(i_out)
    return bdf.EVENT


def integrate_engine(
    engine: Any,
    y0: FloatArray,
    t_span: tuple[float, float],
    t_eval: FloatArray,
    mode: str,
    names: tuple[str, ...],
    rtol: float,
    atol: float,
    progress: ProgressFn | None,
    options: dict[str, Any],
) -> tuple[FloatArray, FloatArray, str | None, float, FloatArray | None]:
    """:meth:`rotcyl.coupled.engine.CoupledEngine.integrate` on the compiled BDF stepper.

    The samples, scaled states, the event, its time and state (or None), as the engine's
    ``_integrate_scipy``; the stepper's counters added to ``engine.stepper_counts``.

    The events are the compiled hooks' (:meth:`rotcyl.coupled.air_pack.CompiledAir.event_table`;
    a system's speed error with :func:`rotcyl.coupled.events.speed_error_limits`); the
    gas-range check asks CoolProp (the engine's ``outside_gas``) only where the kernel
    finds air colder than the highest condensing temperature. A solver option other than
    ``max_step`` and ``first_step`` or an event the hooks do not know is a ValueError.
    """
    from rotcyl.coupled.air_pack import MODES
    from rotcyl.coupled.events import speed_error_limits

    unknown = sorted(set(options) - {"max_step", "first_step"})
    if unknown:
        raise ValueError(
            f"solver option {unknown[0]!r} is invalid for method 'BDF' on the compiled "
            "kernel: allowed are max_step, first_step"
        )
    air = engine.compiled_air()
    limits = (
        engine.release_threshold,
        engine.tank.minimum_pressure if engine.tank is not None else 0.0,
    )
    extra = speed_error_limits(engine) if "speed_error" in names else ()
    dynamic = np.array(engine.dynamic_indices(mode), dtype=np.int64)
    module, args, directions = air.stepper(MODES[mode], dynamic, names, limits, extra)
    scale = engine.scale

    def gas_value(k: int, t: float, z: FloatArray) -> float:
        return -1.0 if engine.outside_gas(z * scale, mode, t)[0] else 1.0

    sol = solve_bdf(
        module,
        y0 / scale,
        t_span,
        t_eval,
        args,
        directions,
        rtol,
        atol,
        max_step=float(options.get("max_step", np.inf)),
        first_step=options.get("first_step"),
        progress=progress,
        slow_event=gas_value,
        dynamic=dynamic,
    )
    counts = engine.stepper_counts
    counts["steps"] += sol.nsteps
    counts["nfev"] += sol.nfev
    counts["njev"] += sol.njev
    counts["nlu"] += sol.nlu
    if sol.event < 0:
        return sol.t, sol.z, None, float(t_span[1]), None
    return sol.t, sol.z, names[sol.event], sol.t_event, sol.z_event
