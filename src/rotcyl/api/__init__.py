"""The Python front door: configuration in, result objects out, no files, no printing.

::

    import rotcyl
    cfg = rotcyl.preset("shop-air").with_values({"geometry.bore": 0.029})
    run = rotcyl.simulate(cfg)      # rigid / elastic / mbs / compressed air, by the config
    run.to_pandas()                 # DataFrame indexed by t [s]; units in run.units
    run.save("results/bore29")      # the files `rotcyl simulate` writes

``runs``      ``preset``, ``load_config``, ``simulate``, ``simulate_many``
``studies``   the studies by name: ``compare``, ``modes``, ``operating_map``, ``flywheel``,
              ``tank_run``, ``starting_torque``, ``paper``, ``slider_crank``, ``balance``,
              ``losses``, ``pv_compare``
``design``    ``sweep``, ``sensitivity``, ``optimize``
``pictures``  ``plot_mechanism``, ``animate``
``export``    ``simulate_steps``, ``export_fmu``, ``linearise``
``parts``     ``strength``, ``strength_envelope``, ``trade``, ``materials``
``calibration`` ``identify``
``range``     ``range_study`` (``rotcyl.range``)
``checks``    what the functions share: the config a study needs

Each function checks its arguments and calls its study's entry; none imports a model or a
study before it is called. The interactive page is :func:`rotcyl.app.page.app_page`.
"""

from rotcyl.api.calibration import identify
from rotcyl.api.design import optimize, sensitivity, sweep
from rotcyl.api.export import export_fmu, linearise, simulate_steps
from rotcyl.api.parts import materials, strength, strength_envelope, trade
from rotcyl.api.pictures import animate, plot_mechanism
from rotcyl.api.range import range_study
from rotcyl.api.runs import load_config, preset, simulate, simulate_many
from rotcyl.api.studies import (
    balance,
    compare,
    flywheel,
    losses,
    modes,
    operating_map,
    paper,
    pv_compare,
    slider_crank,
    starting_torque,
    tank_run,
)

__all__ = [
    "animate",
    "balance",
    "compare",
    "export_fmu",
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
    "pv_compare",
    "range_study",
    "sensitivity",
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
