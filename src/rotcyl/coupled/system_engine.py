"""The rigid pneumatic engine in a system: load laws, vehicle and controller.

:class:`~rotcyl.coupled.engine.PneumaticEngine` appends the system's five states
(:mod:`rotcyl.loads.system_kernel`) after its own and calls the kernel's functions in its
numpy ``evaluate``; this module holds the rest:

* :class:`SystemAir`, the compiled kernel of such an engine: one generated module (the
  air module of :mod:`rotcyl.coupled.air_module`, the system kernel's source and the
  entry points of :data:`ENTRY_SOURCE`). An entry point sets the controller's actuator in
  a copy of the packed floats (``fp``: the regulator's set pressure, the supply pressure
  throttled from the constant supply, or the cut-off angle), lets the air kernel
  (:func:`rotcyl.coupled.compiled_air.engine_rhs`, unchanged) compute the air and the
  engine alone, and then redoes the shaft's equation with the system: the same
  expressions, in the same order, as the numpy ``evaluate``
  (:func:`~rotcyl.loads.system_kernel.shaft_1dof` in the free mode,
  :func:`~rotcyl.loads.system_kernel.force_1dof` held or prescribed), so the two kernels
  agree to rounding;
* :func:`speed_error_event`, the terminal event of a range run (the measured speed
  further from its set point than the tolerance, once a grace time has passed).
"""

from __future__ import annotations

import hashlib
import time
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.coupled.air_pack import CompiledAir, pack
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.system import kernel_text, njit_kernel_lines

#: The entry points of the system's air module (numba), after the air module and the
#: system kernel's text.
ENTRY_SOURCE = '''
from rotcyl.coupled.compiled_air import engine_rhs as _engine_rhs
from rotcyl.coupled.compiled_air import gas_temperature_ph as _gas_temperature_ph
from rotcyl.coupled.compiled_air import D_ALPHA as AIR_D_ALPHA
from rotcyl.coupled.compiled_air import D_HOLD as AIR_D_HOLD
from rotcyl.coupled.compiled_air import D_NET as AIR_D_NET
from rotcyl.coupled.compiled_air import D_QP as AIR_D_QP
from rotcyl.coupled.compiled_air import D_LEAK as AIR_D_LEAK
from rotcyl.coupled.compiled_air import F_ADM1 as AIR_F_ADM1
from rotcyl.coupled.compiled_air import F_HS as AIR_F_HS
from rotcyl.coupled.compiled_air import F_PS as AIR_F_PS
from rotcyl.coupled.compiled_air import F_TANK_REG as AIR_F_TANK_REG
from rotcyl.coupled.compiled_air import F_TS as AIR_F_TS
from rotcyl.coupled.compiled_air import FREE as AIR_FREE
from rotcyl.coupled.compiled_air import HELD as AIR_HELD
from rotcyl.coupled.compiled_air import I_NGAP as AIR_I_NGAP
from rotcyl.coupled.compiled_air import I_OFFSET as AIR_I_OFFSET
from rotcyl.coupled.compiled_air import I_TANK as AIR_I_TANK


@numba.njit(cache=True)
def sys_eval(t, y, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy, aux, diag, sd):
    """dy/dt of the unscaled state y (engine and system) at time t; sd: the system's diagnostics."""
    phi = y[0]
    omega = 0.0 if mode == AIR_HELD else y[1]
    r0 = rig(phi, p, u)
    act = actuator(t, omega, omega, y[base], sp, sd)
    fp2 = fp
    if sp[CTRL] == CTRL_PRESSURE:
        fp2 = fp.copy()
        if ip[AIR_I_TANK] != 0:
            fp2[AIR_F_TANK_REG] = act
        else:
            p_s = min(act, fp[AIR_F_PS])
            if p_s < fp[AIR_F_PS]:
                fp2[AIR_F_TS] = _gas_temperature_ph(p_s, fp[AIR_F_HS], fp[AIR_F_TS], fp, gp)
            fp2[AIR_F_PS] = p_s
    elif sp[CTRL] == CTRL_CUTOFF:
        fp2 = fp.copy()
        fp2[AIR_F_ADM1] = act
    # the air and the engine alone; the shaft's equation is then redone with the system
    _engine_rhs(y, mode, r0, fp2, ip, elem, enodes, gapf, gapi, gp, dy, aux, diag)
    j, dj, dv, c, q_mech = r0[0], r0[1], r0[3], r0[4], r0[5]
    q_pneu = diag[AIR_D_QP]
    dz = np.empty(N_STATES)
    w_ext = ip[AIR_I_OFFSET] + 15
    if mode == AIR_FREE:
        n_mech = q_mech + q_pneu - 0.5 * dj * omega**2 - dv - c * omega
        alpha = shaft_1dof(t, omega, n_mech, j, act, sp, dz, sd)
        dy[1] = alpha
        dy[w_ext] = (q_mech + q_pneu + sd[D_QSYS] + 0.0) * omega
        diag[AIR_D_ALPHA] = alpha
    else:
        q_sys = force_1dof(t, omega, 0.0, act, sp, dz, sd)
        hold = 0.5 * dj * omega**2 + dv + c * omega - q_mech - q_pneu - 0.0 - q_sys
        dy[w_ext] = (q_mech + q_pneu + q_sys + hold) * omega
        diag[AIR_D_HOLD] = hold
    aux[0] = q_mech + q_pneu - dv + sd[D_QREST]
    diag[AIR_D_NET] = aux[0]
    for k in range(N_STATES):
        dy[base + k] = dz[k]


@numba.njit(cache=True)
def sys_scaled(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base):
    """(dz/dt, aux) at the scaled state z."""
    dy = np.empty(z.size)
    aux = np.empty(4)
    diag = np.empty(AIR_D_LEAK + ip[AIR_I_NGAP])
    sd = np.empty(N_DIAG)
    sys_eval(t, z * scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy, aux,
             diag, sd)
    return dy / scale, aux


@numba.njit(cache=True)
def sys_rhs(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base):
    """dz/dt of the scaled state z."""
    return sys_scaled(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)[0]


@numba.njit(cache=True)
def sys_aux(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base):
    """Net torque at rest [N m], tank pressure [Pa], lowest T [K] and p [Pa] at z (events)."""
    return sys_scaled(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)[1]


@numba.njit(cache=True)
def sys_jac(t, z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base):
    """Forward-difference Jacobian over the dynamic columns (the numpy path's steps)."""
    n = z.size
    f0 = sys_rhs(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)
    out = np.zeros((n, n))
    for j in dynamic:
        step = 1.5e-8 * max(abs(z[j]), 1e-6)
        zj = z.copy()
        zj[j] += step
        fj = sys_rhs(t, zj, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)
        for i in range(n):
            out[i, j] = (fj[i] - f0[i]) / step
    return out


@numba.njit(cache=True)
def sys_diagnostics(ts, ys, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base):
    """The air kernel's and the system's diagnostics at many unscaled states, a row each."""
    n = ys.shape[0]
    out = np.zeros((n, AIR_D_LEAK + ip[AIR_I_NGAP]))
    system = np.zeros((n, N_DIAG))
    dy = np.empty(ys.shape[1])
    aux = np.empty(4)
    for k in range(n):
        sys_eval(ts[k], ys[k], mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy,
                 aux, out[k], system[k])
    return out, system
'''


def system_air_text(derivation: dict[str, object]) -> str:
    """The source of the generated system air module for ``derivation``."""
    from rotcyl.coupled.air_module import air_module_text

    return "\n".join(
        [air_module_text(derivation), kernel_text(), njit_kernel_lines(), ENTRY_SOURCE, ""]
    )


class SystemAir(CompiledAir):
    """The compiled right-hand side of a rigid pneumatic engine with a system.

    The methods of :class:`~rotcyl.coupled.air_pack.CompiledAir`, on the entry points of
    :data:`ENTRY_SOURCE`; each takes the time (the laws and the profile depend on it).
    """

    def __init__(self, engine: Any) -> None:  # noqa: D107 - the class docstring says it
        start = time.perf_counter()
        from rotcyl.coupled import compiled_air as ca
        from rotcyl.rigid.compiled_solve import load_module
        from rotcyl.rigid.compiled_terms import parameters, unbalance_vector
        from rotcyl.rigid.numeric import derivation_key, load_derivation

        self._ca = ca
        data = getattr(engine.rigid, "_data", None)
        text = system_air_text(data if data is not None else load_derivation())
        digest = hashlib.sha256(text.encode()).hexdigest()[:12]
        module, _ = load_module(f"air_system_{derivation_key()}_{digest}_jit.py", text)
        self._module = module
        self.p, self.u = parameters(engine.config), unbalance_vector(engine.config)
        self.packed = pack(engine)
        self.scale = np.ascontiguousarray(engine.scale, dtype=float)
        self._args = self.packed.args()
        sp = np.ascontiguousarray(engine.system.sp, dtype=float)
        self._tail = (self.p, self.u, *self._args, sp, int(engine.sys_base))
        z = engine.initial_state(0.3, 1.0) / self.scale
        for mode in range(3):  # compile (or load) now, not inside a solve
            self.rhs(z, mode)
            self.jac(z, mode, np.arange(z.size, dtype=np.int64))
            self.aux(z, mode)
        module.sys_diagnostics(
            np.zeros(1), np.ascontiguousarray(z[None, :] * self.scale), 0, *self._tail
        )
        self.compile_seconds = time.perf_counter() - start

    def solver_functions(self, mode: int, dynamic: np.ndarray) -> tuple[Any, Any]:
        """``fun(t, z)`` and ``jac(t, z)`` in ``mode`` for scipy's solvers."""
        f_rhs, f_jac = self._module.sys_rhs, self._module.sys_jac
        scale, tail = self.scale, self._tail

        def fun(t: float, z: FloatArray) -> FloatArray:
            return f_rhs(float(t), z, scale, mode, *tail)

        def jac(t: float, z: FloatArray) -> FloatArray:
            return f_jac(float(t), z, scale, mode, dynamic, *tail)

        return fun, jac

    def rhs(self, z: FloatArray, mode: int, t: float = 0.0) -> FloatArray:
        """dz/dt of the scaled state ``z`` at time ``t`` [s]."""
        return self._module.sys_rhs(float(t), z, self.scale, mode, *self._tail)

    def aux(self, z: FloatArray, mode: int, t: float = 0.0) -> FloatArray:
        """Net torque at rest [N m] and tank pressure [Pa] at ``z`` and time ``t`` [s]."""
        return self._module.sys_aux(float(t), z, self.scale, mode, *self._tail)

    def jac(self, z: FloatArray, mode: int, dynamic: np.ndarray, t: float = 0.0) -> FloatArray:
        """Forward-difference Jacobian of :meth:`rhs` over the ``dynamic`` columns."""
        return self._module.sys_jac(float(t), z, self.scale, mode, dynamic, *self._tail)

    def diagnostics(
        self,
        y: FloatArray,
        mode: int,
        gap_names: tuple[str, ...],
        t: FloatArray | None = None,
    ) -> dict[str, FloatArray]:
        """The diagnostics of :meth:`CompiledAir.diagnostics` and the system's (key ``system``)."""
        ys = np.ascontiguousarray(y.T, dtype=float)
        ts = np.zeros(ys.shape[0]) if t is None else np.ascontiguousarray(t, dtype=float)
        table, system = self._module.sys_diagnostics(ts, ys, mode, *self._tail)
        out = self.fields_of(table, gap_names)
        out["system"] = system
        return out


def system_scale(engine: Any) -> FloatArray:
    """Scales of the system's states: the actuator's span for the integral, E_ref for the work."""
    ctl = engine.config.control
    span = 1.0 if ctl is None else ctl.actuator_max - ctl.actuator_min
    return np.array([span] + [engine.drive.e_ref] * (sk.N_STATES - 1))


def speed_error_event(engine: Any) -> Any:
    """The terminal event: |set speed - measured speed| reaches ``engine.speed_tolerance``.

    ``engine.speed_grace(t)`` is True while the error is not judged (the start, and the
    settling after a step of the profile); the event function is then the tolerance
    itself, so a run that is still outside the band when the grace ends stops there.
    """
    sp, scale = engine.system.sp, engine.scale
    tol = float(engine.speed_tolerance)
    grace = engine.speed_grace

    def ev(t: float, z: FloatArray) -> float:
        if grace(t):
            return tol
        omega = float(z[1] * scale[1])
        error = sk.set_speed(t, sp) - sk.measured_speed(omega, omega, sp)
        return tol - abs(error)

    ev.direction = -1.0  # type: ignore[attr-defined]
    return ev
