"""Unit and meaning of the columns of the engine in a system (load laws, vehicle, control).

The time-series columns the models add with ``[load]`` laws, ``[vehicle]`` and
``[control]`` (:mod:`rotcyl.loads.system`), and those of ``range.csv`` (the range study).
:mod:`rotcyl.columns` joins them into its tables. Signs: a load torque resists its output's
forward rotation; a force on the vehicle is positive forward.
"""

from __future__ import annotations

from collections.abc import Mapping


def _c(unit: str, quantity: str, meaning: str) -> tuple[str, str, str]:
    return unit, quantity, meaning


#: (unit, quantity, meaning) of each time-series column of the system.
SYSTEM_COLUMNS: Mapping[str, tuple[str, str, str]] = {
    "torque_load_law": _c("N m", "torque", "torque of the [load] laws resisting load.law_output"),
    "power_load_law": _c("W", "power", "power taken by the [load] laws"),
    "work_load_law": _c("J", "energy", "work taken by the [load] laws since t = 0"),
    "torque_generator": _c("N m", "torque", "generator torque k w resisting load.law_output"),
    "power_electrical": _c("W", "power", "generator's electrical power eta k w^2"),
    "energy_electrical": _c("J", "energy", "generator's electrical energy since t = 0"),
    "vehicle_speed": _c("m/s", "velocity", "vehicle speed w_2 r_w / i_f"),
    "distance": _c("m", "length", "distance the vehicle covered since t = 0"),
    "vehicle_acceleration": _c("m/s^2", "acceleration", "vehicle acceleration dv/dt"),
    "traction_force": _c(
        "N", "force", "force of the driven wheels on the vehicle, m dv/dt + road load"
    ),
    "road_load": _c(
        "N", "force", "rolling resistance, grade and aerodynamic drag, against the motion"
    ),
    "torque_vehicle": _c(
        "N m", "torque", "torque of the final drive resisting output 2 (inertia included)"
    ),
    "power_traction": _c("W", "power", "traction force times vehicle speed"),
    "power_driveline_loss": _c("W", "power", "power lost in the final drive"),
    "work_vehicle": _c("J", "energy", "work output 2 did on the final drive since t = 0"),
    "work_traction": _c("J", "energy", "work of the traction force since t = 0"),
    "set_vehicle_speed": _c("m/s", "velocity", "the controller's set point: vehicle speed"),
    "set_omega_block": _c("rad/s", "angular velocity", "the controller's set point: block speed"),
    "actuator_supply_pressure": _c("Pa", "pressure", "the controller's regulator set pressure"),
    "actuator_supply_pressure_unclipped": _c(
        "Pa", "pressure", "the PI's set pressure before its limits"
    ),
    "actuator_cutoff": _c("rad", "angle", "the controller's cut-off angle (admission end)"),
    "actuator_cutoff_unclipped": _c("rad", "angle", "the PI's cut-off angle before its limits"),
    "actuator_drive_torque": _c("N m", "torque", "the controller's torque driving the block"),
    "actuator_drive_torque_unclipped": _c(
        "N m", "torque", "the PI's drive torque before its limits"
    ),
}

#: The columns of ``range.csv`` beyond :data:`SYSTEM_COLUMNS` names (file -> column -> entry).
RANGE_COLUMNS: Mapping[str, tuple[str, str, str]] = {
    "t": _c("s", "time", "time from the start of the range run"),
    "omega_block": _c("rad/s", "angular velocity", "block speed (cycle mean: averaged method)"),
    "p_tank": _c("Pa", "pressure", "absolute tank pressure"),
    "T_tank": _c("K", "temperature", "tank air temperature"),
    "m_tank": _c("kg", "mass", "air mass in the tank"),
    "p_supply": _c("Pa", "pressure", "regulator outlet pressure"),
    "T_supply": _c("K", "temperature", "regulator outlet temperature"),
    **{
        name: SYSTEM_COLUMNS[name]
        for name in (
            "vehicle_speed",
            "set_vehicle_speed",
            "distance",
            "actuator_supply_pressure",
            "actuator_cutoff",
            "actuator_drive_torque",
            "traction_force",
            "road_load",
            "power_traction",
            "work_traction",
        )
    },
}
