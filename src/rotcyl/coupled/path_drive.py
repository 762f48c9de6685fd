"""The air drive's right-hand side through the air path (``[leakage]``, ``[lines]``, ``[heat]``).

:meth:`rotcyl.coupled.drive.AirDrive.rates` hands over here when the config has any of
those sections: the flows, wall heat and line volumes come from
:class:`rotcyl.air.path.AirPath`, the chambers' temperatures from
:func:`rotcyl.air.lines.volume_temperature_rate`, and a tank feeds what the path draws
from the supply. The path's extra states sit after the drive's block (the tank's
included), at ``drive.extra_offset(layout)``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotcyl.air.lines import volume_temperature_rate
from rotcyl.arrays import FloatArray
from rotcyl.coupled.vent import vent_chamber2


def path_rates(
    drive: Any,
    y: FloatArray,
    dy: FloatArray,
    layout: Any,
    mass: FloatArray,
    volume: FloatArray,
    volume_rate: FloatArray,
    state: Any,
    temp: FloatArray,
    supply: tuple[float, float, float],
    f_supply: FloatArray,
    f_exhaust: FloatArray,
    omega: float | None,
    strict: bool,
    tank_diag: dict[str, float],
) -> dict[str, Any]:
    """:meth:`AirDrive.rates` through the air path (leakage, lines, heat: :mod:`rotcyl.air.path`).

    Parameters and returns as :meth:`rotcyl.coupled.drive.AirDrive.rates`, with the
    drive's chamber states (``mass``, ``temp``, ``state``), the supply set point
    ``(p [Pa], T [K], h [J/kg])``, the valve's open fractions and the tank's diagnostics
    already evaluated.
    """
    path, pn = drive.path, drive.pn
    assert path is not None
    if omega is None:
        if path.heat.model == "annand":
            raise ValueError("the air drive needs the block speed for Annand's heat correlation")
        omega = 0.0
    k = drive.extra_offset(layout)
    end = k + path.n_extra  # a system's states (rotcyl.loads.system) may follow
    conductance = np.concatenate(
        [pn.supply_conductance * f_supply, pn.exhaust_conductance * f_exhaust]
    )
    res = path.rates(
        y[k:end],
        mass,
        volume,
        state,
        temp,
        supply,
        conductance,
        drive.critical_ratios,
        drive.flow_coefficients,
        float(omega),
        1e-12 * drive.m_ref,
        strict,
        volume_rate=volume_rate,
    )
    d_temp = volume_temperature_rate(
        mass, volume, volume_rate, state, res.mass_in, res.enthalpy_in, res.heat_in
    )
    dy[layout.mass], dy[layout.temp] = res.mass_in, d_temp
    dy[layout.m_supply], dy[layout.m_exhaust] = res.valve_supply, res.valve_exhaust
    dy[layout.enthalpy], dy[layout.heat] = res.enthalpy_in, res.heat_in
    dy[layout.work] = (state.p - drive.p_amb) * volume_rate
    dy[k:end] = res.extra
    valve_exhaust = res.valve_exhaust
    if drive.vented:  # chamber 2 held at ambient; its vent leaves to the ambient
        vent_m, vent_h = vent_chamber2(
            drive,
            dy,
            layout,
            float(volume_rate[1]),
            float(res.mass_in[1]),
            float(res.enthalpy_in[1]),
            float(res.heat_in[1]),
            float(res.valve_exhaust[1]),
        )
        dy[k + 2] += vent_m
        dy[k + 4] += vent_h
        valve_exhaust = valve_exhaust.copy()
        valve_exhaust[1] += vent_m
    if drive.tank is not None:
        m_t, t_t = tank_diag["m_tank"], tank_diag["T_tank"]
        tank_state = drive.gas.state(m_t / drive.tank.volume, t_t, strict)
        q_tank = drive.tank.heat_conductance * (pn.ambient_temperature - t_t)
        dm = -res.source_mass
        drho = dm / drive.tank.volume
        dy[layout.m_tank] = dm
        dy[layout.t_tank] = (
            -res.source_enthalpy
            + q_tank
            - dm * float(tank_state.u)
            - m_t * float(tank_state.dudrho) * drho
        ) / (m_t * float(tank_state.cv))
    return {
        "p": state.p,
        "T": temp,
        "m": mass,
        "u": state.u,
        "V": volume,
        "f_supply": f_supply,
        "f_exhaust": f_exhaust,
        "mdot_supply": res.valve_supply,
        "mdot_exhaust": valve_exhaust,
        "p_supply": supply[0],
        "T_supply": supply[1],
        **tank_diag,
        **res.diag,
    }
