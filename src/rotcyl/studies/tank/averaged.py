"""Cycle-averaged tank run: the tank's slow balance, the engine's quasi-steady response.

Two time scales. The shop-air engine turns at ≈ 270 rad/s (43 revolutions a second); a
10 L tank at 20 MPa lasts minutes, thousands of revolutions, and the full coupled run
costs about 25 ms of computing per revolution (compiled kernel; 0.2–0.4 s on the numpy
one). Over one revolution the tank barely
changes, so the averaged method integrates only the tank's mass and energy balance
(:func:`rotcyl.studies.tank.balance.integrate_tank`) with the engine replaced by its
cycle-averaged response at the current supply state (p_s, T_s) behind the isenthalpic
regulator: the running speed ω*, the air flow ṁ = m_rev ω*/2π and the power to the
load T_load ω*, tabulated over the supply states of the run and interpolated
(:mod:`rotcyl.studies.tank.response`, which also decides the stall).

Steps of :func:`tank_averaged`:

1. pilot: the response at the initial supply state (p_reg, T_s0), and ω_stall from its
   cycle;
2. a pilot run of the balance with that response held constant gives the range of T_s
   the tank visits, widened by a quarter of its span on each side that is not the start;
3. the table over that range (the pilot is its node at T_s0), in parallel;
4. the run with the table; if its T_s leaves the range by more than 5 % of the span, the
   table is rebuilt around the run (at most ``max_rebuilds`` times).

What the quasi-steady response neglects. It holds the speed at ω* at every instant: the
flywheel's kinetic energy ½ J ω*² (1.8 kJ on the pneumobil preset, 3.1 % of its shaft
work) is neither spent on the start-up from rest nor changed when ω* changes (the full
run spends it at the start and ends with it still in the flywheel), and the speed lags
nothing (its time constant J / (∂T_hold/∂ω) is 2.5 s there, against a run of 126 s).
The first revolutions of a start (chambers filling, the shaft released) are left out
too, and so is the speed ripple (mean speed and ω* differ at second order in it).
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Callable
from typing import Any

import numpy as np

from rotcyl.air.gas import make_gas
from rotcyl.config.air import check_tank
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.loads.system import SystemLoads, steady_torque, system_of
from rotcyl.progress import ProgressFn, part, report
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.studies.tank.balance import (
    ConstantResponse,
    TankRun,
    TankSeries,
    integrate_tank,
    isothermal_exergy,
    supply_state,
    tank_exergy,
)
from rotcyl.studies.tank.response import (
    PILOT_SAMPLES,
    SINGLE_NODE_SPAN,
    TWO_PI,
    build_table,
    flywheel_stall_speed,
    load_torque,
    operating_point,
)

#: Extrapolation beyond the temperature range allowed before a rebuild [-] of its span.
COVERAGE_TOLERANCE = 0.05


def temperature_range(path: FloatArray, start: float, margin: float) -> tuple[float, float]:
    """The range of supply temperatures [K] of ``path``, widened by ``margin`` of its span.

    The start of the run is exact, so an end of the range at ``start`` is not widened.
    """
    lower, upper = float(np.min(path)), float(np.max(path))
    span = upper - lower
    if span < SINGLE_NODE_SPAN:
        return start, start
    if lower < start:
        lower -= margin * span
    if upper > start:
        upper += margin * span
    return lower, upper


#: Shares of :func:`tank_averaged`'s progress: the pilot cycle ends at PILOT_SHARE, the
#: response table at TABLE_SHARE, the tank run has the rest [-].
PILOT_SHARE, TABLE_SHARE = 0.1, 0.95


def tank_averaged(
    config: EngineConfig,
    *,
    temperature_nodes: int = 5,
    pressure_nodes: int = 4,
    stall_speed: float | None = None,
    workers: int | None = None,
    samples: int = 401,
    max_rebuilds: int = 2,
    progress: ProgressFn | None = None,
) -> TankRun:
    """Run on the tank to depletion or stall with the cycle-averaged engine response.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads (its ``initial`` state is not used: the engine runs at ω*) and
        the drive: ``[pneumatics]`` (its supply state is replaced by the regulator's
        output) and ``[tank]``. Another drive:
        :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
    temperature_nodes, pressure_nodes : int
        Nodes of the response table in T_s (>= 1) and in p_s below the regulator (>= 2;
        used only when ``tank.minimum_pressure < tank.regulator_pressure``).
    stall_speed : float, optional
        ω_stall [rad/s]; default the flywheel estimate on the pilot cycle.
    workers : int, optional
        Worker processes for the table; default the CPUs this process may use.
    samples : int
        Samples of the series.
    max_rebuilds : int
        Times the table may be rebuilt when the run leaves its temperature range.
    progress : callable, optional
        Handed the fraction done [-] (:mod:`rotcyl.progress`): the pilot cycle to
        :data:`PILOT_SHARE`, the table's columns to :data:`TABLE_SHARE` (a rebuild runs
        its columns again while the bar holds), then the tank run.

    Returns
    -------
    TankRun
        ``details`` holds the pilot, the stall speed, the table, its temperature range
        and whether the run stayed in it (``table_covers_run``), the tank's heat input
        and first-law residual, and the wall time.

    Raises
    ------
    ConfigError
        Without ``[pneumatics]`` and ``[tank]``, or a parameter out of its range (one
        line naming it).
    SolverError
        When an integration fails, or the response cannot be computed.
    """
    start = time.perf_counter()
    tank = config.require_tank("tank_averaged()")
    pneumatics = config.require_pneumatics("tank_averaged()")
    check_tank(pneumatics, tank)
    if temperature_nodes < 1:
        raise ConfigError(f"temperature_nodes = {temperature_nodes!r} is invalid: allowed is >= 1")
    if pressure_nodes < 2:
        raise ConfigError(f"pressure_nodes = {pressure_nodes!r} is invalid: allowed is >= 2")
    if samples < 2:
        raise ConfigError(f"samples = {samples!r} is invalid: allowed is >= 2")
    if max_rebuilds < 0:
        raise ConfigError(f"max_rebuilds = {max_rebuilds!r} is invalid: allowed is >= 0")
    if stall_speed is not None and not stall_speed > 0.0:
        raise ConfigError(f"stall_speed = {stall_speed!r} is invalid: allowed is > 0 [rad/s]")
    if workers is not None and workers < 1:
        raise ConfigError(f"workers = {workers!r} is invalid: allowed is >= 1")
    gas = make_gas(pneumatics.gas)
    rigid = RigidModel(config)
    constant = load_torque(rigid)
    system = system_of(config)  # speed laws and a vehicle: a load that varies with the speed
    torque: float | Callable[[float], float] = constant
    if system is not None:
        torque = functools.partial(_load_at, constant, system)
    m0 = float(gas.density(tank.initial_pressure, tank.initial_temperature)) * tank.volume
    s0 = supply_state(gas, tank, m0, tank.initial_temperature)
    p_s0, t_s0 = s0["p_supply"], s0["T_supply"]
    exergy = (
        tank_exergy(gas, tank, pneumatics.ambient_pressure, pneumatics.ambient_temperature),
        isothermal_exergy(tank.volume, tank.initial_pressure, pneumatics.ambient_pressure),
    )
    pilot, eng = operating_point(config, p_s0, t_s0, rigid=rigid, samples_per_cycle=PILOT_SAMPLES)
    report(progress, PILOT_SHARE)
    t_amb = pneumatics.ambient_temperature
    details: dict[str, Any] = {"load_torque": constant, "initial_supply": [p_s0, t_s0]}
    if pilot is None:
        series, end = integrate_tank(gas, tank, t_amb, ConstantResponse(0.0, 0.0), torque)
        details.update(
            pilot=None,
            table=None,
            stall_reason="no running speed at the initial supply state: the drive cannot "
            "carry the load",
            wall_time_s=time.perf_counter() - start,
        )
        report(progress, 1.0)
        return _outcome(config, series, end, exergy, details)
    m_rev = pilot.cycle.metrics.air_mass
    omega_stall = stall_speed if stall_speed is not None else flywheel_stall_speed(eng, pilot)
    details["pilot"] = {
        "speed": pilot.speed,
        "air_per_revolution": m_rev,
        "steady_cycles": pilot.evaluations,
    }
    details["stall_speed"] = omega_stall
    constant = ConstantResponse(pilot.speed, pilot.speed * m_rev / TWO_PI)
    path, _ = integrate_tank(gas, tank, t_amb, constant, torque, samples=201)
    t_range = temperature_range(path.T_supply, t_s0, 0.25)
    cpus = workers if workers is not None else len(os.sched_getaffinity(0))
    for rebuild in range(max_rebuilds + 1):
        table = build_table(
            config,
            t_range,
            temperature_nodes=temperature_nodes,
            pressure_nodes=pressure_nodes,
            stall_speed=omega_stall,
            guess=pilot.speed,
            known={t_s0: (pilot.speed, m_rev)},  # p_s0 is the regulator pressure
            workers=cpus,
            progress=part(progress, PILOT_SHARE, TABLE_SHARE),
        )
        series, end = integrate_tank(gas, tank, t_amb, table, torque, samples=samples)
        lower, upper = t_range
        slack = max(COVERAGE_TOLERANCE * (upper - lower), 0.5 * SINGLE_NODE_SPAN)
        covered = series.T_supply.min() >= lower - slack and series.T_supply.max() <= upper + slack
        if covered or rebuild == max_rebuilds:
            break
        t_range = temperature_range(series.T_supply, t_s0, 0.1)
    details.update(
        table=table.to_dict(),
        temperature_range=list(t_range),
        table_covers_run=bool(covered),
        rebuilds=rebuild,
        workers=cpus,
        energy_residual=end["energy_residual"],
        heat_in=end["heat_in"],
        regulator_time=end["regulator_time"],
        wall_time_s=time.perf_counter() - start,
    )
    report(progress, 1.0)
    return _outcome(config, series, end, exergy, details)


def _load_at(constant: float, system: SystemLoads, omega: float) -> float:
    """The load torque on the block at steady speed ``omega`` [N m]: constant plus the system's."""
    return constant + steady_torque(system, omega)


def _outcome(
    config: EngineConfig,
    series: TankSeries,
    end: dict[str, Any],
    exergy: tuple[float, float],
    details: dict[str, Any],
) -> TankRun:
    """The averaged run's TankRun; ``exergy`` is (tank exergy, isothermal exergy) [J]."""
    return TankRun(
        method="averaged",
        series=series,
        run_time=end["run_time"],
        shaft_work=end["shaft_work"],
        air_used=end["air_used"],
        initial_mass=end["initial_mass"],
        exergy=exergy[0],
        depleted=end["event"] == "depleted",
        stalled=end["event"] == "stalled",
        config=config,
        isothermal_exergy=exergy[1],
        details=details,
    )
