"""Elastic simulation: ``solve_ivp`` on the derived M q'' + C + B q' + K dq + G = F.

State ``y = [p, p', E_diss, W_ext]`` with the variant's deflection coordinates
p = (phi, theta1 - i_g phi, theta2 - phi, x - 2 r cos phi) (see :mod:`rotcyl.elastic.derive`;
``formulation="absolute"`` integrates the absolute q instead, as a check); the results are
mapped back to the absolute coordinates. The dissipated energy and the external work are
integrated alongside, so that E_kin + E_pot + E_diss - W_ext = E0 checks the integration. Here
``energy_potential`` is gravity plus the elastic energy of the springs; the elastic part
is also written on its own as ``energy_elastic``.

Initial state (``initial.springs``)
-----------------------------------
The block starts at ``initial.phi_block``, ``initial.omega_block``; every other coordinate
starts where the rigid engine would put it, plus its spring's deflection:

``"quasi_static"`` (default)
    The deflections that carry the initial loads, found on the slow (quasi-static) motion:
    deflections for which each spring's relative acceleration equals that of the
    quasi-static deflection along the rigid motion, and the rate of that deflection
    (Newton's method, central differences along the rigid motion; see
    :func:`initial_state`). The fast modes then start almost at rest, with amplitudes
    O((omega_slow/omega_fast)^4) of the deflection, and the difference from the rigid model
    is the O(1/k) of the slow motion.
``"unstretched"``
    Zero deflection and deflection rate. The springs then take up their load suddenly and
    ring at their natural frequencies with amplitudes O(1/k) in deflection, O(k^-1/2) in
    speed.

Integrator choice (``simulation.elastic_method = "auto"``)
----------------------------------------------------------
f_fast is the spectral radius of the right-hand side's Jacobian at the initial state, over
2 pi [Hz] (for light damping: the highest natural frequency of the linearised model).
f_slow = max(|omega0| / 2 pi, 1 / t_end) is the time scale of the run (the rotation, or the
run itself when the block starts from rest). The problem is treated as stiff, and
integrated with Radau (with the analytic Jacobian), when

    f_fast > STIFF_RATIO * f_slow   and   f_fast * output_dt > 1   and   springs quasi-static

i.e. the fastest mode is much faster than the motion of interest, the samples do not
resolve it (so it is not what the user asks to see), and it is not excited by the start.
Otherwise ``simulation.method`` is used (DOP853 by default). With every spring rigid the
model is the rigid engine and always uses ``simulation.method``. The method, f_fast, f_slow
and the reason go into ``summary.json`` under ``solver``.

Longer than 400 lines: the initial state (``initial.springs``, documented above), the method
choice and :func:`simulate_elastic` are one path from a config to a result, and the initial
state's documentation is a third of the length.

Kernel (``simulation.kernel``)
------------------------------
``"auto"`` and ``"compiled"`` integrate with the numba right-hand side and Jacobian of
:mod:`rotcyl.elastic.compiled_rhs` (:mod:`rotcyl.elastic.kernel`); ``"numpy"`` with the
reference :meth:`ElasticModel.rhs_deflection`. The method choice above uses the numpy
Jacobian either way, so both kernels take the same method.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.elastic.kernel import IMPLICIT_METHODS, choose_kernel, solve_compiled
from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.errors import ConfigError, SolverError
from rotcyl.loads import AppliedLoads, reaction_columns
from rotcyl.loads.system import refuse, system_of
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult, sample_times
from rotcyl.rigid.shaking import shaking_from_coordinates
from rotcyl.rigid.solve import MAX_RHS_CALLS, check_revolutions, integrate, require_finite

#: f_fast / f_slow above which an unresolved, unexcited mode makes the run stiff. Measured
#: (rtol 1e-10 and 1e-8, 0.5 s runs of the paper case and of a loaded varying-speed case):
#: DOP853 pays ~f_fast / f_slow steps per revolution for stability, Radau's step is set by
#: the slow motion but costs ~5x more; DOP853 was 4-5x faster at ratios 100-200, Radau 7x
#: faster at 1090 (the steel preset), 3x at 2000 and 40x at 1e4. Break-even lies between.
STIFF_RATIO = 500.0


def rigid_state(model: ElasticModel, phi: float, omega: float) -> tuple[FloatArray, FloatArray]:
    """Coordinates and rates where the rigid engine would be at block angle and speed."""
    cfg = model.config
    r, ig = cfg.geometry.crank_radius, cfg.transmission.gear_ratio
    full_q = {"phi": phi, "theta1": ig * phi, "theta2": phi, "x": 2 * r * math.cos(phi)}
    full_qd = {
        "phi": omega,
        "theta1": ig * omega,
        "theta2": omega,
        "x": -2 * r * math.sin(phi) * omega,
    }
    return (
        np.array([full_q[n] for n in model.names]),
        np.array([full_qd[n] for n in model.names]),
    )


def _rigid_acceleration(
    model: ElasticModel, phi: float, omega: float, alpha: float
) -> tuple[FloatArray, FloatArray]:
    """q'' of the rigid engine at (phi, omega, alpha), and its derivative in alpha."""
    cfg = model.config
    r, ig = cfg.geometry.crank_radius, cfg.transmission.gear_ratio
    acc = {
        "phi": alpha,
        "theta1": ig * alpha,
        "theta2": alpha,
        "x": -2 * r * (math.sin(phi) * alpha + math.cos(phi) * omega**2),
    }
    grad = {"phi": 1.0, "theta1": ig, "theta2": 1.0, "x": -2 * r * math.sin(phi)}
    return np.array([acc[n] for n in model.names]), np.array([grad[n] for n in model.names])


def quasi_static_deflection(
    model: ElasticModel, phi: float, omega: float, relative: FloatArray | None = None
) -> tuple[FloatArray, float]:
    """Deflections that carry the loads at (phi, omega) with a given relative acceleration.

    Unknowns: the deflection of each elastic coordinate and the block acceleration alpha.
    Equations: q''(q_rigid + dq, q'_rigid) = q''_rigid(alpha) + relative, solved by Newton's
    method with the analytic Jacobian (the deflection rates are taken as zero here).

    Parameters
    ----------
    relative : ndarray, optional
        Relative (deflection) acceleration of each coordinate; default zero.

    Returns
    -------
    dq : ndarray
        Deflection of each coordinate (0 for the block angle) [rad or m].
    alpha : float
        Block acceleration [rad/s^2].
    """
    n = model.n
    q_r, qd_r = rigid_state(model, phi, omega)
    extra = np.zeros(n) if relative is None else np.asarray(relative, float)
    z = np.zeros(n)  # [alpha, deflections of coordinates 1..n-1]
    for _ in range(30):
        q = q_r.copy()
        q[1:] += z[1:]
        y = np.concatenate((q, qd_r, [0.0, 0.0]))
        acc = model.accelerations(q, qd_r)
        target, grad = _rigid_acceleration(model, phi, omega, z[0])
        residual = acc - target - extra
        jac = model.jacobian(0.0, y)[n : 2 * n, :n]  # d q'' / d q
        a = np.empty((n, n))
        a[:, 0] = -grad
        a[:, 1:] = jac[:, 1:]
        step = np.linalg.solve(a, -residual)
        z += step
        if np.all(np.abs(step) <= 1e-15 * (np.abs(z) + 1e-300)) or not np.any(residual):
            break
    dq = np.concatenate(([0.0], z[1:]))
    return dq, float(z[0])


def initial_state(model: ElasticModel) -> tuple[FloatArray, FloatArray]:
    """Initial coordinates and rates from ``config.initial`` (see module docstring).

    The quasi-static start follows the slow motion to second order: a first pass finds the
    deflections with zero relative acceleration at t = -h, 0, h along the rigid motion;
    their central differences give the deflection rate and acceleration; a second pass
    solves for the deflections that carry that acceleration. The fast modes then start with
    amplitudes O((omega_slow / omega_fast)^4) of the deflection.
    """
    init = model.config.initial
    phi0, w0 = init.phi_block, init.omega_block
    q, qd = rigid_state(model, phi0, w0)
    if model.n == 1 or init.springs == "unstretched":
        return q, qd
    _, alpha0 = quasi_static_deflection(model, phi0, w0)
    rate = max(abs(w0), abs(alpha0) ** 0.5, 1.0 / model.config.simulation.t_end)
    h = 1e-3 / rate
    times = (-h, 0.0, h)
    states = [(phi0 + t * w0 + 0.5 * t * t * alpha0, w0 + t * alpha0) for t in times]
    first = [quasi_static_deflection(model, p, w)[0] for p, w in states]
    accel = (first[2] - 2 * first[1] + first[0]) / h**2
    second = [quasi_static_deflection(model, p, w, accel)[0] for p, w in states]
    return q + second[1], qd + (second[2] - second[0]) / (2 * h)


def choose_method(
    model: ElasticModel,
    y0: FloatArray,
    requested: str | None = None,
    jacobian: Any = None,
) -> tuple[str, dict[str, Any]]:
    """The integrator for this run and why (see module docstring).

    Returns
    -------
    method : str
        A ``solve_ivp`` method.
    facts : dict
        ``f_fast_hz``, ``f_slow_hz``, ``stiffness_ratio`` and ``reason``.
    """
    cfg = model.config
    sim = cfg.simulation
    eig = np.linalg.eigvals((jacobian or model.jacobian)(0.0, y0))
    f_fast = float(np.max(np.abs(eig))) / (2 * math.pi)
    f_slow = max(abs(cfg.initial.omega_block) / (2 * math.pi), 1.0 / sim.t_end)
    facts: dict[str, Any] = {
        "f_fast_hz": f_fast,
        "f_slow_hz": f_slow,
        "stiffness_ratio": f_fast / f_slow,
        "stiff_ratio_threshold": STIFF_RATIO,
    }
    choice = requested or sim.elastic_method
    if choice != "auto":
        facts["reason"] = "requested" if requested else "simulation.elastic_method"
        return choice, facts
    if model.n == 1:
        facts["reason"] = "every spring rigid: the rigid engine, simulation.method"
        return sim.method, facts
    unresolved = f_fast * sim.output_dt > 1.0
    quiet = cfg.initial.springs == "quasi_static"
    if f_fast > STIFF_RATIO * f_slow and unresolved and quiet:
        facts["reason"] = (
            f"stiff: f_fast = {f_fast:.4g} Hz > {STIFF_RATIO:g} x f_slow = {f_slow:.4g} Hz, "
            f"not resolved by output_dt (f_fast * output_dt = {f_fast * sim.output_dt:.3g} > 1) "
            "and not excited by the quasi-static start"
        )
        return "Radau", facts
    why = []
    if not f_fast > STIFF_RATIO * f_slow:
        why.append(f"f_fast / f_slow = {f_fast / f_slow:.3g} <= {STIFF_RATIO:g}")
    if not unresolved:
        why.append(f"output_dt resolves f_fast (f_fast * output_dt = {f_fast * sim.output_dt:.3g})")
    if not quiet:
        why.append("unstretched start excites the fast modes")
    facts["reason"] = "not stiff: " + "; ".join(why) + "; simulation.method"
    return sim.method, facts


#: Deflection coordinate, stiffness key, and the result columns of each spring.
_SPRING_COLUMNS = {
    "output1_shaft": ("d1", "twist_out1_shaft", "twist_out1_rate", "torque_out1_shaft"),
    "output2_shaft": ("d2", "twist_out2_shaft", "twist_out2_rate", "torque_out2_shaft"),
    "rod": ("dr", "rod_deflection", "rod_deflection_rate", "rod_force"),
}


def _spring_columns(model: ElasticModel, p: FloatArray, pd: FloatArray) -> dict[str, FloatArray]:
    """Deflection, rate and load of each finite spring straight from the deflection states.

    The spring law of the derivation: V = 1/2 k d^2, D = 1/2 b d'^2. Rod: tension k d + b d'
    (positive stretched, x > s); shafts: torque BY the spring ON its output, -(k d + b d').
    """
    cfg = model.config
    out: dict[str, FloatArray] = {}
    elastic = np.zeros_like(p[0])
    for spring in model.variant:
        coord, deflection, rate, load = _SPRING_COLUMNS[spring]
        i = model.deflection_names.index(coord)
        k, b = getattr(cfg.stiffness, spring), getattr(cfg.damping, spring)
        law = k * p[i] + b * pd[i]
        out[deflection], out[rate] = p[i], pd[i]
        out[load] = law if spring == "rod" else -law
        elastic = elastic + 0.5 * k * p[i] ** 2
    out["energy_elastic"] = elastic
    return out


def simulate_elastic(
    config: EngineConfig,
    *,
    method: str | None = None,
    model: ElasticModel | None = None,
    formulation: str = "deflection",
    max_rhs_calls: int = MAX_RHS_CALLS,
    progress: ProgressFn | None = None,
    **solver_options: Any,
) -> SimulationResult:
    """Integrate the elastic engine over ``simulation.t_end``.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration; its finite ``[stiffness]`` values select the coordinates.
    method : str, optional
        ``solve_ivp`` method; default from ``simulation.elastic_method`` (``auto``: the rule
        of the module docstring).
    model : ElasticModel, optional
        A numeric model already bound to ``config``.
    formulation : {"deflection", "absolute"}
        Coordinates the integrator carries: the deflection coordinates p (default; each
        spring's deflection is a state, so its force k d has no cancellation error) or the
        absolute coordinates q of the printed equations (a second formulation, for checks).
    max_rhs_calls : int
        Budget of right-hand-side evaluations [-] (see :func:`rotcyl.rigid.solve.integrate`);
        a run that cannot finish within it is refused before it starts.
    progress : callable, optional
        Handed the fraction of ``simulation.t_end`` simulated [-] (:mod:`rotcyl.progress`).
    **solver_options
        Passed on to ``solve_ivp``.

    Returns
    -------
    SimulationResult
        Model ``"elastic"``, sampled every ``simulation.output_dt``; the base columns,
        then ``theta_out1``, ``theta_out2``, ``piston_sdot``, ``stone_s``, ``rod_deflection``,
        ``rod_force``, ``twist_out1_shaft``, ``torque_out1_shaft``, ``twist_out2_shaft``,
        ``torque_out2_shaft`` and ``energy_elastic``.

    Raises
    ------
    SolverError
        When ``solve_ivp`` fails, its budget is spent, or a state or energy column is not
        finite (overflow).
    """
    if formulation not in ("deflection", "absolute"):
        raise ValueError(f"formulation {formulation!r}: allowed are 'deflection', 'absolute'")
    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with simulation.model = 'elastic': allowed is "
            "simulation.model = 'rigid' (the friction laws act on the rigid mechanism's loads)"
        )
    sim = config.simulation
    system = system_of(config, sim.t_end)
    if system is not None and formulation != "deflection":
        refuse(config, "elastic", "in the absolute formulation", "the deflection formulation")
    if system is not None and config.simulation.kernel == "compiled":
        refuse(config, "elastic", "with simulation.kernel = 'compiled'",
               "simulation.kernel = 'auto' or 'numpy' (its numpy kernel runs them)")
    kernel = "numpy" if system is not None else choose_kernel(config, formulation)
    check_revolutions(config.initial.omega_block, sim.t_end, max_rhs_calls, "elastic run")
    elastic = model if model is not None else ElasticModel(config)
    n = elastic.n
    t_eval = sample_times(sim.t_end, sim.output_dt)
    try:
        q0, qd0 = initial_state(elastic)
        if formulation == "deflection":
            p0, pd0 = elastic.to_deflection(q0, qd0)
            y0 = np.concatenate((p0, pd0, [0.0, 0.0]))
            model_rhs, model_jac = elastic.rhs_deflection, elastic.jacobian_deflection
        else:
            y0 = np.concatenate((q0, qd0, [0.0, 0.0]))
            model_rhs, model_jac = elastic.rhs, elastic.jacobian
        if not np.all(np.isfinite(y0)):
            raise FloatingPointError("non-finite initial state")
        chosen, facts = choose_method(elastic, y0, method, model_jac)
        if system is not None:  # load laws, vehicle, controller (rotcyl.elastic.system_run)
            from rotcyl.elastic.system_run import system_functions

            model_rhs, system_diagnostics = system_functions(elastic, system)
            model_jac = None  # scipy's finite differences for an implicit method
            y0 = np.concatenate((y0, system.initial_states()))
    except (OverflowError, FloatingPointError, ZeroDivisionError, np.linalg.LinAlgError) as exc:
        raise SolverError(
            f"elastic run failed: the initial state or its Jacobian is not finite ({exc}); "
            "the masses, inertias, loads or speeds are beyond double precision: "
            "check the mass.*, load.* and initial.* values"
        ) from None
    if kernel == "compiled":
        states, kernel_facts, model_rhs = solve_compiled(
            elastic,
            chosen,
            t_eval,
            y0,
            sim.rtol,
            sim.atol,
            max_rhs_calls,
            progress,
            **solver_options,
        )
    else:
        options = dict(solver_options)
        if chosen in IMPLICIT_METHODS and model_jac is not None:
            options.setdefault("jac", model_jac)
        sol, wall = integrate(
            model_rhs,
            y0,
            t_eval,
            chosen,
            sim.rtol,
            sim.atol,
            max_rhs_calls,
            progress=progress,
            **options,
        )
        states = sol.y
        kernel_facts = {
            "nfev": int(sol.nfev),
            "njev": int(getattr(sol, "njev", 0) or 0),
            "wall_time_s": wall,
            "kernel": "numpy",
        }

    e_diss, w_ext = states[2 * n], states[2 * n + 1]
    try:
        with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported below
            acc = np.array(
                [model_rhs(t, y)[n : 2 * n] for t, y in zip(t_eval, states.T, strict=True)]
            ).T
            if formulation == "deflection":
                q, qd, qdd = elastic.to_absolute(states[:n], states[n : 2 * n], acc)
            else:
                q, qd, qdd = states[:n], states[n : 2 * n], acc
            obs = elastic.observables(q, qd, qdd)
            energy = elastic.energies(q, qd)
            if formulation == "deflection":
                # the deflections are states: take them, not differences of absolute coordinates
                obs.update(_spring_columns(elastic, states[:n], states[n : 2 * n]))
                energy["elastic"] = obs.pop("energy_elastic")
    except (OverflowError, FloatingPointError, ZeroDivisionError) as exc:
        raise SolverError(
            f"elastic run failed: {type(exc).__name__} in the result columns; the masses, "
            "inertias, loads or speeds are beyond double precision: check the mass.*, "
            "load.* and initial.* values"
        ) from None
    phi, omega, alpha = q[0], qd[0], qdd[0]
    columns = {
        "t": t_eval,
        "phi_block": phi,
        "omega_block": omega,
        "alpha_block": alpha,
        "phi_crank": 2 * phi,
        "omega_crank": 2 * omega,
        "omega_out1": obs["omega_out1"],
        "omega_out2": obs["omega_out2"],
        "piston_s": obs["piston_s"],
        "piston_x": obs["piston_x"],
        "piston_z": obs["piston_z"],
        "piston_vx": obs["piston_vx"],
        "piston_vz": obs["piston_vz"],
        "energy_kinetic": energy["kinetic"],
        "energy_potential": energy["gravity"] + energy["elastic"],
        "energy_dissipated": e_diss,
        "work_external": w_ext,
        "theta_out1": obs["theta_out1"],
        "theta_out2": obs["theta_out2"],
        "piston_sdot": obs["piston_sdot"],
        "stone_s": obs["stone_s"],
        "rod_deflection": obs["rod_deflection"],
        "rod_force": obs["rod_force"],
        "twist_out1_shaft": obs["twist_out1_shaft"],
        "torque_out1_shaft": obs["torque_out1_shaft"],
        "twist_out2_shaft": obs["twist_out2_shaft"],
        "torque_out2_shaft": obs["torque_out2_shaft"],
        "energy_elastic": energy["elastic"],
    }
    columns.update(shaking_from_coordinates(config, elastic.names, q, qd, qdd))
    diag = None
    if system is not None:
        diag = np.array([system_diagnostics(t, y) for t, y in zip(t_eval, states.T, strict=True)])
        system.check_table(diag, t_eval)
        theta2 = q[elastic.names.index("theta2")] if "theta2" in elastic.names else phi
        columns.update(system.columns(diag, states[2 * n + 2 :], theta2))
    if n == 1:  # every spring rigid: the rigid mechanism's reactions (rotcyl.loads)
        if system is None or diag is None:
            columns.update(reaction_columns(config, phi, omega, alpha))
        else:
            drive = AppliedLoads(torque_O=system.applied(diag)["torque_O"])
            reactions = reaction_columns(config, phi, omega, alpha, drive)
            columns.update(system.with_shaft_torques(reactions, diag))
    require_finite(columns, "elastic")
    solver = {
        "method": chosen,
        **facts,
        "rtol": sim.rtol,
        "atol": sim.atol,
        **kernel_facts,
        "coordinates": list(elastic.names),
        "formulation": formulation,
        "finite_springs": list(elastic.variant),
        "initial_springs": config.initial.springs,
        "energy_potential": "gravity + elastic (energy_elastic)",
    }
    return SimulationResult(
        model="elastic", config=config, t=t_eval, columns=columns, solver=solver
    )
