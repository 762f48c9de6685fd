"""The air side of the coupled engines: valves, flows, chamber balances and tank.

:class:`AirDrive` is the part of the right-hand side that does not depend on the
mechanism. Given the block angle (which sets the rotary valve), the chamber volumes and
their rates, it writes the derivatives of the *air block* of the state: the chambers'
(m, T), the supply, exhaust, enthalpy, heat and indicated-work counters, and the tank's
(m, T). :class:`AirLayout` says where that block sits: after the mechanical states,
2 of them in the rigid engine (:mod:`rotcyl.coupled.engine`), 2n in the elastic one
(:mod:`rotcyl.coupled.elastic_engine`)::

    offset + 0, 1    m_1, m_2                       kg
    offset + 2, 3    T_1, T_2                       K
    offset + 4, 5    ∫ṁ_s,i dt  supply              kg
    offset + 6, 7    ∫ṁ_e,i dt  exhaust             kg
    offset + 8, 9    ∫(ṁ_s h_s* - ṁ_e h_e*) dt      J
    offset + 10, 11  ∫Q̇_wall dt                     J
    offset + 12, 13  ∫(p_i - p_a) dV_i  indicated    J
    offset + 14      E_diss (the mechanism's)        J
    offset + 15      W_ext (the mechanism's)         J
    offset + 16, 17  m_tank, T_tank (with a tank)    kg, K
    then             the air path's extra states     (with [leakage], [lines] or [heat])

With any of ``[leakage]``, ``[lines]``, ``[heat]`` the flows, heat and line volumes come
from :class:`rotcyl.air.path.AirPath` (its extra states follow the block above, the
tank's included); without them the drive is computed as before, bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.air import chamber, flow, valve
from rotcyl.air.gas import make_gas
from rotcyl.air.path import AirPath
from rotcyl.arrays import FloatArray
from rotcyl.config.air import check_tank
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.path_drive import path_rates
from rotcyl.coupled.vent import vent_chamber2


@dataclass(frozen=True)
class AirLayout:
    """Indices of the air block in a state vector that starts with ``offset`` mechanical states.

    The rigid engine's ``AirLayout(2)`` gives the module constants (``MASS`` = 2:4, ...).
    """

    offset: int

    def _pair(self, k: int) -> slice:
        return slice(self.offset + k, self.offset + k + 2)

    @property
    def mass(self) -> slice:
        """m_1, m_2 [kg]."""
        return self._pair(0)

    @property
    def temp(self) -> slice:
        """T_1, T_2 [K]."""
        return self._pair(2)

    @property
    def m_supply(self) -> slice:
        """Mass in through the supply paths [kg]."""
        return self._pair(4)

    @property
    def m_exhaust(self) -> slice:
        """Mass out through the exhausts [kg]."""
        return self._pair(6)

    @property
    def enthalpy(self) -> slice:
        """Enthalpy in [J]."""
        return self._pair(8)

    @property
    def heat(self) -> slice:
        """Wall heat into the gas [J]."""
        return self._pair(10)

    @property
    def work(self) -> slice:
        """Indicated work ∫(p_i - p_a) dV_i [J]."""
        return self._pair(12)

    @property
    def e_diss(self) -> int:
        """Dissipated energy [J]."""
        return self.offset + 14

    @property
    def w_ext(self) -> int:
        """External work [J]."""
        return self.offset + 15

    @property
    def m_tank(self) -> int:
        """Tank air mass [kg] (with a tank only)."""
        return self.offset + 16

    @property
    def t_tank(self) -> int:
        """Tank air temperature [K] (with a tank only)."""
        return self.offset + 17


class AirDrive:
    """Valves, flows, chamber balances and tank: the mechanism-independent right-hand side.

    Parameters
    ----------
    config : EngineConfig
        Geometry (bore, crank radius) of the chambers and the drive: ``[pneumatics]``
        and, optionally, ``[tank]`` (a finite tank behind a regulator; constant supply
        without it).

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section.
    """

    def __init__(self, config: EngineConfig) -> None:
        pn, tank = config.require_pneumatics("the air drive"), config.tank
        if tank is not None:
            check_tank(pn, tank)
        self.pn, self.tank = pn, tank
        self.gas = make_gas(pn.gas)
        self.geometry = chamber.ChamberGeometry(
            bore=config.geometry.bore,
            crank_radius=config.geometry.crank_radius,
            dead_volume=pn.dead_volume,
        )
        self.p_amb = pn.ambient_pressure
        self.h_amb = float(self.gas.enthalpy(pn.ambient_pressure, pn.ambient_temperature))
        #: the exhaust ports' sink: the ambient, or the imposed back-pressure
        self.p_exh = pn.exhaust_sink_pressure
        self.h_exh = float(self.gas.enthalpy(self.p_exh, pn.ambient_temperature))
        #: single-acting (pneumatics.active_chambers = 1): chamber 2 held at ambient
        self.vented = pn.active_chambers == 1
        self.rho_amb = float(self.gas.density(pn.ambient_pressure, pn.ambient_temperature))
        p_s = tank.regulator_pressure if tank is not None else pn.supply_pressure
        t_s = tank.initial_temperature if tank is not None else pn.supply_temperature
        self.p_supply_nominal, self.t_supply_nominal = p_s, t_s
        self.h_supply = float(self.gas.enthalpy(pn.supply_pressure, pn.supply_temperature))
        v_max = self.geometry.swept_volume + pn.dead_volume
        self.m_ref = float(self.gas.density(p_s, t_s)) * v_max
        self.e_ref = p_s * self.geometry.swept_volume
        if tank is not None:
            rho = float(self.gas.density(tank.initial_pressure, tank.initial_temperature))
            self.tank_mass0 = rho * tank.volume
        self.critical_ratios = np.array(
            [pn.supply_critical_ratio] * 2 + [pn.exhaust_critical_ratio] * 2
        )
        self.flow_coefficients = flow.laminar_coefficients(self.critical_ratios)
        #: (p_s - p_a) A: the largest gas force on the piston unit [N]
        self.force_scale = (p_s - self.p_amb) * self.geometry.piston_area
        self.release_threshold = 1e-9 * (p_s - self.p_amb) * 2.0 * self.geometry.crank_radius
        self.release_threshold *= self.geometry.piston_area
        sections = (config.leakage, config.lines, config.heat)
        self.path: AirPath | None = None
        if any(section is not None for section in sections):
            self.path = AirPath(pn, *sections, self.geometry, self.gas)

    def extra_offset(self, layout: AirLayout) -> int:
        """Index of the air path's first extra state (after the tank's, if any)."""
        return layout.offset + (18 if self.tank is not None else 16)

    def extra_dynamic(self, layout: AirLayout) -> list[int]:
        """Indices of the air path's states that feed back (line volumes, walls)."""
        if self.path is None:
            return []
        return [self.extra_offset(layout) + k for k in self.path.dynamic()]

    def n_states(self, layout: AirLayout) -> int:
        """Length of a state vector with this layout."""
        extra = self.path.n_extra if self.path is not None else 0
        return layout.offset + (18 if self.tank is not None else 16) + extra

    def scale(self, layout: AirLayout, mechanical: ArrayLike) -> FloatArray:
        """Scale of each state: ``mechanical`` for the first ``layout.offset``, then the air's."""
        scale = np.ones(self.n_states(layout))
        scale[: layout.offset] = mechanical
        scale[layout.mass] = scale[layout.m_supply] = scale[layout.m_exhaust] = self.m_ref
        scale[layout.temp] = self.t_supply_nominal
        scale[layout.enthalpy] = scale[layout.heat] = scale[layout.work] = self.e_ref
        scale[layout.e_diss] = scale[layout.w_ext] = self.e_ref
        if self.tank is not None:
            scale[layout.m_tank] = self.tank_mass0
            scale[layout.t_tank] = self.tank.initial_temperature
        if self.path is not None:
            k = self.extra_offset(layout)
            scale[k:] = self.path.scale(self.m_ref, self.e_ref, self.t_supply_nominal)
        return scale

    def initial_air(
        self,
        y: FloatArray,
        layout: AirLayout,
        volume: FloatArray,
        start_chambers: tuple[FloatArray, FloatArray] | None,
    ) -> None:
        """Set the chambers (ambient air at ``volume``, or ``start_chambers``) and the tank in y."""
        t_a = self.pn.ambient_temperature
        y[layout.mass] = self.gas.density(self.p_amb, t_a) * volume
        y[layout.temp] = t_a
        if start_chambers is not None:
            y[layout.mass], y[layout.temp] = start_chambers
        if self.tank is not None:
            y[layout.m_tank] = self.tank_mass0
            y[layout.t_tank] = self.tank.initial_temperature
        if self.path is not None:
            k = self.extra_offset(layout)
            extra = self.path.initial(self.p_supply_nominal, self.t_supply_nominal)
            y[k : k + extra.size] = extra  # states after these (a system's) are not the drive's

    def rates(
        self,
        y: FloatArray,
        dy: FloatArray,
        layout: AirLayout,
        phi: float,
        volume: FloatArray,
        volume_rate: FloatArray,
        strict: bool,
        omega: float | None = None,
        *,
        set_pressure: float | None = None,
        cutoff: float | None = None,
    ) -> dict[str, Any]:
        """Write the air block's and the tank's time derivatives into ``dy``.

        Parameters
        ----------
        y, dy : ndarray
            Unscaled state and its derivative (filled in here, except E_diss and W_ext).
        layout : AirLayout
            Where the air states sit.
        phi : float
            Block angle, which sets the valve [rad].
        volume, volume_rate : ndarray
            V_1, V_2 [m^3] and dV_i/dt [m^3/s].
        strict : bool
            Raise when a real-gas state lies outside the equation of state; otherwise
            solver trial iterates get ideal-gas values.
        omega : float, optional
            Block speed [rad/s]; needed by Annand's heat correlation (``[heat]``).
        set_pressure : float, optional
            The regulator's set pressure [Pa] (a controller's, ``[control]``): instead of
            ``tank.regulator_pressure``; without a tank the supply is throttled to it
            isenthalpically, p_s = min(set, supply_pressure).
        cutoff : float, optional
            The cut-off angle [rad] instead of ``pneumatics.admission_end``.

        Returns
        -------
        dict
            Pressures, temperatures, masses, flows, valve fractions, supply state (SI).
        """
        pn = self.pn
        m_floor = 1e-12 * self.m_ref
        mass = np.maximum(y[layout.mass], m_floor)
        temp = np.maximum(y[layout.temp], 1.0)
        if self.vented:  # chamber 2 is the ambient air in its volume
            mass[1], temp[1] = self.rho_amb * volume[1], pn.ambient_temperature
        state = self.gas.state(mass / volume, temp, strict)
        tank_diag: dict[str, float] = {}
        if self.tank is not None:
            m_t = max(float(y[layout.m_tank]), m_floor)
            t_t = max(float(y[layout.t_tank]), 1.0)
            tank_state = self.gas.state(m_t / self.tank.volume, t_t, strict)
            p_tank = float(tank_state.p)
            p_set = self.tank.regulator_pressure if set_pressure is None else set_pressure
            p_s = min(p_set, p_tank)
            h_s = float(tank_state.h)
            try:
                t_s = float(self.gas.temperature_ph(p_s, h_s))
            except ValueError:
                if strict:
                    raise
                t_s = t_t  # a trial iterate outside the real-gas range (see gas.state)
            tank_diag = {
                "p_tank": p_tank,
                "T_tank": t_t,
                "m_tank": m_t,
                "u_tank": float(tank_state.u),
            }
        elif set_pressure is None:
            p_s, h_s, t_s = pn.supply_pressure, self.h_supply, pn.supply_temperature
        else:  # a regulator on the constant supply: isenthalpic from the supply state
            p_s, h_s = min(set_pressure, pn.supply_pressure), self.h_supply
            t_s = pn.supply_temperature
            if p_s < pn.supply_pressure:
                try:
                    t_s = float(self.gas.temperature_ph(p_s, h_s))
                except ValueError:
                    if strict:
                        raise
        f_supply, f_exhaust = valve.open_fractions(phi, pn, cutoff)
        if self.vented:  # chamber 2's valves never open
            f_supply, f_exhaust = f_supply.copy(), f_exhaust.copy()
            f_supply[1] = f_exhaust[1] = 0.0
        if self.path is not None:
            return path_rates(
                self,
                y,
                dy,
                layout,
                mass,
                volume,
                volume_rate,
                state,
                temp,
                (p_s, t_s, h_s),
                f_supply,
                f_exhaust,
                omega,
                strict,
                tank_diag,
            )
        mdot = flow.mass_flow(
            np.array([p_s, p_s, state.p[0], state.p[1]]),
            np.array([t_s, t_s, temp[0], temp[1]]),
            np.array([state.p[0], state.p[1], self.p_exh, self.p_exh]),
            np.array([temp[0], temp[1], pn.ambient_temperature, pn.ambient_temperature]),
            np.concatenate([pn.supply_conductance * f_supply, pn.exhaust_conductance * f_exhaust]),
            self.critical_ratios,
            coefficients=self.flow_coefficients,
        )
        mdot_s, mdot_e = mdot[:2], mdot[2:]
        heat = (
            pn.wall_heat_coefficient
            * self.geometry.wall_area(volume)
            * (pn.wall_temperature - temp)
        )
        rates = chamber.chamber_rates(
            mass, volume, volume_rate, state, mdot_s, h_s, mdot_e, self.h_exh, heat
        )
        dy[layout.mass], dy[layout.temp] = rates.dm, rates.dT
        dy[layout.m_supply], dy[layout.m_exhaust] = mdot_s, mdot_e
        dy[layout.enthalpy], dy[layout.heat] = rates.enthalpy_flow, rates.heat_flow
        dy[layout.work] = (state.p - self.p_amb) * volume_rate
        if self.vented:
            vent, _ = vent_chamber2(
                self,
                dy,
                layout,
                float(volume_rate[1]),
                float(rates.dm[1]),
                float(rates.enthalpy_flow[1]),
                float(rates.heat_flow[1]),
                float(mdot_e[1]),
            )
            mdot_e = mdot_e.copy()
            mdot_e[1] += vent
        if self.tank is not None:
            h_out = float(np.sum(np.where(mdot_s > 0.0, h_s, state.h) * mdot_s))
            q_tank = self.tank.heat_conductance * (pn.ambient_temperature - t_t)
            dm = -float(np.sum(mdot_s))
            drho = dm / self.tank.volume
            dy[layout.m_tank] = dm
            dy[layout.t_tank] = (
                -h_out + q_tank - dm * float(tank_state.u) - m_t * float(tank_state.dudrho) * drho
            ) / (m_t * float(tank_state.cv))
        return {
            "p": state.p,
            "T": temp,
            "m": mass,
            "u": state.u,
            "V": volume,
            "f_supply": f_supply,
            "f_exhaust": f_exhaust,
            "mdot_supply": mdot_s,
            "mdot_exhaust": mdot_e,
            "p_supply": p_s,
            "T_supply": t_s,
            **tank_diag,
        }
