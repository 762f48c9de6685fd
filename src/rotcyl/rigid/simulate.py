"""Rigid 1-DOF simulation: ``solve_ivp`` on the derived equation of motion.

State ``y = [phi, omega, E_diss, W_ext]``: the block angle [rad] and speed [rad/s],
plus the dissipated energy and the external work [J] integrated alongside, so that the
energy balance E_kin + E_pot + E_diss - W_ext = E0 is an independent check of the
integration, not an identity.

Guards (shared with the elastic model through :func:`integrate`): a run is refused before it
starts when its revolutions |omega0| t_end / 2 pi cannot fit in its budget of
:data:`MAX_RHS_CALLS` right-hand-side evaluations, stopped when it spends them, and fails
when a derivative, a state or a result column (the energies included) is not finite;
each with one :class:`SolverError` line naming the keys to change.

Longer than 400 lines: :func:`rigid_columns` (the columns of a run from its states, in
blocks of samples: the batched runs' columns, and the eager reference of the lazy columns a
single run returns, :mod:`rotcyl.rigid.lazy_run`) stays beside the integration it follows.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from rotcyl import kinematics
from rotcyl.loads import reaction_columns
from rotcyl.loads.system import refuse, system_of
from rotcyl.parameters import EngineConfig
from rotcyl.progress import ProgressFn, timed_rhs
from rotcyl.results import SimulationResult, sample_times
from rotcyl.rigid.kernel import choose_kernel, solve_compiled
from rotcyl.rigid.lazy_run import eom_alpha, lazy_rigid_columns, require_finite_blocks
from rotcyl.rigid.messages import budget_message, step_message
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.rigid.pointwise import Columns, pointwise_in_chunks
from rotcyl.rigid.shaking import shaking_columns


class SolverError(RuntimeError):
    """The time integration failed; never returned as a result."""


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


def mechanism_columns(
    config: EngineConfig, t: FloatArray, phi: FloatArray, omega: FloatArray, alpha: FloatArray
) -> dict[str, FloatArray]:
    """Kinematic columns of timeseries.csv from the block motion (rigid mechanism)."""
    geo = config.geometry
    rot = kinematics.body_rotations(phi, omega, alpha, config.transmission.gear_ratio)
    s, _, _ = kinematics.stroke_coordinate(phi, omega, alpha, geo.crank_radius)
    com = kinematics.piston_com(phi, omega, alpha, geo.crank_radius, geo.piston_com_offset)
    return {
        "t": t,
        "phi_block": phi,
        "omega_block": omega,
        "alpha_block": alpha,
        "phi_crank": rot["crank"].angle,
        "omega_crank": rot["crank"].rate,
        "omega_out1": rot["output1"].rate,
        "omega_out2": rot["output2"].rate,
        "piston_s": s,
        "piston_x": com.x,
        "piston_z": com.z,
        "piston_vx": com.vx,
        "piston_vz": com.vz,
    }


def rigid_columns(
    config: EngineConfig,
    rigid: RigidModel,
    t: FloatArray,
    phi: FloatArray,
    omega: FloatArray,
    e_diss: FloatArray,
    w_ext: FloatArray,
    alpha: FloatArray | None = None,
    reactions: Mapping[str, FloatArray] | None = None,
) -> dict[str, FloatArray]:
    """The columns of a rigid run from its integrated states.

    Parameters
    ----------
    config : EngineConfig
        The run's config.
    rigid : RigidModel
        The numeric model bound to ``config``.
    t : ndarray
        Sample times [s].
    phi, omega : ndarray
        Block angle [rad] and speed [rad/s] at ``t``.
    e_diss, w_ext : ndarray
        Dissipated energy and external work integrated alongside [J].
    alpha : ndarray, optional
        Block acceleration [rad/s^2]; default that of the frictionless equation of motion
        (a run with friction passes its own, :mod:`rotcyl.rigid.friction_run`).
    reactions : mapping, optional
        The reaction columns [N, N m]; default those of :func:`rotcyl.loads.reaction_columns`
        (a run with friction passes the ones with its friction loads in them).

    Raises
    ------
    SolverError
        A column or the energy balance is not finite (:func:`require_finite`).
    """
    given = {"t": t, "phi": phi, "omega": omega, "e_diss": e_diss, "w_ext": w_ext}
    given.update({} if alpha is None else {"alpha": alpha})
    given.update({f"reaction:{k}": v for k, v in (reactions or {}).items()})

    def block(t: FloatArray, phi: FloatArray, omega: FloatArray, **b: FloatArray) -> Columns:
        """The columns of a block of samples (each formula is sample by sample)."""
        terms = rigid.terms(phi)
        accel = b.get("alpha")
        if accel is None:
            accel = eom_alpha(terms, omega)
        columns = mechanism_columns(config, t, phi, omega, accel)
        columns.update(
            energy_kinetic=0.5 * terms.J * omega**2,
            energy_potential=terms.V,
            energy_dissipated=b["e_diss"],
            work_external=b["w_ext"],
            reduced_inertia=terms.J,
        )
        columns.update(shaking_columns(config, phi, omega, accel))  # from dH/dt: any torque in it
        if reactions is None:
            columns.update(reaction_columns(config, phi, omega, accel))
        columns.update({k[9:]: v for k, v in b.items() if k.startswith("reaction:")})
        return columns

    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported just below
        columns = pointwise_in_chunks(block, given)
    require_finite(columns, "rigid")
    return columns


def simulate_rigid(
    config: EngineConfig,
    *,
    method: str | None = None,
    model: RigidModel | None = None,
    max_rhs_calls: int = MAX_RHS_CALLS,
    progress: ProgressFn | None = None,
    **solver_options: Any,
) -> SimulationResult:
    """Integrate the rigid engine over ``simulation.t_end``.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration.
    method : str, optional
        ``solve_ivp`` method; default ``simulation.method`` (DOP853).
    model : RigidModel, optional
        A numeric model already bound to ``config`` (saves compiling it again).
    max_rhs_calls : int
        Budget of right-hand-side evaluations [-] (see :func:`integrate`); a run that
        cannot finish within it is refused before it starts (:func:`check_revolutions`).
    progress : callable, optional
        Handed the fraction of ``simulation.t_end`` simulated [-] (:mod:`rotcyl.progress`).
    **solver_options
        Passed on to ``solve_ivp`` (e.g. ``max_step``).

    Returns
    -------
    SimulationResult
        Sampled every ``simulation.output_dt``; its columns are
        :class:`~rotcyl.lazy_columns.LazyColumns` (the integrated states held, the others
        computed when read, bit for bit those of :func:`rigid_columns`).

    Raises
    ------
    SolverError
        When ``solve_ivp`` fails, its budget is spent, or a state or energy column is not
        finite (overflow).
    """
    sim = config.simulation
    check_revolutions(config.initial.omega_block, sim.t_end, max_rhs_calls, "rigid run")
    rigid = model if model is not None else RigidModel(config)
    method = method or sim.method
    t_eval = sample_times(sim.t_end, sim.output_dt)
    y0 = [config.initial.phi_block, config.initial.omega_block, 0.0, 0.0]
    kernel = choose_kernel(config)
    system = system_of(config, sim.t_end)
    if system is not None:  # load laws, [vehicle], [control]: rotcyl.rigid.system_run
        from rotcyl.rigid.system_run import simulate_rigid_system

        if config.friction.any:
            refuse(config, "rigid", "with [friction]", "[friction] or the system keys, not both")

        return simulate_rigid_system(
            config, rigid, system, kernel, method, t_eval, max_rhs_calls, progress,
            **solver_options,
        )
    if config.friction.any:
        from rotcyl.rigid.friction_run import simulate_with_friction

        return simulate_with_friction(
            config, rigid, method, t_eval, y0, max_rhs_calls, progress, **solver_options
        )

    facts: dict[str, Any]
    if kernel == "compiled":
        y, facts = solve_compiled(
            rigid,
            method,
            t_eval,
            y0,
            sim.rtol,
            sim.atol,
            max_rhs_calls,
            progress,
            **solver_options,
        )
    else:
        sol, wall = integrate(
            rigid.rhs,
            y0,
            t_eval,
            method,
            sim.rtol,
            sim.atol,
            max_rhs_calls,
            progress=progress,
            **solver_options,
        )
        y = sol.y
        facts = {"nfev": int(sol.nfev), "wall_time_s": wall, "kernel": "numpy"}
    phi, omega, e_diss, w_ext = y
    # the derived columns are computed when read (rotcyl.rigid.lazy_run), checked here
    columns = lazy_rigid_columns(config, rigid, t_eval, phi, omega, e_diss, w_ext)
    require_finite_blocks(columns, "rigid")
    return SimulationResult(
        model="rigid",
        config=config,
        t=t_eval,
        columns=columns,
        solver={"method": method, "rtol": sim.rtol, "atol": sim.atol, **facts},
    )
