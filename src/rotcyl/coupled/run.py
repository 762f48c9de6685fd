"""Running the coupled engine: start-up from rest, stall detection, and the result columns.

``simulate_pneumatic`` chains the integrated segments of one run (the shaft held while
the chambers fill, then free, or one prescribed-speed segment) and
``assemble_result`` turns their states into the timeseries columns. The mechanism is
``simulation.model``'s: the rigid engine (:class:`~rotcyl.coupled.engine.PneumaticEngine`)
or the elastic one (:class:`~rotcyl.coupled.elastic_engine.ElasticPneumaticEngine`).

Longer than 400 lines: :func:`simulate_pneumatic` (~200 lines) chains the held, free and
prescribed segments with their restart states, and the column assembly beside it reads
exactly those segments; apart, the segment list would be a private format shared by two
modules.
"""

from __future__ import annotations

import dataclasses
import math
import time
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.config.system import check_run_coverage
from rotcyl.coupled.engine import (
    IMPLICIT_METHODS,
    CoupledEngine,
    PneumaticEngine,
    Segment,
)
from rotcyl.coupled.hermite import hermite_crossings
from rotcyl.coupled.path_columns import path_columns
from rotcyl.coupled.samples import Diagnostics, StackedDiagnostics, concatenate
from rotcyl.errors import ConfigError, SolverError
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult, sample_times


@dataclasses.dataclass(frozen=True)
class PneumaticResult(SimulationResult):
    """A compressed-air run: a :class:`SimulationResult` with the last revolution sampled densely.

    Attributes
    ----------
    last_revolution : dict of str to ndarray, or None
        The last full forward revolution of the block: ``"t"`` [s] and every column of
        the run (SI), at the run's output sample just before the revolution and then
        ``last_revolution_samples + 1`` instants uniform in time from its start to the
        end of the run, from the solver's continuous solution (see
        :func:`dense_last_revolution`); None when the run's last segment holds no full
        revolution. Not written to ``timeseries.csv``. The p–V loop of the last
        revolution is ``last_revolution["V1"][1:]``, ``["p1"][1:]`` (and 2).
    """

    last_revolution: dict[str, FloatArray] | None = None

    def last_revolution_result(self) -> PneumaticResult | None:
        """The dense last revolution as a run of its own (None without one)."""
        dense = self.last_revolution
        if dense is None:
            return None
        return dataclasses.replace(self, t=dense["t"], columns=dict(dense), last_revolution=None)


def sampled_states(
    engine: CoupledEngine, segments: list[Segment]
) -> tuple[FloatArray, FloatArray, Diagnostics]:
    """Sample times, unscaled states and strict ``evaluate`` diagnostics of a run's segments.

    The diagnostics are stacked by key (:mod:`rotcyl.coupled.samples`): from the
    compiled kernel in one call per segment where the engine has one
    (:meth:`~rotcyl.coupled.engine.CoupledEngine.sampled_diagnostics`), else from the numpy
    ``evaluate`` at each sample.

    Raises
    ------
    SolverError
        When a sampled state lies outside the equation of state.
    """
    ts: list[FloatArray] = []
    ys: list[FloatArray] = []
    parts: list[Diagnostics] = []
    last = -math.inf
    for seg in segments:
        # the first sample of a segment repeats the last of the one before: keep each
        # sample later than every one before it
        before = np.maximum.accumulate(np.concatenate([[last], seg.t[:-1]]))
        keep = np.flatnonzero(seg.t > before)
        if keep.size == 0:
            continue
        t, y = seg.t[keep], seg.y[:, keep]
        compiled = engine.sampled_diagnostics(y, seg.mode, t)
        if compiled is None:
            diags = []
            for k in range(t.size):
                try:
                    diags.append(engine.evaluate(y[:, k], seg.mode, strict=True, t=t[k])[1])
                except ValueError as exc:
                    raise SolverError(f"solve_ivp failed: sampled state invalid ({exc})") from exc
            compiled = StackedDiagnostics(diags)
        ts.append(t)
        ys.append(y)
        parts.append(compiled)
        last = max(last, float(seg.t.max()))
    if not ts:
        n = engine.n_states
        return np.zeros(0), np.zeros((n, 0)), StackedDiagnostics([])
    return np.concatenate(ts), np.concatenate(ys, axis=1), concatenate(parts)


def pneumatic_columns(
    engine: CoupledEngine, y: FloatArray, diags: Diagnostics
) -> dict[str, FloatArray]:
    """The drive's columns, the same for every mechanism (see :func:`simulate_pneumatic`).

    Parameters
    ----------
    engine : CoupledEngine
        The engine that integrated the states.
    y : ndarray
        Unscaled states, shape (n_states, samples).
    diags : mapping
        ``evaluate`` diagnostics of the samples, stacked by key (:mod:`rotcyl.coupled.samples`).
    """
    lay = engine.layout

    def col(key: str, idx: int | None = None) -> FloatArray:
        values = np.asarray(diags[key], dtype=float)
        return values.copy() if idx is None else values[:, idx].copy()

    columns: dict[str, FloatArray] = {}
    for key in ("p", "T", "V"):
        for i in (0, 1):
            columns[f"{key}{i + 1}"] = col(key, i)
    for i in (0, 1):
        columns[f"m{i + 1}"] = y[lay.mass][i]
    for i in (0, 1):
        columns[f"mdot_supply{i + 1}"] = col("mdot_supply", i)
        columns[f"mdot_exhaust{i + 1}"] = col("mdot_exhaust", i)
    for i in (0, 1):
        columns[f"valve_supply{i + 1}"] = col("f_supply", i)
        columns[f"valve_exhaust{i + 1}"] = col("f_exhaust", i)
    columns["torque_pneumatic"] = col("torque_pneumatic")
    columns["torque_hold"] = col("torque_hold")
    columns["p_supply"] = col("p_supply")
    columns["T_supply"] = col("T_supply")
    columns["mass_supply"] = y[lay.m_supply].sum(axis=0)
    columns["mass_exhaust"] = y[lay.m_exhaust].sum(axis=0)
    for i in (0, 1):
        columns[f"work_indicated{i + 1}"] = y[lay.work][i]
        columns[f"enthalpy_in{i + 1}"] = y[lay.enthalpy][i]
        columns[f"heat_wall{i + 1}"] = y[lay.heat][i]
        columns[f"internal_energy{i + 1}"] = y[lay.mass][i] * col("u", i)
    if engine.tank is not None:
        columns["p_tank"] = col("p_tank")
        columns["T_tank"] = col("T_tank")
        columns["m_tank"] = y[lay.m_tank]
        columns["internal_energy_tank"] = y[lay.m_tank] * col("u_tank")
    columns.update(path_columns(engine, y, diags))  # leakage, lines, heat (if any)
    return columns


def assemble_result(
    engine: CoupledEngine, segments: list[Segment], solver: dict[str, Any]
) -> PneumaticResult:
    """Assemble the SimulationResult of one run from its integrated segments.

    Parameters
    ----------
    engine : CoupledEngine
        The engine that integrated them (rigid or elastic).
    segments : list of Segment
        The pieces of the run, in order.
    solver : dict
        Solver settings and events, stored with the result.

    Returns
    -------
    PneumaticResult
        Model ``engine.model_name`` (no dense last revolution); every sampled state re-evaluated (strict real-gas
        checks) into the mechanism's columns, then the drive's.

    Raises
    ------
    SolverError
        When a sampled state lies outside the equation of state.
    """
    t, y, diags = sampled_states(engine, segments)
    columns = engine.mechanical_columns(t, y, diags)
    columns.update(pneumatic_columns(engine, y, diags))
    return PneumaticResult(
        model=engine.model_name, config=engine.config, t=t, columns=columns, solver=solver
    )


def dense_last_revolution(
    engine: CoupledEngine,
    segment: Segment,
    result: SimulationResult,
    samples: int,
    **integrate_options: Any,
) -> dict[str, FloatArray] | None:
    """The last full revolution of ``segment``, sampled densely from the solver's solution.

    The run is integrated again from its last sample at or before the start of the last
    revolution (a state of the run, so the two agree to the solver tolerance) to its end,
    with that sample and ``samples`` + 1 instants over the revolution. ``solve_ivp`` evaluates its
    continuous (dense) solution there: the steps are the solver's, not shortened, so
    this costs one revolution of integration.

    Parameters
    ----------
    engine : CoupledEngine
        The engine of the run.
    segment : Segment
        The run's last segment (``"free"`` or ``"prescribed"``).
    result : SimulationResult
        The run assembled from its segments (its block angle).
    samples : int
        Intervals over the revolution (>= 1).
    **integrate_options
        ``method``, ``rtol``, ``atol`` and solver options, as the run's.

    Returns
    -------
    dict or None
        ``"t"`` and every column of the run; None when the segment holds no full forward
        revolution.
    """
    if segment.mode == "held" or segment.t.size < 2:
        return None
    # the block angle of the segment's samples, from the assembled run
    phi = np.interp(segment.t, result.t, result["phi_block"])
    target = float(phi[-1]) - 2.0 * math.pi
    before = np.flatnonzero(phi <= target)
    if before.size == 0:
        return None
    k = int(before[-1])
    if np.any(np.diff(phi[k:]) < 0.0):
        return None  # the block turned back within the revolution
    # the start of the revolution on the cubic Hermite interpolant of φ(t), φ' = ω
    # (linear interpolation would miss it by ~1e-5 rad at a 1 ms grid while speeding up)
    j = k + 1
    omega = np.interp(segment.t[k : j + 1], result.t, result["omega_block"])
    roots = hermite_crossings(float(segment.t[k]), float(segment.t[j]), float(phi[k]),
                              float(phi[j]), float(omega[0]), float(omega[1]), target)
    t_a = float(roots[0]) if roots else float(np.interp(target, phi[k:], segment.t[k:]))
    t_end = float(segment.t[-1])
    grid = np.linspace(t_a, t_end, samples + 1)
    grid[-1] = t_end
    # the restart state first: the re-integrated revolution, whose end differs from the
    # run's by the solver tolerance, then starts inside the samples
    t_eval = np.concatenate([[segment.t[k]], grid[grid > segment.t[k]]])
    seg, _, _ = engine.integrate(
        segment.y[:, k].copy(),
        (float(segment.t[k]), t_end),
        t_eval,
        segment.mode,
        **integrate_options,
    )
    t, y, diags = sampled_states(engine, [seg])
    columns = engine.mechanical_columns(t, y, diags)
    columns.update(pneumatic_columns(engine, y, diags))
    return {"t": t, **columns}


def forward_part(result: SimulationResult) -> SimulationResult:
    """The run after the block last turned backwards (all of it if it never did).

    :func:`rotcyl.coupled.cycle.cycle_metrics` finds the last revolution in a block angle
    that only increases. With finite shaft springs the block swings against the outputs and
    may turn back for a moment just after a start from rest, while the engine runs up.
    """
    back = np.flatnonzero(np.diff(result["phi_block"]) < 0.0)
    if back.size == 0:
        return result
    keep = slice(int(back[-1]) + 1, None)
    return dataclasses.replace(
        result,
        t=result.t[keep],
        columns={name: values[keep] for name, values in result.columns.items()},
    )


def make_engine(config: EngineConfig) -> CoupledEngine:
    """The coupled engine of ``config.simulation.model`` (``"rigid"`` or ``"elastic"``).

    The drive is the config's ``[pneumatics]`` and, optionally, ``[tank]``.

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section, or asks for the compiled kernel
        (``simulation.kernel = "compiled"``) on the elastic model.
    ValueError
        For another model (``"mbs"``, which the config validation already refuses).
    """
    model = config.simulation.model
    if model == "rigid":
        return PneumaticEngine(config)
    if model == "elastic":
        from rotcyl.coupled.elastic_engine import ElasticPneumaticEngine
        from rotcyl.loads.system import refuse

        refuse(config, "elastic", "with [pneumatics]")

        if config.simulation.kernel == "compiled":  # the compiled air kernel is the rigid one's
            raise ConfigError(
                'simulation.kernel = "compiled" is invalid with simulation.model = "elastic" '
                'and [pneumatics] (no compiled elastic-pneumatic path): allowed are "auto" or "numpy"'
            )
        return ElasticPneumaticEngine(config)
    raise ValueError(
        f"simulation.model = {model!r} is invalid with [pneumatics]: allowed are 'rigid' and 'elastic'"
    )


def solver_settings(
    config: EngineConfig, method: str | None, rtol: float | None, atol: float | None
) -> tuple[str, float, float]:
    """Method and tolerances: the arguments, else the config's (an explicit method becomes LSODA)."""
    sim = config.simulation
    if method is None:
        method = sim.method if sim.method in IMPLICIT_METHODS else "LSODA"
    return (
        method,
        (rtol if rtol is not None else sim.rtol),
        (atol if atol is not None else sim.atol),
    )


def simulate_pneumatic(
    config: EngineConfig,
    *,
    prescribed_speed: float | None = None,
    t_end: float | None = None,
    output_dt: float | None = None,
    method: str | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    engine: CoupledEngine | None = None,
    last_revolution_samples: int = 720,
    progress: ProgressFn | None = None,
    events: tuple[str, ...] = (),
    **solver_options: Any,
) -> PneumaticResult:
    """Run the compressed-air engine from ``config.initial``, on ``simulation.model``'s mechanism.

    A start from rest (``initial.omega_block == 0``) first holds the shaft while the
    chambers fill, and releases it when the drive torque exceeds the load (the net
    torque on the shaft at rest, Q_mech + Q_pneu - V', passes a threshold of 1e-9 of
    the peak pneumatic torque). If it never does, e.g. at a dead centre where
    Q_pneu = 0 whatever the pressures, the run ends stalled at t = 0. A running engine
    whose speed falls to zero (a stall under load) ends the run there. Neither is an
    error: ``solver["stalled"]`` is True and ``solver["stall_time"]`` says when.

    With ``simulation.model = "elastic"`` only the block is held (the piston unit and the
    outputs ride on their springs, which start at their static deflection), and the net
    torque is the one a brake on the block resists (see
    :mod:`rotcyl.coupled.elastic_engine`).

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, initial state, simulation settings and the drive:
        ``[pneumatics]`` and, optionally, ``[tank]`` (a finite tank behind a regulator;
        the run also ends when it is depleted, ``solver["depleted"]``). Another drive:
        :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
    prescribed_speed : float, optional
        Hold the block at this constant speed [rad/s] instead (cycle analysis).
    t_end, output_dt : float, optional
        Duration and sampling interval [s]; default from ``config.simulation``.
    method : str, optional
        ``solve_ivp`` method; default ``config.simulation.method`` if it is implicit
        (LSODA, Radau, BDF), else LSODA: the chamber equations are stiff. The elastic
        model takes ``simulation.elastic_method`` first when that one is implicit.
    rtol, atol : float, optional
        Tolerances; default ``config.simulation``. ``atol`` applies to the scaled state.
    engine : CoupledEngine, optional
        A prepared engine for ``config`` (saves compiling the model again); default
        :func:`make_engine`.
    last_revolution_samples : int
        Intervals of the dense samples of the last revolution
        (:attr:`PneumaticResult.last_revolution`, :func:`dense_last_revolution`); 0
        skips them.
    progress : callable, optional
        Handed the fraction of ``t_end`` simulated [-] (:mod:`rotcyl.progress`), 1 when
        the run is assembled (a stall or depletion ends it early); it never changes the
        solve.
    events : tuple of str
        Further terminal events of the free segment (:meth:`CoupledEngine.integrate`, e.g.
        ``"speed_error"`` of a range run); the one that ended the run is
        ``solver["event"]``.
    **solver_options
        Passed to ``solve_ivp``.

    Returns
    -------
    PneumaticResult
        The base columns and p1, p2, T1, T2, V1, V2, m1, m2, mdot_supply1/2,
        mdot_exhaust1/2, valve_supply1/2, valve_exhaust1/2, torque_pneumatic,
        torque_hold, p_supply, T_supply (behind the regulator with a tank), mass_supply, mass_exhaust, work_indicated1/2,
        enthalpy_in1/2, heat_wall1/2, internal_energy1/2 (and the tank columns). Model
        ``"rigid-pneumatic"`` (with ``reduced_inertia``) or ``"elastic-pneumatic"`` (with
        the spring columns of :func:`rotcyl.elastic.simulate.simulate_elastic` and
        ``force_pneumatic`` = (p2 - p1) A [N] on the piston unit).

    Raises
    ------
    ConfigError
        When ``config`` has no ``[pneumatics]`` section.
    SolverError
        ``RuntimeError("solve_ivp failed: ...")`` when the integration fails.
    """
    config.require_pneumatics("simulate_pneumatic()")
    eng = engine if engine is not None else make_engine(config)
    sim = config.simulation
    if method is None and eng.model_name == "elastic-pneumatic":
        method = sim.elastic_method if sim.elastic_method in IMPLICIT_METHODS else None
    t_end = sim.t_end if t_end is None else t_end
    check_run_coverage(config, t_end)  # a load file or speed profile must reach the end
    output_dt = sim.output_dt if output_dt is None else output_dt
    method, rtol, atol = solver_settings(config, method, rtol, atol)
    t_eval = sample_times(t_end, output_dt)
    tank_events = ("depleted",) if config.tank is not None else ()

    start = time.perf_counter()
    segments: list[Segment] = []
    info: dict[str, Any] = {"stalled": False, "stall_time": None, "depleted": False}
    if prescribed_speed is not None:
        y0 = eng.initial_state(config.initial.phi_block, prescribed_speed)
        seg, event, t_stop = eng.integrate(
            y0,
            (0.0, t_end),
            t_eval,
            "prescribed",
            method=method,
            rtol=rtol,
            atol=atol,
            events=tank_events,
            progress=progress,
            **solver_options,
        )
        segments.append(seg)
        info["depleted"] = event == "depleted"
        mode_text = "prescribed"
    else:
        y0 = eng.initial_state(config.initial.phi_block, config.initial.omega_block)
        t0 = 0.0
        event = None
        mode_text = "free"
        if config.initial.omega_block == 0.0:
            _, d0 = eng.evaluate(y0, "held")
            if d0["net_torque_at_rest"] <= eng.release_threshold:
                seg, event, t0 = eng.integrate(
                    y0,
                    (0.0, t_end),
                    t_eval,
                    "held",
                    method=method,
                    rtol=rtol,
                    atol=atol,
                    events=("release", *tank_events),
                    progress=progress,
                    **solver_options,
                )
                segments.append(seg)
                y0 = seg.y[:, -1].copy()
                y0[eng.omega_index] = 0.0
                if event is None:
                    info.update(
                        stalled=True,
                        stall_time=0.0,
                        stall_reason=(
                            "the drive torque never exceeded the load at the start angle "
                            f"phi = {config.initial.phi_block:g} rad"
                        ),
                    )
                elif event == "depleted":
                    info["depleted"] = True
        if not info["stalled"] and event != "depleted" and t0 < t_end:
            # after a held segment its last sample is t0; a run started at speed keeps t = 0
            rest = t_eval[t_eval > t0] if segments else t_eval[t_eval >= t0]
            seg, event, t_stop = eng.integrate(
                y0,
                (t0, t_end),
                rest,
                "free",
                method=method,
                rtol=rtol,
                atol=atol,
                events=("stall", *tank_events, *events),
                progress=progress,
                **solver_options,
            )
            segments.append(seg)
            info["event"] = event
            if event == "stall":
                info.update(
                    stalled=True,
                    stall_time=t_stop,
                    stall_reason="the block speed fell to zero under load",
                )
            info["depleted"] = event == "depleted"
        if config.initial.omega_block == 0.0 and segments and segments[0].mode == "held":
            info["release_time"] = None if info["stall_time"] == 0.0 else t0
    wall = time.perf_counter() - start
    solver = {
        "method": method,
        "rtol": rtol,
        "atol": atol,
        "mode": mode_text,
        "prescribed_speed": prescribed_speed,
        "wall_time_s": wall,
        **info,
        **eng.solver_facts(),
    }
    result = assemble_result(eng, segments, solver)
    if last_revolution_samples > 0 and segments:
        dense = dense_last_revolution(
            eng,
            segments[-1],
            result,
            last_revolution_samples,
            method=method,
            rtol=rtol,
            atol=atol,
            **solver_options,
        )
        result = dataclasses.replace(result, last_revolution=dense)
    if progress is not None:
        progress(1.0)
    return result
