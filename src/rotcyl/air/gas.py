"""Equations of state of air: a calorically perfect ideal gas, or CoolProp's real gas.

The chamber and tank balances (:mod:`rotcyl.air.chamber`) carry the states
mass m and temperature T. From the density ρ = m/V and T they need the pressure p,
the specific internal energy u, the specific enthalpy h, the isochoric heat capacity
c_v and (∂u/∂ρ)_T. Both models here give exactly those, from (ρ, T):

* ``IdealGas``: p = ρ R T, u = c_v T, h = c_p T, (∂u/∂ρ)_T = 0 (reference u = 0 at 0 K).
* ``CoolPropAir``: CoolProp's pseudo-pure-fluid Helmholtz equation for air (Lemmon,
  Jacobsen, Penoncello, Friend 2000). Its natural inputs are (ρ, T), so every call is
  explicit (no iteration): p = ρ R T Z(ρ, T), u, h, c_v and (∂u/∂ρ)_T from the
  Helmholtz energy. The real gas thus enters the balances through p (the p dV work and
  the flow), through h of the air flowing in and out, and through u(ρ, T) in the energy
  balance, including the (∂u/∂ρ)_T term that an ideal gas lacks.

Each model has its own reference for u, h and s; a simulation uses one model throughout,
so only differences of u, h and s enter (the exergies of :mod:`rotcyl.air.exergy`).

Range. CoolProp's equation returns a state for any (ρ, T), also inside the two-phase
dome, where p collapses to the saturation pressure of the mixture. The balances here
hold for a single-phase gas only, so :meth:`CoolPropAir.outside_gas` names a state that
is two-phase, liquid, at the critical point, below the equation's lowest temperature
(59.75 K for air) or at p <= 0; :meth:`IdealGas.outside_gas` only T <= 0, ρ <= 0. Instances hold no global state; a CoolProp
model opens its own ``AbstractState`` (which cannot be pickled: build one per process).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray

#: Specific gas constant of dry air [J/(kg K)], from M = 28.96546 g/mol (CoolProp, Lemmon 2000).
R_AIR = 8.314462618 / 0.02896546
#: Isentropic exponent of the calorically perfect ideal-gas air model [-].
GAMMA_AIR = 1.4


@dataclass(frozen=True)
class GasState:
    """Thermodynamic properties at given densities and temperatures.

    Attributes
    ----------
    p : ndarray
        Pressure [Pa].
    u : ndarray
        Specific internal energy [J/kg].
    h : ndarray
        Specific enthalpy [J/kg].
    cv : ndarray
        Isochoric specific heat capacity [J/(kg K)].
    dudrho : ndarray
        (∂u/∂ρ) at constant T [J m^3/kg^2].
    """

    p: FloatArray
    u: FloatArray
    h: FloatArray
    cv: FloatArray
    dudrho: FloatArray


@dataclass(frozen=True)
class IdealGas:
    """Calorically perfect ideal gas.

    Parameters
    ----------
    gas_constant : float
        Specific gas constant R [J/(kg K)].
    gamma : float
        Ratio of specific heats c_p/c_v [-].
    """

    gas_constant: float = R_AIR
    gamma: float = GAMMA_AIR

    @property
    def cv(self) -> float:
        """Isochoric heat capacity R/(γ - 1) [J/(kg K)]."""
        return self.gas_constant / (self.gamma - 1.0)

    @property
    def cp(self) -> float:
        """Isobaric heat capacity γ R/(γ - 1) [J/(kg K)]."""
        return self.gamma * self.cv

    def state(self, density: ArrayLike, temperature: ArrayLike, strict: bool = True) -> GasState:
        """Properties at density [kg/m^3] and temperature [K] (``strict`` is unused)."""
        rho = np.asarray(density, dtype=float)
        t = np.asarray(temperature, dtype=float)
        rho, t = np.broadcast_arrays(rho, t)
        return GasState(
            p=rho * self.gas_constant * t,
            u=self.cv * t,
            h=self.cp * t,
            cv=np.full(t.shape, self.cv),
            dudrho=np.zeros(t.shape),
        )

    def density(self, pressure: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Density at pressure [Pa] and temperature [K] [kg/m^3]."""
        return np.asarray(pressure, float) / (self.gas_constant * np.asarray(temperature, float))

    def enthalpy(self, pressure: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Specific enthalpy at pressure [Pa] and temperature [K] [J/kg]."""
        return np.broadcast_to(self.cp * np.asarray(temperature, float), np.shape(pressure)) * 1.0

    def temperature_ph(self, pressure: ArrayLike, enthalpy: ArrayLike) -> FloatArray:
        """Temperature [K] at pressure [Pa] and specific enthalpy [J/kg]."""
        return np.broadcast_to(np.asarray(enthalpy, float) / self.cp, np.shape(pressure)) * 1.0

    def entropy(self, density: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Specific entropy s = c_v ln T - R ln ρ at density [kg/m^3] and temperature [K] [J/(kg K)].

        The reference (s = 0 at 1 K and 1 kg/m^3) is arbitrary; only differences enter.
        """
        rho, t = np.broadcast_arrays(np.asarray(density, float), np.asarray(temperature, float))
        return self.cv * np.log(t) - self.gas_constant * np.log(rho)

    def outside_gas(self, density: float, temperature: float) -> str:
        """Why (ρ [kg/m^3], T [K]) is not a gas state of the model ("" when it is)."""
        if not (temperature > 0.0 and density > 0.0):
            return f"non-positive density or temperature (rho = {density:.4g} kg/m^3, T = {temperature:.4g} K)"
        return ""

    def pt_outside_gas(self, pressure: float, temperature: float) -> str:
        """Why (p [Pa], T [K]) is not a gas state of the model ("" when it is)."""
        if not (pressure > 0.0 and temperature > 0.0):
            return "non-positive pressure or temperature"
        return ""


class CoolPropAir:
    """Real-gas air from CoolProp (``HEOS`` backend, fluid ``"Air"``).

    Parameters
    ----------
    backend : str
        CoolProp backend; ``"HEOS"`` is the reference Helmholtz equation.
    """

    def __init__(self, backend: str = "HEOS") -> None:
        import CoolProp.CoolProp as cp  # optional dependency, imported only when chosen

        self._cp = cp
        self._as = cp.AbstractState(backend, "Air")
        self.gas_constant = cp.PropsSI("GAS_CONSTANT", "Air") / cp.PropsSI("M", "Air")

    def state(self, density: ArrayLike, temperature: ArrayLike, strict: bool = True) -> GasState:
        """Properties at density [kg/m^3] and temperature [K] (explicit in the EOS).

        Parameters
        ----------
        density, temperature : array_like
            ρ [kg/m^3] and T [K].
        strict : bool
            If False, a state outside the equation's range (CoolProp raises) gets
            ideal-gas values instead, so that a wild trial iterate of the implicit
            solver is rejected by its error test rather than aborting the run. Accepted
            (sampled) states are always re-evaluated with ``strict=True``.
        """
        rho, t = np.broadcast_arrays(np.asarray(density, float), np.asarray(temperature, float))
        out = np.empty((5, *rho.shape))
        st, cp = self._as, self._cp
        for idx in np.ndindex(rho.shape):
            r, tt = float(rho[idx]), float(t[idx])
            try:
                st.update(cp.DmassT_INPUTS, r, tt)
                out[(slice(None), *idx)] = (
                    st.p(),
                    st.umass(),
                    st.hmass(),
                    st.cvmass(),
                    st.first_partial_deriv(cp.iUmass, cp.iDmass, cp.iT),
                )
            except ValueError:
                if strict:
                    raise
                cv = self.gas_constant / (GAMMA_AIR - 1.0)
                out[(slice(None), *idx)] = (
                    r * self.gas_constant * tt,
                    cv * tt,
                    (cv + self.gas_constant) * tt,
                    cv,
                    0.0,
                )
        return GasState(*out)

    @property
    def t_min(self) -> float:
        """The equation's lowest temperature [K] (CoolProp's ``Tmin``; 59.75 K for air)."""
        return float(self._as.Tmin())

    def _pt(self, pressure: ArrayLike, temperature: ArrayLike, what: str) -> FloatArray:
        p, t = np.broadcast_arrays(np.asarray(pressure, float), np.asarray(temperature, float))
        out = np.empty(p.shape)
        st, cp = self._as, self._cp
        for idx in np.ndindex(p.shape):
            st.update(cp.PT_INPUTS, float(p[idx]), float(t[idx]))
            out[idx] = st.rhomass() if what == "rho" else st.hmass()
        return out

    def density(self, pressure: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Density at pressure [Pa] and temperature [K] [kg/m^3]."""
        return self._pt(pressure, temperature, "rho")

    def enthalpy(self, pressure: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Specific enthalpy at pressure [Pa] and temperature [K] [J/kg]."""
        return self._pt(pressure, temperature, "h")

    def temperature_ph(self, pressure: ArrayLike, enthalpy: ArrayLike) -> FloatArray:
        """Temperature [K] at pressure [Pa] and specific enthalpy [J/kg] (iterative flash)."""
        p, h = np.broadcast_arrays(np.asarray(pressure, float), np.asarray(enthalpy, float))
        out = np.empty(p.shape)
        st, cp = self._as, self._cp
        for idx in np.ndindex(p.shape):
            st.update(cp.HmassP_INPUTS, float(h[idx]), float(p[idx]))
            out[idx] = st.T()
        return out

    def entropy(self, density: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Specific entropy at density [kg/m^3] and temperature [K] [J/(kg K)] (CoolProp's reference)."""
        rho, t = np.broadcast_arrays(np.asarray(density, float), np.asarray(temperature, float))
        out = np.empty(rho.shape)
        st, cp = self._as, self._cp
        for idx in np.ndindex(rho.shape):
            st.update(cp.DmassT_INPUTS, float(rho[idx]), float(t[idx]))
            out[idx] = st.smass()
        return out

    def dew_temperature(self, pressure: float) -> float | None:
        """Dew temperature at ``pressure`` [Pa] [K]; None above the dew line's top (no dew point)."""
        st, cp = self._as, self._cp
        if not 0.0 < pressure < st.p_critical():
            return None
        try:
            st.update(cp.PQ_INPUTS, float(pressure), 1.0)
        except ValueError:  # the last kPa below the critical pressure: no converged flash
            return None
        return float(st.T())

    def outside_gas(self, density: float, temperature: float) -> str:
        """Why (ρ [kg/m^3], T [K]) is not a single-phase gas state ("" when it is).

        Refused: T below the equation's lowest temperature, a state CoolProp cannot
        evaluate, p <= 0, and the phases two-phase, liquid and critical point.
        """
        st, cp = self._as, self._cp
        t_min = float(st.Tmin())
        if not temperature >= t_min:
            return f"below the lowest temperature of the equation of state ({t_min:g} K)"
        try:
            st.update(cp.DmassT_INPUTS, float(density), float(temperature))
            p, phase = float(st.p()), st.phase()
        except ValueError as exc:
            return f"outside the equation of state ({' '.join(str(exc).split())})"
        if not p > 0.0:
            return "non-positive pressure"
        if phase in (cp.iphase_twophase, cp.iphase_liquid, cp.iphase_critical_point):
            name = {cp.iphase_twophase: "two-phase", cp.iphase_liquid: "liquid"}.get(
                phase, "critical point"
            )
            dew = self.dew_temperature(p)
            where = f", dew temperature {dew:.4g} K at that pressure" if dew is not None else ""
            return f"{name} (condensing{where})"
        return ""

    def pt_outside_gas(self, pressure: float, temperature: float) -> str:
        """Why (p [Pa], T [K]) is not a single-phase gas state ("" when it is).

        Below the critical pressure the temperature must exceed the dew temperature;
        at any pressure it must reach the equation's lowest temperature.
        """
        t_min = float(self._as.Tmin())
        if not pressure > 0.0:
            return "non-positive pressure"
        if not temperature >= t_min:
            return f"below the lowest temperature of the equation of state ({t_min:g} K)"
        dew = self.dew_temperature(pressure)
        if dew is not None and not temperature > dew:
            return f"at or below the dew temperature {dew:.4g} K at {pressure:g} Pa (air condenses)"
        return ""

    def compressibility(self, pressure: ArrayLike, temperature: ArrayLike) -> FloatArray:
        """Compressibility factor Z = p/(ρ R T) [-]."""
        p, t = np.asarray(pressure, float), np.asarray(temperature, float)
        return p / (self.density(p, t) * self.gas_constant * t)


def make_gas(name: str) -> IdealGas | CoolPropAir:
    """The equation of state named by ``pneumatics.gas`` ("ideal" or "coolprop")."""
    if name == "ideal":
        return IdealGas()
    if name == "coolprop":
        try:
            return CoolPropAir()
        except ImportError as exc:  # pragma: no cover - depends on the environment
            raise RuntimeError(
                "pneumatics.gas = 'coolprop' needs the CoolProp package (pip install CoolProp)"
            ) from exc
    raise ValueError(f"pneumatics.gas = {name!r} is invalid: allowed are 'ideal', 'coolprop'")
