"""What a range run needs: the checked arguments, the run's config and the method's choice.

:func:`prepare` checks ``range()``'s arguments and the config (one line naming the
argument or key), puts the profile into ``[control]`` (a constant ``speed`` or a CSV
``profile``, repeated as a drive cycle), tunes a PI controller on the regulator's set
pressure when the config has no ``[control]`` (:func:`default_control`), starts the
vehicle at the profile's first speed and says which method is valid
(:func:`averaged_validity`).

The default controller. A vehicle on output 2 at speed v is, to the controller, the
plant m_e v' = (eta i_f / r_w) k_T (u - u*) about its operating point, with
m_e = m + (J_eng + J_dt) i_f^2 / r_w^2 and k_T = dT/dp_s the engine's mean torque per unit
supply pressure (two cyclic steady states at the set speed). The gains place the closed
loop's poles at w_n = :data:`CONTROL_BANDWIDTH` with critical damping
(:func:`rotcyl.loads.control.pi_gains`): a 2 % settling time of 5.39 / w_n
(:func:`rotcyl.loads.control.pi_settling_time`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np

from rotcyl.config.control import Control
from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import quote
from rotcyl.coupled.events import SpeedGrace
from rotcyl.errors import ConfigError
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.control import pi_gains, pi_settling_time
from rotcyl.loads.system import pack
from rotcyl.loads.vehicle import output_speed, road_load
from rotcyl.series_file import read_series

#: Default speed band [m/s]: 2 mph, the drive-trace tolerance of chassis-dynamometer tests
#: (US 40 CFR 86.115-78(b)(1)).
DEFAULT_TOLERANCE = 0.44704 * 2.0
#: Default time [s] after the start and after each step of the profile before the speed
#: error is judged.
DEFAULT_GRACE = 10.0
#: Natural frequency [rad/s] of the default controller's closed loop.
CONTROL_BANDWIDTH = 1.0
#: The averaged method holds while a revolution is this short a part of the fastest time
#: scale of the loop (the integral and tracking times, the profile's sample spacing) [-].
AVERAGED_REVOLUTION_SHARE = 0.05

Method = Literal["auto", "averaged", "full"]


@dataclass(frozen=True)
class RangeSetup:
    """A range run, ready to integrate.

    Attributes
    ----------
    config : EngineConfig
        The run's config: the caller's with the profile in ``[control]`` and the vehicle
        starting at the profile's first speed.
    tolerance : float
        Speed band [m/s].
    grace : float
        Time after the start and each step before the error is judged [s].
    max_time : float
        Longest run [s].
    output_dt : float
        Sampling interval of the series [s].
    step_times : tuple of float
        Times the profile jumps [s] (steps; none for a constant or a file).
    period : float
        Period of a repeated profile [s] (0: none).
    method : str
        ``"averaged"`` or ``"full"``: the method that runs.
    method_reason : str
        Why that one (and why not the other).
    tuned : dict
        The default controller's plant and gains (empty when the config had a
        ``[control]``).
    """

    config: EngineConfig
    tolerance: float
    grace: float
    max_time: float
    output_dt: float
    step_times: tuple[float, ...]
    period: float
    method: str
    method_reason: str
    tuned: dict[str, Any]

    @property
    def speed_grace(self) -> SpeedGrace:
        """When the speed error is not judged (the speed-error event's, compiled too)."""
        return SpeedGrace(self.grace, self.step_times, self.period)

    def in_grace(self, t: float) -> bool:
        """True while the speed error is not judged at time ``t`` [s]."""
        return self.speed_grace(t)


def _positive(name: str, value: Any, unit: str) -> float:
    if (
        not isinstance(value, int | float)
        or isinstance(value, bool)
        or not math.isfinite(float(value))
        or not value > 0.0
    ):
        raise ConfigError(f"{name} = {quote(value)} is invalid: allowed is a number > 0 [{unit}]")
    return float(value)


def prepare(
    config: EngineConfig,
    profile: str | Path | None,
    speed: float | None,
    *,
    tolerance: float | None,
    grace: float | None,
    method: Method,
    max_time: float | None,
    output_dt: float | None,
    repeat: bool,
) -> RangeSetup:
    """Check the arguments of ``range()`` and build its :class:`RangeSetup` (module docstring).

    Raises
    ------
    ConfigError
        One line naming the argument or the key.
    """
    config.require_tank("range()")
    if config.vehicle is None:
        raise ConfigError(
            "range() needs a [vehicle] section: allowed is a config with [pneumatics], [tank] "
            "and [vehicle] (e.g. rotcyl.preset('pneumobil'))"
        )
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for range(): allowed "
            "is 'rigid' (the air drive with a vehicle and a controller)"
        )
    if method not in ("auto", "averaged", "full"):
        raise ConfigError(
            f"method = {quote(method)} is invalid: allowed are 'auto', 'averaged', 'full'"
        )
    if profile is not None and speed is not None:
        raise ConfigError("profile and speed are both given: allowed is one of them")
    tol = DEFAULT_TOLERANCE if tolerance is None else _positive("tolerance", tolerance, "m/s")
    wait = DEFAULT_GRACE if grace is None else float(grace)
    if grace is not None and not (math.isfinite(wait) and wait >= 0.0):
        raise ConfigError(f"grace = {quote(grace)} is invalid: allowed is a number >= 0 [s]")
    if speed is not None:
        _positive("speed", speed, "m/s")
    ctl = config.control
    if ctl is None and profile is None and speed is None:
        raise ConfigError(
            "range() needs profile= or speed= (or a [control] with a profile): allowed is a "
            "speed [m/s] or a CSV file of time and speed"
        )
    if ctl is not None and ctl.measure != "vehicle_speed":
        raise ConfigError(
            "control.measure = 'block_speed' is invalid for range(): allowed is "
            "'vehicle_speed' (the range follows a vehicle's speed profile)"
        )
    values: dict[str, Any] = {}
    if speed is not None or profile is not None:
        values.update({"speed": None, "steps": None, "profile_file": None})
        if speed is not None:
            values["speed"] = float(speed)
        else:
            series = read_series(str(Path(profile).expanduser().resolve()), "speed", "profile")  # type: ignore[arg-type]
            if series.kind != "vehicle_speed":
                raise ConfigError(
                    f"profile {quote(Path(series.path).name)} holds a block speed: allowed is a "
                    "vehicle speed (m/s, km/h or mph)"
                )
            values["profile_file"] = series.path
            values["profile_repeat"] = bool(repeat)
    run = config
    tuned: dict[str, Any] = {}
    if ctl is None:
        run, tuned = default_control(config, values)
    elif values:
        run = config.with_values({f"control.{k}": v for k, v in values.items()})
    sp = pack(run)
    v0 = float(sk.set_speed(0.0, sp))
    vehicle = run.vehicle
    assert vehicle is not None
    horizon = max_time if max_time is not None else default_max_time(run)
    _positive("max_time", horizon, "s")
    dt = output_dt if output_dt is not None else min(0.02, horizon / 1000.0)
    _positive("output_dt", dt, "s")
    run = run.with_values(
        {
            "initial.omega_block": float(output_speed(vehicle, v0)),
            "simulation.t_end": float(horizon),
            "simulation.output_dt": float(min(dt, horizon)),
            "simulation.max_samples": int(min(max(horizon / dt * 1.01 + 10, 2.0), 5.0e7)),
        }
    )
    assert run.control is not None
    steps, period = _profile_times(run.control)
    setup = RangeSetup(
        config=run,
        tolerance=tol,
        grace=wait,
        max_time=float(horizon),
        output_dt=float(dt),
        step_times=steps,
        period=period,
        method="full",
        method_reason="",
        tuned=tuned,
    )
    valid, why = averaged_validity(setup)
    if method == "averaged" and not valid:
        raise ConfigError(
            f"method = 'averaged' is invalid here: {why}; allowed is 'full' or 'auto'"
        )
    chosen = "averaged" if (method == "averaged" or (method == "auto" and valid)) else "full"
    reason = (
        "the cycle-averaged engine holds: " + why
        if chosen == "averaged"
        else (
            "asked for" if method == "full" else "the cycle-averaged engine does not hold: " + why
        )
    )
    return RangeSetup(**{**setup.__dict__, "method": chosen, "method_reason": reason})


def _profile_times(ctl: Control) -> tuple[tuple[float, ...], float]:
    """The profile's step times [s] and its repetition period [s] (0 when not repeated)."""
    if ctl.steps is not None:
        return tuple(float(t) for t, _ in ctl.steps[1:]), 0.0
    if ctl.profile_file is not None and ctl.profile_repeat:
        series = read_series(ctl.profile_file, "speed", "control.profile_file")
        return (), float(series.t[-1] - series.t[0])
    return (), 0.0


def profile_speeds(config: EngineConfig) -> tuple[float, float, float]:
    """Lowest, highest set speed [m/s] of ``config.control``'s profile, and its shortest time step [s]."""
    ctl = config.control
    assert ctl is not None
    if ctl.speed is not None:
        return ctl.speed, ctl.speed, math.inf
    if ctl.steps is not None:
        speeds = [v for _, v in ctl.steps]
        times = [t for t, _ in ctl.steps]
        gap = float(np.min(np.diff(times))) if len(times) > 1 else math.inf
        return min(speeds), max(speeds), gap
    assert ctl.profile_file is not None
    series = read_series(ctl.profile_file, "speed", "control.profile_file")
    return float(series.value.min()), float(series.value.max()), float(np.min(np.diff(series.t)))


def averaged_validity(setup: RangeSetup) -> tuple[bool, str]:
    """Whether the cycle-averaged engine represents this run, and why (one clause)."""
    cfg = setup.config
    ctl = cfg.control
    assert ctl is not None and cfg.vehicle is not None
    if ctl.actuator != "supply_pressure":
        return False, (
            f"control.actuator = {ctl.actuator!r}: the averaged engine is tabulated over the "
            "supply pressure only"
        )
    if cfg.load.load_file is not None:
        return False, "load.load_file: a load that changes within a revolution is not averaged"
    low, high, gap = profile_speeds(cfg)
    if not low - setup.tolerance > 0.0:
        return False, (
            f"the profile comes within the tolerance of standstill ({low:.3g} m/s): the "
            "start and stops are resolved revolution by revolution"
        )
    omega = float(output_speed(cfg.vehicle, low - setup.tolerance))
    revolution = 2.0 * math.pi / omega
    integral_time = ctl.proportional_gain / ctl.integral_gain if ctl.integral_gain > 0 else math.inf
    fastest = min(integral_time, gap, ctl.tracking)
    if not revolution <= AVERAGED_REVOLUTION_SHARE * fastest:
        return False, (
            f"a revolution ({revolution:.3g} s at the lowest speed) is not short against the "
            f"loop's fastest time scale ({fastest:.3g} s)"
        )
    return True, (
        f"a revolution takes at most {revolution:.3g} s, under "
        f"{100 * AVERAGED_REVOLUTION_SHARE:g} % of the loop's fastest time scale ({fastest:.3g} s), "
        f"and the profile stays {low - setup.tolerance:.3g} m/s or more above standstill"
    )


def default_max_time(config: EngineConfig) -> float:
    """A bound on the run [s]: the time the tank's exergy lasts at the road load's power, halved.

    No air engine converts more than half of its tank's exergy into traction work, so the
    run ends well before (the speed error or the tank's pressure ends it).
    """
    from rotcyl.air.gas import make_gas
    from rotcyl.studies.tank.balance import tank_exergy

    tank, pn, vehicle = config.tank, config.pneumatics, config.vehicle
    assert tank is not None and pn is not None and vehicle is not None
    exergy = tank_exergy(make_gas(pn.gas), tank, pn.ambient_pressure, pn.ambient_temperature)
    _, high, _ = profile_speeds(config)
    low, _, _ = profile_speeds(config)
    v = max(0.5 * (low + high), 0.1)
    power = float(road_load(vehicle, v)) * v
    return float(min(0.5 * exergy / max(power, 1.0), 1.0e6))


def default_control(
    config: EngineConfig, profile: dict[str, Any]
) -> tuple[EngineConfig, dict[str, Any]]:
    """``config`` with a PI on the regulator's set pressure tuned to its vehicle (module docstring).

    The limits: from 10 % of the regulator pressure's gauge above ambient up to
    ``tank.regulator_pressure`` (the controller throttles below the regulator's setting);
    the bias u0: the set pressure whose mean torque carries the steady road load at the
    profile's speed (a bumpless start).
    """
    from rotcyl.coupled.cycle import steady_cycle
    from rotcyl.rigid.numeric import RigidModel

    tank, pn, vehicle = config.tank, config.pneumatics, config.vehicle
    assert tank is not None and pn is not None and vehicle is not None
    p_high = tank.regulator_pressure
    p_low = pn.exhaust_sink_pressure + 0.1 * (p_high - pn.exhaust_sink_pressure)
    draft = Control(
        actuator="supply_pressure",
        measure="vehicle_speed",
        proportional_gain=1.0,
        integral_gain=1.0,
        actuator_min=p_low,
        actuator_max=p_high,
        **{k: v for k, v in profile.items() if v is not None},
    )
    probe = config.model_copy(update={"control": draft})
    v_set = float(sk.set_speed(0.0, pack(probe)))
    low, high, _ = profile_speeds(probe)
    v_ref = max(v_set, 0.5 * (low + high), 0.5)
    omega = float(output_speed(vehicle, v_ref))
    bare = config.constant_supply().model_copy(update={"vehicle": None, "control": None})
    torques = []
    pressures = (p_high, 0.5 * (p_high + p_low))
    for p in pressures:
        drive = bare.with_drive(pn.model_copy(update={"supply_pressure": float(p)}))
        torques.append(steady_cycle(drive, omega, tol=1e-3, max_cycles=30).metrics.mean_torque)
    k_torque = (torques[0] - torques[1]) / (pressures[0] - pressures[1])
    if not k_torque > 0.0:
        raise ConfigError(
            f"range() cannot tune its controller: the engine's torque at {omega:.4g} rad/s does "
            "not rise with the supply pressure; allowed is a config with a [control] section"
        )
    j_engine = float(np.mean(RigidModel(config).terms(np.linspace(0, 2 * np.pi, 360)).J))
    ratio = vehicle.final_drive_ratio / vehicle.wheel_radius
    mass = vehicle.mass + (j_engine + vehicle.drivetrain_inertia) * ratio**2
    gain = k_torque * vehicle.final_drive_efficiency * ratio / mass  # [m/s^2 per Pa]
    kp, ki = pi_gains(1.0 / gain, 0.0, CONTROL_BANDWIDTH, 1.0)
    # a bumpless start: u0 the set pressure whose mean torque carries the steady load
    # (linear between the two cycles), so the run starts near its operating point
    from rotcyl.loads.system import steady_torque, system_of
    from rotcyl.studies.tank.response import load_torque

    needed = load_torque(RigidModel(config)) + steady_torque(system_of(probe), omega)
    u_star = pressures[0] - (torques[0] - needed) / k_torque
    u_star = float(min(max(u_star, p_low), p_high))
    tuned = draft.model_copy(
        update={"proportional_gain": kp, "integral_gain": ki, "actuator_bias": u_star}
    )
    run = config.model_copy(update={"control": tuned})
    run = run.with_values({})  # validated again as a whole
    facts = {
        "plant_gain_m_s2_per_Pa": gain,
        "torque_per_pressure_Nm_per_Pa": k_torque,
        "effective_mass_kg": mass,
        "tuning_speed_rad_s": omega,
        "natural_frequency_rad_s": CONTROL_BANDWIDTH,
        "proportional_gain": kp,
        "integral_gain": ki,
        "settling_time_2pct_s": pi_settling_time(1.0 / gain, 0.0, kp, ki),
        "steady_set_pressure_Pa": u_star,
    }
    return run, facts
