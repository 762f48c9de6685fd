"""rotcyl: dynamics of the compressed-air engine with rotating cylinders.

The front door is :mod:`rotcyl.api`, whose names are re-exported here::

    import rotcyl
    cfg = rotcyl.preset("shop-air").with_values({"geometry.bore": 0.029})
    run = rotcyl.simulate(cfg)
    run.to_pandas(); run.plot("omega_block"); run.save("results/bore29")

The package by role, imports running one way (top to bottom)::

    cli/                  argparse -> api -> the result's files -> one line
    app/                  the interactive page of `rotcyl app` (Dash), on the api
    api                   simulate() for every model, the studies by name
    output/               writers and figures: the only place that writes files or imports Matplotlib
    studies/              compare, paper, modes, map, flywheel, starting torque, tank,
                          slider-crank side by side
    coupled/              the engines that join a mechanism model and the air drive
    rigid/ elastic/ mbs/  the models (mbs never sees rigid); conventional/ the slider-crank
    air/                  air physics only: gas, flow, valve, chamber, exergy
    results, columns      result objects, the units of every column
    kinematics, parameters, config_text, ranges, progress
"""

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:  # pragma: no cover - the names as a type checker sees them
    from rotcyl.api import (
        animate,
        app_page,
        balance,
        compare,
        flywheel,
        identify,
        load_config,
        losses,
        modes,
        operating_map,
        optimize,
        paper,
        plot_mechanism,
        preset,
        pv_compare,
        sensitivity,
        simulate,
        simulate_many,
        slider_crank,
        starting_torque,
        sweep,
        tank_run,
    )
    from rotcyl.parameters import ConfigError, EngineConfig, preset_config, preset_names
    from rotcyl.results import Outcome, OutputError, Run, SimulationResult
    from rotcyl.results import version as version
    from rotcyl.studies.identify import Identification
    __version__: str

#: Where each public name is defined: ``import rotcyl`` loads none of them, the first use
#: of one imports its module (so that ``rotcyl presets`` never loads the models).
_SOURCES: dict[str, str] = {
    **dict.fromkeys(
        (
            "animate", "app_page", "balance", "compare", "flywheel", "load_config", "losses",
            "modes", "operating_map", "optimize", "paper", "plot_mechanism", "preset",
            "pv_compare", "sensitivity", "simulate", "simulate_many", "slider_crank",
            "starting_torque", "sweep", "tank_run",
        ),
        "rotcyl.api",
    ),
    **dict.fromkeys(
        ("ConfigError", "EngineConfig", "preset_config", "preset_names"), "rotcyl.parameters"
    ),
    **dict.fromkeys(
        ("Outcome", "OutputError", "Run", "SimulationResult", "version"), "rotcyl.results"
    ),
    "identify": "rotcyl.api",
    "Identification": "rotcyl.studies.identify",
}


def __getattr__(name: str) -> Any:
    """A public name (or ``__version__``, or a sub-module), imported on first use."""
    import importlib

    if name == "__version__":
        return importlib.import_module("rotcyl.results").version()
    source = _SOURCES.get(name)
    if source is not None:
        return getattr(importlib.import_module(source), name)
    try:
        return importlib.import_module(f"{__name__}.{name}")
    except ModuleNotFoundError as exc:
        if exc.name != f"{__name__}.{name}":
            raise
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}") from None


def __dir__() -> list[str]:
    return sorted({*globals(), *_SOURCES, "__version__"})


__all__ = [
    "ConfigError",
    "EngineConfig",
    "Outcome",
    "OutputError",
    "Run",
    "SimulationResult",
    "app_page",
    "animate",
    "balance",
    "compare",
    "flywheel",
    "load_config",
    "losses",
    "modes",
    "operating_map",
    "paper",
    "plot_mechanism",
    "preset",
    "preset_config",
    "preset_names",
    "pv_compare",
    "simulate",
    "simulate_many",
    "sensitivity",
    "optimize",
    "sweep",
    "slider_crank",
    "starting_torque",
    "tank_run",
    "identify",
    "Identification",
]
