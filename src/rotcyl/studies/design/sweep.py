"""A sweep: many designs of one config, each run, each reduced to the metrics asked for.

Execution (chosen here, reported in the result):

* ``batch``: a rigid config (no air drive, rigid springs, no friction) whose varied keys
  all enter the rigid equation of motion is integrated by
  :func:`rotcyl.rigid.batch.simulate_batch`, a chunk of designs per stacked solve;
* ``pool``: any other config runs design by design through the ``run`` callable handed in
  (``rotcyl.simulate``), in a process pool of ``workers`` (one process: in this one).

Metrics (:mod:`rotcyl.studies.design.metrics`) are dotted paths into the run's
``summary.json`` (``cycle.shaft_power``, ``energy_balance_residual``) or
``signals.<column>.<statistic>``. A path is checked on the first design that runs: one
that does not name a number is refused with the paths that do.

Journal (:mod:`rotcyl.studies.design.journal`). With ``journal``, every finished design's
row is appended to that CSV file as it finishes; ``resume=True`` reads it back and runs
only the designs it lacks; the final table is the same as an uninterrupted sweep's. A
design that fails (its config refused, its run failed, or a metric it cannot give, such
as the efficiency of a revolution that is not steady) gets status ``failed`` and its
one-line reason (the metrics it did give are kept); the sweep goes on, unless
``require_all`` (a sensitivity study needs every design). On the batch path a solver
failure stops the sweep.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Iterator, Sequence
from pathlib import Path

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.results import Run
from rotcyl.rigid.batch import CHUNK, VARIABLE_INITIAL, VARIABLE_SECTIONS, simulate_batch
from rotcyl.studies.design.journal import Journal, fingerprint, journal_rows, row_text
from rotcyl.studies.design.metrics import DesignMetrics, design_metrics
from rotcyl.studies.design.space import DesignSpace
from rotcyl.studies.design.sweep_result import TAIL, Rows, Sweep

RunFn = Callable[[EngineConfig], Run]
Row = tuple[list[float], str, str]


# --------------------------------------------------------------------------- running


def _check_key_names(config: EngineConfig, keys: Iterable[str]) -> None:
    """An unknown key is a user error before any design runs (a bad value is a failed row)."""
    from rotcyl.config.checks import SECTIONS

    for key in keys:
        section, _, name = key.partition(".")
        if section not in SECTIONS or name not in SECTIONS[section].model_fields:
            config.with_values({key: 0.0})  # raises the loader's line, the closest key named
            raise ConfigError(f"unknown key {key}")  # pragma: no cover - with_values raised


def batchable(config: EngineConfig, keys: Iterable[str]) -> bool:
    """True when the batched rigid kernel can run every design of these keys."""
    return (
        config.pneumatics is None
        and config.simulation.model == "rigid"
        and not config.stiffness.finite()
        and not config.friction.any
        and config.simulation.kernel != "compiled"  # the batch is a vectorised numpy kernel
        and all(k.partition(".")[0] in VARIABLE_SECTIONS or k in VARIABLE_INITIAL for k in keys)
    )


def run_sweep(
    config: EngineConfig,
    space: DesignSpace,
    metrics: Sequence[str],
    run: RunFn,
    *,
    workers: int = 1,
    journal: Path | None = None,
    resume: bool = False,
    pareto: Sequence[str] = (),
    scheduler: str | None = None,
    progress: ProgressFn | None = None,
    require_all: bool = False,
    first_done: Callable[[float], None] | None = None,
) -> Sweep:
    """Run every design of ``space`` on ``config`` and reduce each run to ``metrics``.

    Parameters
    ----------
    config : EngineConfig
        The base config.
    space : DesignSpace
        The designs.
    metrics : sequence of str
        Metric paths (module docstring).
    run : callable
        ``run(config) -> Run`` for designs the batched kernel cannot take.
    workers : int
        Processes of the pool path [-].
    journal : Path, optional
        The journal file (module docstring); it must not exist unless ``resume``.
    resume : bool
        Read ``journal`` back and run only the designs it lacks.
    pareto : sequence of str
        Two metrics for the Pareto figure (``-`` prefix: minimised).
    scheduler : str, optional
        Run on a Dask distributed cluster: ``"local"`` (a LocalCluster of ``workers``
        processes) or a scheduler address ``"tcp://host:port"``
        (:mod:`rotcyl.studies.design.sweep_dask`).
    progress : callable, optional
        Handed the fraction of designs done [-].
    require_all : bool
        Stop at the first failed design (:class:`DesignFailed`) instead of going on.
    first_done : callable, optional
        Handed the wall time [s] of the first design run one by one (the pool path runs
        it in this process before the others), e.g. to estimate the whole sweep's.

    Raises
    ------
    ConfigError
        Bad metrics, a journal that is not this sweep's, or a config error of the first
        design (a later design's config error is its row's reason).
    DesignFailed
        With ``require_all``: the first design that failed, and why.
    """
    metrics = tuple(metrics)
    if not metrics:
        raise ConfigError("a sweep needs at least one metric: allowed is a summary.json path")
    if len(pareto) not in (0, 2) or any(p.lstrip("-") not in metrics for p in pareto):
        raise ConfigError("pareto is invalid: allowed are two of the sweep's metrics (-M: minimised)")
    if isinstance(workers, bool) or not (isinstance(workers, int) and workers >= 1):
        raise ConfigError(f"workers = {workers!r} is invalid: allowed is an integer >= 1")
    if scheduler is not None:
        from rotcyl.studies.design.sweep_dask import check_scheduler

        check_scheduler(scheduler)  # before a journal is made
    _check_key_names(config, space.keys)
    n, m = len(space), len(metrics)
    print_ = fingerprint(config, space, metrics)
    header = ",".join(["design", *space.keys, *metrics, *TAIL]) + "\n"
    rows = Rows(n, m, require_all)
    if journal is not None and resume and journal.exists():
        for row in journal_rows(journal, print_, space, metrics, header):
            rows.put(*row)
    elif journal is not None and journal.exists():
        raise ConfigError(
            f"sweep journal {journal} exists (an interrupted sweep): allowed is resuming it, "
            "or removing it to start again"
        )
    todo = rows.missing()
    start = time.perf_counter()
    execution = "batch" if batchable(config, space.keys) else "pool"
    fresh = journal is not None and not journal.exists()
    book = Journal(journal, header, print_, fresh=fresh)
    try:
        if todo.size and scheduler is not None:
            from rotcyl.studies.design.sweep_dask import run_on_dask

            for row in run_on_dask(
                config, space, metrics, run, todo, execution, scheduler, workers, progress
            ):
                _record(row, space, rows, book)
            execution = f"{execution} on dask"
        elif todo.size:
            if execution == "batch":
                _run_batches(config, space, metrics, todo, rows, book, progress)
            else:
                _run_pool(
                    config, space, metrics, run, todo, rows, book, workers, progress, first_done
                )
    except BaseException:
        book.close()
        book.discard_if_empty()  # nothing ran: no interrupted sweep to resume
        raise
    finally:
        book.close()
    wall = time.perf_counter() - start
    return Sweep(
        config=config,
        space=space,
        metrics=metrics,
        values=rows.values,
        status=rows.statuses(),
        reason=rows.reasons(),
        execution=execution,
        workers=1 if execution == "batch" else min(workers, max(int(todo.size), 1)),
        scheduler=scheduler,
        wall_time=wall,
        resumed=n - int(todo.size),
        pareto=tuple(pareto),
    )


def _run_batches(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    todo: np.ndarray,
    rows: Rows,
    book: Journal,
    progress: ProgressFn | None,
) -> None:
    for lo in range(0, len(todo), CHUNK):
        part = todo[lo : lo + CHUNK].tolist()
        for row in batch_chunk(config, space.keys, space.values[part], metrics, part):
            rows.put(*row)
        book.write(row_text(i, space.values[i], *rows.row(i)) for i in part)
        if progress is not None:
            progress((lo + len(part)) / len(todo))


def batch_chunk(
    config: EngineConfig,
    keys: Sequence[str],
    values: np.ndarray,
    metrics: tuple[str, ...],
    indices: Sequence[int],
) -> list[tuple[int, list[float], str, str]]:
    """Rows of designs ``values[j]`` (design numbers ``indices``) by the batched kernel.

    A design its config refuses (a value out of range, no inertia left) is a failed row
    with the config's one-line reason, as on the pool path; the others run together.
    """
    try:  # the common case: every design valid, validated by the kernel's fast path
        batch = simulate_batch(config, {k: values[:, m] for m, k in enumerate(keys)}, chunk=CHUNK)
    except ConfigError:
        pass  # find the refused designs one by one (below)
    else:
        return [(i, *_status(design_metrics(batch.result(j), metrics))) for j, i in enumerate(indices)]
    rows: dict[int, tuple[int, list[float], str, str]] = {}
    good: list[int] = []
    for j, i in enumerate(indices):
        try:
            config.with_values({k: float(values[j, m]) for m, k in enumerate(keys)})
        except ConfigError as exc:
            rows[j] = (i, [math.nan] * len(metrics), "failed", str(exc).splitlines()[0])
        else:
            good.append(j)
    if good:
        sub = values[good]
        batch = simulate_batch(config, {k: sub[:, m] for m, k in enumerate(keys)}, chunk=CHUNK)
        for b, j in enumerate(good):
            rows[j] = (indices[j], *_status(design_metrics(batch.result(b), metrics)))
    return [rows[j] for j in range(len(indices))]


def design_chunk(
    tasks: Sequence[tuple[EngineConfig, dict[str, float], tuple[str, ...], RunFn, int]],
) -> list[tuple[int, list[float], str, str]]:
    """Rows of designs run one by one (a Dask task holds several)."""
    return [_design_row(task) for task in tasks]


def _design_row(
    task: tuple[EngineConfig, dict[str, float], tuple[str, ...], RunFn, int],
) -> tuple[int, list[float], str, str]:
    """One design in whichever process: ``(index, metrics, status, reason)``."""
    config, design, metrics, run, i = task
    try:
        result = run(config.with_values(design))
    except (ConfigError, RuntimeError, ValueError) as exc:
        return i, [math.nan] * len(metrics), "failed", str(exc).splitlines()[0]
    return i, *_status(design_metrics(result.result, metrics, result.summary))


def _status(got: DesignMetrics) -> Row:
    """A run's row: ``ok``, or ``failed`` with the reason of a metric it could not give."""
    return got.values, "failed" if got.reason else "ok", got.reason


def tasks_of(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    run: RunFn,
    indices: Iterable[int],
) -> Iterator[tuple[EngineConfig, dict[str, float], tuple[str, ...], RunFn, int]]:
    """The tasks of designs ``indices``, made one at a time as a pool takes them."""
    for i in indices:
        yield config, space.design(int(i)), metrics, run, int(i)


def _run_pool(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    run: RunFn,
    todo: np.ndarray,
    rows: Rows,
    book: Journal,
    workers: int,
    progress: ProgressFn | None,
    first_done: Callable[[float], None] | None = None,
) -> None:
    start = time.perf_counter()
    first = _design_row(next(tasks_of(config, space, metrics, run, todo[:1])))
    if first_done is not None:
        first_done(time.perf_counter() - start)
    _record(first, space, rows, book)  # in this process: a bad metric path raises here, once
    if progress is not None:
        progress(1 / len(todo))
    rest = tasks_of(config, space, metrics, run, todo[1:])
    if todo.size == 1:
        return
    if workers == 1:
        for k, task in enumerate(rest, start=2):
            _record(_design_row(task), space, rows, book)
            if progress is not None:
                progress(k / len(todo))
        return
    from rotcyl.studies.map.point import _die_with_parent, worker_pool

    with worker_pool(min(workers, int(todo.size) - 1), _quiet_worker, (_die_with_parent,)) as pool:
        # the pool takes the tasks from the generator as its pipe to the workers has room,
        # so a sweep of millions of designs never holds them all
        for k, row in enumerate(pool.imap_unordered(_design_row, rest), start=2):
            _record(row, space, rows, book)
            if progress is not None:
                progress(k / len(todo))


def _quiet_worker(die_with_parent: Callable[[], None]) -> None:
    """Pool initializer: the parent handles Ctrl-C; a worker dies with its parent."""
    import signal

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    for sig in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, signal.SIG_DFL)
    die_with_parent()


def _record(
    row: tuple[int, list[float], str, str],
    space: DesignSpace,
    rows: Rows,
    book: Journal,
) -> None:
    i, vals, st, why = row
    rows.put(i, vals, st, why)
    book.write([row_text(i, space.values[i], vals, st, why)])
