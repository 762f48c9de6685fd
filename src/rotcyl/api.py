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

Longer than 400 lines: about 100 of them are the Examples of the ten public functions,
which ``tests/test_doctests.py`` runs; without its docstrings the module holds under 200
lines of code.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from rotcyl.parameters import ConfigError, EngineConfig, preset_config
from rotcyl.parameters import load_config as _load_config
from rotcyl.progress import ProgressFn, progress_bar
from rotcyl.results import Outcome, Run, SimulationResult, summary

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called
    from rotcyl.studies.compare import Comparison
    from rotcyl.studies.flywheel import FlywheelStudy
    from rotcyl.studies.modes_study import ModesStudy
    from rotcyl.studies.opmap import OperatingMap
    from rotcyl.studies.paper import PaperCase
    from rotcyl.studies.pv_compare import PVComparison
    from rotcyl.studies.starting import StartingTorque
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
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic(config, progress=progress)
    raise ConfigError(  # pragma: no cover - the config's own validation refuses it first
        f"simulation.model = {model!r} is invalid: allowed are 'rigid', 'mbs', 'elastic'"
    )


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
        return Run(result, summary(result), Outcome())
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
    if config.tank is not None:
        extra["depleted"] = outcome.depleted
    if "mass_from_supply" in result.columns:  # the air path's balances (rotcyl.coupled.path_columns)
        from rotcyl.coupled.cycle import balance_residuals
        from rotcyl.coupled.path_columns import system_balance_residuals

        extra["air_balance"] = {**balance_residuals(result), **system_balance_residuals(result)}
    return Run(result, summary(result, extra), outcome)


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
    20 s or more (about a minute with the real gas of the ``pneumobil`` preset).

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
