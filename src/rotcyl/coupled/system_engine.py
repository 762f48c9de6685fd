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
* the compiled hooks of the events (:data:`STEPPER_HOOKS`), a range run's speed error
  among them (:func:`rotcyl.coupled.events.speed_error_event` in Python).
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
def sys_eval(t, y, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy, aux, diag, sd,
             memo):
    """dy/dt of the unscaled state y (engine and system) at time t; sd: the system's diagnostics,
    memo: the tank regulator flash's start (empty: none; _engine_rhs)."""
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
                fp2[AIR_F_TS] = _gas_temperature_ph(p_s, fp[AIR_F_HS], fp[AIR_F_TS], fp, gp,
                                                    np.zeros(0))
            fp2[AIR_F_PS] = p_s
    elif sp[CTRL] == CTRL_CUTOFF:
        fp2 = fp.copy()
        fp2[AIR_F_ADM1] = act
    # the air and the engine alone; the shaft's equation is then redone with the system
    _engine_rhs(y, mode, r0, fp2, ip, elem, enodes, gapf, gapi, gp, dy, aux, diag, memo)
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
             diag, sd, np.zeros(0))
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
    memo = np.zeros(2)  # each sample's regulator flash starts from the one before
    for k in range(n):
        sys_eval(ts[k], ys[k], mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy,
                 aux, out[k], system[k], memo)
    return out, system
'''

#: The compiled stepper's hooks (:mod:`rotcyl.coupled.implicit_bdf`) on the system's
#: entry points, as :data:`rotcyl.coupled.air_module.STEPPER_HOOKS` are on the air
#: kernel's: ``args`` is ``(scale, mode, dynamic, codes, limits, p, u, fp, ip, elem,
#: enodes, gapf, gapi, gp, sp, base, y, dy, diag, last_aux, last_z, memo, sd, last_t)``,
#: ``sd`` the system's diagnostics (scratch) and ``last_t`` the time of the latest
#: right-hand side (the system depends on time).
STEPPER_HOOKS = '''
import math

#: As rotcyl.coupled.air_module.STEPPER_HOOKS: the state of the latest right-hand side
#: stands for an event check's within NEAR_STATE (at the same time), where its coldest air
#: is warmer than the condensing limit by GAS_MARGIN.
NEAR_STATE = 1e-6
GAS_MARGIN = 1e-3


@numba.njit(cache=True)
def ode_rhs(t, z, args, out):
    \"\"\"dz/dt of the scaled state z at time t into out; its state and events kept in args.\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    sp, base, y, dy, diag, last_aux, last_z, memo, sd, last_t = args[14:]
    for i in range(z.size):
        y[i] = z[i] * scale[i]
    sys_eval(t, y, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base, dy, last_aux,
             diag, sd, memo)
    for i in range(z.size):
        out[i] = dy[i] / scale[i]
        last_z[i] = z[i]
    last_t[0] = t


@numba.njit(cache=True)
def ode_jac(t, z, args, out):
    \"\"\"The forward-difference Jacobian of the system's right-hand side into out.\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    sp, base = args[14], args[15]
    j = sys_jac(t, z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)
    for i in range(out.shape[0]):
        for k in range(out.shape[1]):
            out[i, k] = j[i, k]


@numba.njit(cache=True)
def _near_last(t, z, dynamic, last_z, last_t):
    \"\"\"Whether the latest right-hand side was at t (t < 0: any time) and within NEAR_STATE
    of z.\"\"\"
    if t >= 0.0 and last_t[0] != t:
        return False
    for j in dynamic:
        if not abs(last_z[j] - z[j]) <= NEAR_STATE * max(abs(z[j]), 1.0):
            return False
    return True


@numba.njit(cache=True)
def _in_grace(t, limits):
    \"\"\"Whether the speed error is not judged at t (rotcyl.coupled.events.SpeedGrace):
    limits[4:] are the grace [s], the period [s], the step count and the step times [s].\"\"\"
    grace, period = limits[4], limits[5]
    if t < grace:
        return True
    local = t if period <= 0.0 else t % period
    for i in range(int(limits[6])):
        if 0.0 <= local - limits[7 + i] < grace:
            return True
    return False


@numba.njit(cache=True)
def ode_events(t, z, args, g):
    \"\"\"The events at (t, z) into g, as rotcyl.coupled.air_module.STEPPER_HOOKS's: 0 stall,
    1 release, 2 depleted, 3 gas range (NaN: CoolProp's phase test, in Python), and 4 the
    speed error of a range run (rotcyl.coupled.events.speed_error_event's value:
    the band limits[3] less |set - measured speed|, the band itself in the grace).\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    sp, base = args[14], args[15]
    last_aux, last_z, last_t = args[19], args[20], args[23]
    for k in range(codes.size):
        code = codes[k]
        if code == 0:
            g[k] = z[1] * scale[1]
        elif code == 1:
            a = sys_aux(t, z, scale, 1, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)
            g[k] = a[0] - limits[0]
        elif code == 4:
            if _in_grace(t, limits):
                g[k] = limits[3]
            else:
                omega = z[1] * scale[1]
                g[k] = limits[3] - abs(set_speed(t, sp) - measured_speed(omega, omega, sp))
        elif code == 2:
            # the tank pressure is the tank state's alone (at any time): the latest
            # right-hand side's where its sign is certain, else the pressure at z
            if _near_last(-1.0, z, dynamic, last_z, last_t) and (
                abs(last_aux[1] - limits[1]) > GAS_MARGIN * limits[1]
            ):
                g[k] = last_aux[1] - limits[1]
            else:
                g[k] = _tank_pressure(z, scale, fp, ip, gp) - limits[1]
        else:
            if (
                _near_last(t, z, dynamic, last_z, last_t)
                and last_aux[2] > limits[2] * (1.0 + GAS_MARGIN)
                and last_aux[3] > 0.0
            ):
                g[k] = 1.0
                continue
            a = sys_aux(t, z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp, sp, base)
            g[k] = 1.0 if (a[2] > limits[2] and a[3] > 0.0) else math.nan
'''


def system_air_text(derivation: dict[str, object]) -> str:
    """The source of the generated system air module for ``derivation``."""
    from rotcyl.coupled.air_module import air_module_text

    return "\n".join(
        [
            air_module_text(derivation, hooks=STEPPER_HOOKS),
            kernel_text(),
            njit_kernel_lines(),
            ENTRY_SOURCE,
            "",
        ]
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
        self._warm_state = z
        self._stepper_loaded = False
        for mode in range(3):  # compile (or load) now, not inside a solve
            self.rhs(z, mode)
            self.jac(z, mode, np.arange(z.size, dtype=np.int64))
            self.aux(z, mode)
        module.sys_diagnostics(
            np.zeros(1), np.ascontiguousarray(z[None, :] * self.scale), 0, *self._tail
        )
        self.compile_seconds = time.perf_counter() - start

    def event_table(self) -> tuple[dict[str, int], dict[str, float]]:
        """The air kernel's events and a range run's speed error (code 4, falling)."""
        codes, signs = super().event_table()
        return {**codes, "speed_error": 4}, {**signs, "speed_error": -1.0}

    def stepper_scratch(self) -> tuple[FloatArray, ...]:
        """The hooks' scratch (:data:`STEPPER_HOOKS`): the air kernel's, the system's
        diagnostics and the time of the latest right-hand side."""
        return (*super().stepper_scratch(), np.zeros(sk.N_DIAG), np.full(1, np.nan))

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
