"""Run the Exudyn model with a fixed step and turn its states into a SimulationResult.

Integrator: Exudyn's implicit generalized-alpha method on the index-3 equations
(position-level constraints, so the constraints hold to the Newton tolerance at every
step and do not drift), fixed step, full Newton with tight tolerances, no adaptive step
reduction. It is second-order accurate. The spectral radius rho_inf = 0.5 is a choice:

* rho_inf = 1 (the trapezoidal rule) lets the Lagrange multipliers of index-3
  constraints oscillate from step to step by 100 times the reactions;
* rho_inf = 0.9 leaves a start transient in the multipliers and the accelerations that
  decays only over ~100 steps, and step-to-step noise of ~1e-5 of the reactions;
* rho_inf = 0.5 damps both within a few steps. The reactions and accelerations carry
  a start transient of O(step), about 2e-6 of the largest reaction at the default step,
  and then agree with Newton-Euler to ~1.5e-6 of it.

Index-3 integration keeps the positions on the constraints, but not the velocities:
they satisfy the velocity-level constraints only to O(step^2). The piston unit, whose
velocity depends nonlinearly on the angles, shows this most: its velocity is off the
loop-closure value by ~1.1e-5 (relative) at a step of 2.5e-4 s. The default step
(:func:`default_step`, 6.25e-5 s at 20 rad/s) is chosen so that it stays below 1e-6;
the block speed is then within ~3e-8 of the exact solution.

The velocity-level (index-2) variants drift off the constraints and are not used.
Any failed Newton step, singular system, non-finite state or column, constraint drift or
an energy balance off by more than :data:`ENERGY_FAILURE` (a step far too large; the
scale of the balance is at least the energy gravity can exchange, so a run from rest is
not measured against zero) raises ``RuntimeError("mbs solve failed: ...")``. A run whose
peak speed outgrows its step (a run-up) is repeated at the step of that speed (see
:func:`simulate_mbs`); a run needing more than :data:`MAX_STEPS` steps is refused before
it starts. ``simulation.rtol``/``atol`` and
``simulation.method`` do not apply to this fixed-step model, whose accuracy is set by the
step.

The columns, including the reactions and their sign conventions, are described in
:mod:`rotcyl.mbs.outputs`.

Longer than 400 lines: the generalized-alpha settings, the recorder of Exudyn's states and
their conversion into a SimulationResult are one pass over one Exudyn system: the result is
read from the coordinates the recorder stores, and the measured accuracy of the integrator
above is a third of the length.
"""

from __future__ import annotations

import math
import time
from typing import TYPE_CHECKING, Any

import exudyn
import numpy as np

from rotcyl.errors import ConfigError, MbsSolverError
from rotcyl.loads.system import refuse
from rotcyl.mbs.build import MbsModel, build_mbs
from rotcyl.mbs.outputs import constraint_violation, state_columns
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult, sample_times

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig

#: Largest default step [s].
DEFAULT_MAX_STEP = 6.25e-5
#: Largest default block rotation per step [rad] (limits the step at high speed).
DEFAULT_MAX_ANGLE_STEP = 1.25e-3
#: A default-step run whose peak block speed turns the block by more than this multiple
#: of :data:`DEFAULT_MAX_ANGLE_STEP` per step is repeated at a step set by that peak [-].
#: The errors scale with (omega * step)^2, so a run that is not repeated is within
#: 1.25^2 = 1.6x of the errors at the nominal angle step; the speed ripple of the test
#: cases (up to 1.15x of the initial speed) does not trigger a repeat.
REFINE_FACTOR = 1.25
#: Most solves of one default-step run (the first, and the refinements) [-].
MAX_ATTEMPTS = 4
#: Most steps one solve may take [-]: ~100 us per step, a few minutes of work (the paper
#: case takes 32 000).
MAX_STEPS = 2_000_000
#: Spectral radius at infinity of the generalized-alpha method [-].
SPECTRAL_RADIUS = 0.5
#: Newton tolerances of the implicit step (relative and absolute residual) [-].
NEWTON_TOLERANCE = 1.0e-10
#: Position-level constraint violation [m] above which a run counts as failed.
CONSTRAINT_FAILURE = 1.0e-7
#: Relative energy-balance residual above which a run counts as failed [-]: a fixed-step
#: solve with far too large a step "succeeds" with a badly wrong answer, and this catches it.
ENERGY_FAILURE = 1.0e-3


def default_step(config: EngineConfig) -> float:
    """Default integration step [s]: the largest divisor of ``output_dt`` within the limits.

    The limits are :data:`DEFAULT_MAX_STEP` and :data:`DEFAULT_MAX_ANGLE_STEP` divided by
    the initial block speed (the relative errors scale with (omega * step)^2). At
    20 rad/s and ``output_dt`` = 1 ms this is 6.25e-5 s: the piston velocity is then
    within ~7e-7 and the block speed within ~3e-8 (relative) of the exact solution. From
    rest it is :data:`DEFAULT_MAX_STEP`; :func:`simulate_mbs` refines it when the run
    reaches a higher speed.
    """
    omega = abs(config.initial.omega_block)
    h_max = (
        DEFAULT_MAX_STEP if omega == 0.0 else min(DEFAULT_MAX_STEP, DEFAULT_MAX_ANGLE_STEP / omega)
    )
    return _fit_step(config.simulation.output_dt, h_max)


def _fit_step(output_dt: float, step: float) -> float:
    """Largest step <= ``step`` that divides ``output_dt`` into whole steps [s]."""
    if not (math.isfinite(step) and step > 0.0):
        raise ValueError(f"step = {step!r} is invalid: allowed is a finite number > 0")
    n = max(1, math.ceil(output_dt / step * (1.0 - 1e-12)))
    return output_dt / n


def _settings(t_start: float, t_stop: float, n_steps: int) -> exudyn.SimulationSettings:
    settings = exudyn.SimulationSettings()
    ti = settings.timeIntegration
    ti.startTime = t_start
    ti.endTime = t_stop
    ti.numberOfSteps = n_steps
    ti.adaptiveStep = False
    ti.automaticStepSize = False
    ti.verboseMode = 0
    ti.newton.useModifiedNewton = False
    ti.newton.relativeTolerance = NEWTON_TOLERANCE
    ti.newton.absoluteTolerance = NEWTON_TOLERANCE
    ti.newton.maxIterations = 25
    ga = ti.generalizedAlpha
    ga.spectralRadius = SPECTRAL_RADIUS
    ga.useIndex2Constraints = False
    ga.useNewmark = False
    ga.computeInitialAccelerations = True
    settings.solution.file.write = False
    settings.solution.sensors.active = False
    settings.show.statistics = False
    settings.show.computationTime = False
    return settings


class _Recorder:
    """Post-step callback: stores the state at the sample times, integrates the damper power.

    Runs after every step, so it is kept to plain float arithmetic; without dampers it
    only checks the time.
    """

    def __init__(
        self,
        model: MbsModel,
        t_grid: np.ndarray,
        tol: float,
        progress: ProgressFn | None = None,
    ) -> None:
        sd = model.mbs.systemData
        self.progress = progress
        n, n2, nae = t_grid.size, sd.ODE2Size(), sd.AEsize()
        self.t_grid = t_grid.tolist()
        self.tol = tol
        self.q, self.v, self.a = (np.full((n, n2), np.nan) for _ in range(3))
        self.lam = np.full((n, nae), np.nan)
        self.e_diss = np.full(n, np.nan)
        self.next_sample = 0
        self.t_last: float | None = None
        self.p_last = 0.0
        self.energy = 0.0
        d = model.config.damping
        self.damped = any(b > 0.0 for b in (d.piston, d.block, d.crank, d.output))
        self.coeff = (d.piston, d.block, d.crank, d.output)
        self.e = model.config.geometry.piston_com_offset
        ode2 = model.ode2
        self.index = (
            *(int(i) for i in ode2["block"]),
            *(int(i) for i in ode2["piston"]),
            int(ode2["crank"][2]),
            int(ode2["out1"][0]),
            int(ode2["out2"][0]),
        )

    def power(self, q: list[float], v: list[float]) -> float:
        """Dissipated power of all dampers [W].

        b_p sdot^2 + b_b phi'^2 + b_c psi'^2 + b_o (theta_1'^2 + theta_2'^2), with sdot the
        sliding speed of pin A in the block (as :func:`rotcyl.mbs.outputs.slide_rate`).
        """
        bx, bz, bphi, px, pz, pphi, crank, out1, out2 = self.index
        b_p, b_b, b_c, b_o = self.coeff
        c, s = math.cos(q[bphi]), math.sin(q[bphi])
        cp, sp = math.cos(q[pphi]), math.sin(q[pphi])
        # A - O and v_A - v_O, with A = P - e u_p
        rx, rz = q[px] - self.e * cp - q[bx], q[pz] - self.e * sp - q[bz]
        vx = v[px] - self.e * v[pphi] * sp - v[bx]
        vz = v[pz] + self.e * v[pphi] * cp - v[bz]
        sdot = vx * c + vz * s + v[bphi] * (-rx * s + rz * c)
        return (
            b_p * sdot**2
            + b_b * v[bphi] ** 2
            + b_c * v[crank] ** 2
            + b_o * (v[out1] ** 2 + v[out2] ** 2)
        )

    def __call__(self, mbs: exudyn.MainSystem, t: float) -> bool:
        sd = mbs.systemData
        if self.damped:
            power = self.power(sd.GetODE2Coordinates().tolist(), sd.GetODE2Coordinates_t().tolist())
            if self.t_last is not None and t > self.t_last:
                self.energy += 0.5 * (power + self.p_last) * (t - self.t_last)
            self.t_last, self.p_last = t, power
        k = self.next_sample
        if k < len(self.t_grid) and abs(t - self.t_grid[k]) <= self.tol:
            self.q[k] = sd.GetODE2Coordinates()
            self.v[k] = sd.GetODE2Coordinates_t()
            self.a[k] = sd.GetODE2Coordinates_tt()
            self.lam[k] = sd.GetAECoordinates()
            self.e_diss[k] = self.energy
            self.next_sample = k + 1
            if self.progress is not None:
                self.progress(self.next_sample / len(self.t_grid))
        return True


def _solve(
    model: MbsModel, recorder: _Recorder, segments: list[tuple[float, float, int]]
) -> dict[str, Any]:
    mbs = model.mbs
    mbs.SetPostStepUserFunction(recorder)
    newton_steps = jacobians = 0
    for i, (t0, t1, n_steps) in enumerate(segments):
        settings = _settings(t0, t1, n_steps)
        try:
            ok = exudyn.SolveDynamic(mbs, settings, updateInitialValues=i + 1 < len(segments))
        except Exception as exc:  # Exudyn raises its own error types from C++
            raise MbsSolverError(
                f"mbs solve failed: Exudyn raised {type(exc).__name__}: {exc}"
            ) from exc
        solver = mbs.sys.get("dynamicSolver")
        if not ok:
            t_fail = mbs.systemData.GetTime()
            detail = ""
            if solver is not None:
                conv = solver.conv
                flags = {
                    "Newton did not converge": not conv.newtonConverged,
                    "Newton diverged": conv.newtonSolutionDiverged,
                    "singular system Jacobian": conv.linearSolverFailed,
                    "mass matrix not invertible": conv.massMatrixNotInvertible,
                }
                detail = ", ".join(k for k, bad in flags.items() if bad)
            raise MbsSolverError(
                f"mbs solve failed: {detail or 'Exudyn reported failure'} near t = {t_fail:.6g} s "
                f"(step {(t1 - t0) / n_steps:.3g} s)"
            )
        if solver is not None:
            newton_steps += int(solver.it.newtonStepsCount)
            jacobians += int(solver.it.newtonJacobiCount)
    return {"newton_iterations": newton_steps, "jacobian_evaluations": jacobians}


def _energy_scale(config: EngineConfig) -> float:
    """Energy the gravity loads can exchange over a revolution [J], g (m_p + m_s)(2r + |e|).

    A floor for the scale of the energy-balance check: a run from rest without loads moves
    by round-off only, so its kinetic energy and work are no scale for a residual.
    """
    m, geo = config.mass, config.geometry
    reach = 2.0 * geo.crank_radius + abs(geo.piston_com_offset)
    return config.environment.gravity * (m.piston_mass + m.aux_stone_mass) * reach


def _energy_residual(result: SimulationResult) -> float:
    """Relative energy-balance residual, the potential-energy swing as the scale's floor."""
    c = result.columns
    with np.errstate(over="ignore", invalid="ignore"):
        total = (
            c["energy_kinetic"]
            + c["energy_potential"]
            + c["energy_dissipated"]
            - c["work_external"]
        )
        scale = max(
            abs(float(total[0])),
            float(np.max(np.abs(c["energy_kinetic"]))),
            float(np.max(np.abs(c["energy_dissipated"]))),
            float(np.max(np.abs(c["work_external"]))),
            _energy_scale(result.config),
            1e-300,
        )
        return float(np.max(np.abs(total - total[0])) / scale)


def _check_budget(config: EngineConfig, h: float, why: str) -> int:
    """Number of steps of size ``h`` over the run; raises when above :data:`MAX_STEPS`."""
    sim = config.simulation
    n_steps = math.ceil(sim.t_end / h * (1.0 - 1e-12))
    if n_steps > MAX_STEPS:
        raise MbsSolverError(
            f"mbs run refused: {why} needs a step of {h:.3g} s, {n_steps:.3g} steps over "
            f"simulation.t_end = {sim.t_end:.4g} s, more than the {MAX_STEPS:.3g} a run may "
            "take; lower simulation.t_end or the speed (initial.omega_block, load.*)"
        )
    return n_steps


def _run(config: EngineConfig, h: float, progress: ProgressFn | None = None) -> SimulationResult:
    """One fixed-step solve at step ``h`` (a divisor of ``output_dt``), checked.

    ``progress`` is handed the fraction of the samples recorded [-].
    """
    sim = config.simulation
    t_grid = sample_times(sim.t_end, sim.output_dt)
    per_sample = round(sim.output_dt / h)
    n_full = int(np.floor(sim.t_end / sim.output_dt + 1e-9))
    segments = [(0.0, n_full * sim.output_dt, n_full * per_sample)]
    rest = sim.t_end - segments[0][1]
    if rest > 1e-9 * sim.output_dt:  # t_end is not a whole number of samples
        segments.append((segments[0][1], sim.t_end, max(1, math.ceil(rest / h * (1.0 - 1e-12)))))

    start = time.perf_counter()
    model = build_mbs(config)
    recorder = _Recorder(model, t_grid, tol=1e-6 * h, progress=progress)
    try:
        return _result(config, model, recorder, segments, h, start)
    except MbsSolverError as exc:
        speeds = np.abs(recorder.v[: recorder.next_sample, int(model.ode2["block"][2])])
        speeds = speeds[np.isfinite(speeds)]
        exc.peak_speed = float(speeds.max()) if speeds.size else 0.0
        raise


def _result(
    config: EngineConfig,
    model: MbsModel,
    recorder: _Recorder,
    segments: list[tuple[float, float, int]],
    h: float,
    start: float,
) -> SimulationResult:
    """Solve the segments with ``recorder`` attached, check the states, build the result."""
    t_grid = np.asarray(recorder.t_grid)
    stats = _solve(model, recorder, segments)
    wall = time.perf_counter() - start

    if recorder.next_sample != t_grid.size or not (
        np.all(np.isfinite(recorder.q))
        and np.all(np.isfinite(recorder.v))
        and np.all(np.isfinite(recorder.a))
        and np.all(np.isfinite(recorder.lam))
    ):
        raise MbsSolverError(
            f"mbs solve failed: non-finite or incomplete states ({recorder.next_sample} of "
            f"{t_grid.size} samples recorded)"
        )
    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported just below
        columns = state_columns(
            model, t_grid, recorder.q, recorder.v, recorder.a, recorder.lam, recorder.e_diss
        )
    for name, values in columns.items():
        bad = ~np.isfinite(values)
        if np.any(bad):
            raise MbsSolverError(
                f"mbs solve failed: {name} is not finite from t = {t_grid[np.argmax(bad)]:g} s "
                "(overflow: the masses, inertias, loads or speeds are beyond double precision; "
                "check the mass.*, load.* and initial.* values)"
            )
    residual, residual_angle = constraint_violation(model, recorder.q)
    res_max = float(np.max(residual))
    if res_max > CONSTRAINT_FAILURE:
        raise MbsSolverError(f"mbs solve failed: constraints drift by {res_max:.3g} m")
    solver = {
        "method": f"exudyn GeneralizedAlpha (index 3, rho_inf = {SPECTRAL_RADIUS})",
        "exudyn_version": exudyn.__version__,
        "step": h,
        "n_steps": sum(s[2] for s in segments),
        "newton_tolerance": NEWTON_TOLERANCE,
        "removed_constraint": "x component (along OE) of the crank bearing at E",
        "constraint_residual_angle": float(np.max(residual_angle)),
        "wall_time_s": wall,
        **stats,
    }
    result = SimulationResult(
        model="mbs",
        config=config,
        t=t_grid,
        columns=columns,
        solver=solver,
        constraint_residual=res_max,
    )
    balance = _energy_residual(result)
    if not balance <= ENERGY_FAILURE:
        raise MbsSolverError(
            f"mbs solve failed: the energy balance is off by {balance:.3g} (relative); "
            f"the step {h:.3g} s is far too large"
        )
    return result


def simulate_mbs(
    config: EngineConfig, *, step: float | None = None, progress: ProgressFn | None = None
) -> SimulationResult:
    """Simulate the engine with the independent Exudyn multibody model.

    The default step follows the speed the run reaches: a first solve at
    :func:`default_step` (set by the initial speed); when the largest block speed of its
    samples, |omega|_max, turns the block by more than :data:`REFINE_FACTOR` x
    :data:`DEFAULT_MAX_ANGLE_STEP` per step (a run-up, e.g. from rest under a drive
    torque), the run is repeated at the step :data:`DEFAULT_MAX_ANGLE_STEP` / |omega|_max,
    up to :data:`MAX_ATTEMPTS` solves in all. Runs whose speed stays near its initial value
    are solved once, at the step of :func:`default_step`.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration; its initial state, ``t_end`` and ``output_dt`` are used.
    step : float, optional
        Integration step [s]. Rounded down to the nearest divisor of ``output_dt`` and
        used as given (no refinement); default: the rule above.
    progress : callable, optional
        Handed the fraction of the samples recorded [-] (:mod:`rotcyl.progress`); a
        repeated solve at a finer step starts its slice again (the bar holds meanwhile).

    Returns
    -------
    SimulationResult
        ``model = "mbs"``, sampled every ``output_dt`` from 0 to ``t_end``; the columns of
        docs/conventions.md, then ``piston_sdot`` and the reaction columns of this module.
        ``constraint_residual`` is the largest position-level constraint violation [m]
        over the samples (including the removed x bearing equation at E).
        ``solver["attempts"]`` lists the steps tried [s].

    Raises
    ------
    RuntimeError
        ``"mbs solve failed: ..."`` when a step fails (Newton, singular system), the
        state or a column becomes non-finite, the constraints drift, or the energy balance
        is off by more than :data:`ENERGY_FAILURE` (a step far too large);
        ``"mbs run refused: ..."`` when the run needs more than :data:`MAX_STEPS` steps.
    """
    refuse(config, "mbs")  # no load laws, [vehicle] or [control] in the Exudyn model
    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with simulation.model = 'mbs': allowed is "
            "simulation.model = 'rigid' (or the compressed-air run on it)"
        )
    if config.simulation.kernel == "compiled":
        raise ConfigError(
            "simulation.kernel = 'compiled' is invalid with simulation.model = 'mbs': "
            "the multibody model steps in Exudyn's own solver; allowed are 'auto' and 'numpy'"
        )
    sim = config.simulation
    if step is not None:
        h = _fit_step(sim.output_dt, step)
        _check_budget(config, h, f"the given step {step:.3g} s")
        result = _run(config, h, progress)
        result.solver["attempts"] = [h]
        return result
    omega0 = abs(config.initial.omega_block)
    h = default_step(config)
    _check_budget(config, h, f"initial.omega_block = {omega0:.4g} rad/s")
    tried: list[float] = []
    for _ in range(MAX_ATTEMPTS):
        tried.append(h)
        try:
            result = _run(config, h, progress)
        except MbsSolverError as exc:
            # a run-up can fail at a step made for its start: refine on the speed it reached
            peak = exc.peak_speed
            if not peak * h > REFINE_FACTOR * DEFAULT_MAX_ANGLE_STEP:
                raise
        else:
            peak = float(np.max(np.abs(result["omega_block"])))
            if peak * h <= REFINE_FACTOR * DEFAULT_MAX_ANGLE_STEP:
                break
        h_new = _fit_step(sim.output_dt, DEFAULT_MAX_ANGLE_STEP / peak)  # < h / 1.25
        _check_budget(config, h_new, f"the block speed the run reaches, {peak:.4g} rad/s,")
        h = h_new
    else:
        raise MbsSolverError(
            f"mbs solve failed: the step did not settle in {MAX_ATTEMPTS} solves "
            f"(steps {', '.join(f'{x:.3g}' for x in tried)} s); pass a step"
        )
    result.solver["attempts"] = tried
    return result
