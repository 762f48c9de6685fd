"""Compressible leakage flow through a narrow gap: its entrance and its length in series.

A gap of height h, width w and length L (flow along L) between two spaces at the
pressures p_u > p_d. Two limits are closed-form:

* Long, narrow gap: isothermal compressible plane Poiseuille flow. With the mass flow ṁ
  constant along the gap, dp/dx = -12 μ ṁ / (ρ w h^3) and ρ = p/(R T); integrating from
  p_1 to p_d at the upstream temperature T_u::

      ṁ_lam(p_1) = K (p_1^2 - p_d^2),    K = w h^3 / (24 μ(T_u) R T_u L)

* Short, wide gap: the entrance is an orifice of area A = C_d w h, an ISO 6358 element
  (:mod:`rotcyl.air.flow`) whose sonic conductance is that of an isentropic nozzle of
  ideal-gas air (γ = 1.4) of that area::

      C = C_d w h sqrt(γ/R) (2/(γ+1))^((γ+1)/(2(γ-1))) / (ρ0 sqrt(T0))

  and critical ratio b (0.528 for the isentropic nozzle); it chokes at p_1/p_u <= b.

The gap law puts the two in series: the air passes the entrance from p_u to the pressure
p_1 at the gap's mouth, then the gap from p_1 to p_d, the same mass flow through both::

    ṁ = ṁ_ent(p_u -> p_1) = ṁ_lam(p_1),   p_d <= p_1 <= p_u

The entrance flow falls and the gap flow rises with p_1, so the root is unique; it is
found per gap and evaluation by a safeguarded Newton iteration on z = p_1 - p_d in
[0, p_u - p_d] (:func:`series_flow`, started from the two flows' quadrature blend),
written in z so that a small Δp loses no digits, to a step below 1e-15 of the smaller of
the two pressure drops (the one that sets the flow's relative error). Exact in
both limits (a long gap: p_1 -> p_u, the laminar flow; a short one: p_1 -> p_d, the
orifice), C¹ in every pressure (the implicit function of two C¹ flows whose difference
has a non-zero slope) and linear in Δp near Δp = 0 (two linear resistances in series),
so an ODE driven by it stays Lipschitz. The earlier quadrature blend
ṁ_lam ṁ_ent / sqrt(ṁ_lam² + ṁ_ent²) was within -2...+3 % of this at 2-5 bar but up to
13 % high at small pressure differences (``tests/air/test_gap_series.py`` measures it).
The entrance is isenthalpic, so ideal-gas air reaches the gap at T_u. The flow carries
the upstream enthalpy (adiabatic throttling). The viscosity follows Sutherland's law for
air.

:func:`series_flow` uses only :mod:`math` and calls no other function, so that the compiled air kernel compiles this
very function with numba (:mod:`rotcyl.coupled.compiled_air`, which pins this file's
sha256 so that its numba cache is never stale).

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


def laminar_constant(
    t_up: ArrayLike, height: ArrayLike, width: ArrayLike, length: ArrayLike,
    gas_constant: float = R_AIR,
) -> FloatArray:
    """K = w h^3 / (24 μ(T_u) R T_u L) of the Poiseuille flow K (p_1^2 - p_d^2) [kg/(s Pa^2)]."""
    t = np.asarray(t_up, dtype=float)
    h, w, ell = (np.asarray(v, dtype=float) for v in (height, width, length))
    return w * h**3 / (24.0 * viscosity(t) * gas_constant * t * ell)


def series_flow(
    p_up: float,
    p_down: float,
    k_lam: float,
    m_choked: float,
    b: float,
    a: float,
    c: float,
    y_l: float,
    guess: float,
) -> float:
    """The gap flow [kg/s] with the entrance and the gap in series (module docstring).

    Parameters
    ----------
    p_up, p_down : float
        Upstream and downstream pressure [Pa], p_up >= p_down.
    k_lam : float
        K of the gap's Poiseuille flow [kg/(s Pa^2)] (:func:`laminar_constant`).
    m_choked : float
        The entrance's choked flow C ρ0 p_up sqrt(T0/T_u) [kg/s].
    b, a, c, y_l : float
        The entrance's critical ratio and laminar cubic (:func:`rotcyl.air.flow.laminar_coefficients`).
    guess : float
        A first estimate of the flow [kg/s] (0 < guess; e.g. the quadrature blend).

    Returns
    -------
    float
        The mass flow through both [kg/s], >= 0.
    """
    d = p_up - p_down
    if not d > 0.0 or k_lam <= 0.0 or m_choked <= 0.0:
        return 0.0
    scale = p_up * (1.0 - b)  # dy/dz = -1/scale
    lo, hi = 0.0, d
    # z of the laminar flow ``guess``: K z (z + 2 p_d) = guess, solved without cancellation
    q = guess / k_lam
    z = q / (p_down + math.sqrt(p_down * p_down + q)) if q > 0.0 else 0.5 * d
    z = min(max(z, 0.0), d)
    ent = lam = s_ent = s_lam = 0.0
    for i in range(101):
        # ISO 6358 ψ(y) and dψ/dy at y = (1 - p_1/p_u)/(1 - b) (choked for y >= 1)
        y = (d - z) / scale
        if y >= 1.0:
            psi, dpsi = 1.0, 0.0
        elif y < y_l:
            psi, dpsi = (a + c * y * y) * y, a + 3.0 * c * y * y
        else:
            psi = math.sqrt(y * (2.0 - y))
            dpsi = (1.0 - y) / psi
        ent, lam = m_choked * psi, k_lam * z * (z + 2.0 * p_down)
        s_ent, s_lam = -m_choked * dpsi / scale, 2.0 * k_lam * (z + p_down)  # <= 0 < s_lam
        if i == 100:
            break
        f = ent - lam
        if f > 0.0:
            lo = z
        else:
            hi = z
        new = z - f / (s_ent - s_lam)
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        # the smaller of the two pressure drops sets the flow's relative error
        done = abs(new - z) <= 1e-15 * min(new, d - new)
        z = new
        if done:
            break
    # both flows at the last z, weighted so that z's own error cancels to first order
    # (ent + s_ent dz = lam + s_lam dz): the insensitive one counts (choked: ent alone)
    return (s_lam * ent - s_ent * lam) / (s_lam - s_ent)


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
        return self.series(p_from, t_from, p_to, t_to, lam, ent)

    def series(
        self,
        p_from: ArrayLike,
        t_from: ArrayLike,
        p_to: ArrayLike,
        t_to: ArrayLike,
        lam: ArrayLike,
        ent: ArrayLike,
    ) -> FloatArray:
        """The series flow of each gap [kg/s] (signed), from its two full-Δp flows.

        ``lam`` and ``ent`` are :meth:`laminar` and :meth:`entrance` at these states (the
        entrance flows come with the other ISO elements of an air path); they start the
        iteration of :func:`series_flow`.
        """
        a, c, y_l = self.coefficients
        arrays = np.broadcast_arrays(
            *(np.asarray(v, dtype=float) for v in (p_from, t_from, p_to, t_to, lam, ent)),
            self.height, self.width, self.length, self.conductance, self.critical_ratio, a, c, y_l,
        )  # fmt: skip
        out = np.zeros(arrays[0].shape)
        flat = [v.ravel() for v in arrays]
        for g in range(out.size):
            p1, t1, p2, t2, full_lam, full_ent, h, w, ell, cond, b, a_g, c_g, yl_g = (
                float(v[g]) for v in flat
            )
            forward = p1 >= p2
            p_up, t_up, p_dn = (p1, t1, p2) if forward else (p2, t2, p1)
            mu = MU_REF * (t_up / _T_SUTH) ** 1.5 * (_T_SUTH + SUTHERLAND_MU) / (t_up + SUTHERLAND_MU)
            k = w * h**3 / (24.0 * mu * R_AIR * t_up * ell)  # laminar_constant, on floats
            m_choked = cond * flow.RHO_REF * p_up * math.sqrt(flow.T_REF / t_up)
            den = math.hypot(full_lam, full_ent)
            guess = abs(full_lam * full_ent) / den if den > 0.0 else 0.0
            magnitude = series_flow(p_up, p_dn, k, m_choked, b, a_g, c_g, yl_g, guess)
            out.flat[g] = magnitude if forward else -magnitude
        return out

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
        """ṁ_lam ṁ_ent / sqrt(ṁ_lam² + ṁ_ent²) with the sign of the flow [kg/s]: the
        quadrature blend, the start of :func:`series_flow` (no longer the gap law)."""
        den = np.hypot(lam, ent)
        return np.divide(lam * np.abs(ent), den, out=np.zeros_like(den), where=den > 0.0)
