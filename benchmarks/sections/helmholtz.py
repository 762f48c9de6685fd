"""The compiled Helmholtz equation of air (``rotcyl.air.helmholtz``) against CoolProp.

Per call, warm: side A is one numba function looping over 1e5 calls (1000 gas states,
100 passes) of :func:`~rotcyl.air.helmholtz.state` or
:func:`~rotcyl.air.helmholtz.temperature_ph`; side B is CoolProp's Python
``AbstractState.update`` over the same 1000 states, with the outputs the numpy air path
reads (``DmassT_INPUTS`` + p, u, h, c_v, (∂u/∂ρ)_T; ``HmassP_INPUTS`` + T). Errors:
max relative difference from CoolProp's DmassT state (state; CoolProp's error is 0 by
definition), and from the T of CoolProp's PT flash that gave h (the flash; both sides).
"""

from __future__ import annotations

import math

import numpy as np
from timing import Row, finish, interleave, print_row

from sections.common import Context

N_STATES = 1000
PASSES = 100


def _gas_states(cp, air) -> tuple[np.ndarray, np.ndarray]:
    """Random single-phase (ρ [kg/m^3], T [K]), ρ log-uniform 1e-2..300, T 120..600 K."""
    rng = np.random.default_rng(5)
    rho, temp = [], []
    bad = (cp.iphase_twophase, cp.iphase_liquid, cp.iphase_critical_point)
    while len(rho) < N_STATES:
        r, t = math.exp(rng.uniform(math.log(1e-2), math.log(300.0))), rng.uniform(120.0, 600.0)
        try:
            air.update(cp.DmassT_INPUTS, r, t)
            air.update(cp.PT_INPUTS, air.p(), t)
        except ValueError:
            continue
        if air.phase() not in bad:
            rho.append(r)
            temp.append(t)
    return np.array(rho), np.array(temp)


def run(ctx: Context) -> None:
    """Two rows: state(ρ, T) and temperature_ph, per call, numba vs CoolProp."""
    import CoolProp.CoolProp as cp
    import numba

    from rotcyl.air import helmholtz as hz

    print("helmholtz: compiled Helmholtz equation vs CoolProp's AbstractState, per call",
          flush=True)
    hp = hz.coefficients()
    air = cp.AbstractState("HEOS", "Air")
    rho, temp = _gas_states(cp, air)
    ref = np.empty((N_STATES, 5))
    p = np.empty(N_STATES)
    h = np.empty(N_STATES)
    for i in range(N_STATES):
        air.update(cp.DmassT_INPUTS, rho[i], temp[i])
        ref[i] = (air.p(), air.umass(), air.hmass(), air.cvmass(),
                  air.first_partial_deriv(cp.iUmass, cp.iDmass, cp.iT))
        p[i] = air.p()
        air.update(cp.PT_INPUTS, p[i], temp[i])
        h[i] = air.hmass()

    @numba.njit
    def states_loop(rho, temp, hp, passes):
        out = np.empty((rho.size, 5))
        for _ in range(passes):
            for i in range(rho.size):
                out[i] = hz.state(rho[i], temp[i], hp)
        return out

    @numba.njit
    def flash_loop(p, h, temp, hp, passes):
        out = np.empty(p.size)
        for _ in range(passes):
            for i in range(p.size):
                out[i] = hz.temperature_ph(p[i], h[i], hp, 1.1 * temp[i])
        return out

    def coolprop_states():
        out = np.empty((N_STATES, 5))
        for i in range(N_STATES):
            air.update(cp.DmassT_INPUTS, rho[i], temp[i])
            out[i] = (air.p(), air.umass(), air.hmass(), air.cvmass(),
                      air.first_partial_deriv(cp.iUmass, cp.iDmass, cp.iT))
        return out

    def coolprop_flash():
        out = np.empty(N_STATES)
        for i in range(N_STATES):
            air.update(cp.HmassP_INPUTS, h[i], p[i])
            out[i] = air.T()
        return out

    scale = np.abs(ref)
    scale[:, 1:3] = np.maximum(scale[:, 1:3], (ref[:, 3] * temp)[:, None])
    sides = [
        ("state(rho, T)", "DmassT_INPUTS + p, u, h, cv, du/drho",
         lambda: states_loop(rho, temp, hp, PASSES), N_STATES * PASSES,
         coolprop_states, N_STATES,
         lambda out: float(np.max(np.abs(out - ref) / scale)), 0.0,
         "max relative difference from CoolProp's DmassT (u, h over max(|u|, cv T))"),
        ("temperature_ph(p, h)", "HmassP_INPUTS + T",
         lambda: flash_loop(p, h, temp, hp, PASSES), N_STATES * PASSES,
         coolprop_flash, N_STATES,
         lambda out: float(np.max(np.abs(out / temp - 1.0))), None,
         "max |T/T_true - 1|, T_true the T of CoolProp's PT flash that gave h"),
    ]
    for name, b_what, a_fn, a_calls, b_fn, b_calls, error, b_error, kind in sides:
        timings = interleave(a_fn, b_fn, ctx.repeats)  # warm: one untimed call each first
        row = Row("helmholtz", f"air {name}, per call", "numba loop (rotcyl.air.helmholtz)",
                  f"CoolProp Python {b_what}", unit="us/call", error_kind=kind)
        row.a_times = [t / a_calls * 1e6 for t in timings.a]
        row.b_times = [t / b_calls * 1e6 for t in timings.b]
        row.a_error = error(timings.a_out)
        row.b_error = error(timings.b_out) if b_error is None else b_error
        row.note = (f"A: {a_calls} calls in one njit loop; B: {b_calls} Python calls; "
                    "ratio = per-call B / A")
        print_row(finish(row))
        ctx.rows.append(row)
