"""The front door's runs: a config from a preset or a file, and one run or many of it.

Which model runs is decided once, by :func:`rotcyl.models.select`, from the config:
``[pneumatics]`` present gives the compressed-air engine on ``simulation.model``'s
mechanism (``rigid`` or ``elastic``; ``mbs`` with air is refused), otherwise
``simulation.model`` itself.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config.parameters import EngineConfig, preset_config
from rotcyl.config.parameters import load_config as _load_config
from rotcyl.progress import progress_bar
from rotcyl.results import Outcome, Run, SimulationResult
from rotcyl.summary import summary

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called
    from numpy.typing import ArrayLike

    from rotcyl.rigid.batch import RigidBatch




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


def _shaking(result: SimulationResult) -> dict[str, Any]:
    """summary.json's ``shaking``: orders of the shaking force and moment, last revolution."""
    from rotcyl.studies.balancing.orders import shaking_orders

    return shaking_orders(result)


def pneumatic_cycle(result: SimulationResult, config: EngineConfig) -> dict[str, Any]:
    """summary.json's ``cycle``: the metrics of the last complete revolution, or why none."""
    from rotcyl.coupled.cycle import cycle_metrics

    try:
        metrics = cycle_metrics(result)
    except ValueError as exc:
        return {"complete": False, "reason": f"no complete revolution in the run ({exc})"}
    return {"complete": True, **metrics.to_dict()}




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
        Columns, the ``summary.json`` document (computed when first read, then kept) and
        the typed outcome.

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
    import functools

    from rotcyl.models import select

    simulation = select(config)  # refuses a config no model can run, before any work
    with progress_bar("simulate", config.simulation.t_end, "s", progress) as bar:
        result = simulation(config, progress=bar)
    outcome = Outcome()
    if config.pneumatics is not None:
        outcome = Outcome(
            stalled=bool(result.solver.get("stalled")),
            stall_time=result.solver.get("stall_time"),
            stall_reason=result.solver.get("stall_reason"),
            depleted=bool(result.solver.get("depleted")),
        )
    # the summary (its spectra, shaking orders and cycle) is computed when first read
    return Run(result, functools.partial(run_summary, result, outcome), outcome)


def run_summary(result: SimulationResult, outcome: Outcome) -> dict[str, Any]:
    """The ``summary.json`` document of a run of :func:`simulate` (its ``summary``,
    computed when first read): the signals, the shaking orders and, with
    ``[pneumatics]``, the cycle of the last revolution, the stall and the air balances."""
    config = result.config
    if config.pneumatics is None:
        return summary(result, {"shaking": _shaking(result)})
    from rotcyl.coupled.run import forward_part

    cycle = pneumatic_cycle(forward_part(result), config)
    extra: dict[str, Any] = {"stalled": outcome.stalled, "cycle": cycle}
    extra["shaking"] = _shaking(result)
    if config.tank is not None:
        extra["depleted"] = outcome.depleted
    if "mass_from_supply" in result.columns:  # the air path's balances (rotcyl.coupled.path_columns)
        from rotcyl.coupled.cycle import balance_residuals
        from rotcyl.coupled.path_columns import system_balance_residuals

        extra["air_balance"] = {**balance_residuals(result), **system_balance_residuals(result)}
    return summary(result, extra)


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
