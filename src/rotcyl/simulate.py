"""Rigid 1-DOF simulation: ``solve_ivp`` on the derived equation of motion.

State ``y = [phi, omega, E_diss, W_ext]``: the block angle [rad] and speed [rad/s],
plus the dissipated energy and the external work [J] integrated alongside, so that the
energy balance E_kin + E_pot + E_diss - W_ext = E0 is an independent check of the
integration, not an identity.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from scipy.integrate import solve_ivp

from rotcyl import kinematics
from rotcyl.numeric import FloatArray, RigidModel
from rotcyl.parameters import EngineConfig
from rotcyl.results import SimulationResult, sample_times


class SolverError(RuntimeError):
    """The time integration failed; never returned as a result."""


def integrate(
    rhs: Callable[[float, FloatArray], Sequence[float] | FloatArray],
    y0: Sequence[float] | FloatArray,
    t_eval: FloatArray,
    method: str,
    rtol: float,
    atol: float,
    **options: Any,
) -> tuple[Any, float]:
    """``solve_ivp`` from 0 to ``t_eval[-1]`` that raises instead of returning garbage.

    Parameters
    ----------
    rhs : callable
        ``rhs(t, y)``; a non-finite derivative stops the solve with :class:`SolverError`
        (left alone, some methods shrink their step forever on NaN).
    y0 : array_like
        Initial state.
    t_eval : ndarray
        Sample times [s], from 0.
    method, rtol, atol, **options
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
        When ``solve_ivp`` fails, or a derivative or the solution is not finite.
    """

    def checked(t: float, y: FloatArray) -> Sequence[float] | FloatArray:
        dy = rhs(t, y)
        # one float sum is the cheapest check on the hot path: NaN and inf propagate
        if not math.isfinite(sum(dy)):
            raise SolverError(
                f"solve_ivp failed: non-finite acceleration at t = {t:g} s, state {list(y)}"
            )
        return dy

    start = time.perf_counter()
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
    wall = time.perf_counter() - start
    if not sol.success:
        raise SolverError(
            f"solve_ivp failed: {sol.message} (method {method}, "
            f"t = {sol.t[-1] if sol.t.size else 0.0:g} s)"
        )
    if sol.y.shape[1] != t_eval.size or not np.all(np.isfinite(sol.y)):
        raise SolverError(f"solve_ivp failed: non-finite or incomplete solution (method {method})")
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


def simulate_rigid(
    config: EngineConfig,
    *,
    method: str | None = None,
    model: RigidModel | None = None,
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
    **solver_options
        Passed on to ``solve_ivp`` (e.g. ``max_step``).

    Returns
    -------
    SimulationResult
        Sampled every ``simulation.output_dt``.

    Raises
    ------
    SolverError
        When ``solve_ivp`` fails or returns non-finite values.
    """
    sim = config.simulation
    rigid = model if model is not None else RigidModel(config)
    method = method or sim.method
    t_eval = sample_times(sim.t_end, sim.output_dt)
    y0 = [config.initial.phi_block, config.initial.omega_block, 0.0, 0.0]

    sol, wall = integrate(rigid.rhs, y0, t_eval, method, sim.rtol, sim.atol, **solver_options)
    phi, omega, e_diss, w_ext = sol.y
    terms = rigid.terms(phi)
    alpha = (terms.Q - 0.5 * terms.dJ * omega**2 - terms.dV - terms.c * omega) / terms.J
    columns = mechanism_columns(config, t_eval, phi, omega, alpha)
    columns.update(
        energy_kinetic=0.5 * terms.J * omega**2,
        energy_potential=terms.V,
        energy_dissipated=e_diss,
        work_external=w_ext,
        reduced_inertia=terms.J,
    )
    return SimulationResult(
        model="rigid",
        config=config,
        t=t_eval,
        columns=columns,
        solver={
            "method": method,
            "rtol": sim.rtol,
            "atol": sim.atol,
            "nfev": int(sol.nfev),
            "wall_time_s": wall,
        },
    )
