"""Compressible leakage flow through a narrow gap: laminar Poiseuille with an entrance limit.

A gap of height h, width w and length L (flow along L) between two spaces at the
pressures p_u > p_d. Two limits are closed-form:

* Long, narrow gap: isothermal compressible plane Poiseuille flow. With the mass flow ṁ
  constant along the gap, dp/dx = -12 μ ṁ / (ρ w h^3) and ρ = p/(R T); integrating from
  p_u to p_d at the upstream temperature T_u::

      ṁ_lam = w h^3 (p_u^2 - p_d^2) / (24 μ(T_u) R T_u L)

* Short, wide gap: the entrance is an orifice of area A = C_d w h, an ISO 6358 element
  (:mod:`rotcyl.air.flow`) whose sonic conductance is that of an isentropic nozzle of
  ideal-gas air (γ = 1.4) of that area::

      C = C_d w h sqrt(γ/R) (2/(γ+1))^((γ+1)/(2(γ-1))) / (ρ0 sqrt(T0))

  and critical ratio b (0.528 for the isentropic nozzle); it chokes at p_d/p_u <= b.

The gap law blends the two in quadrature, as two resistances in series whose larger
one dominates::

    ṁ = ṁ_lam ṁ_ent / sqrt(ṁ_lam^2 + ṁ_ent^2)

exact in both limits (relative error ½ (ṁ_lam/ṁ_ent)^2 in the laminar one and
½ (ṁ_ent/ṁ_lam)^2 in the orifice one), continuous and smooth in every dimension and
pressure, and linear in Δp near Δp = 0 (both parts are: ISO 6358's laminar region, and
p_u^2 - p_d^2 ≈ 2 p Δp), so an ODE driven by it stays Lipschitz. The flow carries the
upstream enthalpy (adiabatic throttling). The viscosity follows Sutherland's law for air.

Moving wall. In a piston's gap one wall (the piston skirt) slides at the piston speed U
along the flow direction; the gas between drags along with the mean velocity U/2, the
Couette flow of the plane gap, added to the pressure-driven part::

    ṁ_C = ρ̄ w h U / 2,    ρ̄ = (ρ_from + ρ_to) / 2

(U > 0 from "from" towards "to"). It vanishes at rest and reverses with the stroke.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.air import flow
from rotcyl.air.gas import GAMMA_AIR, R_AIR
from rotcyl.arrays import FloatArray

#: Sutherland's law for air: reference viscosity [Pa s] at T = 273.15 K, and the constant [K].
MU_REF, SUTHERLAND_MU = 1.716e-5, 110.4
#: Sutherland's law for air: reference thermal conductivity [W/(m K)] at 273.15 K, constant [K].
K_REF, SUTHERLAND_K = 0.0241, 194.0
_T_SUTH = 273.15


def viscosity(temperature: ArrayLike) -> FloatArray:
    """Dynamic viscosity of air by Sutherland's law [Pa s] at temperature [K]."""
    t = np.asarray(temperature, dtype=float)
    return MU_REF * (t / _T_SUTH) ** 1.5 * (_T_SUTH + SUTHERLAND_MU) / (t + SUTHERLAND_MU)


def conductivity(temperature: ArrayLike) -> FloatArray:
    """Thermal conductivity of air by Sutherland's law [W/(m K)] at temperature [K]."""
    t = np.asarray(temperature, dtype=float)
    return K_REF * (t / _T_SUTH) ** 1.5 * (_T_SUTH + SUTHERLAND_K) / (t + SUTHERLAND_K)


def nozzle_conductance(
    area: ArrayLike, gamma: float = GAMMA_AIR, gas_constant: float = R_AIR
) -> FloatArray:
    """ISO 6358 sonic conductance of an isentropic nozzle of the given throat area.

    Parameters
    ----------
    area : array_like
        Effective throat area C_d A [m^2].
    gamma, gas_constant : float
        Isentropic exponent [-] and gas constant [J/(kg K)] of the air.

    Returns
    -------
    ndarray
        C [m^3/(s Pa)], so that C ρ0 p sqrt(T0/T) is the nozzle's choked mass flow.
    """
    star = (2.0 / (gamma + 1.0)) ** ((gamma + 1.0) / (2.0 * (gamma - 1.0)))
    factor = math.sqrt(gamma / gas_constant) * star / (flow.RHO_REF * math.sqrt(flow.T_REF))
    return np.asarray(area, dtype=float) * factor


def poiseuille_flow(
    p_from: ArrayLike,
    t_from: ArrayLike,
    p_to: ArrayLike,
    t_to: ArrayLike,
    height: ArrayLike,
    width: ArrayLike,
    length: ArrayLike,
    gas_constant: float = R_AIR,
) -> FloatArray:
    """Signed isothermal compressible Poiseuille flow at the upstream temperature [kg/s]."""
    p1, t1, p2, t2 = (np.asarray(v, dtype=float) for v in (p_from, t_from, p_to, t_to))
    t_up = np.where(p1 >= p2, t1, t2)
    h, w, ell = (np.asarray(v, dtype=float) for v in (height, width, length))
    return w * h**3 * (p1 * p1 - p2 * p2) / (24.0 * viscosity(t_up) * gas_constant * t_up * ell)


class GapSet:
    """A fixed set of gaps, evaluated together (coefficients precomputed).

    Parameters
    ----------
    height, width, length : array_like
        Dimensions of each gap [m].
    discharge_coefficient : float
        C_d of the gap entrances [-].
    critical_ratio : float
        ISO 6358 b of the entrances [-].
    """

    def __init__(
        self,
        height: ArrayLike,
        width: ArrayLike,
        length: ArrayLike,
        discharge_coefficient: float,
        critical_ratio: float,
    ) -> None:
        self.height = np.asarray(height, dtype=float)
        self.width = np.asarray(width, dtype=float)
        self.length = np.asarray(length, dtype=float)
        self.conductance = nozzle_conductance(discharge_coefficient * self.width * self.height)
        self.critical_ratio = np.full(self.height.shape, float(critical_ratio))
        self.coefficients = flow.laminar_coefficients(self.critical_ratio)

    def laminar(
        self, p_from: ArrayLike, t_from: ArrayLike, p_to: ArrayLike, t_to: ArrayLike
    ) -> FloatArray:
        """The Poiseuille part ṁ_lam [kg/s] (signed, from -> to)."""
        return poiseuille_flow(p_from, t_from, p_to, t_to, self.height, self.width, self.length)

    def entrance(
        self, p_from: ArrayLike, t_from: ArrayLike, p_to: ArrayLike, t_to: ArrayLike
    ) -> FloatArray:
        """The ISO 6358 entrance part ṁ_ent [kg/s] (signed, from -> to)."""
        return flow.mass_flow(
            p_from,
            t_from,
            p_to,
            t_to,
            self.conductance,
            self.critical_ratio,
            coefficients=self.coefficients,
        )

    def mass_flow(
        self, p_from: ArrayLike, t_from: ArrayLike, p_to: ArrayLike, t_to: ArrayLike
    ) -> FloatArray:
        """Signed gap mass flow [kg/s] from "from" to "to" (see the module docstring).

        Parameters
        ----------
        p_from, t_from, p_to, t_to : array_like
            Pressures [Pa] and temperatures [K] on both sides, one per gap.
        """
        lam = self.laminar(p_from, t_from, p_to, t_to)
        ent = self.entrance(p_from, t_from, p_to, t_to)
        return self.blend(lam, ent)

    def couette(
        self,
        p_from: ArrayLike,
        t_from: ArrayLike,
        p_to: ArrayLike,
        t_to: ArrayLike,
        speed: ArrayLike,
    ) -> FloatArray:
        """The drag flow ṁ_C = ρ̄ w h U / 2 of a wall sliding at ``speed`` U [m/s] (from -> to) [kg/s]."""
        rho = 0.5 * (
            np.asarray(p_from, float) / (R_AIR * np.asarray(t_from, float))
            + np.asarray(p_to, float) / (R_AIR * np.asarray(t_to, float))
        )
        return 0.5 * rho * self.width * self.height * np.asarray(speed, dtype=float)

    @staticmethod
    def blend(lam: FloatArray, ent: FloatArray) -> FloatArray:
        """ṁ_lam ṁ_ent / sqrt(ṁ_lam² + ṁ_ent²) with the sign of the flow [kg/s]."""
        den = np.hypot(lam, ent)
        return np.divide(lam * np.abs(ent), den, out=np.zeros_like(den), where=den > 0.0)
