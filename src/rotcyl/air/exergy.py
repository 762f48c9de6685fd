"""Exergy of air relative to the dead state (p0, T0): flowing air and air held in a tank.

The dead state is the ambient, p0 = ``pneumatics.ambient_pressure`` and
T0 = ``pneumatics.ambient_temperature``. With h, u, s and v = 1/ρ from the gas model in
use (:mod:`rotcyl.air.gas`, ideal or CoolProp)::

    ψ = (h - h0) - T0 (s - s0)                          flow exergy [J/kg]
    φ = (u - u0) + p0 (v - v0) - T0 (s - s0)            closed-system exergy [J/kg]

ψ is the most work a steady stream of air can deliver on its way to the dead state
with heat exchanged only with the ambient; φ is the most work the air held in a rigid
vessel can deliver (less the work on the atmosphere). Both are >= 0 and vanish at the
dead state. For the calorically perfect ideal gas (R, c_p, c_v constant)::

    ψ = R T0 ln(p/p0) + c_p [(T - T0) - T0 ln(T/T0)]
    φ = c_v (T - T0) + p0 R (T/p - T0/p0) - T0 [c_p ln(T/T0) - R ln(p/p0)]

and at T = T0 a tank of volume V at pressure p holds m φ = p0 V [r ln r - r + 1],
r = p/p0 (the isothermal tank exergy of :func:`rotcyl.studies.tank.balance.isothermal_exergy`).
"""

from __future__ import annotations

import math

from rotcyl.air.gas import CoolPropAir, IdealGas

Gas = IdealGas | CoolPropAir


def flow_exergy(
    gas: Gas,
    pressure: float,
    temperature: float,
    ambient_pressure: float,
    ambient_temperature: float,
) -> float:
    """Specific flow exergy ψ = h - h0 - T0 (s - s0) of air at (p, T) [J/kg].

    Parameters
    ----------
    gas : IdealGas or CoolPropAir
        Equation of state.
    pressure, temperature : float
        State of the stream [Pa], [K].
    ambient_pressure, ambient_temperature : float
        Dead state p0 [Pa], T0 [K].
    """
    rho = float(gas.density(pressure, temperature))
    rho0 = float(gas.density(ambient_pressure, ambient_temperature))
    dh = float(gas.enthalpy(pressure, temperature)) - float(
        gas.enthalpy(ambient_pressure, ambient_temperature)
    )
    ds = float(gas.entropy(rho, temperature)) - float(gas.entropy(rho0, ambient_temperature))
    return dh - ambient_temperature * ds


def closed_exergy(
    gas: Gas,
    density: float,
    temperature: float,
    ambient_pressure: float,
    ambient_temperature: float,
) -> float:
    """Specific closed-system exergy φ = u - u0 + p0 (v - v0) - T0 (s - s0) of air at (ρ, T) [J/kg].

    Parameters
    ----------
    gas : IdealGas or CoolPropAir
        Equation of state.
    density, temperature : float
        State of the held air [kg/m^3], [K].
    ambient_pressure, ambient_temperature : float
        Dead state p0 [Pa], T0 [K].
    """
    rho0 = float(gas.density(ambient_pressure, ambient_temperature))
    u = float(gas.state(density, temperature).u)
    u0 = float(gas.state(rho0, ambient_temperature).u)
    ds = float(gas.entropy(density, temperature)) - float(gas.entropy(rho0, ambient_temperature))
    dv = 1.0 / density - 1.0 / rho0
    return (u - u0) + ambient_pressure * dv - ambient_temperature * ds


def ideal_flow_exergy(
    gas: IdealGas,
    pressure: float,
    temperature: float,
    ambient_pressure: float,
    ambient_temperature: float,
) -> float:
    """ψ = R T0 ln(p/p0) + c_p [(T - T0) - T0 ln(T/T0)] of the ideal gas [J/kg] (closed form)."""
    t0 = ambient_temperature
    return gas.gas_constant * t0 * math.log(pressure / ambient_pressure) + gas.cp * (
        (temperature - t0) - t0 * math.log(temperature / t0)
    )


def ideal_closed_exergy(
    gas: IdealGas,
    pressure: float,
    temperature: float,
    ambient_pressure: float,
    ambient_temperature: float,
) -> float:
    """φ of the ideal gas at (p [Pa], T [K]) in closed form (module docstring) [J/kg]."""
    r, t0, p0 = gas.gas_constant, ambient_temperature, ambient_pressure
    return (
        gas.cv * (temperature - t0)
        + p0 * r * (temperature / pressure - t0 / p0)
        - t0 * (gas.cp * math.log(temperature / t0) - r * math.log(pressure / p0))
    )
