"""The choice of model: which simulation runs a config.

Written once, here, for :func:`rotcyl.simulate` and every study that runs a config:

* :func:`select` is the run of a config: with ``[pneumatics]`` (and optionally
  ``[tank]``) the coupled compressed-air engine on the rigid or elastic mechanism
  (:func:`rotcyl.coupled.run.simulate_pneumatic`); without, the mechanism model of
  ``simulation.model``;
* :func:`simulator` is the simulation of one mechanism model by its name: ``"rigid"``
  (Lagrange), ``"mbs"`` (Exudyn), ``"mbs-compliant"`` (Exudyn with radial spring-dampers
  at O and E) or ``"elastic"``.

Each simulation is called as ``run(config, progress=...)`` and returns a
:class:`~rotcyl.results.SimulationResult`; the models are imported when chosen.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import SimulationResult

#: A simulation: ``run(config, progress=None, **options) -> SimulationResult``.
Simulation = Callable[..., SimulationResult]

#: The mechanism models, by their ``simulation.model`` name.
MECHANISM_MODELS = ("rigid", "mbs", "mbs-compliant", "elastic")


def simulator(model: str) -> Simulation:
    """The simulation of the mechanism model ``model`` (one of :data:`MECHANISM_MODELS`).

    Raises
    ------
    ConfigError
        Another name.
    """
    if model == "rigid":
        from rotcyl.rigid.simulate import simulate_rigid

        return simulate_rigid
    if model == "mbs":
        from rotcyl.mbs import simulate_mbs

        return simulate_mbs
    if model == "mbs-compliant":
        from rotcyl.mbs.compliant import simulate_compliant

        return simulate_compliant
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic
    raise ConfigError(  # the config's own validation refuses it first
        f"simulation.model = {model!r} is invalid: allowed are "
        + ", ".join(repr(m) for m in MECHANISM_MODELS)
    )


def select(config: EngineConfig) -> Simulation:
    """The simulation that runs ``config``: the air drive's, or its mechanism model's.

    Raises
    ------
    ConfigError
        ``[tank]`` without ``[pneumatics]``, or ``[pneumatics]`` on a multibody model
        (the compressed-air drive is coupled to the reduced models).
    """
    if config.pneumatics is None:
        if config.tank is not None:
            raise ConfigError("[tank] needs a [pneumatics] section: allowed is both or neither")
        return simulator(config.simulation.model)
    if config.simulation.model == "mbs":
        raise ConfigError(
            "simulation.model = 'mbs' is invalid with [pneumatics]: allowed are 'rigid' and "
            "'elastic' (the compressed-air drive is coupled to the reduced models)"
        )
    from rotcyl.coupled.run import simulate_pneumatic

    return simulate_pneumatic


def run(config: EngineConfig, **options: Any) -> SimulationResult:
    """One run of ``config`` by the simulation :func:`select` chooses (``options``, such as
    ``progress``, passed on)."""
    return select(config)(config, **options)
