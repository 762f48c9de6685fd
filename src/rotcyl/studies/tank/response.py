"""The engine's cycle-averaged response to its supply state, tabulated for a tank run.

At a supply state (p_s, T_s) the engine runs steadily at ω*(p_s, T_s), the running speed
under the config's load (:func:`rotcyl.studies.map.operating.running_speed` with the
drive's supply pressure and temperature set to p_s, T_s), and draws m_rev per
revolution, ṁ = m_rev ω* / 2π; the load takes P = T_load ω*, T_load = -⟨Q_mech⟩.

Response table (:class:`ResponseTable`). ω* and m_rev are tabulated on a tensor grid of
Chebyshev–Lobatto nodes and interpolated by barycentric Lagrange polynomials (smooth,
exact at the nodes), ω* as ω*²: near the stall ω*(p_s) falls like a square root, ω*²
almost linearly (and in T_s it interpolates better too):

* supply temperature: the nodes span the range the tank visits
  (:func:`rotcyl.studies.tank.averaged.tank_averaged` finds it). Measured on the
  pneumobil preset (CoolProp, 0.6 MPa, 178–259 K): three nodes miss ṁ by 2.6e-3 and ω*
  by 3.5e-4 between the nodes, and the run time by 9e-4 against five nodes; five nodes
  interpolate to the noise of the steady cycles (≈ 1e-4; over 190–293 K, 3e-5).
* supply pressure: one node (the regulator pressure) while the run ends at or above it
  (``tank.minimum_pressure >= tank.regulator_pressure``: the supply state then varies
  in T_s only); otherwise nodes over [p_low(T_s), p_reg] in the mapped coordinate
  ξ = (p_s - p_low)/(p_reg - p_low), where p_low is the minimum pressure or the stall
  pressure below.

Each temperature node is one column (:func:`response_column`), computed from the
regulator pressure down with each speed the guess for the next; the columns run in
parallel worker processes (each builds its own engines: CoolProp states do not pickle).

Stall. Near its stall the running speed falls steeply to zero, and with it ṁ: the
quasi-steady tank would never drain past that pressure. The free engine stops earlier,
once its flywheel can no longer carry it over the energy deficit ΔE of a revolution
(the largest dip of ∫(Q_pneu + Q_mech - c ω) dφ - ΔV below its mean): at the stall
speed ω_stall = √(2 ΔE / J̄), J̄ the mean reduced inertia (:func:`flywheel_stall_speed`).
Where the supply pressure can fall (below the regulator) each column checks the drive
at the minimum pressure and ω_stall: if the mean holding torque there is positive, the
column's lower edge is the stall pressure, the root in p_s of that holding torque
(Brent), where ω* = ω_stall. A run ends *stalled* when p_s reaches it.

Longer than 400 lines: the Chebyshev-Lobatto table (nodes, barycentric basis,
:class:`ResponseTable`) and the runs that fill it (:func:`response_column`,
:func:`build_table`) are tuned together: the measured interpolation errors above fix the
node counts.
"""

from __future__ import annotations

import math
import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from typing import Any

import numpy as np
from pydantic import ValidationError
from scipy.integrate import cumulative_trapezoid
from scipy.interpolate import BarycentricInterpolator
from scipy.optimize import brentq

from rotcyl.config.air import Pneumatics
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.errors import SolverError, StallError
from rotcyl.loads.system import steady_inertia
from rotcyl.progress import ProgressFn
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.studies.map.operating import OperatingPoint, mean_hold_torque, running_speed

TWO_PI = 2.0 * math.pi

#: Samples per revolution of the response's steady cycles: the metrics used (indicated
#: work, air mass) come from the integrated counters at the revolution's ends, exact at
#: any sampling; fewer samples only save the strict re-evaluation of each one.
CYCLE_SAMPLES = 24
#: Samples per revolution of the pilot cycle, whose torque gives the stall speed.
PILOT_SAMPLES = 360
#: A temperature range narrower than this [K] gets a single node (ṁ changes ≈ 0.2 %/K).
SINGLE_NODE_SPAN = 0.2
#: Start method of the worker processes.
START_METHOD = "fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn"


def lobatto_nodes(lower: float, upper: float, count: int) -> FloatArray:
    """Chebyshev–Lobatto nodes on [lower, upper], ascending; one node: ``upper``."""
    if count == 1:
        return np.array([float(upper)])
    k = np.arange(count)
    nodes = lower + (upper - lower) * 0.5 * (1.0 - np.cos(math.pi * k / (count - 1)))
    nodes[0], nodes[-1] = lower, upper  # exact ends
    return nodes


def lagrange_basis(x: float, nodes: FloatArray) -> FloatArray:
    """Values at ``x`` of the Lagrange polynomials of ``nodes`` (scipy's barycentric form).

    Exact (a unit vector) at a node; one node: the constant 1.
    """
    n = nodes.size
    if n == 1:
        return np.ones(1)
    return np.asarray(BarycentricInterpolator(nodes, np.eye(n), axis=0)(float(x)), dtype=float)


@dataclass(frozen=True)
class ResponseTable:
    """The engine's cycle-averaged response, tabulated over the supply states of a run.

    Attributes
    ----------
    temperatures : ndarray
        Supply-temperature nodes, ascending [K].
    xi : ndarray
        Nodes of ξ = (p_s - p_low)/(p_high - p_low) in [0, 1], ascending [-].
    pressure_high : float
        Upper supply pressure, the regulator's [Pa].
    pressure_low : ndarray
        Lower edge p_low at each temperature node [Pa].
    stalled : tuple of bool
        Whether that edge is the stall pressure (else the minimum pressure).
    speed : ndarray
        ω* at the nodes, shape (temperatures, xi) [rad/s].
    air_per_revolution : ndarray
        m_rev at the nodes, same shape [kg].
    stall_speed : float
        ω_stall used for the stall edges [rad/s].
    evaluations : int
        Steady cycles computed for the table.
    """

    temperatures: FloatArray
    xi: FloatArray
    pressure_high: float
    pressure_low: FloatArray
    stalled: tuple[bool, ...]
    speed: FloatArray
    air_per_revolution: FloatArray
    stall_speed: float
    evaluations: int

    def __call__(self, supply_pressure: float, supply_temperature: float) -> tuple[float, float]:
        """Interpolated ω* [rad/s] (from ω*²) and ṁ [kg/s] at (p_s [Pa], T_s [K])."""
        lt = lagrange_basis(supply_temperature, self.temperatures)
        if self.xi.size == 1:
            lp = np.ones(1)
        else:
            low = float(lt @ self.pressure_low)
            lp = lagrange_basis((supply_pressure - low) / (self.pressure_high - low), self.xi)
        speed = math.sqrt(max(float(lt @ self.speed**2 @ lp), 0.0))
        air = max(float(lt @ self.air_per_revolution @ lp), 0.0)
        return speed, speed * air / TWO_PI

    def stall_pressure(self, supply_temperature: float) -> float:
        """The interpolated lower edge [Pa] if any column stalls there, else 0."""
        if not any(self.stalled):
            return 0.0
        return float(lagrange_basis(supply_temperature, self.temperatures) @ self.pressure_low)

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for summary.json)."""
        return {
            "temperatures": self.temperatures.tolist(),
            "xi": self.xi.tolist(),
            "pressure_high": self.pressure_high,
            "pressure_low": self.pressure_low.tolist(),
            "stalled": list(self.stalled),
            "speed": self.speed.tolist(),
            "air_per_revolution": self.air_per_revolution.tolist(),
            "stall_speed": self.stall_speed,
            "evaluations": self.evaluations,
        }


def supply_pneumatics(pneumatics: Pneumatics, pressure: float, temperature: float) -> Pneumatics:
    """The drive with its supply at (p_s [Pa], T_s [K]), validated again.

    ``model_copy(update=...)`` would skip the validators; the supply range they check
    (p_s > ambient, 100 K <= T_s <= 1000 K) is not guaranteed for a cold tank.

    Raises
    ------
    SolverError
        When the supply state lies outside what ``[pneumatics]`` allows.
    """
    data = {
        **pneumatics.model_dump(),
        "supply_pressure": pressure,
        "supply_temperature": temperature,
    }
    try:
        return Pneumatics.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        raise SolverError(
            f"the tank's supply state p_s = {pressure:.6g} Pa, T_s = {temperature:.6g} K is "
            f"outside the engine model ({first['msg']})"
        ) from None


def supply_config(config: EngineConfig, pressure: float, temperature: float) -> EngineConfig:
    """``config`` with its supply at (p_s [Pa], T_s [K]) and no tank: a constant supply.

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section.
    SolverError
        When the supply state lies outside what ``[pneumatics]`` allows
        (:func:`supply_pneumatics`).
    """
    pneumatics = config.require_pneumatics("supply_config()")
    return config.with_drive(supply_pneumatics(pneumatics, pressure, temperature))


def operating_point(
    config: EngineConfig,
    pressure: float,
    temperature: float,
    *,
    guess: float = 30.0,
    rigid: RigidModel | None = None,
    samples_per_cycle: int = CYCLE_SAMPLES,
) -> tuple[OperatingPoint | None, PneumaticEngine]:
    """The running speed at one supply state, or None when the engine stalls there.

    The engine runs on ``config``'s ``[pneumatics]`` with its supply at (``pressure``
    [Pa], ``temperature`` [K]) and no tank (:func:`supply_config`).

    Returns
    -------
    point : OperatingPoint or None
        From :func:`rotcyl.studies.map.operating.running_speed`; None when it reports that
        the engine stalls under the load.
    engine : PneumaticEngine
        The engine at that supply state.
    """
    drive = supply_config(config, pressure, temperature)
    eng = PneumaticEngine(drive, rigid=rigid)
    try:
        op = running_speed(drive, guess=guess, engine=eng, samples_per_cycle=samples_per_cycle)
    except StallError:
        return None, eng
    return op, eng


def flywheel_stall_speed(engine: PneumaticEngine, point: OperatingPoint) -> float:
    """ω_stall = √(2 ΔE / J̄) from the steady cycle at the running speed [rad/s].

    ΔE is the largest dip below its mean of E(φ) = ∫(Q_pneu + Q_mech - c ω) dφ - (V - V0)
    over the revolution (its small residual trend removed), J̄ the mean reduced inertia.
    """
    res = point.cycle.result
    phi = res["phi_block"]
    terms = engine.rigid.terms(phi)
    torque = res["torque_pneumatic"] + terms.Q - terms.c * point.speed
    energy = cumulative_trapezoid(torque, phi, initial=0.0) - (terms.V - terms.V[0])
    energy -= energy[-1] * (phi - phi[0]) / (phi[-1] - phi[0])
    inertia = float(np.mean(terms.J)) + steady_inertia(engine.system)  # a vehicle turns along
    return math.sqrt(2.0 * float(energy.mean() - energy.min()) / inertia)


def load_torque(rigid: RigidModel) -> float:
    """T_load = -⟨Q_mech⟩ over a revolution [N m]: power to the load is T_load ω."""
    phi = np.linspace(0.0, TWO_PI, 720, endpoint=False)
    return -float(np.mean(rigid.terms(phi).Q))


def response_column(
    config: EngineConfig,
    temperature: float,
    xi: FloatArray,
    pressure_high: float,
    pressure_min: float,
    stall_speed: float,
    guess: float,
    known: tuple[float, float] | None = None,
) -> dict[str, Any]:
    """One temperature column of the table (runs in a worker process).

    Parameters
    ----------
    config : EngineConfig
        Engine and drive (``[pneumatics]``; its supply state is the table's).
    temperature : float
        Supply temperature of the column [K].
    xi : ndarray
        ξ nodes, ascending; a single node means the regulator pressure only.
    pressure_high, pressure_min : float
        Regulator and tank minimum pressure [Pa].
    stall_speed : float
        ω_stall [rad/s].
    guess : float
        First speed tried [rad/s].
    known : (float, float), optional
        ω* [rad/s] and m_rev [kg] already known at (pressure_high, temperature).

    Returns
    -------
    dict
        ``pressure_low`` [Pa], ``stalled``, ``speed`` and ``air`` at the nodes (lists,
        ascending ξ), ``evaluations`` (steady cycles).
    """
    rigid = RigidModel(config)
    evaluations = 0
    low, stalled, edge = pressure_min, False, None
    if xi.size > 1:
        holds: dict[float, tuple[float, float]] = {}

        def hold(p: float) -> float:
            nonlocal evaluations
            if p in holds:
                return holds[p][0]
            drive = supply_config(config, p, temperature)
            eng = PneumaticEngine(drive, rigid=rigid)
            cyc = steady_cycle(drive, stall_speed, engine=eng, samples_per_cycle=CYCLE_SAMPLES)
            evaluations += 1
            holds[p] = (mean_hold_torque(eng, cyc), cyc.metrics.air_mass)
            return holds[p][0]

        xtol = 1e-3 * (pressure_high - pressure_min)
        if hold(pressure_min) >= 0.0:  # the drive cannot keep ω_stall at the minimum pressure
            if hold(pressure_high) >= 0.0:
                raise SolverError(
                    f"the engine stalls at the regulator pressure {pressure_high:.6g} Pa at a "
                    f"supply temperature of {temperature:.6g} K: the cycle-averaged tank run "
                    "covers a stall only below the regulator (try --method full)"
                )
            low = float(brentq(hold, pressure_min, pressure_high, xtol=xtol))
            stalled = True
            if low not in holds:
                hold(low)
            edge = (stall_speed, holds[low][1])
    speeds, airs = [0.0] * xi.size, [0.0] * xi.size
    for k in range(xi.size - 1, -1, -1):  # from the regulator pressure down: chained guesses
        p = low + xi[k] * (pressure_high - low) if xi.size > 1 else pressure_high
        if k == xi.size - 1 and known is not None:
            speeds[k], airs[k] = known
        elif k == 0 and edge is not None:
            speeds[k], airs[k] = edge
        else:
            op, _ = operating_point(config, p, temperature, guess=guess, rigid=rigid)
            if op is None:
                raise SolverError(
                    f"the engine stalls at p_s = {p:.6g} Pa, T_s = {temperature:.6g} K, above "
                    "the stall pressure the table found: the response is not monotonic in p_s"
                )
            evaluations += op.evaluations
            speeds[k], airs[k] = op.speed, op.cycle.metrics.air_mass
        guess = speeds[k]
    return {
        "pressure_low": low,
        "stalled": stalled,
        "speed": speeds,
        "air": airs,
        "evaluations": evaluations,
    }


def _run_columns(
    tasks: list[dict[str, Any]], workers: int, progress: ProgressFn | None = None
) -> list[dict[str, Any]]:
    """The columns of ``tasks`` (keyword dicts), in a process pool when workers > 1.

    ``progress`` is handed the fraction of the columns done [-] (in their order).
    """
    if workers <= 1 or len(tasks) <= 1:
        out = []
        for task in tasks:
            out.append(response_column(**task))
            if progress is not None:
                progress(len(out) / len(tasks))
        return out
    pool = ProcessPoolExecutor(
        max_workers=min(workers, len(tasks)), mp_context=multiprocessing.get_context(START_METHOD)
    )
    try:
        futures = [pool.submit(response_column, **task) for task in tasks]
        out = []
        for f in futures:
            out.append(f.result())
            if progress is not None:
                progress(len(out) / len(tasks))
    except BaseException:
        pool.shutdown(wait=True, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return out


def build_table(
    config: EngineConfig,
    temperature_range: tuple[float, float],
    *,
    temperature_nodes: int,
    pressure_nodes: int,
    stall_speed: float,
    guess: float,
    known: dict[float, tuple[float, float]] | None = None,
    workers: int = 1,
    progress: ProgressFn | None = None,
) -> ResponseTable:
    """Tabulate the response over ``temperature_range`` [K] and the supply pressures.

    ``config`` carries the drive and the tank (``[pneumatics]``, ``[tank]``): the
    pressures run from the regulator's down to the tank's minimum.

    ``known`` maps a supply temperature [K] to (ω* [rad/s], m_rev [kg]) already computed
    at the regulator pressure (the pilot); a node there is not computed again.
    ``progress`` is handed the fraction of the columns computed [-].
    """
    tank = config.require_tank("build_table()")
    lower, upper = temperature_range
    n_t = 1 if upper - lower < SINGLE_NODE_SPAN else temperature_nodes
    temps = lobatto_nodes(lower, upper, n_t)
    regulated_only = tank.minimum_pressure >= tank.regulator_pressure
    xi = lobatto_nodes(0.0, 1.0, 1 if regulated_only else pressure_nodes)
    known = known or {}
    tasks = [
        {
            "config": config,
            "temperature": float(t),
            "xi": xi,
            "pressure_high": tank.regulator_pressure,
            "pressure_min": tank.minimum_pressure,
            "stall_speed": stall_speed,
            "guess": guess,
            "known": known.get(float(t)),
        }
        for t in temps
    ]
    cheap = [k for k, task in enumerate(tasks) if xi.size == 1 and task["known"] is not None]
    work = [task for k, task in enumerate(tasks) if k not in cheap]
    done = iter(_run_columns(work, workers, progress))
    columns = []
    for k, task in enumerate(tasks):
        if k in cheap:
            speed, air = task["known"]
            column = {"pressure_low": tank.minimum_pressure, "stalled": False, "evaluations": 0}
            columns.append({**column, "speed": [speed], "air": [air]})
        else:
            columns.append(next(done))
    return ResponseTable(
        temperatures=temps,
        xi=xi,
        pressure_high=tank.regulator_pressure,
        pressure_low=np.array([c["pressure_low"] for c in columns]),
        stalled=tuple(bool(c["stalled"]) for c in columns),
        speed=np.array([c["speed"] for c in columns]),
        air_per_revolution=np.array([c["air"] for c in columns]),
        stall_speed=stall_speed,
        evaluations=sum(int(c["evaluations"]) for c in columns),
    )
