"""Running on a finite tank behind a regulator, to depletion or a stall: ``rotcyl tank``.

:func:`tank_run` is the study: ``tank_run(config, method=...)`` returns a
:class:`~rotcyl.studies.tank.balance.TankRun` (``to_pandas()``, ``plot()``,
``summary``, ``message``, ``save(folder)``). Two methods:

* ``"full"`` (:func:`tank_full`): the coupled simulation of engine and tank
  (:func:`rotcyl.coupled.run.simulate_pneumatic`), every revolution resolved
  (about 5 ms of computing per revolution on the compiled kernel and its BDF stepper,
  7 times that on LSODA, 0.2–0.4 s on the numpy kernel; the pneumobil preset, about
  3,900 revolutions to depletion, in about 21 s of integration): to check the other,
  and for the start-up and the speed's lag that the averaged method leaves out.
* ``"averaged"`` (:func:`rotcyl.studies.tank.averaged.tank_averaged`, default): the
  tank's balance with the engine's cycle-averaged response; the pneumobil preset's
  ~5,400 revolutions cost 33 steady cycles, about 3 s of computing on two cores
  (compiled kernel).

A saved run (``TankRun.save``, ``TankRun.write_into``) holds ``summary.json``,
``tank.csv`` (see :data:`~rotcyl.studies.tank.balance.SERIES_COLUMNS`; ``full`` adds
the whole ``timeseries.csv``) and ``figures/tank_run.png``. Matplotlib is imported only
by the figure.
"""

from __future__ import annotations

import dataclasses
import time
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import ConfigError
from rotcyl.studies.tank.averaged import tank_averaged
from rotcyl.studies.tank.balance import (
    TankRun,
    TankSeries,
    isothermal_exergy,
    tank_csv,
    tank_exergy,
    tank_message,
    tank_summary,
)

if TYPE_CHECKING:
    from matplotlib.figure import Figure

__all__ = [
    "TankRun",
    "plot_tank_run",
    "tank_csv",
    "tank_full",
    "tank_message",
    "tank_run",
    "tank_summary",
]

#: The methods of :func:`tank_run`.
METHODS = ("averaged", "full")


def tank_run(
    config: EngineConfig,
    *,
    method: Literal["averaged", "full"] = "averaged",
    **options: Any,
) -> TankRun:
    """Run on the config's tank to depletion or a stall under the load.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` and ``[tank]``; for ``"full"`` ``simulation.t_end`` bounds
        the run.
    method : {"averaged", "full"}
        Cycle-averaged tank balance
        (:func:`~rotcyl.studies.tank.averaged.tank_averaged`), or the full coupled
        simulation (:func:`tank_full`).
    **options
        Passed to that function (e.g. ``workers``, ``pressure_nodes`` for ``"averaged"``;
        ``t_end`` for ``"full"``; ``progress``, a :data:`rotcyl.progress.ProgressFn`, for
        both).

    Returns
    -------
    TankRun
        The run, with ``config`` and its computing time ``wall_time`` [s].

    Raises
    ------
    ConfigError
        Without ``[pneumatics]`` and ``[tank]``, an unknown ``method``, an option out of
        range, or (full) a ``simulation.t_end`` that ends before the run does.
    """
    if config.pneumatics is None or config.tank is None:
        raise ConfigError("tank: a tank run needs [pneumatics] and [tank] sections")
    if method not in METHODS:
        raise ConfigError(f"method = {method!r} is invalid: allowed are 'averaged', 'full'")
    compute = tank_averaged if method == "averaged" else tank_full
    start = time.perf_counter()
    run = compute(config, **options)
    wall = time.perf_counter() - start
    return dataclasses.replace(run, wall_time=wall)


def tank_full(config: EngineConfig, **options: Any) -> TankRun:
    """Run the full coupled simulation on the tank to depletion or a stall under the load.

    The exergy is :func:`~rotcyl.studies.tank.balance.tank_exergy` of the full tank,
    the closed-system exergy of its air from the gas model in use;
    ``isothermal_exergy`` is the ideal-gas p_a V [r ln r - r + 1], r = p0/p_a. The
    shaft work is the work on the load, -∫Q_mech ω dt (bearing damping excluded).

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, initial state and the drive: ``[pneumatics]`` (its supply
        pressure is replaced by the regulator's) and ``[tank]``; ``simulation.t_end``
        bounds the run. Another drive: :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
    **options
        Passed to :func:`rotcyl.coupled.run.simulate_pneumatic` (e.g. ``t_end``,
        ``progress``).

    Returns
    -------
    TankRun
        ``wall_time`` not measured (NaN; :func:`tank_run` measures it); with ``result``, the coupled run (its samples start at ``output_dt`` when the
        engine starts at speed, at 0 from rest).

    Raises
    ------
    ConfigError
        Without ``[pneumatics]`` and ``[tank]``, or when the run reaches
        ``simulation.t_end`` (or ``t_end``) before the tank is depleted or the engine stalls.
    """
    tank = config.require_tank("tank_full()")
    pneumatics = config.require_pneumatics("tank_full()")
    engine = PneumaticEngine(config)
    result = simulate_pneumatic(config, engine=engine, **options)
    c = result.columns
    load_work = -(c["work_external"][-1] - c["work_indicated1"][-1] - c["work_indicated2"][-1])
    m0 = engine.tank_mass0
    if not (result.solver["depleted"] or result.solver["stalled"]):
        t_end = float(result.t[-1])
        rho_min = float(engine.gas.density(tank.minimum_pressure, float(c["T_tank"][-1])))
        left = float(c["m_tank"][-1]) - rho_min * tank.volume
        estimate = t_end * (1.0 + left / max(m0 - float(c["m_tank"][-1]), 1e-300))
        raise ConfigError(
            f"simulation.t_end = {t_end:g} s is too short: the tank (now at "
            f"{float(c['p_tank'][-1]):.4g} Pa, minimum {tank.minimum_pressure:.4g} Pa) was not "
            f"depleted and the engine did not stall; allowed is a t_end beyond the run time, "
            f"about {estimate:.3g} s at the air use so far (or method='averaged')"
        )
    phi, omega = c["phi_block"], c["omega_block"]
    series = TankSeries(
        t=result.t.copy(),
        p_tank=c["p_tank"],
        T_tank=c["T_tank"],
        m_tank=c["m_tank"],
        p_supply=c["p_supply"],
        # the regulator outlet T(p_s, h_tank) the run's kernel computed at each sample
        T_supply=np.asarray(c["T_supply"], dtype=float),
        speed=omega,
        power=-engine.rigid.terms(phi).Q * omega + _system_power(c),
        mass_flow=c["mdot_supply1"] + c["mdot_supply2"],
    )
    solver = {k: v for k, v in result.solver.items() if k != "stall_reason"}
    return TankRun(
        method="full",
        series=series,
        run_time=float(result.t[-1]),
        shaft_work=float(load_work),
        air_used=float(m0 - c["m_tank"][-1]),
        initial_mass=m0,
        exergy=tank_exergy(
            engine.gas, tank, pneumatics.ambient_pressure, pneumatics.ambient_temperature
        ),
        depleted=bool(result.solver["depleted"]),
        stalled=bool(result.solver["stalled"]),
        isothermal_exergy=isothermal_exergy(
            tank.volume, tank.initial_pressure, pneumatics.ambient_pressure
        ),
        config=config,
        details={"solver": solver, "air_drawn_counter": float(c["mass_supply"][-1])},
        result=result,
    )


def _system_power(c: Any) -> Any:
    """The power into the load laws and the vehicle [W] (0 without them, :mod:`rotcyl.loads.system`)."""
    power = 0.0
    if "power_load_law" in c:
        power = power + c["power_load_law"]
    if "torque_vehicle" in c:
        power = power + c["torque_vehicle"] * c["omega_out2"]
    return power


def plot_tank_run(run: TankRun) -> Figure:
    """Tank pressure and temperature, speed and power against time (``figures/tank_run.png``)."""
    from rotcyl.output.decimate import plot_line
    from rotcyl.output.plotting import Figure  # sets Matplotlib's config folder first

    s = run.series
    fig = Figure(figsize=(7.0, 7.6), layout="constrained")
    ax_p, ax_w, ax_pow = fig.subplots(3, 1, sharex=True)
    # each line reduced to the pixel columns it is drawn in (the same drawn line; a full
    # run has ~145,000 samples)
    plot_line(ax_p, s.t, 1e-6 * s.p_tank, color="C0", label="tank pressure")
    ax_p.set_ylabel("tank pressure [MPa]", color="C0")
    ax_t = ax_p.twinx()
    plot_line(ax_t, s.t, s.T_tank, color="C3", label="tank temperature")
    plot_line(ax_t, s.t, s.T_supply, color="C3", ls="--", label="supply temperature")
    ax_t.set_ylabel("temperature [K]", color="C3")
    ax_t.legend(loc="upper right", fontsize="small")
    ending = "the stall" if run.stalled else "depletion"
    ax_p.set_title(f"Tank run ({run.method}): {run.run_time:.4g} s to {ending}")
    plot_line(ax_w, s.t, s.speed, color="C2", lw=0.8)
    ax_w.set_ylabel("block speed [rad/s]")
    plot_line(ax_pow, s.t, s.power, color="C1", lw=0.8)
    ax_pow.axhline(run.mean_power, color="k", lw=0.6, ls=":", label="mean")
    ax_pow.set_ylabel("power to the load [W]")
    ax_pow.set_xlabel("time [s]")
    ax_pow.legend(loc="best", fontsize="small")
    for ax in (ax_p, ax_w, ax_pow):
        ax.grid(True, alpha=0.3)
    for ax in (ax_t, ax_w, ax_pow):
        ax.ticklabel_format(useOffset=False, axis="y")
    return fig
