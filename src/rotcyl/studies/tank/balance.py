"""The tank side of a tank run: its mass and energy balance, its exergy, the run's result.

The exergy of the full tank (:func:`tank_exergy`) is the closed-system exergy of its
air relative to the ambient (p_a, T_a), from the gas model in use (ideal or CoolProp)::

    X = m0 [(u - u0) + p_a (v - v0) - T_a (s - s0)]     (see rotcyl.air.exergy)

For ideal-gas air at T_a it is the isothermal exergy p_a V [r ln r - r + 1]
(:func:`isothermal_exergy`, kept for comparison); for real-gas air at 20 MPa it is
3.7 % lower (Z = 1.026: less air in the tank than the ideal gas law says).

A rigid tank of volume V holds air of mass m at temperature T (density ρ = m/V, the
config's equation of state gives p, u, h, c_v and (∂u/∂ρ)_T, see
:mod:`rotcyl.air.gas`). It feeds the engine through an isenthalpic regulator
(as :mod:`rotcyl.coupled.engine`)::

    p_s = min(p_reg, p),   T_s = T(p_s, h)                    supply state
    dm/dt     = -ṁ                                            mass balance
    d(m u)/dt = -ṁ h + G (T_a - T)                            energy balance
    dT/dt     = [-ṁ h + G (T_a - T) + ṁ u + m (∂u/∂ρ)_T ṁ/V] / (m c_v)

with ṁ the air the engine draws and G = ``tank.heat_conductance`` the wall's h·A to the
ambient temperature T_a. :func:`integrate_tank` integrates this balance for an engine
given as its response ω*(p_s, T_s), ṁ(p_s, T_s) (:class:`EngineResponse`); the
cycle-averaged method of :mod:`rotcyl.studies.tank.averaged` supplies one.

Longer than 400 lines: :func:`integrate_tank`'s balance equations above define the columns
:class:`TankSeries` holds, :class:`TankRun` summarises and :func:`tank_csv` writes, and the
exergy functions are the reference that summary is measured against.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Protocol

import numpy as np
from scipy.integrate import solve_ivp

from rotcyl.air import flow
from rotcyl.air.exergy import closed_exergy
from rotcyl.air.gas import CoolPropAir, IdealGas
from rotcyl.arrays import FloatArray
from rotcyl.config.air import Tank
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import SolverError
from rotcyl.output import writers
from rotcyl.results import Saveable, SimulationResult

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

Gas = IdealGas | CoolPropAir

#: Columns of ``tank.csv``, in order, with their units.
SERIES_COLUMNS: dict[str, str] = {
    "t": "s",
    "p_tank": "Pa",
    "T_tank": "K",
    "m_tank": "kg",
    "p_supply": "Pa",
    "T_supply": "K",
    "speed": "rad/s",
    "power": "W",
    "mass_flow": "kg/s",
}


def isothermal_exergy(volume: float, pressure: float, ambient_pressure: float) -> float:
    """Isothermal exergy of an ideal-gas tank at the ambient temperature [J].

    The work of expanding the tank's air reversibly and isothermally at T_a from
    ``pressure`` down to the ambient pressure p_a, less the work on the atmosphere::

        X = p_a V [ r ln r - r + 1 ],   r = p0 / p_a

    Parameters
    ----------
    volume : float
        Tank volume V [m^3].
    pressure : float
        Tank pressure p0, absolute [Pa].
    ambient_pressure : float
        Ambient pressure p_a [Pa].

    Returns
    -------
    float
        X [J]; 0 at p0 = p_a. (Real gas and a tank away from T_a are not included.)
    """
    r = pressure / ambient_pressure
    return ambient_pressure * volume * (r * math.log(r) - r + 1.0)


def tank_exergy(gas: Gas, tank: Tank, ambient_pressure: float, ambient_temperature: float) -> float:
    """Closed-system exergy of the full tank relative to the ambient [J].

    Parameters
    ----------
    gas : IdealGas or CoolPropAir
        Equation of state of the tank air.
    tank : Tank
        The tank (volume, initial pressure and temperature).
    ambient_pressure, ambient_temperature : float
        Dead state p_a [Pa], T_a [K].

    Returns
    -------
    float
        X = m0 [(u - u0) + p_a (v - v0) - T_a (s - s0)] [J], m0 = ρ(p0, T0) V.
    """
    rho = float(gas.density(tank.initial_pressure, tank.initial_temperature))
    phi = closed_exergy(gas, rho, tank.initial_temperature, ambient_pressure, ambient_temperature)
    return rho * tank.volume * phi


@dataclass(frozen=True)
class TankSeries:
    """Time series of a tank run (the columns of ``tank.csv``).

    Attributes
    ----------
    t : ndarray
        Time [s].
    p_tank, T_tank, m_tank : ndarray
        Tank pressure [Pa], temperature [K], air mass [kg].
    p_supply, T_supply : ndarray
        Supply state behind the regulator [Pa], [K].
    speed : ndarray
        Block speed [rad/s] (cycle-averaged: the running speed ω*).
    power : ndarray
        Power delivered to the load [W].
    mass_flow : ndarray
        Air drawn from the tank [kg/s].
    """

    t: FloatArray
    p_tank: FloatArray
    T_tank: FloatArray
    m_tank: FloatArray
    p_supply: FloatArray
    T_supply: FloatArray
    speed: FloatArray
    power: FloatArray
    mass_flow: FloatArray

    def columns(self) -> dict[str, FloatArray]:
        """The series as ``{name: array}`` in the order of :data:`SERIES_COLUMNS`."""
        return {name: getattr(self, name) for name in SERIES_COLUMNS}


@dataclass(frozen=True)
class TankRun(Saveable):
    """Outcome of a run on a tank (either method), the result of ``rotcyl tank``.

    Attributes
    ----------
    method : {"averaged", "full"}
        How it was computed.
    series : TankSeries
        The time series.
    run_time : float
        Time to depletion or stall [s].
    shaft_work : float
        Work delivered to the load [J].
    air_used : float
        Air drawn from the tank [kg].
    initial_mass : float
        Air in the tank at the start [kg].
    exergy : float
        Exergy of the full tank, :func:`tank_exergy` (the gas model's) [J].
    depleted, stalled : bool
        How the run ended: tank at ``tank.minimum_pressure``, or the engine stalled.
    config : EngineConfig
        The resolved configuration of the run (with the drive and the tank it ran on).
    isothermal_exergy : float
        The ideal-gas isothermal exergy of the full tank, :func:`isothermal_exergy` [J]
        (for comparison; equal to ``exergy`` for ideal-gas air at T_a).
    details : dict
        Method-specific facts for ``summary.json`` (response table, solver settings).
    result : SimulationResult or None
        The full coupled run (``method="full"`` only).
    wall_time : float
        Computing time of the run [s] (NaN when it was not measured).
    """

    method: Literal["averaged", "full"]
    series: TankSeries
    run_time: float
    shaft_work: float
    air_used: float
    initial_mass: float
    exergy: float
    depleted: bool
    stalled: bool
    config: EngineConfig = field(repr=False)
    isothermal_exergy: float = float("nan")
    details: dict[str, Any] = field(default_factory=dict, repr=False)
    result: SimulationResult | None = field(default=None, repr=False)
    wall_time: float = float("nan")

    @property
    def exergy_fraction(self) -> float:
        """Shaft work / exergy of the full tank [-] (the run's exergy efficiency)."""
        return self.shaft_work / self.exergy

    @property
    def mean_power(self) -> float:
        """Shaft work / run time [W] (0 for a run that stalled at once)."""
        return self.shaft_work / self.run_time if self.run_time > 0.0 else 0.0

    @property
    def air_used_normal_litres(self) -> float:
        """Air used in normal litres at the ISO 8778 reference (1.185 g per NL) [NL]."""
        return self.air_used / flow.RHO_REF * 1.0e3

    # ------------------------------------------------------------------ the views

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document (:func:`tank_summary`)."""
        return tank_summary(self, self.config, self.wall_time)

    @property
    def message(self) -> str:
        """The one line ``rotcyl tank`` prints (:func:`tank_message`)."""
        return tank_message(self)

    def to_pandas(self) -> pandas.DataFrame:
        """The ``tank.csv`` table as a DataFrame indexed by ``t`` [s].

        Columns in the order of :data:`SERIES_COLUMNS`; their units in
        ``frame.attrs["units"]``.
        """
        import pandas as pd

        cols = self.series.columns()
        data = {name: np.asarray(cols[name], dtype=float) for name in SERIES_COLUMNS if name != "t"}
        frame = pd.DataFrame(data, index=pd.Index(np.asarray(self.series.t, dtype=float), name="t"))
        frame.attrs["units"] = dict(SERIES_COLUMNS)
        frame.attrs["method"] = self.method
        return frame

    def plot(self) -> Figure:
        """The tank-run figure (``figures/tank_run.png``): pressure, temperature, speed, power."""
        from rotcyl.studies.tank.run import plot_tank_run

        return plot_tank_run(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write the files of ``rotcyl tank`` into the existing ``folder``.

        ``tank.csv``, for ``method="full"`` ``timeseries.csv``, ``figures/tank_run.png``
        and ``summary.json``.
        """
        folder = Path(folder)
        writers.write_text_atomic(folder / "tank.csv", tank_csv(self.series))
        if self.result is not None:
            writers.write_timeseries(folder / "timeseries.csv", self.result)
        if figures:
            from rotcyl.output import plotting

            plotting.save(self.plot(), folder / "figures" / "tank_run.png")
        writers.write_json(folder / "summary.json", self.summary)


def tank_csv(series: TankSeries) -> str:
    """The ``tank.csv`` text: a header row (:data:`SERIES_COLUMNS`), then one row per sample."""
    from rotcyl.output.float_text import csv_rows

    data = np.column_stack([np.asarray(c, dtype=float) for c in series.columns().values()])
    return ",".join(SERIES_COLUMNS) + "\n" + csv_rows(data)  # repr: the same double back


def tank_message(run: TankRun) -> str:
    """The one-line result: run time, shaft work, exergy fraction, how it ended."""
    s = run.series
    ending = (
        f"stalled at a supply of {s.p_supply[-1] / 1e6:.3g} MPa"
        if run.stalled
        else f"depleted at {s.p_tank[-1] / 1e6:.3g} MPa"
    )
    return (
        f"tank run ({run.method}): {run.run_time:.4g} s until {ending}; shaft work "
        f"{run.shaft_work / 1e3:.4g} kJ = {100.0 * run.exergy_fraction:.3g} % of the tank's "
        f"exergy ({run.exergy / 1e3:.4g} kJ); air {run.air_used:.4g} kg "
        f"({run.air_used_normal_litres:.4g} NL), mean power {run.mean_power:.4g} W"
    )


def tank_summary(run: TankRun, config: EngineConfig, wall_time: float) -> dict[str, Any]:
    """The ``summary.json`` document of a tank run.

    ``exergy_J`` is the closed-system exergy of the full tank from the gas model in use,
    ``exergy_fraction`` = ``exergy_efficiency`` the shaft work over it;
    ``isothermal_exergy_J`` and ``isothermal_exergy_fraction`` the ideal-gas isothermal
    figures (equal to those for ideal-gas air at the ambient temperature).
    """
    s = run.series
    return {
        "rotcyl_version": writers.version(),
        "method": run.method,
        "run_time_s": run.run_time,
        "shaft_work_J": run.shaft_work,
        "exergy_J": run.exergy,
        "exergy_fraction": run.exergy_fraction,
        "exergy_efficiency": run.exergy_fraction,
        "isothermal_exergy_J": run.isothermal_exergy,
        "isothermal_exergy_fraction": run.shaft_work / run.isothermal_exergy,
        "air_used_kg": run.air_used,
        "air_used_NL": run.air_used_normal_litres,
        "initial_tank_mass_kg": run.initial_mass,
        "mean_power_W": run.mean_power,
        "depleted": run.depleted,
        "stalled": run.stalled,
        "final_tank_pressure_Pa": float(s.p_tank[-1]),
        "final_tank_temperature_K": float(s.T_tank[-1]),
        "final_supply_pressure_Pa": float(s.p_supply[-1]),
        "final_supply_temperature_K": float(s.T_supply[-1]),
        "wall_time_s": wall_time,
        "message": tank_message(run),
        "details": run.details,
        "parameters": config.to_dict(),
    }


class EngineResponse(Protocol):
    """The engine as the tank sees it: a steady response to the supply state."""

    def __call__(self, supply_pressure: float, supply_temperature: float) -> tuple[float, float]:
        """Running speed ω* [rad/s] and air mass flow ṁ [kg/s] at (p_s [Pa], T_s [K])."""
        ...

    def stall_pressure(self, supply_temperature: float) -> float:
        """Supply pressure [Pa] at which the engine stalls at T_s [K]; <= 0 if it never does."""
        ...


@dataclass(frozen=True)
class ConstantResponse:
    """An engine that runs at one speed and draws one mass flow whatever the supply.

    Parameters
    ----------
    speed : float
        Running speed [rad/s].
    mass_flow : float
        Air mass flow [kg/s].
    """

    speed: float
    mass_flow: float

    def __call__(self, supply_pressure: float, supply_temperature: float) -> tuple[float, float]:
        """``(speed, mass_flow)`` at any supply state."""
        return self.speed, self.mass_flow

    def stall_pressure(self, supply_temperature: float) -> float:
        """0: it never stalls."""
        return 0.0


def supply_state(gas: Gas, tank: Tank, mass: float, temperature: float) -> dict[str, float]:
    """Tank and supply state at tank air mass [kg] and temperature [K].

    Returns
    -------
    dict
        ``p``, ``u``, ``h``, ``cv``, ``dudrho`` of the tank air (SI, see
        :class:`rotcyl.air.gas.GasState`), ``p_supply`` [Pa], ``T_supply`` [K].
    """
    st = gas.state(mass / tank.volume, temperature)
    p, h = float(st.p), float(st.h)
    if p > tank.regulator_pressure:
        p_s = tank.regulator_pressure
        t_s = float(gas.temperature_ph(p_s, h))
    else:  # the regulator is wide open: the tank air itself
        p_s, t_s = p, temperature
    return {
        "p": p,
        "u": float(st.u),
        "h": h,
        "cv": float(st.cv),
        "dudrho": float(st.dudrho),
        "p_supply": p_s,
        "T_supply": t_s,
    }


def integrate_tank(
    gas: Gas,
    tank: Tank,
    ambient_temperature: float,
    response: EngineResponse,
    load_torque: float | Callable[[float], float],
    *,
    samples: int = 401,
    rtol: float = 1e-9,
    max_time: float | None = None,
) -> tuple[TankSeries, dict[str, Any]]:
    """Integrate the tank's balance with the engine's response until depletion or stall.

    The state is [m, T, ∫ṁ dt, ∫ω dt, ∫ṁ h dt, ∫G (T_a - T) dt]; the counters give the
    air used, the shaft work T_load ∫ω dt and the first-law residual of the tank. LSODA
    (it switches to BDF when a large ``heat_conductance`` makes T stiff) with dense
    output. The run ends at the first of the terminal events

    * ``depleted``: p = ``tank.minimum_pressure``;
    * ``stalled``: p_s = ``response.stall_pressure(T_s)``;
    * the tank air, or the air behind the regulator, leaving the single-phase gas region
      (``gas.outside_gas``, ``gas.pt_outside_gas``): a SolverError naming it, the time,
      p and T.

    Parameters
    ----------
    gas : IdealGas or CoolPropAir
        Equation of state of the tank air.
    tank : Tank
        The tank and its regulator.
    ambient_temperature : float
        Temperature of the tank's surroundings T_a [K].
    response : EngineResponse
        The engine's speed and air flow at the supply state.
    load_torque : float or callable
        Load torque on the block, T_load = -⟨Q_mech⟩ [N m]: power = T_load ω; or T_load(ω)
        for a load that depends on the speed (speed laws, a vehicle: the state then
        integrates the power T_load(ω) ω instead of ω).
    samples : int
        Samples of the returned series, uniform in time (the end state is the last).
    rtol : float
        Relative tolerance of ``solve_ivp`` (absolute: ``rtol`` on the scaled state).
    max_time : float, optional
        Give up after this time [s]; default 1000 times the initial emptying time m0/ṁ0.

    Returns
    -------
    series : TankSeries
    end : dict
        ``event`` ("depleted", "stalled"), ``run_time`` [s], ``air_used`` [kg],
        ``shaft_work`` [J], ``heat_in`` [J], ``energy_residual`` (first law of the tank,
        relative to the enthalpy that left) [-], ``regulator_time`` (when p fell to the
        regulator pressure, or None) [s], ``initial_mass`` [kg].

    Raises
    ------
    SolverError
        When the integration fails, a state leaves the equation of state, or no event
        ends the run by ``max_time``.
    """
    m0 = float(gas.density(tank.initial_pressure, tank.initial_temperature)) * tank.volume
    t0 = tank.initial_temperature
    s0 = supply_state(gas, tank, m0, t0)
    speed0, mdot0 = response(s0["p_supply"], s0["T_supply"])
    u0 = s0["u"]
    stall0 = response.stall_pressure(s0["T_supply"])
    base = {"initial_mass": m0, "regulator_time": None, "heat_in": 0.0, "energy_residual": 0.0}
    if not (mdot0 > 0.0 and speed0 > 0.0) or s0["p_supply"] <= stall0:
        series = _series(gas, tank, response, load_torque, np.array([0.0]), np.array([[m0], [t0]]))
        end = {"event": "stalled", "run_time": 0.0, "air_used": 0.0, "shaft_work": 0.0}
        return series, {**base, **end}
    t_scale = m0 / mdot0
    e_scale = m0 * max(abs(s0["h"]), abs(u0), 1.0)
    varying = callable(load_torque)
    counter = abs(load_torque(speed0) * speed0) * t_scale if varying else speed0 * t_scale  # type: ignore[operator]
    scale = np.array([m0, t0, m0, counter if counter > 0.0 else e_scale, e_scale, e_scale])
    g, t_amb = tank.heat_conductance, ambient_temperature

    def state(z: FloatArray) -> dict[str, float]:
        return supply_state(gas, tank, float(z[0] * m0), float(z[1] * t0))

    def rhs(t: float, z: FloatArray) -> FloatArray:
        m, temp = float(z[0] * m0), float(z[1] * t0)
        s = state(z)
        speed, mdot = response(s["p_supply"], s["T_supply"])
        q = g * (t_amb - temp)
        dtemp = (-mdot * s["h"] + q + mdot * s["u"] + m * s["dudrho"] * mdot / tank.volume) / (
            m * s["cv"]
        )
        work = load_torque(speed) * speed if varying else speed
        dy = np.array([-mdot, dtemp, mdot, work, mdot * s["h"], q])
        return dy / scale

    def depleted(t: float, z: FloatArray) -> float:
        return state(z)["p"] - tank.minimum_pressure

    def stalled(t: float, z: FloatArray) -> float:
        s = state(z)
        return s["p_supply"] - response.stall_pressure(s["T_supply"])

    def regulator(t: float, z: FloatArray) -> float:
        return state(z)["p"] - tank.regulator_pressure

    def tank_air(z: FloatArray) -> tuple[str, float, float, str]:
        """Where the air leaves the single-phase gas region: (where, p, T, reason) or ''."""
        m, temp = float(z[0] * m0), float(z[1] * t0)
        reason = gas.outside_gas(m / tank.volume, temp)
        if reason:
            return "the tank", float(gas.state(m / tank.volume, temp, strict=False).p), temp, reason
        try:
            s = state(z)
        except ValueError as exc:  # CoolProp's flash of the regulator outlet failed
            return "the supply line behind the regulator", math.nan, math.nan, str(exc)
        reason = gas.pt_outside_gas(s["p_supply"], s["T_supply"])
        if reason:
            return "the supply line behind the regulator", s["p_supply"], s["T_supply"], reason
        return "", float("nan"), float("nan"), ""

    def gas_range(t: float, z: FloatArray) -> float:
        return -1.0 if tank_air(z)[0] else 1.0

    for ev, terminal in ((depleted, True), (stalled, True), (regulator, False), (gas_range, True)):
        ev.terminal, ev.direction = terminal, -1.0  # type: ignore[attr-defined]
    t_max = 1.0e3 * t_scale if max_time is None else max_time
    z0 = np.array([1.0, 1.0, 0.0, 0.0, 0.0, 0.0])
    try:
        sol = solve_ivp(
            rhs,
            (0.0, t_max),
            z0,
            method="LSODA",
            rtol=rtol,
            atol=rtol,
            events=(depleted, stalled, regulator, gas_range),
            dense_output=True,
        )
    except ValueError as exc:  # CoolProp outside its range, or a bad step
        raise SolverError(f"solve_ivp failed: {exc} (tank balance, method LSODA)") from exc
    if not sol.success:
        raise SolverError(f"solve_ivp failed: {sol.message} (tank balance, method LSODA)")
    if sol.t_events[3].size:
        where, p, temp, reason = tank_air(sol.y_events[3][0])
        raise SolverError(
            f"the air in {where or 'the tank'} left the single-phase gas region at "
            f"t = {float(sol.t_events[3][0]):.6g} s: p = {p:.4g} Pa, T = {temp:.4g} K "
            f"({reason or 'at its edge'}); the model holds for gaseous air only"
        )
    if sol.status != 1:
        raise SolverError(
            f"tank run did not end: the tank was neither depleted nor the engine stalled by "
            f"t = {t_max:g} s (tank pressure {state(sol.y[:, -1])['p']:.4g} Pa)"
        )
    event = "depleted" if sol.t_events[0].size else "stalled"
    t_end = float(sol.t_events[0][0] if event == "depleted" else sol.t_events[1][0])
    z_end = sol.y_events[0][0] if event == "depleted" else sol.y_events[1][0]
    t = np.linspace(0.0, t_end, max(samples, 2))
    z = sol.sol(t)
    z[:, -1] = z_end
    series = _series(gas, tank, response, load_torque, t, z[:2] * scale[:2, None])
    y_end = z_end * scale
    u_end = supply_state(gas, tank, float(y_end[0]), float(y_end[1]))["u"]
    # first law of the tank: U_end - U0 = -∫ṁ h dt + Q
    residual = (y_end[0] * u_end - m0 * u0 + y_end[4] - y_end[5]) / max(y_end[4], 1e-300)
    reg = sol.t_events[2]
    return series, {
        **base,
        "event": event,
        "run_time": t_end,
        "air_used": float(y_end[2]),
        "shaft_work": float(y_end[3] if varying else load_torque * y_end[3]),  # type: ignore[operator]
        "heat_in": float(y_end[5]),
        "energy_residual": float(residual),
        "regulator_time": float(reg[0]) if reg.size else None,
    }


def _series(
    gas: Gas,
    tank: Tank,
    response: EngineResponse,
    load_torque: float | Callable[[float], float],
    t: FloatArray,
    mass_temperature: FloatArray,
) -> TankSeries:
    """The sampled series from tank masses and temperatures (rows of ``mass_temperature``)."""
    rows = []
    for m, temp in mass_temperature.T:
        s = supply_state(gas, tank, float(m), float(temp))
        speed, mdot = response(s["p_supply"], s["T_supply"])
        rows.append((s["p"], temp, m, s["p_supply"], s["T_supply"], speed, mdot))
    p, temp, m, p_s, t_s, speed, mdot = (np.array(c, dtype=float) for c in zip(*rows, strict=True))
    return TankSeries(
        t=np.asarray(t, dtype=float),
        p_tank=p,
        T_tank=temp,
        m_tank=m,
        p_supply=p_s,
        T_supply=t_s,
        speed=speed,
        power=(
            np.array([load_torque(w) * w for w in speed])
            if callable(load_torque)
            else load_torque * speed
        ),
        mass_flow=mdot,
    )
