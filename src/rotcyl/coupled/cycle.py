"""Cycle metrics of a run, and the cyclic steady state at a prescribed speed.

Longer than 400 lines: :func:`steady_cycle` stops on the indicated work and air mass that
:func:`cycle_metrics` measures over one revolution, and both read that revolution through
the same interpolation helpers (``_at``, ``_time_at_angle``) and the criteria documented
below.

One engine cycle is one block revolution: each chamber expands from its TDC to its BDC
and exhausts back once per revolution (both cylinders work every revolution, half a
turn apart). Over one revolution starting at block angle φ_a::

    W_ind   = Σ_i ∮ (p_i - p_a) dV_i                       indicated work [J]
    ΔE_mech = ΔE_kin + ΔE_pot                              mechanical energy gained [J]
    W_shaft = W_ind - ΔE_diss - ΔE_mech                    work delivered to the load [J]
    T_mean  = W_shaft / 2π                                  mean shaft torque [N m]
    P       = W_shaft / t_cycle                             shaft power [W]
    m_air   = mass drawn from the supply                    [kg]
    FAC     = m_air / ρ0 / t_cycle · 60 000                 free-air consumption [NL/min]
    ψ_s     = h(p_s, T_s) - h0 - T_a (s(p_s, T_s) - s0)     flow exergy of the supply [J/kg]
    η_ex    = W_shaft / (m_air ψ_s)                          exergy efficiency [-]
    η_iso   = W_shaft / (m_air R T_a ln(p_s / p_a))          isothermal efficiency [-]
    C_s     = (ω_max - ω_min) / ω_mean                      speed-fluctuation coefficient [-]

ρ0 = 1.185 kg/m^3 is the ISO 8778 reference (20 °C, 100 kPa, 65 % RH): one normal litre
(ANR) is 1.185 g.

Efficiencies. The dead state is the ambient (p_a, T_a); h, s come from the run's gas
model (:func:`rotcyl.air.exergy.flow_exergy`); for the ideal gas
ψ_s = R T_a ln(p_s/p_a) + c_p [(T_s - T_a) - T_a ln(T_s/T_a)]. The walls exchange heat
at their temperature, the exhaust leaves to the ambient, so by the second law
η_ex <= 1 whatever the supply temperature (wall heat from a wall hotter than T_a aside,
which brings exergy of its own). η_iso is the classical figure: its denominator is the
ideal-gas isothermal work of the air at the ambient temperature, so it equals η_ex for
ideal-gas air supplied at T_s = T_a and is no second-law bound otherwise (air supplied
colder than T_a and warmed by the walls gives η_iso > 1).

Both are reported only for a cycle that means something (otherwise None, with
``efficiency_reason``):

* steady: the revolution is steady when |ΔE_mech| <= ``STEADY_TOLERANCE`` (1e-3) ×
  |W_ind|. A run speeding up or slowing down (a stall) converts kinetic energy, which
  no efficiency of the air should count (a run decelerating into a stall gave
  η_iso = 2.81). ``steady`` and ``mechanical_energy_change`` say how it was judged.
  With a flywheel ΔE_mech is a few parts per million of E_kin, so the ends of the
  revolution must be sharp: the last revolution of a free run is read from its dense
  samples (``PneumaticResult.last_revolution``, 721 over the revolution), any other
  revolution from the output samples by cubic interpolation (on shop-air at
  270 rad/s and a 1 ms grid that reads ΔE_mech to about ±6e-4 W_ind).
* air used: m_air > ``AIR_MASS_FLOOR`` (1e-6) × ρ(p_s, T_s) V_swept (a millionth of the
  supply air of one chamber fill); with less, the ratio is 0/0 (a run without air flow
  gave 1.2e12).

Cyclic steady state (prescribed speed): the run continues revolution by revolution until
the indicated work and the air mass of a revolution both change by at most ``tol``
(relative, default 1e-4) from the revolution before.

Balance residuals of a run (:func:`balance_residuals`): the mechanical energy balance of
the result (``energy_balance_residual``), the air mass balance of the chambers
(m_1 + m_2 - m(0) = ∫ṁ_s - ∫ṁ_e) and the first law of the chambers
(U - U(0) = H_in + Q - W_ind - p_a ΔV), each the largest deviation over the run,
relative to the mass or energy that flowed.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from rotcyl.air import flow
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.exergy import Gas, flow_exergy
from rotcyl.air.gas import R_AIR, make_gas
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.engine import M_SUPPLY, WORK, PneumaticEngine, Segment
from rotcyl.coupled.hermite import hermite_crossings, hermite_value
from rotcyl.coupled.run import assemble_result, solver_settings
from rotcyl.results import SimulationResult

#: A revolution is steady when |ΔE_kin + ΔE_pot| <= this × |W_ind| [-].
STEADY_TOLERANCE = 1e-3
#: Air mass below this × ρ(p_s, T_s) V_swept counts as no air used [-].
AIR_MASS_FLOOR = 1e-6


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
    exergy_efficiency : float or None
        Shaft work / flow exergy of the air used, m_air ψ_s [-]; None when not steady
        or without air (see ``efficiency_reason``).
    isothermal_efficiency : float or None
        Shaft work / (m_air R T_a ln(p_s/p_a)) [-]; None as ``exergy_efficiency``.
    speed_fluctuation : float
        (ω_max - ω_min) / ω_mean [-].
    supply_exergy : float
        Specific flow exergy ψ_s of the supply air [J/kg].
    mechanical_energy_change : float
        ΔE_kin + ΔE_pot over the revolution [J].
    steady : bool
        |ΔE_mech| <= STEADY_TOLERANCE |W_ind|.
    efficiency_reason : str or None
        Why the efficiencies are None (None when they are numbers).
    mechanical_efficiency : float or None
        Shaft work / indicated work [-]: what the dampers and the friction couples leave of
        the air's work on the pistons; None as ``exergy_efficiency``.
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
    exergy_efficiency: float | None
    isothermal_efficiency: float | None
    speed_fluctuation: float
    supply_exergy: float = float("nan")
    mechanical_energy_change: float = 0.0
    steady: bool = True
    efficiency_reason: str | None = None
    mechanical_efficiency: float | None = None

    def to_dict(self) -> dict[str, Any]:
        """Plain dict (for summary.json)."""
        return asdict(self)


def _at(result: SimulationResult, name: str, t: float) -> float:
    """Column ``name`` at time ``t`` [s]: the cubic through the four nearest samples.

    Exact at a sample. Between samples its error is O(h^4): the steadiness test compares
    a change of the kinetic energy with 1e-3 of the indicated work, a few parts per
    million of the kinetic energy of a flywheel engine, which linear interpolation at a
    1 ms output grid misses by more than the tolerance.
    """
    times, values = result.t, result[name]
    n = times.size
    i = int(np.searchsorted(times, t, side="right")) - 1
    if n < 4:
        return float(np.interp(t, times, values))
    if 0 <= i < n and times[i] == t:
        return float(values[i])
    lo = min(max(i - 1, 0), n - 4)
    nodes, data = times[lo : lo + 4], values[lo : lo + 4]
    total = 0.0
    for j in range(4):
        weight = 1.0
        for k in range(4):
            if k != j:
                weight *= (t - nodes[k]) / (nodes[j] - nodes[k])
        total += weight * float(data[j])
    return total


def _phi_at(result: SimulationResult, t: float) -> float:
    """Block angle [rad] at time ``t`` [s] on the cubic Hermite interpolant (φ' = ω)."""
    times, phi = result.t, result["phi_block"]
    i = int(np.searchsorted(times, t, side="right")) - 1
    if 0 <= i < times.size and times[i] == t:
        return float(phi[i])
    i = min(max(i, 0), times.size - 2)
    omega = result["omega_block"]
    return hermite_value(float(times[i]), float(times[i + 1]), float(phi[i]), float(phi[i + 1]),
                         float(omega[i]), float(omega[i + 1]), t)


def _time_at_angle(result: SimulationResult, angle: float) -> float:
    """The time [s] at which the block reaches ``angle`` [rad] (φ increasing).

    The root of the cubic Hermite interpolant of φ(t) with φ' = ω on the bracketing
    samples (O(h^4), as :func:`_at`).
    """
    t, phi = result.t, result["phi_block"]
    j = int(np.searchsorted(phi, angle, side="left"))
    if j < phi.size and phi[j] == angle:
        return float(t[j])
    j = min(max(j, 1), phi.size - 1)
    omega = result["omega_block"]
    roots = hermite_crossings(float(t[j - 1]), float(t[j]), float(phi[j - 1]), float(phi[j]),
                              float(omega[j - 1]), float(omega[j]), angle)
    return float(roots[0]) if roots else float(np.interp(angle, phi, t))


def cycle_metrics(
    result: SimulationResult,
    *,
    t_start: float | None = None,
    supply_pressure: float | None = None,
    supply_temperature: float | None = None,
    gas: Gas | None = None,
) -> CycleMetrics:
    """Metrics of the revolution that starts at ``t_start`` (default: the last full one).

    Parameters
    ----------
    result : SimulationResult
        A pneumatic run (from :func:`rotcyl.coupled.run.simulate_pneumatic`); its
        ``config.pneumatics`` is the drive it ran on (ambient and supply state of the
        efficiency).
    t_start : float, optional
        Start of the revolution [s]; default the start of the last full revolution,
        from the run's dense samples of it where it has them
        (:attr:`rotcyl.coupled.run.PneumaticResult.last_revolution`).
    supply_pressure, supply_temperature : float, optional
        Supply state of the efficiency's exergy [Pa], [K]; default the section's, or for
        a run on a tank the regulator outlet (columns ``p_supply``, ``T_supply``) at the
        middle of the revolution.
    gas : IdealGas or CoolPropAir, optional
        Equation of state of the exergy; default ``make_gas(pneumatics.gas)``.

    Returns
    -------
    CycleMetrics

    Raises
    ------
    ConfigError
        When the run's config has no ``[pneumatics]`` section.
    ValueError
        When the run holds no full revolution after ``t_start``.
    """
    pneumatics = result.config.require_pneumatics("cycle_metrics()")
    dense = getattr(result, "last_revolution_result", None)
    if t_start is None and dense is not None and result.last_revolution is not None:
        # the run's last revolution sampled densely from the solver: no interpolation
        # between output samples at its ends (see the module docstring)
        result = dense()
    t, phi = result.t, result["phi_block"]
    if t_start is None:
        target = phi[-1] - 2.0 * math.pi
        if target < phi[0] or not np.all(np.diff(phi) >= 0.0):
            raise ValueError("the run holds no full forward revolution")
        t_start, phi_a = _time_at_angle(result, target), float(target)
    else:
        phi_a = _phi_at(result, t_start)
    if phi[-1] < phi_a + 2.0 * math.pi - 1e-9:
        raise ValueError(f"no full revolution after t = {t_start:g} s")
    t_end = _time_at_angle(result, phi_a + 2.0 * math.pi)

    def delta(name: str) -> float:
        return _at(result, name, t_end) - _at(result, name, t_start)

    w1, w2 = delta("work_indicated1"), delta("work_indicated2")
    w_ind = w1 + w2
    d_mech = delta("energy_kinetic") + delta("energy_potential")
    shaft = w_ind - delta("energy_dissipated") - d_mech
    t_cycle = t_end - t_start
    # with an air path: all the air drawn from the supply (leaks and line included)
    m_air = delta("mass_from_supply" if "mass_from_supply" in result.columns else "mass_supply")
    p_s, t_s = pneumatics.supply_pressure, pneumatics.supply_temperature
    if "p_tank" in result.columns and "T_supply" in result.columns:
        # a tank: the regulator's outlet, at the middle of the revolution (it changes little)
        t_mid = 0.5 * (t_start + t_end)
        p_s, t_s = _at(result, "p_supply", t_mid), _at(result, "T_supply", t_mid)
    p_s = p_s if supply_pressure is None else supply_pressure
    t_s = t_s if supply_temperature is None else supply_temperature
    p_a, t_a = pneumatics.ambient_pressure, pneumatics.ambient_temperature
    gas = gas if gas is not None else make_gas(pneumatics.gas)
    psi = flow_exergy(gas, p_s, t_s, p_a, t_a)
    geo = result.config.geometry
    swept = ChamberGeometry(geo.bore, geo.crank_radius, pneumatics.dead_volume).swept_volume
    m_floor = AIR_MASS_FLOOR * float(gas.density(p_s, t_s)) * swept
    steady = abs(d_mech) <= STEADY_TOLERANCE * abs(w_ind)
    reason: str | None = None
    if not m_air > m_floor:
        reason = (
            f"no air used: {m_air:.3g} kg drawn in the revolution, at most {m_floor:.3g} kg "
            f"({AIR_MASS_FLOOR:g} of one chamber fill at the supply state)"
        )
    elif not steady:
        reason = (
            f"not steady: the mechanical energy changed by {d_mech:.4g} J over the revolution, "
            f"more than {STEADY_TOLERANCE:g} of the indicated work {w_ind:.4g} J "
            "(the engine is speeding up or slowing down)"
        )
    elif not psi > 0.0:
        reason = f"the supply air has no exergy (psi_s = {psi:.3g} J/kg)"
    eta_ex = eta_iso = None
    if reason is None:
        eta_ex = shaft / (m_air * psi)
        eta_iso = shaft / (m_air * R_AIR * t_a * math.log(p_s / p_a))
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
        exergy_efficiency=eta_ex,
        isothermal_efficiency=eta_iso,
        speed_fluctuation=float((omega.max() - omega.min()) / omega_mean),
        supply_exergy=psi,
        mechanical_energy_change=d_mech,
        steady=bool(steady),
        efficiency_reason=reason,
        mechanical_efficiency=shaft / w_ind if reason is None and w_ind != 0.0 else None,
    )


def balance_residuals(result: SimulationResult) -> dict[str, float]:
    """The balance residuals of a pneumatic run (see the module docstring).

    Parameters
    ----------
    result : SimulationResult
        A pneumatic run (or one revolution of a steady cycle).

    Returns
    -------
    dict
        ``energy_balance_residual`` (mechanical, :meth:`SimulationResult.energy_balance_residual`),
        ``mass_balance_residual`` (air in the chambers against the mass that flowed) and
        ``air_energy_residual`` (first law of the chambers against the energy that
        flowed), all relative [-].
    """
    c = result.columns

    def drift(x: np.ndarray) -> np.ndarray:
        return x - x[0]

    mass = c["m1"] + c["m2"]
    flows = c["mass_supply"] - c["mass_exhaust"]
    if "mass_leak" in c:  # the air path's leakage out of the chambers
        flows = flows - c["mass_leak"]
    mass_scale = max(
        float(np.max(np.abs(drift(c["mass_supply"])))),
        float(np.max(np.abs(drift(c["mass_exhaust"])))),
        float(np.max(mass)),
        1e-300,
    )
    mass_res = float(np.max(np.abs(drift(mass) - drift(flows))) / mass_scale)
    p_a = result.config.pneumatics.ambient_pressure if result.config.pneumatics else 0.0
    energy_res, energy_scale = np.zeros(result.t.size), 1e-300
    for i in (1, 2):
        terms = [
            drift(c[f"enthalpy_in{i}"]),
            drift(c[f"heat_wall{i}"]),
            drift(c[f"work_indicated{i}"]),
            p_a * drift(c[f"V{i}"]),
        ]
        energy_res = (
            energy_res
            + drift(c[f"internal_energy{i}"])
            - (terms[0] + terms[1] - terms[2] - terms[3])
        )
        energy_scale = max(energy_scale, *(float(np.max(np.abs(x))) for x in terms))
    return {
        "energy_balance_residual": result.energy_balance_residual(),
        "mass_balance_residual": mass_res,
        "air_energy_residual": float(np.max(np.abs(energy_res)) / energy_scale),
    }


def likely_last(changes: list[float], tol: float) -> bool:
    """Whether the next revolution of :func:`steady_cycle` is likely to converge.

    Parameters
    ----------
    changes : list of float
        The relative changes of the revolutions so far (from the second on) [-].
    tol : float
        The convergence tolerance [-].

    Returns
    -------
    bool
        True when the next change, predicted from the last one and the ratio of the last
        two (0.1 with one change known; the changes of a steady cycle fall geometrically,
        1e-3 to 1e-1 per revolution on the shop-air map), is at most 10 ``tol``. A
        revolution sampled needlessly costs its samples (about 0.6 of an unsampled
        revolution), one unsampled that turns out last costs one revolution more, so
        the rule errs towards sampling; it never changes the result.
    """
    if not changes:
        return False  # the first two revolutions: no change to predict from
    ratio = 0.1 if len(changes) < 2 else min(changes[-1] / max(changes[-2], 1e-300), 1.0)
    return changes[-1] * ratio <= 10.0 * tol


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
        Mechanism, loads (they only change the holding torque) and the drive,
        ``[pneumatics]``; a ``[tank]`` is not used (the supply is constant). Another
        drive: :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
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
        A prepared engine for ``config`` without its tank
        (:meth:`~rotcyl.config.parameters.EngineConfig.constant_supply`).
    method, rtol, atol, **solver_options
        As :func:`rotcyl.coupled.run.simulate_pneumatic`.

    Returns
    -------
    SteadyCycle

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section.
    """
    pneumatics = config.require_pneumatics("steady_cycle()")
    if not omega > 0.0:
        raise ValueError(f"omega = {omega!r} is invalid: allowed is a speed > 0 [rad/s]")
    eng = engine if engine is not None else PneumaticEngine(config.constant_supply())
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
    changes: list[float] = []

    def revolution(y_start: FloatArray, t_start: float, dense: bool) -> Segment:
        """One revolution from ``y_start``; sampled densely, or at its two ends only."""
        t_eval = t_start + period * np.linspace(0.0, 1.0, samples_per_cycle + 1 if dense else 2)
        t_eval[-1] = t_start + period
        seg, _, _ = eng.integrate(
            y_start,
            (t_start, t_start + period),
            t_eval,
            "prescribed",
            method=method,
            rtol=rtol,
            atol=atol,
            **options,
        )
        return seg

    for cycle in range(1, max_cycles + 1):  # noqa: B007 - reported below
        # only the last revolution's samples are kept: sample the ones likely to be last
        # (the solver's steps do not depend on the samples, so a revolution that ends
        # the loop unsampled is integrated again, the same, with them)
        dense = cycle == max_cycles or likely_last(changes, tol)
        seg = revolution(y, t0, dense)
        end = seg.y[:, -1]
        start = seg.y[:, 0]
        w = float(np.sum(end[WORK] - start[WORK]))
        m = float(np.sum(end[M_SUPPLY] - start[M_SUPPLY]))
        if previous is not None:
            change = max(
                abs(w - previous[0]) / max(abs(w), 1e-300),
                abs(m - previous[1]) / max(abs(m), 1e-300),
            )
            changes.append(change)
        previous = (w, m)
        if change <= tol and not dense:
            seg = revolution(y, t0, True)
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
        **eng.solver_facts(),
    }
    result = assemble_result(eng, [seg], solver)
    metrics = cycle_metrics(result, t_start=float(seg.t[0]), gas=eng.gas)
    return SteadyCycle(
        metrics=metrics,
        result=result,
        cycles=cycle,
        converged=change <= tol,
        change=change,
        tolerance=tol,
    )
