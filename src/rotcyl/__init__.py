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

from rotcyl.api import (
    animate,
    app_page,
    balance,
    compare,
    flywheel,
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
from rotcyl.results import Outcome, OutputError, Run, SimulationResult, version

__version__ = version()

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
]
