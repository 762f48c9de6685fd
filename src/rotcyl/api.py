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
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import Any

from rotcyl.parameters import ConfigError, EngineConfig, preset_config
from rotcyl.parameters import load_config as _load_config
from rotcyl.results import Outcome, Run, SimulationResult, summary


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
    """
    return preset_config(name, overrides)


def load_config(path: str | Path, overrides: Iterable[str] = ()) -> EngineConfig:
    """Read a TOML config file (``preset = NAME`` starts from a shipped preset).

    Raises
    ------
    ConfigError
        The file cannot be read or holds a bad key or value (one line).
    """
    return _load_config(path, overrides)


def _mechanism_run(config: EngineConfig) -> SimulationResult:
    model = config.simulation.model
    if model == "rigid":
        from rotcyl.simulate import simulate_rigid

        return simulate_rigid(config)
    if model == "mbs":
        from rotcyl.mbs import simulate_mbs

        return simulate_mbs(config)
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic(config)
    raise ConfigError(  # pragma: no cover - the config's own validation refuses it first
        f"simulation.model = {model!r} is invalid: allowed are 'rigid', 'mbs', 'elastic'"
    )


def _pneumatic_cycle(result: SimulationResult, config: EngineConfig) -> dict[str, Any]:
    """summary.json's ``cycle``: the metrics of the last complete revolution, or why none."""
    from rotcyl.pneumatics.cycle import cycle_metrics

    pn, tank = config.pneumatics, config.tank
    assert pn is not None
    supply = tank.regulator_pressure if tank is not None else None
    try:
        metrics = cycle_metrics(result, pn, supply_pressure=supply)
    except ValueError as exc:
        return {"complete": False, "reason": f"no complete revolution in the run ({exc})"}
    return {"complete": True, **metrics.to_dict()}


def simulate(config: EngineConfig) -> Run:
    """One run of the model the config asks for.

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]`` (and optionally ``[tank]``): the coupled compressed-air run
        on the rigid or elastic mechanism (``simulation.model``), with its cycle metrics.
        Without: the rigid (Lagrange), multibody (Exudyn) or elastic model.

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
    """
    if config.pneumatics is None:
        if config.tank is not None:
            raise ConfigError("[tank] needs a [pneumatics] section: allowed is both or neither")
        result = _mechanism_run(config)
        return Run(result, summary(result), Outcome())
    if config.simulation.model == "mbs":
        raise ConfigError(
            "simulation.model = 'mbs' is invalid with [pneumatics]: allowed are 'rigid' and "
            "'elastic' (the compressed-air drive is coupled to the reduced models)"
        )
    from rotcyl.pneumatics.run import forward_part, simulate_pneumatic

    result = simulate_pneumatic(config, config.pneumatics, config.tank)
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
    return Run(result, summary(result, extra), outcome)
