"""Cycle metrics of a run, and the cyclic steady state at a prescribed speed.

One engine cycle is one block revolution: each chamber expands from its TDC to its BDC
and exhausts back once per revolution (both cylinders work every revolution, half a
turn apart). Over one revolution starting at block angle φ_a::

    W_ind   = Σ_i ∮ (p_i - p_a) dV_i                       indicated work [J]
    W_shaft = W_ind - ΔE_diss - ΔE_kin - ΔE_pot            work delivered to the load [J]
    T_mean  = W_shaft / 2π                                  mean shaft torque [N m]
    P       = W_shaft / t_cycle                             shaft power [W]
    m_air   = mass drawn from the supply                    [kg]
    FAC     = m_air / ρ0 / t_cycle · 60 000                 free-air consumption [NL/min]
    η_iso   = W_shaft / (m_air R T_s ln(p_s / p_a))         isothermal efficiency [-]
    C_s     = (ω_max - ω_min) / ω_mean                      speed-fluctuation coefficient [-]

ρ0 = 1.185 kg/m^3 is the ISO 8778 reference (20 °C, 100 kPa, 65 % RH): one normal litre
(ANR) is 1.185 g. R is the ideal-gas constant of air in the efficiency, for either gas
model (the denominator is the ideal-gas isothermal exergy of the air used).

Cyclic steady state (prescribed speed): the run continues revolution by revolution until
the indicated work and the air mass of a revolution both change by at most ``tol``
(relative, default 1e-4) from the revolution before.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from rotcyl.parameters import EngineConfig
from rotcyl.pneumatics import flow
from rotcyl.pneumatics.config import Pneumatics
from rotcyl.pneumatics.engine import M_SUPPLY, WORK, PneumaticEngine
from rotcyl.pneumatics.gas import R_AIR
from rotcyl.pneumatics.run import assemble_result, solver_settings
from rotcyl.results import SimulationResult


@dataclass(frozen=True)
class CycleMetrics:
    """Metrics of one engine revolution (see the module docstring).

    Attributes
    ----------
    t_start, t_cycle : float
        Start [s] and duration [s] of the revolution.
    omega_mean : float
        Mean block speed 2π / t_cycle [rad/s].
    indicated_work, indicated_work1, indicated_work2 : float
        Indicated work of both chambers and of each [J].
    shaft_work : float
        Work delivered to the load [J].
    mean_torque : float
        Mean shaft torque [N m].
    shaft_power : float
        Mean shaft power [W].
    air_mass : float
        Air drawn from the supply [kg].
    free_air_consumption : float
        [NL/min] at the ISO 8778 reference.
    isothermal_efficiency : float
        Shaft work / isothermal exergy of the air used [-].
    speed_fluctuation : float
        (ω_max - ω_min) / ω_mean [-].
    """

    t_start: float
    t_cycle: float
    omega_mean: float
    indicated_work: float
    indicated_work1: float
    indicated_work2: float
    shaft_work: float
    mean_torque: float
    shaft_power: float
    air_mass: float
    free_air_consumption: float
    isothermal_efficiency: float
    speed_fluctuation: float

    def to_dict(self) -> dict[str, float]:
        """Plain dict (for summary.json)."""
        return asdict(self)


def _at(result: SimulationResult, name: str, t: float) -> float:
    return float(np.interp(t, result.t, result[name]))


def cycle_metrics(
    result: SimulationResult,
    pneumatics: Pneumatics,
    t_start: float | None = None,
    supply_pressure: float | None = None,
    supply_temperature: float | None = None,
) -> CycleMetrics:
    """Metrics of the revolution that starts at ``t_start`` (default: the last full one).

    Parameters
    ----------
    result : SimulationResult
        A pneumatic run (from :func:`rotcyl.pneumatics.run.simulate_pneumatic`).
    pneumatics : Pneumatics
        Its drive (ambient and supply state for the efficiency).
    t_start : float, optional
        Start of the revolution [s]; default the start of the last full revolution.
    supply_pressure, supply_temperature : float, optional
        Supply state of the efficiency's exergy [Pa], [K]; default the section's.

    Returns
    -------
    CycleMetrics

    Raises
    ------
    ValueError
        When the run holds no full revolution after ``t_start``.
    """
    t, phi = result.t, result["phi_block"]
    if t_start is None:
        target = phi[-1] - 2.0 * math.pi
        if target < phi[0] or not np.all(np.diff(phi) >= 0.0):
            raise ValueError("the run holds no full forward revolution")
        t_start = float(np.interp(target, phi, t))
    phi_a = _at(result, "phi_block", t_start)
    if phi[-1] < phi_a + 2.0 * math.pi - 1e-9:
        raise ValueError(f"no full revolution after t = {t_start:g} s")
    t_end = float(np.interp(phi_a + 2.0 * math.pi, phi, t))

    def delta(name: str) -> float:
        return _at(result, name, t_end) - _at(result, name, t_start)

    w1, w2 = delta("work_indicated1"), delta("work_indicated2")
    w_ind = w1 + w2
    shaft = w_ind - delta("energy_dissipated") - delta("energy_kinetic") - delta("energy_potential")
    t_cycle = t_end - t_start
    m_air = delta("mass_supply")
    p_s = pneumatics.supply_pressure if supply_pressure is None else supply_pressure
    t_s = pneumatics.supply_temperature if supply_temperature is None else supply_temperature
    exergy = m_air * R_AIR * t_s * math.log(p_s / pneumatics.ambient_pressure)
    inside = (t >= t_start) & (t <= t_end)
    omega = np.concatenate(
        [
            [_at(result, "omega_block", t_start)],
            result["omega_block"][inside],
            [_at(result, "omega_block", t_end)],
        ]
    )
    omega_mean = 2.0 * math.pi / t_cycle
    return CycleMetrics(
        t_start=t_start,
        t_cycle=t_cycle,
        omega_mean=omega_mean,
        indicated_work=w_ind,
        indicated_work1=w1,
        indicated_work2=w2,
        shaft_work=shaft,
        mean_torque=shaft / (2.0 * math.pi),
        shaft_power=shaft / t_cycle,
        air_mass=m_air,
        free_air_consumption=m_air / flow.RHO_REF / t_cycle * 60.0e3,
        isothermal_efficiency=shaft / exergy if exergy > 0.0 else float("nan"),
        speed_fluctuation=float((omega.max() - omega.min()) / omega_mean),
    )


@dataclass(frozen=True)
class SteadyCycle:
    """A cyclic steady state at a prescribed speed.

    Attributes
    ----------
    metrics : CycleMetrics
        Metrics of the last revolution.
    result : SimulationResult
        The last revolution, sampled.
    cycles : int
        Revolutions integrated.
    converged : bool
        Whether the change between the last two revolutions fell below ``tolerance``.
    change : float
        That relative change (max over indicated work and air mass) [-].
    tolerance : float
        The tolerance used [-].
    """

    metrics: CycleMetrics
    result: SimulationResult
    cycles: int
    converged: bool
    change: float
    tolerance: float


def steady_cycle(
    config: EngineConfig,
    pneumatics: Pneumatics,
    omega: float,
    *,
    tol: float = 1e-4,
    max_cycles: int = 40,
    samples_per_cycle: int = 720,
    phi0: float = 0.0,
    engine: PneumaticEngine | None = None,
    method: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    **solver_options: Any,
) -> SteadyCycle:
    """Hold the engine at the speed ``omega`` until it reaches cyclic steady state.

    Parameters
    ----------
    config : EngineConfig
        Mechanism and loads (the loads only change the holding torque).
    pneumatics : Pneumatics
        The drive.
    omega : float
        Prescribed block speed, > 0 [rad/s].
    tol : float
        Relative change between revolutions of indicated work and air mass [-].
    max_cycles : int
        Revolutions at most; ``converged`` is False when they run out.
    samples_per_cycle : int
        Samples of the returned revolution.
    phi0 : float
        Block angle at which each revolution starts [rad].
    engine : PneumaticEngine, optional
        A prepared engine for ``config`` and ``pneumatics``.
    method, rtol, atol, **solver_options
        As :func:`rotcyl.pneumatics.run.simulate_pneumatic`.

    Returns
    -------
    SteadyCycle
    """
    if not omega > 0.0:
        raise ValueError(f"omega = {omega!r} is invalid: allowed is a speed > 0 [rad/s]")
    eng = engine if engine is not None else PneumaticEngine(config, pneumatics)
    method, rtol, atol = solver_settings(config, method, rtol, atol)
    # a step may not jump over a whole valve window
    shortest = min(
        pneumatics.admission_end - pneumatics.admission_start,
        pneumatics.exhaust_end - pneumatics.exhaust_start,
    )
    options = {"max_step": shortest / (8.0 * omega), **solver_options}
    period = 2.0 * math.pi / omega
    y = eng.initial_state(phi0, omega)
    previous: tuple[float, float] | None = None
    change, t0 = math.inf, 0.0
    for cycle in range(1, max_cycles + 1):  # noqa: B007 - reported below
        t_eval = t0 + period * np.linspace(0.0, 1.0, samples_per_cycle + 1)
        t_eval[-1] = t0 + period
        seg, _, _ = eng.integrate(
            y,
            (t0, t0 + period),
            t_eval,
            "prescribed",
            method=method,
            rtol=rtol,
            atol=atol,
            **options,
        )
        end = seg.y[:, -1]
        start = seg.y[:, 0]
        w = float(np.sum(end[WORK] - start[WORK]))
        m = float(np.sum(end[M_SUPPLY] - start[M_SUPPLY]))
        if previous is not None:
            change = max(
                abs(w - previous[0]) / max(abs(w), 1e-300),
                abs(m - previous[1]) / max(abs(m), 1e-300),
            )
        previous = (w, m)
        y, t0 = end.copy(), t0 + period
        if change <= tol:
            break
    solver = {
        "method": method,
        "rtol": rtol,
        "atol": atol,
        "mode": "prescribed",
        "prescribed_speed": omega,
        "cycles": cycle,
        "cyclic_change": change,
        "cyclic_tolerance": tol,
    }
    result = assemble_result(eng, [seg], solver)
    metrics = cycle_metrics(result, pneumatics, t_start=float(seg.t[0]))
    return SteadyCycle(
        metrics=metrics,
        result=result,
        cycles=cycle,
        converged=change <= tol,
        change=change,
        tolerance=tol,
    )
