"""The guarded time integration every reduced model shares: ``solve_ivp`` with a budget.

:func:`integrate` runs ``solve_ivp`` on a right-hand side and fails, with one
:class:`~rotcyl.errors.SolverError` line naming the keys to change, when a derivative or a
state is not finite or the run spends its :data:`MAX_RHS_CALLS` right-hand-side
evaluations; :func:`check_revolutions` refuses, before it starts, a run that cannot fit
in that budget, and :func:`require_finite` is the finiteness guard of a run's columns.
The rigid model (:mod:`rotcyl.rigid.simulate`), its compiled and friction kernels and the
elastic model all integrate through here.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from rotcyl.errors import SolverError
from rotcyl.progress import ProgressFn, timed_rhs
from rotcyl.rigid.messages import budget_message, step_message
from rotcyl.rigid.numeric import FloatArray

__all__ = [
    "MAX_RHS_CALLS",
    "MIN_CALLS_PER_REVOLUTION",
    "SolverError",
    "check_revolutions",
    "integrate",
    "require_finite",
]

#: Right-hand-side evaluations one ``solve_ivp`` run may spend [-]. At the ~25 us an
#: evaluation of the rigid model costs this is a few minutes of work; the longest runs
#: the tests and the presets make spend < 1e5 (the paper case: ~800).
MAX_RHS_CALLS = 10_000_000
#: Fewest right-hand-side evaluations one block revolution costs, for the check before a
#: run starts [-]. Measured with DOP853 on a varying-speed case: 125 per revolution at
#: rtol 1e-10 and 23 at rtol 1e-6; 10 is below every method and tolerance allowed.
MIN_CALLS_PER_REVOLUTION = 10


class _BudgetSpent(Exception):
    """Raised inside the right-hand side when the run has spent its evaluations."""


def check_revolutions(
    omega: float, t_end: float, max_rhs_calls: int = MAX_RHS_CALLS, what: str = "run"
) -> None:
    """Refuse, before it starts, a run that cannot finish within its evaluation budget.

    Parameters
    ----------
    omega : float
        Initial block speed [rad/s] (``initial.omega_block``).
    t_end : float
        Simulated time [s] (``simulation.t_end``).
    max_rhs_calls : int
        The run's budget of right-hand-side evaluations [-].
    what : str
        Name of the run in the message.

    Raises
    ------
    SolverError
        When |omega| t_end / 2 pi revolutions at :data:`MIN_CALLS_PER_REVOLUTION`
        evaluations each exceed ``max_rhs_calls``.
    """
    revolutions = abs(omega) * t_end / (2.0 * math.pi)
    allowed = max_rhs_calls / MIN_CALLS_PER_REVOLUTION
    if not revolutions <= allowed:
        raise SolverError(
            f"{what} refused: initial.omega_block = {omega:.4g} rad/s over simulation.t_end = "
            f"{t_end:.4g} s is {revolutions:.3g} block revolutions, more than the {allowed:.3g} "
            f"a run may integrate ({max_rhs_calls:.3g} right-hand-side evaluations); "
            "lower initial.omega_block or simulation.t_end"
        )


def require_finite(columns: dict[str, FloatArray], what: str) -> None:
    """Raise when a result column, or the energy balance built from them, is not finite.

    An overflowing state or energy (e.g. 1/2 J omega^2 beyond 1.8e308 J for a huge inertia,
    or a huge acceleration on a tiny one) would otherwise leave NaN in the energy balance
    and ``null`` in summary.json.

    Parameters
    ----------
    columns : dict of str to ndarray
        The result columns.
    what : str
        Name of the model in the message.

    Raises
    ------
    SolverError
        Naming the first non-finite column and the time of its first bad sample [s].
    """
    t = columns["t"]
    checked = dict(columns)
    energy = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")
    if all(k in columns for k in energy):
        with np.errstate(over="ignore", invalid="ignore"):
            checked["energy balance E_kin + E_pot + E_diss - W_ext"] = (
                columns[energy[0]] + columns[energy[1]] + columns[energy[2]] - columns[energy[3]]
            )
    for name, values in checked.items():
        bad = ~np.isfinite(values)
        if np.any(bad):
            raise SolverError(
                f"{what} run failed: {name} is not finite from t = {t[np.argmax(bad)]:g} s "
                "(overflow: the masses, inertias, loads or speeds are beyond double precision; "
                "check the mass.*, load.* and initial.* values)"
            )


def _text(y: Sequence[float] | FloatArray) -> str:
    """A state vector in one short line."""
    return "[" + ", ".join(f"{float(v):.6g}" for v in y) + "]"


def integrate(
    rhs: Callable[[float, FloatArray], Sequence[float] | FloatArray],
    y0: Sequence[float] | FloatArray,
    t_eval: FloatArray,
    method: str,
    rtol: float,
    atol: float,
    max_rhs_calls: int = MAX_RHS_CALLS,
    *,
    progress: ProgressFn | None = None,
    **options: Any,
) -> tuple[Any, float]:
    """``solve_ivp`` from 0 to ``t_eval[-1]`` that raises instead of returning garbage.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y)``; a non-finite derivative (or an overflow raised while evaluating it)
        stops the solve with :class:`SolverError` (left alone, some methods shrink their
        step forever on NaN).
    y0 : array_like
        Initial state.
    t_eval : ndarray
        Sample times [s], from 0.
    method, rtol, atol
        Passed on to ``solve_ivp``.
    max_rhs_calls : int
        Budget of ``rhs`` evaluations [-], default :data:`MAX_RHS_CALLS`; the solve stops
        with :class:`SolverError` when it is spent.
    progress : callable, optional
        Handed the simulated time over ``t_eval[-1]`` [-] as the solve goes (throttled,
        :func:`rotcyl.progress.timed_rhs`) and 1 at the end; it never changes the solve.
    **options
        Passed on to ``solve_ivp``.

    Returns
    -------
    sol : OdeResult
        The successful, finite solution at ``t_eval``.
    wall : float
        Wall time of the solve [s].

    Raises
    ------
    SolverError
        When ``solve_ivp`` fails, a derivative or the solution is not finite, or the
        budget of evaluations is spent.
    """
    calls = 0
    rhs = timed_rhs(rhs, float(t_eval[-1]), progress)

    def checked(t: float, y: FloatArray) -> Sequence[float] | FloatArray:
        nonlocal calls
        calls += 1
        if calls > max_rhs_calls:
            raise _BudgetSpent(t)
        try:
            dy = rhs(t, y)
            # one float sum is the cheapest check on the hot path: NaN and inf propagate
            finite = math.isfinite(dy.sum() if isinstance(dy, np.ndarray) else sum(dy))
        except (OverflowError, FloatingPointError, ZeroDivisionError) as exc:
            raise SolverError(
                f"solve_ivp failed: {type(exc).__name__} in the equations at t = {t:g} s "
                f"(overflow: check the mass.*, load.* and initial.* values), state {_text(y)}"
            ) from None
        if not finite:
            raise SolverError(
                f"solve_ivp failed: non-finite acceleration at t = {t:g} s, state {_text(y)}"
            )
        return dy

    if not np.all(np.isfinite(np.asarray(y0, dtype=float))):
        raise SolverError(f"solve_ivp failed: non-finite initial state {_text(y0)}")
    start = time.perf_counter()
    try:
        # an overflow is reported as one SolverError line, not as numpy warnings on stderr
        with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
            sol = solve_ivp(
                checked,
                (0.0, float(t_eval[-1])),
                y0,
                method=method,
                t_eval=t_eval,
                rtol=rtol,
                atol=atol,
                **options,
            )
    except _BudgetSpent as spent:
        raise SolverError(
            budget_message(max_rhs_calls, float(spent.args[0]), float(t_eval[-1]), method)
        ) from None
    wall = time.perf_counter() - start
    if not sol.success:
        t_fail = float(np.asarray(sol.t)[-1]) if np.size(sol.t) else 0.0
        raise SolverError(step_message(method, t_fail, str(sol.message)))
    if sol.y.shape[1] != t_eval.size or not np.all(np.isfinite(sol.y)):
        raise SolverError(f"solve_ivp failed: non-finite or incomplete solution (method {method})")
    if progress is not None:
        progress(1.0)
    return sol, wall
