"""The design studies: many designs of one config, each run by :func:`rotcyl.simulate`
(or a steady cycle): ``sweep``, ``sensitivity``, ``optimize``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.api.checks import require_drive, require_rigid
from rotcyl.api.runs import simulate
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.progress import progress_bar
from rotcyl.results import Outcome, Run

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called
    from numpy.typing import ArrayLike

    from rotcyl.studies.design.optimize import Optimum
    from rotcyl.studies.design.sensitivity import Sensitivity
    from rotcyl.studies.design.sweep_result import Sweep




def _steady_cycle_run(config: EngineConfig, speed: float) -> Run:
    """The cyclic steady state at the block speed ``speed`` [rad/s], as a sweep's run.

    ``summary["cycle"]`` holds the last revolution's metrics (as ``rotcyl simulate``'s),
    with ``converged`` and ``cycles``; the columns are that revolution's.
    """
    from rotcyl.coupled.cycle import steady_cycle

    require_drive(config, "the steady-cycle study", steady=True)
    require_rigid(config, "the steady-cycle study")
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
    from rotcyl.studies.design.space import from_table, grid, read_designs
    from rotcyl.studies.design.space import sample as draw
    from rotcyl.studies.design.sweep import run_sweep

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
    from rotcyl.studies.design.sensitivity import run_sensitivity, samples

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
    penalty (:mod:`rotcyl.studies.design.optimize`).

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
    from rotcyl.studies.design.optimize import run_optimize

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
