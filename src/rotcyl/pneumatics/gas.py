"""Equations of state of air: a calorically perfect ideal gas, or CoolProp's real gas.

The chamber and tank balances (:mod:`rotcyl.pneumatics.chamber`) carry the states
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

Each model has its own reference for u and h; a simulation uses one model throughout,
so only differences of u and h enter. Instances hold no global state; a CoolProp
model opens its own ``AbstractState`` (which cannot be pickled: build one per process).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

FloatArray = NDArray[np.float64]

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
