"""Rigid 1-DOF simulation: ``solve_ivp`` on the derived equation of motion.

State ``y = [phi, omega, E_diss, W_ext]``: the block angle [rad] and speed [rad/s],
plus the dissipated energy and the external work [J] integrated alongside, so that the
energy balance E_kin + E_pot + E_diss - W_ext = E0 is an independent check of the
integration, not an identity.

Guards (shared with the elastic model through :func:`rotcyl.rigid.solve.integrate`): a run
is refused before it starts when its revolutions |omega0| t_end / 2 pi cannot fit in its
budget of right-hand-side evaluations, stopped when it spends them, and fails when a
derivative, a state or a result column (the energies included) is not finite; each with
one :class:`~rotcyl.errors.SolverError` line naming the keys to change. The columns of a
run from its states are :mod:`rotcyl.rigid.columns`.
"""

from __future__ import annotations

from typing import Any

from rotcyl.config.parameters import EngineConfig
from rotcyl.loads.system import refuse, system_of
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult, sample_times
from rotcyl.rigid.kernel import choose_kernel, solve_compiled
from rotcyl.rigid.lazy_run import lazy_rigid_columns, require_finite_blocks
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.solve import MAX_RHS_CALLS, check_revolutions, integrate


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
        computed when read, bit for bit those of :func:`~rotcyl.rigid.columns.rigid_columns`).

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
