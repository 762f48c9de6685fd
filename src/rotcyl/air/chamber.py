"""Working chambers: volumes, pneumatic torque, and the open-system mass and energy balance.

Geometry (docs/conventions.md: cylinder 1 on the +u side, stroke coordinate s = 2r cos φ of
the piston unit, φ = 0 the TDC of cylinder 1). The head of cylinder 1 is at s = 2r
plus the clearance, so with A = π bore²/4::

    V1(φ) = V_dead + A (2r - s) = V_dead + 2 r A (1 - cos φ)
    V2(φ) = V_dead + A (2r + s) = V_dead + 2 r A (1 + cos φ)
    dV1/dφ = 2 r A sin φ = -dV2/dφ

Torque sign. The gas in chamber 1 pushes the piston unit along -u with the force
(p1 - p_a) A (the piston backs are at ambient); the virtual work on δφ is
-(p1 - p_a) A δs = (p1 - p_a) A 2r sin φ δφ = (p1 - p_a) dV1/dφ δφ, and likewise
for chamber 2 (force +(p2 - p_a) A along u). So the generalised force on φ is::

    Q_pneu = (p1 - p_a) dV1/dφ + (p2 - p_a) dV2/dφ = (p1 - p2) 2 r A sin φ

— positive (driving +φ) while the expanding chamber has the higher pressure. Because
V1 + V2 is constant, the ambient terms cancel: gauge and absolute pressures give the
same torque, and the torque vanishes at both dead centres (sin φ = 0) whatever the
pressures.

Balance of one chamber (states m, T; ρ = m/V; the valve flows ṁ_s into the chamber
through the supply path and ṁ_e out of it through the exhaust path, both signed)::

    dm/dt = ṁ_s - ṁ_e
    dU/dt = ṁ_s h_s* - ṁ_e h_e* + Q̇_wall - p dV/dt           (U = m u)
    h_s* = h_supply if ṁ_s > 0 else h;   h_e* = h if ṁ_e > 0 else h_ambient
    Q̇_wall = h_w A_wall (T_wall - T),   A_wall = 2 A + π bore V/A

and with u = u(ρ, T), dU/dt = ṁ u + m [c_v dT/dt + (∂u/∂ρ)_T dρ/dt],
dρ/dt = (dm/dt - ρ dV/dt)/V::

    dT/dt = [dU/dt - (dm/dt) u - m (∂u/∂ρ)_T dρ/dt] / (m c_v)

For the ideal gas (∂u/∂ρ)_T = 0 and, with inflow through the supply and outflow
through the exhaust, this is the familiar
m c_v dT/dt = ṁ_s (c_p T_s - c_v T) - ṁ_e R T + Q̇_wall - p dV/dt.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.air.gas import GasState
from rotcyl.arrays import FloatArray


@dataclass(frozen=True)
class ChamberGeometry:
    """Geometry of the two working chambers.

    Attributes
    ----------
    bore : float
        Cylinder bore [m].
    crank_radius : float
        Crank radius r = stroke/4 [m]; the piston stroke is 4 r.
    dead_volume : float
        Clearance volume of each chamber [m^3].
    """

    bore: float
    crank_radius: float
    dead_volume: float

    @property
    def piston_area(self) -> float:
        """A = π bore²/4 [m^2]."""
        return 0.25 * math.pi * self.bore**2

    @property
    def swept_volume(self) -> float:
        """Swept volume of one chamber, A · 4 r [m^3]."""
        return self.piston_area * 4.0 * self.crank_radius

    def volumes(self, phi: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Chamber volumes and their derivatives at block angles φ.

        Parameters
        ----------
        phi : array_like
            Block angle [rad].

        Returns
        -------
        volume, dvolume : ndarray
            Shape ``(2, *phi.shape)``: V1, V2 [m^3] and dV1/dφ, dV2/dφ [m^3/rad].
        """
        k = 2.0 * self.crank_radius * self.piston_area
        if isinstance(phi, float):
            cos, sin = math.cos(phi), math.sin(phi)
            v0 = self.dead_volume
            return np.array([v0 + k * (1.0 - cos), v0 + k * (1.0 + cos)]), np.array(
                [k * sin, -k * sin]
            )
        phi = np.asarray(phi, dtype=float)
        cos, sin = np.cos(phi), np.sin(phi)
        volume = np.stack([self.dead_volume + k * (1.0 - cos), self.dead_volume + k * (1.0 + cos)])
        dvolume = np.stack([k * sin, -k * sin])
        return volume, dvolume

    def wall_area(self, volume: ArrayLike) -> FloatArray:
        """Heat-exchanging wall: head + piston + the liner of the gas column [m^2]."""
        a = self.piston_area
        return 2.0 * a + math.pi * self.bore * np.asarray(volume, dtype=float) / a


def pneumatic_torque(
    pressure: ArrayLike, dvolume: ArrayLike, ambient_pressure: float
) -> FloatArray:
    """Generalised force of the chamber pressures on φ [N m].

    Parameters
    ----------
    pressure : array_like
        Chamber pressures, shape ``(2, ...)`` [Pa].
    dvolume : array_like
        dV_i/dφ, shape ``(2, ...)`` [m^3/rad].
    ambient_pressure : float
        Pressure on the piston backs [Pa].

    Returns
    -------
    ndarray
        Q_pneu = Σ (p_i - p_a) dV_i/dφ [N m].
    """
    p = np.asarray(pressure, dtype=float)
    return np.sum((p - ambient_pressure) * np.asarray(dvolume, dtype=float), axis=0)


@dataclass(frozen=True)
class ChamberRates:
    """Time derivatives and energy flows of the chambers (arrays over the chambers).

    Attributes
    ----------
    dm : ndarray
        dm/dt [kg/s].
    dT : ndarray
        dT/dt [K/s].
    enthalpy_flow : ndarray
        Net enthalpy inflow ṁ_s h_s* - ṁ_e h_e* [W].
    heat_flow : ndarray
        Wall heat into the gas [W].
    """

    dm: FloatArray
    dT: FloatArray
    enthalpy_flow: FloatArray
    heat_flow: FloatArray


def chamber_rates(
    mass: FloatArray,
    volume: FloatArray,
    volume_rate: FloatArray,
    gas: GasState,
    supply_flow: FloatArray,
    supply_enthalpy: float | FloatArray,
    exhaust_flow: FloatArray,
    ambient_enthalpy: float | FloatArray,
    heat_flow: FloatArray,
) -> ChamberRates:
    """Open-system mass and energy balance (see the module docstring).

    Parameters
    ----------
    mass : ndarray
        Air mass in each chamber [kg].
    volume, volume_rate : ndarray
        V [m^3] and dV/dt [m^3/s].
    gas : GasState
        Chamber properties at ρ = m/V and T.
    supply_flow : ndarray
        Signed mass flow into the chamber through the supply path [kg/s].
    supply_enthalpy : float or ndarray
        Specific enthalpy of the supply air [J/kg].
    exhaust_flow : ndarray
        Signed mass flow out of the chamber through the exhaust path [kg/s].
    ambient_enthalpy : float or ndarray
        Specific enthalpy of ambient air drawn back through the exhaust [J/kg].
    heat_flow : ndarray
        Wall heat into the gas [W].

    Returns
    -------
    ChamberRates
    """
    h_in = np.where(supply_flow > 0.0, supply_enthalpy, gas.h)
    h_out = np.where(exhaust_flow > 0.0, gas.h, ambient_enthalpy)
    enthalpy = supply_flow * h_in - exhaust_flow * h_out
    dm = supply_flow - exhaust_flow
    du_total = enthalpy + heat_flow - gas.p * volume_rate
    rho = mass / volume
    drho = (dm - rho * volume_rate) / volume
    dT = (du_total - dm * gas.u - mass * gas.dudrho * drho) / (mass * gas.cv)
    return ChamberRates(dm=dm, dT=dT, enthalpy_flow=enthalpy, heat_flow=heat_flow)
