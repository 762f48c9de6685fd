"""rotcyl: dynamics of the compressed-air engine with rotating cylinders.

The front door is :mod:`rotcyl.api`, whose names are re-exported here, with every error
and every result type a user types code against::

    import rotcyl
    cfg = rotcyl.preset("shop-air").with_values({"geometry.bore": 0.029})
    run = rotcyl.simulate(cfg)
    run.to_pandas(); run.plot("omega_block"); run.save("results/bore29")

The package by role, imports running one way (top to bottom, inside functions too)::

    cli/ app/             the command line; the interactive page of `rotcyl app` (Dash)
    api/                  simulate() for every model, the studies by name
    studies/              one package a study: map, flywheel, modes, design (sweep,
                          sensitivity, optimize), tank, starting, compare, paper, losses,
                          balancing, slider_crank, pv_compare; each its computation, its
                          result, its files and its figures
    models                the one choice of model from the config
    coupled/              the engines that join a mechanism model and the air drive
    rigid/ elastic/ mbs/  the models (mbs never sees rigid); conventional/ the slider-crank
    results, summary      the result types; a run's summary.json
    output/               what every result shares: output folders, writers, report.html,
                          the figures of a run and their helpers, the mechanism drawn,
                          animations (Matplotlib only in figure modules, imported lazily)
    loads/, air/          joint loads and friction; air physics only
    config/               the configuration: TOML in, validated and frozen
    errors, signals, columns, kinematics, progress, lazy_columns, arrays
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - the names as a type checker sees them
    from rotcyl.api import (
        animate,
        balance,
        compare,
        export_fmu,
        identify,
        linearise,
        load_config,
        losses,
        materials,
        modes,
        operating_map,
        paper,
        plot_mechanism,
        pv_compare,
        simulate_steps,
        starting_torque,
        strength,
        strength_envelope,
        tank_run,
        trade,
    )
    from rotcyl.api import range_study as range  # noqa: A004 - the study's public name
    from rotcyl.api.design import optimize, sensitivity, sweep
    from rotcyl.api.runs import preset, simulate, simulate_many
    from rotcyl.api.studies import flywheel, slider_crank
    from rotcyl.app.page import AppPage, app_page
    from rotcyl.config.parameters import preset_config
    from rotcyl.config.sections import EngineConfig
    from rotcyl.config.text import preset_names
    from rotcyl.errors import (
        CacheEntryError,
        ConfigError,
        FrictionNotConverged,
        MbsSolverError,
        MissingExtraError,
        OutputError,
        SolverError,
        StallError,
    )
    from rotcyl.export.fmu import FmuExport
    from rotcyl.export.state_space import Linearisation
    from rotcyl.output.animation_plan import Animation
    from rotcyl.output.figure_options import figure_options
    from rotcyl.output.writers import version as version
    from rotcyl.results import Outcome, Run, Saveable, SimulationResult
    from rotcyl.rigid.batch import RigidBatch
    from rotcyl.studies.balancing.study import BalanceStudy
    from rotcyl.studies.compare.study import Comparison
    from rotcyl.studies.design.optimize import Optimum
    from rotcyl.studies.design.sensitivity import Sensitivity
    from rotcyl.studies.design.sweep_result import Sweep
    from rotcyl.studies.flywheel.study import FlywheelStudy
    from rotcyl.studies.identify.records import Record
    from rotcyl.studies.identify.result import Identification
    from rotcyl.studies.losses.study import LossBreakdown
    from rotcyl.studies.map.study import OperatingMap
    from rotcyl.studies.modes.study import ModesStudy
    from rotcyl.studies.paper.study import PaperCase
    from rotcyl.studies.pv_compare.study import PVComparison
    from rotcyl.studies.range.result import RangeResult
    from rotcyl.studies.slider_crank.study import SliderCrankComparison
    from rotcyl.studies.starting.study import StartingTorque
    from rotcyl.studies.strength.envelope import StrengthEnvelope
    from rotcyl.studies.strength.materials import MaterialList
    from rotcyl.studies.strength.study import StrengthReport
    from rotcyl.studies.strength.trade import TradeStudy
    from rotcyl.studies.tank.balance import TankRun
    __version__: str

#: Where each public name is defined: ``import rotcyl`` loads none of them, the first use
#: of one imports its module (so that ``rotcyl presets`` never loads the models).
_SOURCES: dict[str, str] = {
    **dict.fromkeys(
        (
            "animate", "balance", "compare", "export_fmu", "flywheel", "identify", "linearise",
            "load_config", "losses", "materials", "modes", "operating_map", "optimize", "paper",
            "plot_mechanism", "preset", "pv_compare", "sensitivity", "simulate",
            "simulate_many", "simulate_steps", "slider_crank", "starting_torque", "strength",
            "strength_envelope", "sweep", "tank_run", "trade",
        ),
        "rotcyl.api",
    ),
    "app_page": "rotcyl.app.page",
    "AppPage": "rotcyl.app.page",
    **dict.fromkeys(("EngineConfig", "preset_config", "preset_names"), "rotcyl.config.parameters"),
    "range": "rotcyl.api:range_study",  # rotcyl.range; api.range_study (no builtin shadowed there)
    **dict.fromkeys(
        (
            "CacheEntryError", "ConfigError", "FrictionNotConverged", "MbsSolverError",
            "MissingExtraError", "OutputError", "SolverError", "StallError",
        ),
        "rotcyl.errors",
    ),
    **dict.fromkeys(("Outcome", "Run", "Saveable", "SimulationResult"), "rotcyl.results"),
    "version": "rotcyl.output.writers",
    "figure_options": "rotcyl.output.figure_options",
    # the result types of the studies and of animate, simulate_many
    "Animation": "rotcyl.output.animation_plan",
    "RigidBatch": "rotcyl.rigid.batch",
    "BalanceStudy": "rotcyl.studies.balancing.study",
    "Comparison": "rotcyl.studies.compare.study",
    "Optimum": "rotcyl.studies.design.optimize",
    "Sensitivity": "rotcyl.studies.design.sensitivity",
    "Sweep": "rotcyl.studies.design.sweep_result",
    "FlywheelStudy": "rotcyl.studies.flywheel.study",
    "LossBreakdown": "rotcyl.studies.losses.study",
    "OperatingMap": "rotcyl.studies.map.study",
    "ModesStudy": "rotcyl.studies.modes.study",
    "PaperCase": "rotcyl.studies.paper.study",
    "PVComparison": "rotcyl.studies.pv_compare.study",
    "SliderCrankComparison": "rotcyl.studies.slider_crank.study",
    "StartingTorque": "rotcyl.studies.starting.study",
    "TankRun": "rotcyl.studies.tank.balance",
    "FmuExport": "rotcyl.export.fmu",
    "Linearisation": "rotcyl.export.state_space",
    "StrengthReport": "rotcyl.studies.strength.study",
    "StrengthEnvelope": "rotcyl.studies.strength.envelope",
    "TradeStudy": "rotcyl.studies.strength.trade",
    "MaterialList": "rotcyl.studies.strength.materials",
    "Identification": "rotcyl.studies.identify",
    "Record": "rotcyl.studies.identify",
    "RangeResult": "rotcyl.studies.range",
}


def __getattr__(name: str) -> Any:
    """A public name (or ``__version__``, or a sub-module), imported on first use."""
    import importlib

    if name == "__version__":
        return importlib.import_module("rotcyl.output.writers").version()
    source = _SOURCES.get(name)
    if source is not None:
        module, _, attribute = source.partition(":")
        return getattr(importlib.import_module(module), attribute or name)
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__() -> list[str]:
    return sorted({*globals(), *_SOURCES, "__version__"})


__all__ = [
    "RangeResult",
    "Animation",
    "AppPage",
    "BalanceStudy",
    "CacheEntryError",
    "Comparison",
    "ConfigError",
    "EngineConfig",
    "FlywheelStudy",
    "FmuExport",
    "FrictionNotConverged",
    "Identification",
    "Linearisation",
    "LossBreakdown",
    "MaterialList",
    "MbsSolverError",
    "MissingExtraError",
    "ModesStudy",
    "OperatingMap",
    "Optimum",
    "Outcome",
    "OutputError",
    "PVComparison",
    "PaperCase",
    "Record",
    "RigidBatch",
    "Run",
    "Saveable",
    "Sensitivity",
    "SimulationResult",
    "SliderCrankComparison",
    "SolverError",
    "StallError",
    "StartingTorque",
    "StrengthEnvelope",
    "StrengthReport",
    "Sweep",
    "TankRun",
    "TradeStudy",
    "animate",
    "app_page",
    "balance",
    "compare",
    "export_fmu",
    "figure_options",
    "flywheel",
    "identify",
    "linearise",
    "load_config",
    "losses",
    "materials",
    "modes",
    "operating_map",
    "optimize",
    "paper",
    "plot_mechanism",
    "preset",
    "preset_config",
    "preset_names",
    "pv_compare",
    "sensitivity",
    "range",
    "simulate",
    "simulate_many",
    "simulate_steps",
    "slider_crank",
    "starting_torque",
    "strength",
    "strength_envelope",
    "sweep",
    "tank_run",
    "trade",
]
