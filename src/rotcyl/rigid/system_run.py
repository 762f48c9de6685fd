"""The rigid engine in a system: load laws, vehicle and controller (:mod:`rotcyl.loads.system`).

State ``[phi, omega, E_diss, W_ext, z_0 .. z_4]``: the rigid run's four and the system's
five (PI integral, work into the laws, electrical energy, work into the vehicle, traction
work). The block acceleration comes from :func:`rotcyl.loads.system_kernel.shaft_1dof`
with N = Q - J'/2 w^2 - V' - c w of the derived model, and W_ext' = (Q + Q_sys) w, so the
energy balance E_kin + E_pot + E_diss - W_ext = E0 of the engine stays exact: the laws and
the vehicle (its inertia included) are external to it.

Kernels (``simulation.kernel``): ``"numpy"`` calls the kernel functions as Python;
``"compiled"`` (and ``"auto"``) compiles the same functions with the derived terms in one
generated module (:func:`compiled_system_module`), whose stepper runs the whole solve.
"""

from __future__ import annotations

import hashlib
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import SYMBOL_TABLE
from rotcyl.config.sections import EngineConfig
from rotcyl.loads import AppliedLoads, reaction_columns
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.system import SystemLoads, kernel_text, njit_kernel_lines, table_1dof
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult
from rotcyl.rigid.numeric import RigidModel

#: The rigid right-hand side with the system, in the stepper's convention.
RHS_SOURCE = """
N_PARAMETERS = {n}


def rhs(t, y, args, out):
    phi = y[0]
    omega = y[1]
    j, dj, v, dv, c, q = terms(phi, args[:N_PARAMETERS], args[N_PARAMETERS:N_PARAMETERS + 5])
    sp = args[N_PARAMETERS + 5:]
    d = np.empty(N_DIAG)
    dz = np.empty(N_STATES)
    n_mech = q - 0.5 * dj * omega * omega - dv - c * omega
    u = actuator(t, omega, omega, y[4], sp, d)
    alpha = shaft_1dof(t, omega, n_mech, j, u, sp, dz, d)
    out[0] = omega
    out[1] = alpha
    out[2] = c * omega * omega
    out[3] = (q + d[D_QSYS]) * omega
    for k in range(N_STATES):
        out[4 + k] = dz[k]
"""


def numpy_rhs(rigid: RigidModel, system: SystemLoads) -> Any:
    """``rhs(t, y)`` of the state above for ``solve_ivp`` (the numpy kernel)."""
    sp = system.sp
    d = np.zeros(sk.N_DIAG)
    dz = np.zeros(sk.N_STATES)

    def rhs(t: float, y: FloatArray) -> list[float]:
        phi, omega = float(y[0]), float(y[1])
        j, dj, _v, dv, c, q = rigid.terms_at(phi)
        n_mech = q - 0.5 * dj * omega * omega - dv - c * omega
        u = sk.actuator(t, omega, omega, float(y[4]), sp, d)
        alpha = sk.shaft_1dof(t, omega, n_mech, j, u, sp, dz, d)
        return [omega, alpha, c * omega * omega, (q + d[sk.D_QSYS]) * omega, *dz.tolist()]

    return rhs


def system_module_text(derivation: dict[str, object]) -> str:
    """The generated module: derived terms, stepper, the system's kernel and its ``rhs``."""
    from rotcyl.rigid import explicit_rk
    from rotcyl.rigid.compiled_solve import kernel_source, njit_lines
    from rotcyl.rigid.compiled_terms import module_text

    return "\n".join(
        [
            module_text(derivation),
            kernel_source(),
            kernel_text(),
            RHS_SOURCE.format(n=len(SYMBOL_TABLE)),
            njit_kernel_lines(),
            njit_lines(("rhs", *explicit_rk.KERNEL)),
            "",
        ]
    )


def compiled_system_module(rigid: RigidModel, args: FloatArray) -> tuple[Any, float]:
    """Load (compiling on first use) the generated rigid-system module; (module, seconds spent)."""
    import time

    from rotcyl.rigid.compiled_solve import load_module, warm_up
    from rotcyl.rigid.numeric import derivation_key

    start = time.perf_counter()
    text = system_module_text(rigid._data)
    digest = hashlib.sha256(text.encode()).hexdigest()[:12]
    module, _ = load_module(f"rigid_system_{derivation_key()}_{digest}_rk.py", text)
    seconds = 0.0
    if not getattr(module, "_rotcyl_warm", False):
        warm_up(module, 4 + sk.N_STATES, args)
        module.table_1dof(
            *(np.zeros(1) for _ in range(4)), np.zeros(1), 1.0, args[len(SYMBOL_TABLE) + 5 :]
        )
        module._rotcyl_warm = True
        seconds = time.perf_counter() - start
    return module, seconds


def simulate_rigid_system(
    config: EngineConfig,
    rigid: RigidModel,
    system: SystemLoads,
    kernel: str,
    method: str,
    t_eval: FloatArray,
    max_rhs_calls: int,
    progress: ProgressFn | None,
    **solver_options: Any,
) -> SimulationResult:
    """The rigid run with the system (called by :func:`rotcyl.rigid.simulate.simulate_rigid`).

    Returns
    -------
    SimulationResult
        The rigid run's columns (phi'' and the output shaft torques with the system in
        them) and the system's (:meth:`rotcyl.loads.system.SystemLoads.columns`).

    Raises
    ------
    SolverError
        As the rigid run.
    ConfigError
        An output speed outside ``load.torque_speed_table`` without extrapolation.
    """
    from rotcyl.rigid.kernel import model_args, solve_module
    from rotcyl.rigid.lazy_run import lazy_rigid_columns, require_finite_blocks
    from rotcyl.rigid.simulate import integrate

    sim = config.simulation
    y0 = [config.initial.phi_block, config.initial.omega_block, 0.0, 0.0]
    y0 += system.initial_states().tolist()
    module = None
    facts: dict[str, Any]
    if kernel == "compiled":
        args = np.concatenate([model_args(rigid), system.sp])
        module, seconds = compiled_system_module(rigid, args)
        y, facts = solve_module(
            module,
            args,
            seconds,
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
            numpy_rhs(rigid, system),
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
    phi, omega, e_diss, w_ext = y[:4]
    z = y[4:]
    terms = rigid.terms(phi)
    n_mech = terms.Q - 0.5 * terms.dJ * omega**2 - terms.dV - terms.c * omega
    diag = table_1dof(system, t_eval, omega, n_mech, terms.J, z[sk.Z_PI], True, module)
    system.check_table(diag, t_eval)
    alpha = diag[:, sk.D_ALPHA].copy()
    drive = AppliedLoads(torque_O=system.applied(diag)["torque_O"])
    reactions = system.with_shaft_torques(reaction_columns(config, phi, omega, alpha, drive), diag)
    columns = lazy_rigid_columns(
        config,
        rigid,
        t_eval,
        phi,
        omega,
        e_diss,
        w_ext,
        alpha=alpha,
        reactions=reactions,
        extra=system.columns(diag, z, phi),
    )
    require_finite_blocks(columns, "rigid")
    return SimulationResult(
        model="rigid",
        config=config,
        t=t_eval,
        columns=columns,
        solver={"method": method, "rtol": sim.rtol, "atol": sim.atol, **facts, "system": True},
    )
