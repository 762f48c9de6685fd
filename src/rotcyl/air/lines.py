"""Supply and exhaust lines: fixed volumes between the valve and the regulator or ambient.

Exhaust line. The exhaust ports (and the leakage into the exhaust) discharge into one
volume V_e, the manifold, line and muffler, which discharges to ambient through the
muffler, an ISO 6358 element (C_m, b_m). Its air (m_e, T_e) obeys the balances of a
rigid open volume (no work, adiabatic)::

    dm/dt = Σ ṁ_in - Σ ṁ_out
    dT/dt = [Σ ṁ h* - (dm/dt) u - m (∂u/∂ρ)_T (dm/dt)/V] / (m c_v)

so the back-pressure p_e rises with the air flow. At a constant inflow ṁ of
temperature T_e the line settles where the muffler passes ṁ: choked
(p_a/p_e <= b_m), p_e = ṁ sqrt(T_e/T0) / (C_m ρ0).

Supply line. The regulator feeds a line volume V_s through its outlet and the line,
one ISO 6358 element (C_l, b_l), and the valve draws from that volume (p_valve_inlet).
The regulator's flow characteristic is a linear droop: its outlet pressure is
p_r = p_set - d ṁ_r at the flow ṁ_r through it, so ṁ_r solves::

    ṁ_r = ṁ_ISO(p_set - d ṁ_r, T_set -> p_s, T_s)

solved here by a safeguarded Newton iteration (the right side falls as ṁ_r grows: one
root in [0, ṁ_ISO(p_set)]). The regulator is non-relieving: no flow back through it
(ṁ_r = 0 while the line is at or above the set point).
"""

from __future__ import annotations

import math

import numpy as np

from rotcyl.air import flow
from rotcyl.air.gas import GasState
from rotcyl.arrays import FloatArray


def volume_temperature_rate(
    mass: FloatArray,
    volume: float | FloatArray,
    volume_rate: float | FloatArray,
    gas: GasState,
    mass_in: FloatArray,
    enthalpy_in: FloatArray,
    heat_in: float | FloatArray,
) -> FloatArray:
    """dT/dt of an open volume from its net mass, enthalpy and heat inflows.

    Parameters
    ----------
    mass : ndarray
        Air mass [kg].
    volume, volume_rate : float or ndarray
        V [m^3] and dV/dt [m^3/s].
    gas : GasState
        Properties at ρ = m/V and T.
    mass_in, enthalpy_in : ndarray
        Net mass [kg/s] and enthalpy [W] flowing in.
    heat_in : float or ndarray
        Heat into the air [W].

    Returns
    -------
    ndarray
        dT/dt [K/s] (the balance of :mod:`rotcyl.air.chamber`, with the work p dV/dt).
    """
    du_total = enthalpy_in + heat_in - gas.p * volume_rate
    drho = (mass_in - mass / volume * volume_rate) / volume
    return (du_total - mass_in * gas.u - mass * gas.dudrho * drho) / (mass * gas.cv)


def _iso_forward(
    p_up: float, t_up: float, p_down: float, conductance: float, b: float, coeffs: tuple
) -> tuple[float, float]:
    """ISO 6358 forward flow [kg/s] and its derivative in p_up [kg/(s Pa)] (p_up >= p_down)."""
    a, c, y_l = (float(np.asarray(v)) for v in coeffs)
    k = conductance * flow.RHO_REF * math.sqrt(flow.T_REF / t_up)
    r = p_down / p_up
    y = (1.0 - r) / (1.0 - b)
    if y >= 1.0:
        psi, dpsi_dy = 1.0, 0.0
    elif y < y_l:
        psi, dpsi_dy = (a + c * y * y) * y, a + 3.0 * c * y * y
    else:
        psi = math.sqrt(y * (2.0 - y))
        dpsi_dy = (1.0 - y) / psi
    # dψ/dp_u = dψ/dy dy/dr dr/dp_u = dψ/dy (-1/(1-b)) (-r/p_u)
    dpsi = dpsi_dy * r / ((1.0 - b) * p_up)
    return k * p_up * psi, k * (psi + p_up * dpsi)


def regulator_flow(
    p_set: float,
    t_set: float,
    p_line: float,
    droop: float,
    conductance: float,
    critical_ratio: float,
    coefficients: tuple,
) -> tuple[float, float]:
    """Flow through a drooping, non-relieving regulator into the supply line.

    Parameters
    ----------
    p_set, t_set : float
        Set (zero-flow outlet) pressure [Pa] and the temperature of the air [K].
    p_line : float
        Pressure in the supply line [Pa].
    droop : float
        d in p_r = p_set - d ṁ [Pa s/kg].
    conductance, critical_ratio : float
        ISO 6358 C [m^3/(s Pa)] and b [-] of the regulator outlet and line.
    coefficients : tuple
        ``flow.laminar_coefficients(critical_ratio)``.

    Returns
    -------
    mdot, p_outlet : float
        Flow into the line [kg/s] (>= 0) and the regulator's outlet pressure [Pa].
    """
    if not p_set > p_line:
        return 0.0, p_set
    hi, _ = _iso_forward(p_set, t_set, p_line, conductance, critical_ratio, coefficients)
    if droop == 0.0:
        return hi, p_set
    lo, m = 0.0, hi
    for _ in range(60):
        p_r = p_set - droop * m
        if p_r <= p_line:
            g, dg = m, 1.0
        else:
            f, df = _iso_forward(p_r, t_set, p_line, conductance, critical_ratio, coefficients)
            g, dg = m - f, 1.0 + droop * df
        if g > 0.0:
            hi = m
        else:
            lo = m
        step = m - g / dg
        new = step if lo < step < hi else 0.5 * (lo + hi)
        if abs(new - m) <= 1e-14 * max(hi, 1e-300):
            m = new
            break
        m = new
    return m, p_set - droop * m
