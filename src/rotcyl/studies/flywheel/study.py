"""Flywheel sizing from the turning-moment diagram, verified by a free run.

Longer than 400 lines: :func:`design_flywheel` sizes the inertia from the turning-moment
diagram and checks it at once by :func:`free_run`, and :class:`FlywheelStudy` reports both;
the check's tolerances are stated against the sizing's assumptions below.

At the operating speed ω (the steady running speed, or a given one) the cyclic steady
state at that prescribed speed gives the net torque on the block over one revolution::

    T_net(φ) = Q_pneu + Q_mech - V' - ½ J' ω² - c ω        (= -T_hold of the prescribed run)

A free-running engine gains kinetic energy where T_net exceeds its mean and loses it
where it falls short. The fluctuation energy and its swing::

    E(φ) = ∫_{φ0}^{φ} (T_net - mean T_net) dφ,     ΔE = max E - min E

T_net is sampled uniformly over one revolution: a smooth periodic function, so E comes
from its Fourier series (each harmonic integrated exactly, spectral accuracy) and its
extremes from the trigonometric interpolant on a 16 times finer grid. A second estimate
uses the solver's own work counters for the pneumatic part (``quadrature_check``).

With a constant reduced inertia I, ½ I (ω_max² - ω_min²) = ΔE, and with the mean speed
at the mid-speed this is I ω² C_s = ΔE, so the inertia that keeps the
speed-fluctuation coefficient C_s = (ω_max - ω_min) / ω_mean at its target is::

    I = ΔE / (C_s ω²)     (reduced to the block)

The mechanism's own mean reduced inertia J (every body, any existing flywheel
included) counts towards it: the flywheel adds ΔI = max(I - J, 0) to the block, that is
ΔI / k² on a shaft turning at k times the block speed (k from
:func:`rotcyl.kinematics.body_rotations`). The relation is first order: the pneumatic
torque depends on the speed, which now fluctuates by C_s, so the achieved C_s differs
from the target by a relative O(C_s).

Verification: a free run (:func:`rotcyl.coupled.run.simulate_pneumatic`) with the
flywheel on output 2. Two choices keep it short and its answer the steady one:

* The load. At the running speed the config's load holds the engine there. At a given
  speed it generally does not, and a free run would drift to the running speed; so the
  free runs carry a constant torque on the block (``load.block_drive_torque`` changed by
  the mean holding torque at ω, reported as ``load_trim_torque``) that makes ω the free
  running speed. It changes the mean of T_net only, not E.
* The start. The run starts at an angle φ0 where E equals its mean, at the speed the
  periodic solution has there to first order (½ I ω0² = ½ I ω² + E(φ0) - mean E, so
  ω0 ≈ ω), and with the chambers in their cyclic state at φ0 (from the steady cycle)
  instead of ambient air. A start from ambient chambers puts a few joules into the
  block, an error of order C_s in the mean speed that decays only with the time constant
  τ = I / (dT_hold/dω) of the load, damping and torque-speed slope (tens of revolutions
  with a flywheel); started on the periodic solution, what is left is of second order
  in C_s. The run lasts one time constant, max(5, ⌈τ ω / 2π⌉) revolutions, at most 60
  (what is left to settle is already of second order, so a heavier flywheel needs no
  longer run); the relative change of C_s between its last two revolutions is reported
  as ``cs_last_change`` (~1e-6 for the shop-air engine).

:func:`flywheel_study` is the entry point of ``rotcyl flywheel``: it returns a
:class:`FlywheelStudy`, the result object (the design, its config and wall time) whose
``to_pandas()`` is the ``turning_moment.csv`` table, ``plot()`` the turning-moment
diagram, ``summary`` and ``message`` the ``summary.json`` document and the printed line,
and ``save(folder)`` / ``write_into(folder)`` write the command's files.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.parameters import EngineConfig, replace
from rotcyl.coupled.cycle import CycleMetrics, balance_residuals, cycle_metrics, steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import ConfigError, SolverError
from rotcyl.kinematics import body_rotations
from rotcyl.progress import ProgressFn, part, report
from rotcyl.results import Saveable, SimulationResult
from rotcyl.studies.flywheel.turning_moment import SAMPLES, TurningMoment, turning_moment
from rotcyl.studies.map.operating import mean_hold_torque, running_speed

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

#: Relative speed step of the torque-speed slope (central difference).
SLOPE_STEP = 0.02
#: Bounds on the revolutions of a verification run.
MIN_REVOLUTIONS, MAX_REVOLUTIONS = 5, 60
#: Shafts a flywheel can sit on, with their names in ``body_rotations``.
SHAFTS = ("output2", "block", "output1")
#: Figures :meth:`FlywheelStudy.plot` draws, by ``kind``.
PLOT_KINDS: tuple[str, ...] = ("turning_moment", "speed")


def speed_ratios(config: EngineConfig) -> dict[str, float]:
    """Speed of each flywheel shaft over the block speed, from the kinematics [-].

    Returns
    -------
    dict
        ``output2``, ``block``, ``output1``: k = ω_shaft / ω_block (constant for this
        mechanism); a flywheel of inertia I_f there adds k² I_f to the reduced inertia.
    """
    rot = body_rotations(0.0, 1.0, 0.0, config.transmission.gear_ratio)
    return {name: float(rot[name].rate) for name in SHAFTS}


@dataclass(frozen=True)
class FreeRun:
    """A verification run of the free engine.

    Attributes
    ----------
    result : SimulationResult
        The run (``result.config`` is the config it ran, flywheel and trim included).
    speed_fluctuation : float
        C_s of the last revolution [-].
    previous_fluctuation : float
        C_s of the revolution before [-].
    omega_mean : float
        Mean speed of the last revolution [rad/s].
    kinetic_energy_swing : float
        max - min of the kinetic energy over the last revolution [J].
    revolutions : int
        Revolutions the run was asked for.
    start_angle, start_speed : float
        Initial block angle [rad] and speed [rad/s].
    metrics : CycleMetrics or None
        Metrics of the last revolution (its efficiencies, steadiness).
    residuals : dict
        Balance residuals of the whole run [-] (:func:`rotcyl.coupled.cycle.balance_residuals`).
    """

    result: SimulationResult
    speed_fluctuation: float
    previous_fluctuation: float
    omega_mean: float
    kinetic_energy_swing: float
    revolutions: int
    start_angle: float
    start_speed: float
    metrics: CycleMetrics | None = None
    residuals: dict[str, float] = field(default_factory=dict)

    @property
    def last_change(self) -> float:
        """|C_s(last) - C_s(previous)| / C_s(last) [-]."""
        change = abs(self.speed_fluctuation - self.previous_fluctuation)
        return change / self.speed_fluctuation if self.speed_fluctuation > 0.0 else change


def free_run(
    config: EngineConfig,
    moment: TurningMoment,
    added_inertia: float,
    revolutions: int,
    *,
    load_trim: float = 0.0,
    progress: ProgressFn | None = None,
) -> FreeRun:
    """Run the free engine with ``added_inertia`` on output 2, started on its periodic state.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads and the drive (``[pneumatics]``, and a ``[tank]`` if it has one).
    moment : TurningMoment
        The diagram at the operating speed (start angle, speed and chamber state).
    added_inertia : float
        Added reduced inertia ΔI, >= 0 [kg m^2]; output 2 gets ΔI / k2².
    revolutions : int
        Revolutions to run, >= 2.
    load_trim : float
        Added to ``load.block_drive_torque`` [N m].
    progress : callable, optional
        Handed the fraction of the run simulated [-] (:mod:`rotcyl.progress`).

    Returns
    -------
    FreeRun

    Raises
    ------
    SolverError
        When the integration fails or the engine stalls.
    """
    pneumatics = config.require_pneumatics("free_run()")
    if not added_inertia >= 0.0:
        raise ValueError(f"added_inertia = {added_inertia!r} is invalid: allowed is >= 0 [kg m^2]")
    if revolutions < 2:
        raise ValueError(f"revolutions = {revolutions!r} is invalid: allowed is an integer >= 2")
    omega = moment.speed
    inertia = moment.mean_inertia + added_inertia
    offset = moment.energy - np.mean(moment.energy)
    i = int(np.argmin(np.abs(offset)))
    start_speed = math.sqrt(omega**2 + 2.0 * float(offset[i]) / inertia)
    start_angle = float(moment.phi[i])
    k2 = speed_ratios(config)["output2"]
    run_config = replace(
        config,
        {
            "mass.output2_inertia": config.mass.output2_inertia + added_inertia / k2**2,
            "load.block_drive_torque": config.load.block_drive_torque + load_trim,
            "initial.phi_block": start_angle,
            "initial.omega_block": start_speed,
        },
    )
    res = moment.steady.result
    engine = PneumaticEngine(
        run_config,
        start_chambers=(
            np.array([res["m1"][i], res["m2"][i]]),
            np.array([res["T1"][i], res["T2"][i]]),
        ),
    )
    period = 2.0 * math.pi / omega
    shortest = min(
        pneumatics.admission_end - pneumatics.admission_start,
        pneumatics.exhaust_end - pneumatics.exhaust_start,
    )
    result = simulate_pneumatic(
        run_config,
        t_end=(revolutions + 0.5) * period,
        output_dt=period / SAMPLES,
        engine=engine,
        max_step=shortest / (8.0 * omega),  # as steady_cycle: no step over a valve window
        last_revolution_samples=0,  # sampled densely already
        progress=progress,
    )
    if result.solver["stalled"]:
        raise SolverError(
            f"the free run stalled at t = {result.solver['stall_time']:.4g} s: "
            f"{result.solver.get('stall_reason', 'the block stopped')}"
        )
    last = cycle_metrics(result)
    phi_start = float(np.interp(last.t_start, result.t, result["phi_block"]))
    t_prev = float(np.interp(phi_start - 2.0 * math.pi, result["phi_block"], result.t))
    previous = cycle_metrics(result, t_start=t_prev)
    inside = (result.t >= last.t_start) & (result.t <= last.t_start + last.t_cycle)
    return FreeRun(
        result=result,
        speed_fluctuation=last.speed_fluctuation,
        previous_fluctuation=previous.speed_fluctuation,
        omega_mean=last.omega_mean,
        kinetic_energy_swing=float(np.ptp(result["energy_kinetic"][inside])),
        revolutions=revolutions,
        start_angle=start_angle,
        start_speed=start_speed,
        metrics=last,
        residuals=balance_residuals(result),
    )


def torque_speed_slope(config: EngineConfig, speed: float, engine: PneumaticEngine) -> float:
    """d(mean holding torque)/dω at ``speed`` [N m s/rad] (> 0: a stable operating point).

    Central difference over ±``SLOPE_STEP`` of the speed, each a cyclic steady state of
    ``engine``, prepared for ``config`` and its drive (:func:`steady_cycle`).
    """
    holds = [
        mean_hold_torque(
            engine,
            steady_cycle(config, speed * f, engine=engine, samples_per_cycle=36),
        )
        for f in (1.0 - SLOPE_STEP, 1.0 + SLOPE_STEP)
    ]
    return (holds[1] - holds[0]) / (2.0 * SLOPE_STEP * speed)


def _is_real(value: object) -> bool:
    """A real number that is not a bool."""
    return isinstance(value, int | float | np.integer | np.floating) and not isinstance(
        value, bool | np.bool_
    )


def _revolutions(time_constant: float, speed: float) -> int:
    """One settling time constant of revolutions, within the bounds."""
    turns = math.ceil(time_constant * speed / (2.0 * math.pi))
    return int(min(max(turns, MIN_REVOLUTIONS), MAX_REVOLUTIONS))


@dataclass(frozen=True)
class FlywheelDesign:
    """A flywheel for a target speed-fluctuation coefficient, and its verification.

    Attributes
    ----------
    cs_target : float
        Target C_s [-].
    speed_source : str
        ``"running_speed"`` (under the config's load) or ``"given"``.
    moment : TurningMoment
        The diagram at the operating speed ``moment.speed`` [rad/s].
    load_trim : float
        Torque added on the block in the free runs so that the operating speed is their
        running speed (the mean holding torque there) [N m].
    required_inertia : float
        I = ΔE / (C_s ω²), reduced to the block [kg m^2].
    added_inertia : float
        ΔI = max(I - J, 0), reduced to the block [kg m^2].
    flywheel : dict
        ΔI / k² on ``output2``, ``block`` and ``output1`` [kg m^2].
    ratios : dict
        Their speed ratios k to the block [-].
    cs_predicted_without : float
        ΔE / (J ω²): C_s of the mechanism as it is [-].
    torque_slope : float or None
        d(mean holding torque)/dω [N m s/rad] (None when the revolutions were given).
    time_constant, time_constant_without : float or None
        Settling time constants (J + ΔI) / slope and J / slope [s].
    run : FreeRun
        The free run with the flywheel.
    without : FreeRun or None
        The free run without it (None when nothing is added, or not asked for).
    """

    cs_target: float
    speed_source: str
    moment: TurningMoment
    load_trim: float
    required_inertia: float
    added_inertia: float
    flywheel: dict[str, float]
    ratios: dict[str, float]
    cs_predicted_without: float
    torque_slope: float | None
    time_constant: float | None
    time_constant_without: float | None
    run: FreeRun
    without: FreeRun | None

    @property
    def cs_without(self) -> float:
        """Achieved C_s without the added flywheel [-]."""
        return (self.without or self.run).speed_fluctuation


#: Where the phases of :func:`design_flywheel` end in its progress [-]: the operating
#: point with its turning moment, the torque-speed slope, the free run with the flywheel
#: (the run without it has the rest).
PHASES = (0.2, 0.3, 0.65)


def design_flywheel(
    config: EngineConfig,
    cs: float,
    speed: float | None = None,
    *,
    revolutions: int | None = None,
    compare: bool = True,
    progress: ProgressFn | None = None,
) -> FlywheelDesign:
    """Size a flywheel for the speed-fluctuation coefficient ``cs`` and verify it.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads (and any existing flywheel) and the drive, ``[pneumatics]``
        (constant supply; a ``[tank]`` is not used).
    cs : float
        Target C_s = (ω_max - ω_min) / ω_mean, 0 < cs < 1 [-].
    speed : float, optional
        Operating block speed [rad/s]; default the running speed under the load.
    revolutions : int, optional
        Revolutions of each free run; default from the settling time constant (see the
        module docstring), which costs two more steady cycles.
    compare : bool
        Also run without the added flywheel.
    progress : callable, optional
        Handed the fraction done [-] (:mod:`rotcyl.progress`), by phase: the operating
        point and its turning moment, the torque-speed slope, the free run with the
        flywheel and the one without (:data:`PHASES`).

    Returns
    -------
    FlywheelDesign

    Raises
    ------
    ConfigError
        No ``[pneumatics]``, or a bad ``cs``, ``speed`` or ``revolutions`` (one line
        naming it).
    SolverError
        When the engine stalls under its load, the operating point is unstable, or a
        solve fails.
    """
    config.require_pneumatics("design_flywheel()")
    config = config.constant_supply()
    if not (_is_real(cs) and 0.0 < cs < 1.0):
        raise ConfigError(f"cs = {cs!r} is invalid: allowed is a number with 0 < cs < 1")
    if speed is not None and not (_is_real(speed) and math.isfinite(speed) and speed > 0.0):
        raise ConfigError(
            f"speed = {speed!r} is invalid: allowed is a block speed > 0 [rad/s] or None "
            "(the running speed under the load)"
        )
    if revolutions is not None and not (
        isinstance(revolutions, int | np.integer)
        and not isinstance(revolutions, bool)
        and revolutions >= 2
    ):
        raise ConfigError(
            f"revolutions = {revolutions!r} is invalid: allowed is an integer >= 2 or None "
            "(from the settling time constant)"
        )
    engine = PneumaticEngine(config)
    if speed is None:
        op = running_speed(config, engine=engine)
        moment = turning_moment(config, op.speed, engine=engine, steady=op.cycle)
        source = "running_speed"
    else:
        moment = turning_moment(config, speed, engine=engine)
        source = "given"
    report(progress, PHASES[0])
    omega = moment.speed
    trim = mean_hold_torque(engine, moment.steady)
    required = moment.energy_swing / (cs * omega**2)
    added = max(required - moment.mean_inertia, 0.0)
    ratios = speed_ratios(config)
    slope = tau = tau_without = None
    if revolutions is None:
        slope = torque_speed_slope(config, omega, engine)
        if not slope > 0.0:
            raise SolverError(
                f"the operating point at {omega:.4g} rad/s is unstable: the mean holding torque "
                f"falls with speed ({slope:.3g} N m s/rad), a free run runs away from it"
            )
        tau = (moment.mean_inertia + added) / slope
        tau_without = moment.mean_inertia / slope
    report(progress, PHASES[1])
    turns = revolutions if tau is None else _revolutions(tau, omega)
    both = compare and added > 0.0
    run = free_run(
        config,
        moment,
        added,
        turns,
        load_trim=trim,
        progress=part(progress, PHASES[1], PHASES[2] if both else 1.0),
    )
    without = None
    if both:
        turns_without = revolutions if tau_without is None else _revolutions(tau_without, omega)
        without = free_run(
            config,
            moment,
            0.0,
            turns_without,
            load_trim=trim,
            progress=part(progress, PHASES[2], 1.0),
        )
    report(progress, 1.0)
    return FlywheelDesign(
        cs_target=cs,
        speed_source=source,
        moment=moment,
        load_trim=trim,
        required_inertia=required,
        added_inertia=added,
        flywheel={name: added / k**2 for name, k in ratios.items()},
        ratios=ratios,
        cs_predicted_without=moment.energy_swing / (moment.mean_inertia * omega**2),
        torque_slope=slope,
        time_constant=tau,
        time_constant_without=tau_without,
        run=run,
        without=without,
    )


@dataclass(frozen=True)
class FlywheelStudy(Saveable):
    """The result of :func:`flywheel_study` (``rotcyl flywheel``): a design and its views.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration the study ran on (with ``[pneumatics]``).
    design : FlywheelDesign
        The flywheel, its turning-moment diagram and the verification runs.
    wall_time : float
        Wall time of the computation [s].
    """

    config: EngineConfig
    design: FlywheelDesign
    wall_time: float

    @property
    def moment(self) -> TurningMoment:
        """The turning-moment diagram at the operating speed."""
        return self.design.moment

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document (:func:`rotcyl.studies.flywheel.files.flywheel_summary`)."""
        from rotcyl.studies.flywheel.files import flywheel_summary

        return flywheel_summary(self.design, self.wall_time)

    @property
    def message(self) -> str:
        """The one line ``rotcyl flywheel`` prints."""
        from rotcyl.studies.flywheel.files import flywheel_message

        return flywheel_message(self.design)

    def to_pandas(self) -> pandas.DataFrame:
        """The ``turning_moment.csv`` table indexed by the block angle ``phi`` [rad].

        Columns ``net_torque`` [N m], ``fluctuation_energy`` [J] and ``pneumatic_torque``
        [N m], one row per uniform angle of the revolution (units in ``df.attrs["units"]``).
        """
        from rotcyl.studies.flywheel.files import turning_moment_frame

        return turning_moment_frame(self.design.moment)

    def plot(self, kind: str = "turning_moment") -> Figure:
        """A figure of the study; no pyplot state.

        Parameters
        ----------
        kind : {"turning_moment", "speed"}
            The turning-moment diagram with the fluctuation energy
            (``turning_moment.png``), or the free runs' block speed with and without the
            flywheel (``flywheel_speed.png``).

        Raises
        ------
        ConfigError
            An unknown ``kind`` (one line).
        """
        if kind not in PLOT_KINDS:
            raise ConfigError(
                f"kind = {kind!r} is invalid: allowed are " + ", ".join(map(repr, PLOT_KINDS))
            )
        from rotcyl.studies.flywheel import figures as flywheel_figures

        if kind == "speed":
            return flywheel_figures.plot_flywheel_speed(self.design)
        return flywheel_figures.plot_turning_moment(self.design.moment)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``turning_moment.csv``, ``figures/`` and ``summary.json`` (the files of
        ``rotcyl flywheel``) into the existing ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic
        from rotcyl.studies.flywheel.files import turning_moment_csv

        folder = Path(folder)
        write_text_atomic(folder / "turning_moment.csv", turning_moment_csv(self.design.moment))
        if figures:
            from rotcyl.studies.flywheel.figures import write_flywheel_figures

            write_flywheel_figures(self.design, folder / "figures")
        write_json(folder / "summary.json", self.summary)


def flywheel_study(
    config: EngineConfig,
    cs: float,
    speed: float | None = None,
    *,
    revolutions: int | None = None,
    compare: bool = True,
    progress: ProgressFn | None = None,
) -> FlywheelStudy:
    """Size a flywheel for ``cs`` on the drive of ``config`` and verify it (``rotcyl flywheel``).

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` (constant supply; a ``[tank]`` is not used).
    cs : float
        Target speed-fluctuation coefficient (ω_max - ω_min) / ω_mean, 0 < cs < 1 [-].
    speed : float, optional
        Operating block speed [rad/s]; default the running speed under the load.
    revolutions : int, optional
        Revolutions of each free run, >= 2; default from the settling time constant.
    compare : bool
        Also run without the added flywheel.
    progress : callable, optional
        Handed the fraction done [-] (see :func:`design_flywheel`).

    Returns
    -------
    FlywheelStudy

    Raises
    ------
    ConfigError
        No ``[pneumatics]``, or a bad ``cs``, ``speed`` or ``revolutions`` (one line).
    SolverError
        As :func:`design_flywheel`.
    """
    if config.pneumatics is None:
        raise ConfigError("flywheel: the config needs a [pneumatics] section")
    start = time.perf_counter()
    design = design_flywheel(
        config,
        cs,
        speed,
        revolutions=revolutions,
        compare=compare,
        progress=progress,
    )
    return FlywheelStudy(config=config, design=design, wall_time=time.perf_counter() - start)
