"""A road vehicle on output shaft 2 (``[vehicle]``): road load, reflected inertia, packing.

The engine drives the vehicle through output 2 and a final drive of ratio i_f (output-2
speed over wheel speed) and efficiency eta; the vehicle speed is v = w_2 r_w / i_f and
its distance r_w / i_f times output 2's angle since the start. The road load
(Gillespie, Fundamentals of Vehicle Dynamics, 1992, ch. 4; Guzzella and Sciarretta,
Vehicle Propulsion Systems, 2013, sec. 2.1) is

    F_road = C_rr m g cos(theta) tanh(v / v_s) + m g sin(theta) + rho C_d A (v + v_w)|v + v_w| / 2

with theta = atan(grade); tanh(v / v_s) is a regularised sign (rolling resistance builds
up over ``rolling_speed_scale`` from standstill). At output 2 the vehicle is the torque

    T_s = J_dt a_2 + kappa (J_m a_2 + R),   J_m = m r_w^2 / i_f^2,   R = F_road r_w / i_f

with kappa = 1/eta while the engine drives the wheels and eta while they drive it
(:mod:`rotcyl.loads.system_kernel`). The traction force is F_t = m dv/dt + F_road.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.system import Vehicle
from rotcyl.loads import system_kernel as sk


def pack_vehicle(vehicle: Vehicle | None, sp: FloatArray) -> None:
    """Write ``vehicle`` into the header ``sp`` (nothing without one)."""
    if vehicle is None:
        return
    theta = math.atan(vehicle.grade)
    sp[sk.VEH_ON] = 1.0
    sp[sk.V_MASS], sp[sk.V_RADIUS] = vehicle.mass, vehicle.wheel_radius
    sp[sk.V_RATIO], sp[sk.V_ETA] = vehicle.final_drive_ratio, vehicle.final_drive_efficiency
    sp[sk.V_CRR], sp[sk.V_CDA], sp[sk.V_RHO] = (
        vehicle.rolling_resistance,
        vehicle.drag_area,
        vehicle.air_density,
    )
    sp[sk.V_SIN], sp[sk.V_COS] = math.sin(theta), math.cos(theta)
    sp[sk.V_G], sp[sk.V_JDT] = vehicle.gravity, vehicle.drivetrain_inertia
    sp[sk.V_WIND], sp[sk.V_SCALE] = vehicle.wind_speed, vehicle.rolling_speed_scale


def road_load(vehicle: Vehicle, speed: ArrayLike) -> FloatArray:
    """F_road [N] at vehicle speeds ``speed`` [m/s] (module docstring).

    Examples
    --------
    >>> from rotcyl.config.system import Vehicle
    >>> car = Vehicle(mass=100.0, wheel_radius=0.25, final_drive_ratio=4.0,
    ...               rolling_resistance=0.01, gravity=10.0)
    >>> round(float(road_load(car, 5.0)), 6)
    10.0
    """
    v = np.asarray(speed, dtype=float)
    theta = math.atan(vehicle.grade)
    weight = vehicle.mass * vehicle.gravity
    air = v + vehicle.wind_speed
    return (
        vehicle.rolling_resistance
        * weight
        * math.cos(theta)
        * np.tanh(v / vehicle.rolling_speed_scale)
        + weight * math.sin(theta)
        + 0.5 * vehicle.air_density * vehicle.drag_area * air * np.abs(air)
    )


def output_speed(vehicle: Vehicle, speed: ArrayLike) -> FloatArray:
    """Output-2 speed [rad/s] at vehicle speed ``speed`` [m/s]: w_2 = v i_f / r_w."""
    return np.asarray(speed, dtype=float) * vehicle.final_drive_ratio / vehicle.wheel_radius


def steady_torque(vehicle: Vehicle, speed: ArrayLike) -> FloatArray:
    """Shaft torque at output 2 [N m] that holds vehicle speed ``speed`` [m/s] steady.

    R / eta while the road load resists (the engine drives), R eta when it pushes
    (downhill), R = F_road r_w / i_f.
    """
    r = road_load(vehicle, speed) * vehicle.wheel_radius / vehicle.final_drive_ratio
    eta = vehicle.final_drive_efficiency
    return np.where(r > 0.0, r / eta, r * eta)


def reflected_inertia(vehicle: Vehicle) -> float:
    """The vehicle's mass and drive train at output 2, J_m + J_dt [kg m^2] (eta = 1)."""
    ratio = vehicle.wheel_radius / vehicle.final_drive_ratio
    return vehicle.mass * ratio * ratio + vehicle.drivetrain_inertia
