"""The Python front door: configuration in, result objects out, no files, no printing.

::

    import rotcyl
    cfg = rotcyl.preset("shop-air").with_values({"geometry.bore": 0.029})
    run = rotcyl.simulate(cfg)      # rigid / elastic / mbs / compressed air, by the config
    run.to_pandas()                 # DataFrame indexed by t [s]; units in run.units
    run.save("results/bore29")      # the files `rotcyl simulate` writes

Which model runs is decided here, once, from the config: ``[pneumatics]`` present gives
the compressed-air engine on ``simulation.model``'s mechanism (``rigid`` or ``elastic``;
``mbs`` with air is refused), otherwise ``simulation.model`` itself.

Longer than 400 lines: it is the one front door, and most of it is the numpydoc
docstrings and running Examples of its public functions (``tests/test_doctests.py`` runs
them); each function's code is a short check and a call into its study.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from rotcyl.parameters import ConfigError, EngineConfig, preset_config
from rotcyl.parameters import load_config as _load_config
from rotcyl.progress import ProgressFn, progress_bar
from rotcyl.results import Outcome, Run, SimulationResult, summary

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called
    from matplotlib.figure import Figure
    from numpy.typing import ArrayLike

    from rotcyl.app.page import AppPage
    from rotcyl.rigid.batch import RigidBatch
    from rotcyl.studies.animation import Animation
    from rotcyl.studies.balancing import BalanceStudy
    from rotcyl.studies.compare import Comparison
    from rotcyl.studies.flywheel import FlywheelStudy
    from rotcyl.studies.identify import Identification, Record
    from rotcyl.studies.losses import LossBreakdown
    from rotcyl.studies.modes_study import ModesStudy
    from rotcyl.studies.opmap import OperatingMap
    from rotcyl.studies.optimize import Optimum
    from rotcyl.studies.paper import PaperCase
    from rotcyl.studies.pv_compare import PVComparison
    from rotcyl.studies.sensitivity import Sensitivity
    from rotcyl.studies.slider_crank import SliderCrankComparison
    from rotcyl.studies.starting import StartingTorque
    from rotcyl.studies.sweep_result import Sweep
    from rotcyl.studies.tank.run import TankRun


def preset(name: str, overrides: Iterable[str] = ()) -> EngineConfig:
    """A shipped preset as a validated config.

    Parameters
    ----------
    name : str
        Preset name (``rotcyl.preset_names()``): ``paper``, ``steel``, ``shop-air``, ...
    overrides : iterable of str
        ``section.key=value`` items, as the CLI's ``--set``.

    Raises
    ------
    ConfigError
        An unknown preset or a bad override (one line).

    Examples
    --------
    >>> import rotcyl
    >>> rotcyl.preset("paper").geometry.stroke
    0.075
    >>> rotcyl.preset("shop-air", ["geometry.bore=0.029"]).geometry.bore
    0.029
    """
    return preset_config(name, overrides)


def load_config(path: str | Path, overrides: Iterable[str] = ()) -> EngineConfig:
    """Read a TOML config file (``preset = NAME`` starts from a shipped preset).

    Raises
    ------
    ConfigError
        The file cannot be read or holds a bad key or value (one line).

    Examples
    --------
    >>> import pathlib, tempfile, rotcyl
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "engine.toml"
    >>> _ = path.write_text('''
    ... preset = "paper"   # start from a shipped preset
    ... [geometry]
    ... bore = 0.029       # [m]
    ... ''')
    >>> cfg = rotcyl.load_config(path, ["simulation.t_end=0.5"])
    >>> cfg.preset, cfg.geometry.bore, cfg.simulation.t_end
    ('paper', 0.029, 0.5)
    >>> folder.cleanup()
    """
    return _load_config(path, overrides)


def _mechanism_run(config: EngineConfig, progress: ProgressFn | None = None) -> SimulationResult:
    model = config.simulation.model
    if model == "rigid":
        from rotcyl.rigid.simulate import simulate_rigid

        return simulate_rigid(config, progress=progress)
    if model == "mbs":
        from rotcyl.mbs import simulate_mbs

        return simulate_mbs(config, progress=progress)
    if model == "mbs-compliant":
        from rotcyl.mbs.compliant import simulate_compliant

        return simulate_compliant(config, progress=progress)
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic(config, progress=progress)
    raise ConfigError(  # pragma: no cover - the config's own validation refuses it first
        f"simulation.model = {model!r} is invalid: allowed are 'rigid', 'mbs', 'elastic'"
    )


def _shaking(result: SimulationResult) -> dict[str, Any]:
    """summary.json's ``shaking``: orders of the shaking force and moment, last revolution."""
    from rotcyl.studies.orders import shaking_orders

    return shaking_orders(result)


def _pneumatic_cycle(result: SimulationResult, config: EngineConfig) -> dict[str, Any]:
    """summary.json's ``cycle``: the metrics of the last complete revolution, or why none."""
    from rotcyl.coupled.cycle import cycle_metrics

    try:
        metrics = cycle_metrics(result)
    except ValueError as exc:
        return {"complete": False, "reason": f"no complete revolution in the run ({exc})"}
    return {"complete": True, **metrics.to_dict()}


#: What a study's progress bar counts (a percentage of the work; a map counts its points).
_PERCENT = 100.0


def simulate(config: EngineConfig, *, progress: bool = False) -> Run:
    """One run of the model the config asks for.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` (and optionally ``[tank]``): the coupled compressed-air run
        on the rigid or elastic mechanism (``simulation.model``), with its cycle metrics.
        Without: the rigid (Lagrange), multibody (Exudyn) or elastic model.
    progress : bool
        A progress bar of the simulated time on stderr, drawn only when stderr is a
        terminal; it never changes the result.

    Returns
    -------
    Run
        Columns, the ``summary.json`` document and the typed outcome.

    Raises
    ------
    ConfigError
        A config the models cannot honour (e.g. ``[pneumatics]`` with ``model = "mbs"``).
    SolverError
        The integration failed (a ``RuntimeError``).

    Examples
    --------
    >>> import rotcyl
    >>> run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.1"]))
    >>> run.model, round(float(run["omega_block"][-1]), 6)
    ('rigid', 20.0)
    >>> run.units["omega_block"], run.to_pandas().index.name
    ('rad/s', 't')

    With ``[pneumatics]``, the compressed-air engine (here 0.1 s of its start from rest):

    >>> air = rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.1"]))
    >>> air.model, air.outcome.stalled, air.units["p1"]
    ('rigid-pneumatic', False, 'Pa')
    """
    if config.pneumatics is None:
        if config.tank is not None:
            raise ConfigError("[tank] needs a [pneumatics] section: allowed is both or neither")
        with progress_bar("simulate", config.simulation.t_end, "s", progress) as bar:
            result = _mechanism_run(config, bar)
        return Run(result, summary(result, {"shaking": _shaking(result)}), Outcome())
    if config.simulation.model == "mbs":
        raise ConfigError(
            "simulation.model = 'mbs' is invalid with [pneumatics]: allowed are 'rigid' and "
            "'elastic' (the compressed-air drive is coupled to the reduced models)"
        )
    from rotcyl.coupled.run import forward_part, simulate_pneumatic

    with progress_bar("simulate", config.simulation.t_end, "s", progress) as bar:
        result = simulate_pneumatic(config, progress=bar)
    cycle = _pneumatic_cycle(forward_part(result), config)
    outcome = Outcome(
        stalled=bool(result.solver.get("stalled")),
        stall_time=result.solver.get("stall_time"),
        stall_reason=result.solver.get("stall_reason"),
        depleted=bool(result.solver.get("depleted")),
    )
    extra: dict[str, Any] = {"stalled": outcome.stalled, "cycle": cycle}
    extra["shaking"] = _shaking(result)
    if config.tank is not None:
        extra["depleted"] = outcome.depleted
    if "mass_from_supply" in result.columns:  # the air path's balances (rotcyl.coupled.path_columns)
        from rotcyl.coupled.cycle import balance_residuals
        from rotcyl.coupled.path_columns import system_balance_residuals

        extra["air_balance"] = {**balance_residuals(result), **system_balance_residuals(result)}
    return Run(result, summary(result, extra), outcome)


def simulate_many(
    config: EngineConfig, values: Mapping[str, ArrayLike], *, progress: bool = False
) -> RigidBatch:
    """Many rigid designs integrated together (one vectorised solve per chunk of designs).

    Parameters
    ----------
    config : EngineConfig
        The base config: rigid model, no ``[pneumatics]``, rigid springs, no friction.
    values : mapping of str to array_like
        Dotted keys of ``[geometry]``, ``[mass]``, ``[transmission]``, ``[damping]``,
        ``[environment]``, ``[load]`` or ``initial.phi_block`` / ``initial.omega_block``,
        each to a 1-D array of one length N: design i is ``config`` with the i-th entries.
    progress : bool
        A progress bar of the designs done on stderr (only on a terminal).

    Returns
    -------
    RigidBatch
        ``len(batch)`` designs; ``batch[i]`` is the i-th design's run, with the columns and
        methods of :func:`simulate`'s; ``batch.to_pandas()`` one row per design. Each
        design's local error is bounded at least as tightly as in its own run.

    Raises
    ------
    ConfigError
        A config or values the kernel cannot honour, or a design out of range (its index
        named).
    SolverError
        The integration failed.

    Examples
    --------
    >>> import numpy as np, rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.2"])
    >>> batch = rotcyl.simulate_many(cfg, {"initial.omega_block": np.array([10.0, 20.0])})
    >>> len(batch), round(float(batch[1]["omega_block"][-1]), 6)
    (2, 20.0)
    >>> list(batch.to_pandas().columns[:2])
    ['initial.omega_block', 'phi_block.final']
    """
    from rotcyl.rigid.batch import simulate_batch

    n = len(next(iter(values.values()), ()))  # for the bar's total; checked by the kernel
    with progress_bar("simulate_many", float(n), "designs", progress) as bar:
        return simulate_batch(config, values, progress=bar)


# --------------------------------------------------------------------------- the studies


def _require_drive(config: EngineConfig, study: str, tank: bool = False) -> None:
    """Refuse a config a compressed-air study cannot honour (one line, naming the key)."""
    if config.pneumatics is None:
        raise ConfigError(
            f"{study} needs a [pneumatics] section: allowed is a compressed-air config "
            "(e.g. rotcyl.preset('shop-air'))"
        )
    if tank and config.tank is None:
        raise ConfigError(
            f"{study} needs a [tank] section: allowed is a config with [pneumatics] and "
            "[tank] (e.g. rotcyl.preset('pneumobil'))"
        )


def _require_rigid(config: EngineConfig, study: str) -> None:
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for {study}: allowed "
            "is 'rigid' (its cycle analysis runs on the rigid model; simulate() runs the "
            "drive on the elastic model)"
        )


def _refuse_drive(config: EngineConfig, study: str) -> None:
    if config.pneumatics is not None:
        raise ConfigError(
            f"[pneumatics] is not supported by {study}: allowed is a config without "
            "[pneumatics] and [tank] (simulate() runs the compressed-air drive)"
        )


def compare(config: EngineConfig, *, progress: bool = False) -> Comparison:
    """The rigid (Lagrange) and the multibody (Exudyn) model on one config, compared.

    ``progress=True`` draws a progress bar on stderr when it is a terminal.

    Raises
    ------
    ConfigError
        A config with ``[pneumatics]`` (the multibody model has no air drive).

    Examples
    --------
    >>> import rotcyl
    >>> cmp = rotcyl.compare(rotcyl.preset("paper", ["simulation.t_end=0.05"]))
    >>> cmp.comparison["signals"]["omega_block"]["max_relative_difference"] < 1e-6
    True
    >>> cmp.message  # doctest: +ELLIPSIS
    'rigid vs mbs (block speed max relative difference ...)'
    """
    from rotcyl.studies.compare import compare as _compare

    _refuse_drive(config, "compare()")
    with progress_bar("compare", _PERCENT, "%", progress) as bar:
        return _compare(config, progress=bar)


def modes(
    config: EngineConfig, speeds: Sequence[float] | None = None, *, progress: bool = False
) -> ModesStudy:
    """Natural frequencies (Floquet), damping, mode shapes and the Campbell diagram.

    Parameters
    ----------
    config : EngineConfig
        At least one finite ``[stiffness]``; the modes at ``initial.omega_block``.
    speeds : sequence of float, optional
        Block speeds of the Campbell diagram [rad/s]; default 0 to past the first 1x
        critical speed.
    progress : bool
        A progress bar on stderr (the modal analysis, then the Campbell speeds), drawn
        only when stderr is a terminal.

    Examples
    --------
    >>> import rotcyl
    >>> study = rotcyl.modes(rotcyl.preset("steel"), speeds=[0.0, 20.0])
    >>> study.message
    'modes at 20 rad/s: 15.56 Hz (output2_shaft), 20.22 Hz (output1_shaft), 3469 Hz (rod); 0 critical speeds'
    >>> study.to_pandas()["spring"].tolist()
    ['output2_shaft', 'output1_shaft', 'rod']
    """
    from rotcyl.studies.modes import modes as _modes

    _refuse_drive(config, "modes()")
    with progress_bar("modes", _PERCENT, "%", progress) as bar:
        return _modes(config, speeds, progress=bar)


def _count(values: Sequence[float]) -> int:
    """Items of a grid axis for the progress bar (1 for a scalar; checked by the study)."""
    try:
        return len(values)
    except TypeError:
        return 1


def operating_map(
    config: EngineConfig,
    speeds: Sequence[float],
    pressures: Sequence[float],
    *,
    workers: int | None = None,
    tol: float = 1e-4,
    max_cycles: int = 40,
    progress: bool = False,
) -> OperatingMap:
    """Cyclic steady states over every block speed [rad/s] and supply pressure [Pa abs].

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``, ``simulation.model = "rigid"``.
    speeds, pressures : sequence of float
        The grid; speeds > 0, pressures above ``pneumatics.ambient_pressure``.
    workers : int, optional
        Processes (default one per CPU core; 1 runs in this process).
    tol : float
        Cyclic steady state: relative change of the indicated work and the air mass of a
        revolution [-].
    max_cycles : int
        Revolutions per point at most.
    progress : bool
        A progress bar of the points on stderr, drawn only when stderr is a terminal.

    Examples
    --------
    One point (30 rad/s on 0.6 MPa abs), in this process:

    >>> import rotcyl
    >>> grid = rotcyl.operating_map(rotcyl.preset("shop-air"), [30.0], [6.0e5], workers=1)
    >>> point = grid.to_pandas().iloc[0]
    >>> point["status"], round(float(point["shaft_power_w"]), -1)
    ('ok', 260.0)
    """
    from rotcyl.studies.opmap import operating_map as _map

    _require_drive(config, "operating_map()")
    _require_rigid(config, "operating_map()")
    total = _count(speeds) * _count(pressures)
    with progress_bar("map", total, "points", progress) as bar:
        return _map(
            config,
            speeds,
            pressures,
            workers=workers,
            tol=tol,
            max_cycles=max_cycles,
            progress=bar,
        )


def _steady_cycle_run(config: EngineConfig, speed: float) -> Run:
    """The cyclic steady state at the block speed ``speed`` [rad/s], as a sweep's run.

    ``summary["cycle"]`` holds the last revolution's metrics (as ``rotcyl simulate``'s),
    with ``converged`` and ``cycles``; the columns are that revolution's.
    """
    from rotcyl.coupled.cycle import steady_cycle

    _require_drive(config, "the steady-cycle study")
    _require_rigid(config, "the steady-cycle study")
    steady = steady_cycle(config.constant_supply(), speed)
    cycle = {
        **steady.metrics.to_dict(),
        "converged": steady.converged,
        "cycles": steady.cycles,
    }
    return Run(steady.result, {"cycle": cycle}, Outcome())


def _study(study: str, speed: float | None) -> Any:
    """The run of each design: :func:`simulate`, or the steady cycle at ``speed``."""
    import functools

    if study == "simulate":
        if speed is not None:
            raise ConfigError("speed is invalid with study 'simulate': allowed with 'steady-cycle'")
        return simulate
    if study == "steady-cycle":
        if speed is None or not speed > 0:
            raise ConfigError(f"study 'steady-cycle' needs speed > 0 [rad/s]: got {speed!r}")
        return functools.partial(_steady_cycle_run, speed=float(speed))
    raise ConfigError(f"study {study!r} is invalid: allowed are 'simulate' and 'steady-cycle'")


def sweep(
    config: EngineConfig,
    vary: Mapping[str, Sequence[float]] | None = None,
    *,
    metrics: Sequence[str],
    sample: str | None = None,
    n: int | None = None,
    seed: int = 0,
    designs: Mapping[str, ArrayLike] | str | Path | None = None,
    pareto: Sequence[str] = (),
    workers: int = 1,
    journal: str | Path | None = None,
    resume: bool = False,
    scheduler: str | None = None,
    study: str = "simulate",
    speed: float | None = None,
    progress: bool = False,
) -> Sweep:
    """Many designs of ``config``, each run by :func:`simulate` and reduced to ``metrics``.

    Parameters
    ----------
    config : EngineConfig
        The base config.
    vary : mapping of str to sequence of float, optional
        Dotted keys (as ``--set``) to ``(low, high, n)`` for the full grid, or to
        ``(low, high)`` with ``sample``.
    metrics : sequence of str
        Paths into each run's summary.json (``cycle.shaft_power``) or
        ``signals.<column>.<mean|min|max|amplitude|frequency_hz>``.
    sample : {"lhs", "sobol", "halton"}, optional
        Draw ``n`` designs from the box of ``vary`` (scipy.stats.qmc, ``seed``).
    n, seed : int
        Sample size and seed.
    designs : mapping or path, optional
        The designs as columns ``{key: values}`` or a CSV file (a header of keys),
        instead of ``vary``.
    pareto : sequence of str
        Two metrics whose Pareto front is drawn (``-M``: minimised).
    workers : int
        Processes for designs that run one by one [-]. Rigid configs varying only the
        equation's parameters run through :func:`simulate_many` instead.
    journal : path, optional
        Append each finished row to this CSV file as it finishes; with ``resume``, read
        it back and run only the designs it lacks.
    scheduler : str, optional
        Run on a Dask distributed cluster: ``"local"`` (a LocalCluster of ``workers``
        processes) or ``"tcp://HOST:PORT"``; the table is the same as a local run's.
    study : {"simulate", "steady-cycle"}
        What runs for each design: :func:`simulate`, or (compressed air, rigid model) the
        cyclic steady state at the block speed ``speed`` [rad/s], whose metrics are
        ``cycle.*`` (``cycle.shaft_power``, ``cycle.exergy_efficiency``, ...).
    progress : bool
        A progress bar of the designs on stderr (only on a terminal).

    Returns
    -------
    Sweep
        ``to_pandas()`` one row per design (keys, metrics, status, reason), ``plot()``,
        ``save(folder)``.

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.2", "load.block_drive_torque=1"])
    >>> table = rotcyl.sweep(
    ...     cfg, {"mass.block_inertia": (1.0, 3.0, 3)}, metrics=["signals.omega_block.max"]
    ... ).to_pandas()
    >>> table["status"].tolist(), table["signals.omega_block.max"].round(4).tolist()
    (['ok', 'ok', 'ok'], [20.0242, 20.0216, 20.0195])
    """
    from rotcyl.studies.design_space import from_table, grid, read_designs
    from rotcyl.studies.design_space import sample as draw
    from rotcyl.studies.sweep import run_sweep

    given = [x is not None for x in (vary, designs)]
    if sum(given) != 1:
        raise ConfigError("sweep needs either vary or designs: allowed is exactly one of them")
    if designs is not None:
        if sample is not None:
            raise ConfigError("sample is invalid with designs: allowed is one or the other")
        space = (
            read_designs(Path(designs)) if isinstance(designs, str | Path) else from_table(designs)
        )
    elif sample is not None:
        if n is None:
            raise ConfigError("sample needs n: allowed is an integer >= 1 designs")
        space = draw(vary or {}, sample, n, seed)
    else:
        space = grid(vary or {})  # type: ignore[arg-type]
    with progress_bar("sweep", float(len(space)), "designs", progress) as bar:
        return run_sweep(
            config,
            space,
            metrics,
            _study(study, speed),
            workers=workers,
            journal=Path(journal) if journal is not None else None,
            resume=resume,
            pareto=pareto,
            scheduler=scheduler,
            progress=bar,
        )


def sensitivity(
    config: EngineConfig,
    vary: Mapping[str, Sequence[float]],
    metric: str,
    *,
    method: str = "sobol",
    n: int = 256,
    seed: int = 0,
    workers: int = 1,
    study: str = "simulate",
    speed: float | None = None,
    progress: bool = False,
) -> Sensitivity:
    """Global sensitivity of one metric to config keys (SALib), each design run by :func:`simulate`.

    Parameters
    ----------
    config : EngineConfig
        The base config.
    vary : mapping of str to (float, float)
        ``{key: (low, high)}``, uniform ranges.
    metric : str
        A sweep metric path (see :func:`sweep`).
    method : {"sobol", "morris"}
        Sobol' first-order and total indices (Saltelli sampling, N (K + 2) designs, N a
        power of 2) or Morris screening (N trajectories, N (K + 1) designs); both with
        95 % bootstrap intervals.
    n : int
        N above.
    study, speed
        What runs for each design, as in :func:`sweep`.

    Returns
    -------
    Sensitivity
        ``to_pandas()`` one row per key; ``plot()``; ``save(folder)``.

    Examples
    --------
    ``geometry.bore`` does not enter the rigid model's J, V or c: its indices are zero.

    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.2", "load.block_drive_torque=1"])
    >>> s = rotcyl.sensitivity(
    ...     cfg,
    ...     {"mass.block_inertia": (1.0, 3.0), "geometry.bore": (0.02, 0.04)},
    ...     "signals.omega_block.mean",
    ...     n=16,
    ... )
    >>> s.to_pandas().loc["geometry.bore", ["S1", "ST"]].tolist()
    [0.0, 0.0]
    """
    from rotcyl.studies.sensitivity import run_sensitivity, samples

    count = len(samples(vary, method, n, seed))
    with progress_bar("sensitivity", float(count), "designs", progress) as bar:
        return run_sensitivity(
            config,
            vary,
            metric,
            _study(study, speed),
            method=method,
            n=n,
            seed=seed,
            workers=workers,
            progress=bar,
        )


def optimize(
    config: EngineConfig,
    vary: Mapping[str, Sequence[float]],
    objective: str,
    *,
    constraints: Sequence[str] = (),
    popsize: int = 10,
    maxiter: int = 40,
    tol: float = 1e-6,
    seed: int = 0,
    workers: int = 1,
    study: str = "simulate",
    speed: float | None = None,
    progress: bool = False,
) -> Optimum:
    """The design within ``vary`` that optimises ``objective`` under ``constraints``.

    Differential evolution (scipy), one generation per sweep, constraints as an exact
    penalty (:mod:`rotcyl.studies.optimize`).

    Parameters
    ----------
    config : EngineConfig
        The base config.
    vary : mapping of str to (float, float)
        ``{key: (low, high)}``, the box.
    objective : str
        ``"max:METRIC"`` or ``"min:METRIC"`` (a sweep metric path).
    constraints : sequence of str
        ``"METRIC>=X"`` or ``"METRIC<=X"``.
    popsize, maxiter, tol, seed
        scipy's differential evolution settings (population per key, generations,
        relative convergence tolerance, seed).
    study, speed
        What runs for each design, as in :func:`sweep`.

    Returns
    -------
    Optimum
        ``best`` and ``best_config`` (what ``best.toml`` holds), ``to_pandas()`` the
        history, ``plot()``, ``save(folder)``.

    Examples
    --------
    The output-2 inertia that lets a 2 N m drive torque raise the speed from 20 rad/s to
    at most 20.2 rad/s in 1 s: J = 2 N m x 1 s / 0.2 rad/s = 10 kg m^2 in all.

    >>> import rotcyl
    >>> cfg = rotcyl.preset(
    ...     "paper",
    ...     ["environment.gravity=0", "simulation.t_end=1", "load.block_drive_torque=2"],
    ... )
    >>> opt = rotcyl.optimize(
    ...     cfg,
    ...     {"mass.output2_inertia": (0.1, 20.0)},
    ...     "max:signals.omega_block.max",
    ...     constraints=["signals.omega_block.max<=20.2"],
    ...     tol=1e-8,
    ...     maxiter=100,
    ... )
    >>> round(opt.best["mass.output2_inertia"], 4), round(opt.best_metrics["signals.omega_block.max"], 5)
    (2.7472, 20.2)
    """
    from rotcyl.studies.optimize import run_optimize

    with progress_bar("optimize", float(maxiter + 1), "generations", progress) as bar:
        return run_optimize(
            config,
            vary,
            objective,
            _study(study, speed),
            constraints=constraints,
            popsize=popsize,
            maxiter=maxiter,
            tol=tol,
            seed=seed,
            workers=workers,
            progress=bar,
        )


def flywheel(
    config: EngineConfig, cs: float, speed: float | None = None, *, progress: bool = False
) -> FlywheelStudy:
    """The flywheel that holds the speed fluctuation to ``cs``, verified by a free run.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``, ``simulation.model = "rigid"``.
    cs : float
        Target speed-fluctuation coefficient (w_max - w_min) / w_mean [-].
    speed : float, optional
        Operating block speed [rad/s]; default the steady running speed under the load.
    progress : bool
        A progress bar on stderr (its phases), drawn only when stderr is a terminal.

    Examples
    --------
    Not run as a doctest: the free runs that verify the design take about 15 s.

    >>> import rotcyl
    >>> study = rotcyl.flywheel(rotcyl.preset("shop-air"), 0.05, speed=100.0)  # doctest: +SKIP
    >>> study.message  # doctest: +SKIP
    'flywheel at 100 rad/s: dE = 5.546 J, I = 0.01109 kg m^2 <= mechanism 0.05527: ...'
    """
    from rotcyl.studies.flywheel import flywheel_study

    _require_drive(config, "flywheel()")
    _require_rigid(config, "flywheel()")
    with progress_bar("flywheel", _PERCENT, "%", progress) as bar:
        return flywheel_study(config, cs, speed, progress=bar)


def tank_run(
    config: EngineConfig,
    method: Literal["averaged", "full"] = "averaged",
    *,
    progress: bool = False,
) -> TankRun:
    """The run on the config's ``[tank]`` to depletion or a stall.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` and ``[tank]``, ``simulation.model = "rigid"``.
    method : {"averaged", "full"}
        Cycle-averaged tank balance (fast) or the full coupled simulation.
    progress : bool
        A progress bar on stderr (the response table's columns, or the simulated time),
        drawn only when stderr is a terminal.

    Examples
    --------
    Not run as a doctest: the averaged method's table of cyclic steady states takes
    seconds (about 3 s of computing for the ``pneumobil`` preset on the compiled kernel,
    7 s end to end on two cores; 29 s and 35 s on ``simulation.kernel = "numpy"``, with the
    same result to the digits below).

    >>> import rotcyl
    >>> run = rotcyl.tank_run(rotcyl.preset("pneumobil"))  # doctest: +SKIP
    >>> run.message  # doctest: +SKIP
    'tank run (averaged): 125.9 s until depleted at 0.8 MPa; shaft work 57.46 kJ = ...'
    """
    from rotcyl.studies.tank.run import tank_run as _tank

    _require_drive(config, "tank_run()", tank=True)
    _require_rigid(config, "tank_run()")
    with progress_bar("tank", _PERCENT, "%", progress) as bar:
        return _tank(config, method=method, progress=bar)


def starting_torque(
    config: EngineConfig,
    pressure: float | None = None,
    points: int = 721,
    closed: Literal["ambient", "isothermal"] = "ambient",
) -> StartingTorque:
    """The air's static torque against block angle, the load at rest and the no-start bands.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``.
    pressure : float, optional
        Absolute supply pressure [Pa]; default ``pneumatics.supply_pressure``.
    points : int
        Block angles over one revolution.
    closed : {"ambient", "isothermal"}
        Pressure of a chamber with both ports shut.

    Examples
    --------
    >>> import rotcyl
    >>> start = rotcyl.starting_torque(rotcyl.preset("shop-air"), points=73)
    >>> start.supply_pressure, round(float(start.torque.max()), 2)
    (600000.0, 15.04)
    >>> start.to_pandas()[["phi_deg", "torque_nm", "load_at_rest_nm"]].shape
    (73, 3)
    """
    from rotcyl.studies.starting import starting_torque as _start

    _require_drive(config, "starting_torque()")
    return _start(config, pressure=pressure, points=points, closed=closed)


def paper(with_multibody: bool = True, *, progress: bool = False) -> PaperCase:
    """The paper case end to end (the ``paper`` preset): what ``rotcyl paper`` reports.

    Parameters
    ----------
    with_multibody : bool
        Also run the independent multibody model beside the Lagrange model.
    progress : bool
        A progress bar of the model runs on stderr, drawn only when stderr is a terminal.

    Examples
    --------
    >>> import rotcyl
    >>> case = rotcyl.paper(with_multibody=False)
    >>> case.result.model, round(float(case.result["omega_block"].mean()), 4)
    ('rigid', 20.0)
    """
    from rotcyl.studies.paper import paper as _paper

    with progress_bar("paper", _PERCENT, "%", progress) as bar:
        return _paper(with_multibody, progress=bar)


# --------------------------------------------------------------------------- the page


def app_page(config: EngineConfig | str = "paper") -> AppPage:
    """The interactive page of ``rotcyl app``: sliders in, live figures out.

    Parameters
    ----------
    config : EngineConfig or str
        The base config shown first: a shipped preset's name, or a config (named
        ``config`` in the page's dropdown). The dropdown offers the shipped presets too.

    Returns
    -------
    AppPage
        ``.serve(host="127.0.0.1", port=8050)`` runs it until interrupted; ``.dash`` is the
        Dash app (a WSGI app in ``.dash.server``); ``.view(base, positions)`` computes
        what the page shows for slider positions.

    Raises
    ------
    ConfigError
        An unknown preset name.

    Examples
    --------
    >>> import rotcyl
    >>> page = rotcyl.app_page("paper")
    >>> page.names[:4]
    ['paper', 'pneumobil', 'shop-air', 'steel']
    >>> view = page.view("paper", {"initial.omega_block": 30.0})
    >>> view.config.simulation.t_end == 2 * (2 * 3.141592653589793) / 30.0
    True
    >>> round(view.numbers["omega_mean"], 3), view.run.model
    (30.0, 'rigid')
    """
    from rotcyl.app.page import AppPage as _AppPage
    from rotcyl.parameters import preset_names

    if isinstance(config, str):
        first = {config: preset_config(config)}
    else:
        first = {"config": config}
    return _AppPage(first, presets=preset_names())


# --------------------------------------------------------------------------- pictures


def plot_mechanism(
    config: EngineConfig,
    phi: float,
    *,
    detail: bool = True,
    pressures: tuple[float, float] | None = None,
) -> Figure:
    """The mechanism drawn to scale at block angle ``phi`` [rad] (a Matplotlib Figure).

    The block with both cylinders, the piston unit, both stones in their grooves, the
    crank with its pins, the points O, E, A, B, the axes u, w, x, z and the angle φ,
    labelled; ``pressures`` = (p1, p2) [Pa] shades the chambers. See
    :func:`rotcyl.output.mechanism.plot_mechanism`.

    Examples
    --------
    >>> import math, rotcyl
    >>> fig = rotcyl.plot_mechanism(rotcyl.preset("paper"), math.radians(30.0))
    >>> [a.get_title() for a in fig.axes]
    ['the engine, to scale', 'detail: plate, grooves, stones and crank']
    >>> b = fig.findobj(lambda a: a.get_gid() == "joint:B")[0]
    >>> round(float(b.get_xdata()[0]), 6), round(float(b.get_ydata()[0]), 6)
    (0.009375, -0.016238)
    """
    from rotcyl.output.mechanism import plot_mechanism as _plot

    return _plot(config, phi, detail=detail, pressures=pressures)


def animate(
    source: Run | ModesStudy | EngineConfig | str | Path,
    *,
    speed: float = 1.0,
    fps: int = 25,
    start: float | None = None,
    end: float | None = None,
    max_frames: int = 1500,
    frames_per_period: int = 24,
) -> Animation:
    """The animation of a run (the mechanism moving) or of the mode shapes.

    Parameters
    ----------
    source : Run, ModesStudy, EngineConfig or path
        A run (:func:`simulate`), a modes study (:func:`modes`), a config (simulated
        first, as :func:`simulate`), or the folder of ``rotcyl simulate`` or
        ``rotcyl modes``.
    speed : float
        Real-time factor of a run: simulated seconds per animation second [-]
        (1 = real time, 0.1 = ten times slower).
    fps : int
        Frames per second [1/s].
    start, end : float, optional
        The animated window of a run [s]; default the whole run.
    max_frames : int
        Refuse a run's animation of more frames than this.
    frames_per_period : int
        Frames of the one period of each mode shape.

    Returns
    -------
    Animation
        ``.save("engine.gif" | ".mp4" | ".html")``, ``.to_html()``, ``.frame(k)``,
        ``.frame_count``, ``.duration`` [s], ``.message``; a notebook shows it inline.

    Raises
    ------
    ConfigError
        A bad option, or a folder that is not a run or modes output.

    Examples
    --------
    >>> import rotcyl
    >>> run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.2"]))
    >>> movie = rotcyl.animate(run, speed=0.5, fps=10)
    >>> movie.frame_count, movie.duration
    (5, 0.5)
    >>> movie.message
    'animation of t = 0 to 0.2 s: 5 frames at 10 fps (0.5 s), real-time factor 0.5'
    """
    from rotcyl.studies import animation as plan
    from rotcyl.studies.modes_study import ModesStudy

    run_options = {"speed": speed, "fps": fps, "start": start, "end": end, "max_frames": max_frames}
    if isinstance(source, str | Path):
        from rotcyl.output.run_folder import read_output_folder

        config, result, document = read_output_folder(source, option="source")
        if result is not None:
            return plan.run_animation(result, **run_options)
        assert document is not None
        return plan.modes_document_animation(
            config, document, fps=fps, frames_per_period=frames_per_period
        )
    if isinstance(source, ModesStudy):
        return plan.modes_animation(source, fps=fps, frames_per_period=frames_per_period)
    if isinstance(source, EngineConfig):
        source = simulate(source)
    if isinstance(source, Run):
        return plan.run_animation(source.result, **run_options)
    raise ConfigError(
        f"source = {type(source).__name__} is invalid: allowed are a Run, a ModesStudy, "
        "an EngineConfig or the path of a run or modes folder"
    )


def slider_crank(
    config: EngineConfig,
    rod_ratio: float = 0.25,
    *,
    speed: float | None = None,
    gas_force: Callable[[Any], Any] | None = None,
    split: Literal["mbs", "axial"] = "mbs",
    rod_mass: float | None = None,
    rod_inertia: float | None = None,
    points: int = 720,
) -> SliderCrankComparison:
    """The Tusi engine beside a slider-crank of the same stroke, bore, masses and friction.

    Both run one revolution at a constant speed under the same gas force, the
    slider-crank's at the same piston position (the same indicator diagram); see
    :mod:`rotcyl.studies.slider_crank`.

    Parameters
    ----------
    config : EngineConfig
        The Tusi engine; with ``[pneumatics]`` its air drive's cyclic steady state gives
        the gas force.
    rod_ratio : float
        lambda = crank radius / rod length of the slider-crank, 0 < lambda < 1.
    speed : float, optional
        Output speed [rad/s]; default ``initial.omega_block`` if > 0, else the running
        speed under the config's load.
    gas_force : callable, optional
        F(phi) [N] on the Tusi piston unit along +u, instead of the air drive (without
        ``[pneumatics]`` and ``gas_force`` the engines run without gas force).
    split : {"mbs", "axial"}
        The Tusi engine's indeterminate radial load: the multibody model's (bearing E
        carries no x-load) or the one in which pin A passes the gas force along the
        cylinder axis.
    rod_mass, rod_inertia : float, optional
        The slider-crank's rod [kg], [kg m^2]; default the auxiliary stone's mass as a
        uniform rod.
    points : int
        Angles over the revolution.

    Raises
    ------
    ConfigError
        A bad argument, or ``friction.guide`` without ``geometry.guide_length``.

    Examples
    --------
    A given gas force, F = -300 sin(phi) N on the piston unit (it drives the engine):

    >>> import numpy as np, rotcyl
    >>> cmp = rotcyl.slider_crank(
    ...     rotcyl.preset("shop-air"), 0.25, speed=30.0, gas_force=lambda phi: -300 * np.sin(phi)
    ... )
    >>> s, t = cmp.results["slider_crank"], cmp.results["tusi"]
    >>> round(s["side_force_gas_peak"], 2), round(t["piston_lateral_peak"], 2)
    (77.14, 17.05)
    >>> cmp.to_pandas()[["slider_side_force", "tusi_piston_lateral"]].shape
    (720, 2)
    """
    from rotcyl.studies.slider_crank import slider_crank_comparison

    return slider_crank_comparison(
        config,
        rod_ratio,
        speed=speed,
        gas_force=gas_force,
        split=split,
        rod_mass=rod_mass,
        rod_inertia=rod_inertia,
        points=points,
    )


def balance(config: EngineConfig, crank_only: bool = False) -> BalanceStudy:
    """The counterweights that cancel the rotating shaking force, verified by a re-run.

    The crank counterweight (``mass.crank_unbalance``, against the order-2 force of
    unequal piston and stone masses) and the block counterweight (``mass.block_unbalance``,
    against the order-1 force of a piston-unit offset) are found from the kinematics, the
    engine runs as configured and balanced, and the shaking orders of the two last
    revolutions are compared (:mod:`rotcyl.studies.balancing`).

    Parameters
    ----------
    config : EngineConfig
        Any config :func:`simulate` runs (rigid, elastic, multibody, compressed air); the
        run should hold at least one full block revolution.
    crank_only : bool
        Only the crank counterweight (the block's stays as configured).

    Raises
    ------
    ConfigError
        A counterweight beyond the range of its key, or one the multibody model cannot
        build (a body of zero inertia).

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.4", "mass.aux_stone_mass=0.4"])
    >>> study = rotcyl.balance(cfg, crank_only=True)
    >>> round(study.weights.crank_unbalance, 6)  # -(m_p - m_s) r [kg m]
    -0.01125
    >>> f = study.to_pandas()
    >>> round(float(f.loc[2, "forward_before"]), 3), float(f.loc[2, "forward_after"]) < 1e-9
    (18.0, True)
    """
    from rotcyl.studies.balancing import balance as _balance

    return _balance(config, crank_only=crank_only)


def losses(config: EngineConfig, *, points: int = 720) -> LossBreakdown:
    """Each friction couple's loss over one revolution at the operating point.

    The block turns at the constant speed ``initial.omega_block`` against the ``[load]``
    torques; the reactions, with the friction loads in them, set every couple's loss. The
    simulated mechanical efficiency (output work / drive work) stands beside the paper's
    product formula with the same coefficients (:mod:`rotcyl.studies.losses`).

    Parameters
    ----------
    config : EngineConfig
        With ``[friction]``.
    points : int
        Block angles over the revolution.

    Raises
    ------
    ConfigError
        Without friction or at zero speed.

    Examples
    --------
    >>> import rotcyl
    >>> steel = rotcyl.losses(rotcyl.preset("tribo-steel"))
    >>> round(steel.efficiency, 3), round(steel.paper_efficiency, 3)
    (0.966, 0.749)
    >>> steel.to_pandas().loc["guides", "share"].round(2)
    np.float64(0.44)
    """
    from rotcyl.studies.losses import losses as _losses

    return _losses(config, points=points)


def pv_compare(
    config: EngineConfig,
    measured_csv: str | Path,
    *,
    speed: float | None = None,
    chamber: int = 1,
) -> PVComparison:
    """A measured indicator record (angle or volume, pressure) against the simulated p-V loop.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` (and any ``[leakage]``, ``[lines]``, ``[heat]``).
    measured_csv : str or Path
        The record of one chamber over one cycle: a header row naming an angle (with
        its unit, ``deg`` or ``rad``) or a volume column and a pressure column, units in
        the header or a units row (:mod:`rotcyl.studies.indicator_file`).
    speed : float, optional
        Block speed of the measurement [rad/s]: simulated at that prescribed speed on
        the config's supply. Default: a free run of the config and its last revolution.
    chamber : {1, 2}
        The chamber of the record.

    Raises
    ------
    ConfigError
        Without ``[pneumatics]``, a bad argument, or a file that cannot be read (one line).

    Examples
    --------
    >>> import pathlib, tempfile, rotcyl
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "indicator.csv"
    >>> rows = ["angle [deg],pressure [bar]"]
    >>> rows += [f"{a},{6.0 if a < 120 else 1.01325}" for a in range(0, 360, 5)]
    >>> _ = path.write_text("\\n".join(rows))
    >>> cmp = rotcyl.pv_compare(rotcyl.preset("shop-air"), path, speed=100.0)
    >>> cmp.measured.rows, cmp.source, round(cmp.speed, 1)
    (72, 'steady_cycle', 100.0)
    >>> 0.0 < cmp.work_simulated < cmp.work_measured  # the ideal square loop does more
    True
    >>> sorted(cmp.summary)[:3]
    ['ambient_pressure', 'chamber', 'indicated_work_measured']
    >>> folder.cleanup()
    """
    from rotcyl.studies.pv_compare import pv_compare as _pv

    _require_drive(config, "pv_compare()")
    return _pv(config, measured_csv, speed=speed, chamber=chamber)


def identify(
    config: EngineConfig,
    records: Sequence[str | Path | tuple[str | Path, Mapping[str, Any]] | Record],
    fit: Mapping[str, Sequence[float] | None] | Sequence[str],
    *,
    kind: str | None = None,
    sigma: float | None = None,
    initial_speed: Literal["fit", "first"] = "fit",
    starts: int = 1,
    seed: int = 0,
    workers: int = 1,
    profile: str | None = None,
    absolute_sigma: bool = False,
    max_nfev: int = 200,
    progress: bool = False,
) -> Identification:
    """Identify config keys from measured records: weighted least squares with uncertainty.

    Parameters
    ----------
    config : EngineConfig
        The engine; its values of the fitted keys are the start.
    records : sequence
        Measured records: CSV files (``coastdown``, ``torque_speed``, ``indicator`` or
        ``timeseries``, named in the file's ``[record]`` table or by ``kind``), each a path,
        a ``(path, {option or config key: value})`` pair (``{"mass.output2_inertia":
        0.05}``: that record ran with a known added inertia), or a
        :class:`~rotcyl.studies.identify.Record` (:mod:`rotcyl.studies.identify.records`).
    fit : mapping or sequence of str
        ``{key: (low, high) | None}``: the numeric config keys to fit, with bounds inside
        the key's valid range (None: that range); ``NAME:key`` fits a key for record NAME
        only.
    kind : str, optional
        The kind of records that name none.
    sigma : float, optional
        The noise of single-channel records that give none, in their column's unit;
        otherwise estimated from the residuals.
    initial_speed : {"fit", "first"}
        A coast-down's initial speed, when its record does not set
        ``initial.omega_block``: fitted as ``NAME:initial.omega_block`` (its first sample is
        as noisy as the others), or taken from the first sample.
    starts, seed : int
        Local fits from the config's values and ``starts - 1`` Latin-hypercube points in
        the bounds (seeded); the best is kept, every optimum reported.
    workers : int
        Processes for the model runs that cannot be batched (rigid coast-downs and time
        records are integrated together through the batch of :func:`simulate_many`).
    profile : str, optional
        A fitted key whose profile likelihood is computed.
    absolute_sigma : bool
        The given sigma are exact: covariance (JᵀJ)⁻¹ and normal intervals, instead of
        s²(JᵀJ)⁻¹ and t intervals.
    max_nfev : int
        Residual evaluations of one local fit at most.
    progress : bool
        A progress bar of the model evaluations on stderr (only on a terminal).

    Returns
    -------
    Identification
        ``values``, ``to_pandas()`` (fit.csv), ``uncertainty`` (covariance, standard
        errors, 95 % intervals, correlation, singular values, findings), ``identified``
        (the config with the estimates), ``summary``, ``message``, ``plot()``,
        ``save(folder)``.

    Raises
    ------
    ConfigError
        A record, key, bound or option that cannot be used (one line naming it).
    SolverError
        A model run failed.

    Examples
    --------
    A coast-down made by the model itself with a known block damping, fitted from a start
    40 % off; its initial speed is given, so that only the damping is fitted:

    >>> import pathlib, tempfile, rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=1", "simulation.output_dt=0.05",
    ...                               "damping.block=0.05"])
    >>> run = rotcyl.simulate(cfg)
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "coast.csv"
    >>> rows = ["t [s],omega [rad/s]"]
    >>> rows += [f"{t!r},{w!r}" for t, w in zip(run["t"].tolist(), run["omega_block"].tolist())]
    >>> _ = path.write_text("\\n".join(rows))
    >>> ident = rotcyl.identify(cfg.with_values({"damping.block": 0.03}),
    ...                         [(path, {"kind": "coastdown", "initial.omega_block": 20.0})],
    ...                         {"damping.block": (0.0, 1.0)})
    >>> round(ident.values["damping.block"], 9), ident.identifiable
    (0.05, True)
    >>> list(ident.to_pandas().columns[:3])
    ['unit', 'initial', 'estimate']
    >>> folder.cleanup()
    """
    from rotcyl.studies.identify import identify as _identify

    with progress_bar("identify", 1.0, "%", progress) as bar:
        return _identify(
            config,
            records,
            fit,
            kind=kind,
            sigma=sigma,
            initial_speed=initial_speed,
            starts=starts,
            seed=seed,
            workers=workers,
            profile=profile,
            absolute_sigma=absolute_sigma,
            max_nfev=max_nfev,
            progress=bar,
        )
