"""A sweep: many designs of one config, each run, each reduced to the metrics asked for.

Execution (chosen here, reported in the result):

* ``batch``: a rigid config (no air drive, rigid springs, no friction) whose varied keys
  all enter the rigid equation of motion is integrated by
  :func:`rotcyl.rigid.batch.simulate_batch`, a chunk of designs per stacked solve;
* ``pool``: any other config runs design by design through the ``run`` callable handed in
  (``rotcyl.simulate``), in a process pool of ``workers`` (one process: in this one).

Metrics are dotted paths into the run's ``summary.json`` (``cycle.shaft_power``,
``energy_balance_residual``, ``solver.nfev``) or ``signals.<column>.<statistic>``
(statistics ``mean``, ``min``, ``max``, ``amplitude``, ``frequency_hz``), which is computed
from the column alone, without the whole summary. A path is checked on the first design
that runs: one that does not name a number is refused with the paths that do.

Journal. With ``journal``, every finished design's row is appended to that CSV file and
flushed to disk as it finishes (whole rows only; the first line carries a fingerprint of
the config, the designs and the metrics). ``resume=True`` reads it back and runs only the
designs it lacks; the final table is the same as an uninterrupted sweep's. A design that
fails gets status ``failed`` and its one-line reason; the sweep goes on.
"""

from __future__ import annotations

import hashlib
import json
import math
import multiprocessing
import os
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config_text import ConfigError
from rotcyl.parameters import EngineConfig
from rotcyl.progress import ProgressFn
from rotcyl.results import Run, Saveable, SimulationResult, dominant_frequency, summary
from rotcyl.rigid.batch import CHUNK, VARIABLE_INITIAL, VARIABLE_SECTIONS, simulate_batch
from rotcyl.studies.design_space import DesignSpace

if TYPE_CHECKING:  # pragma: no cover
    import pandas

RunFn = Callable[[EngineConfig], Run]
STATISTICS = ("mean", "min", "max", "amplitude", "frequency_hz")
#: Columns after the keys and the metrics in every row.
TAIL = ("status", "reason")
JOURNAL_MAGIC = "# rotcyl sweep journal"


# --------------------------------------------------------------------------- metrics


def _signal(result: SimulationResult, column: str, stat: str) -> float:
    x = result.columns[column]
    if stat == "mean":
        return float(np.mean(x))
    if stat == "min":
        return float(np.min(x))
    if stat == "max":
        return float(np.max(x))
    if stat == "amplitude":
        return float(0.5 * np.ptp(x))
    return dominant_frequency(result.t, x)


def _walk(doc: Any, path: str) -> Any:
    node = doc
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _numeric_paths(doc: Any, prefix: str = "") -> list[str]:
    out: list[str] = []
    if isinstance(doc, Mapping):
        for k, v in doc.items():
            if k == "parameters":
                continue
            out += _numeric_paths(v, f"{prefix}{k}.")
    elif isinstance(doc, int | float) and not isinstance(doc, bool):
        out.append(prefix.rstrip("."))
    return out


def metric_values(
    result: SimulationResult, metrics: Sequence[str], doc: Mapping[str, Any] | None = None
) -> list[float]:
    """The metrics of one run, in order (see the module docstring for the paths).

    Parameters
    ----------
    result : SimulationResult
        The run's columns.
    metrics : sequence of str
        Metric paths.
    doc : mapping, optional
        The run's summary document; built (about 70 ms) only when a path needs it.

    Raises
    ------
    ConfigError
        A path that names no number of this run (the valid paths listed, shortened).
    """
    values: list[float] = []
    for path in metrics:
        parts = path.split(".")
        if len(parts) == 3 and parts[0] == "signals" and parts[1] in result.columns:
            if parts[2] not in STATISTICS:
                raise ConfigError(
                    f"metric {path!r} is invalid: allowed statistics are {', '.join(STATISTICS)}"
                )
            values.append(_signal(result, parts[1], parts[2]))
            continue
        if doc is None:
            doc = summary(result)
        value = _walk(doc, path)
        if isinstance(value, bool) or not isinstance(value, int | float):
            known = _numeric_paths(doc)
            shown = ", ".join(p for p in known if not p.startswith("signals."))
            raise ConfigError(
                f"metric {path!r} is not a number of this run: allowed are "
                f"signals.<column>.<{'|'.join(STATISTICS)}> and {shown}"
            )
        values.append(float(value))
    return values


# --------------------------------------------------------------------------- the result


@dataclass(frozen=True)
class Sweep(Saveable):
    """The table of a sweep: one row per design.

    Attributes
    ----------
    config : EngineConfig
        The base config.
    space : DesignSpace
        The designs.
    metrics : tuple of str
        The metric paths, one column each.
    values : ndarray
        Shape (N, M): metric j of design i (``nan`` where the design failed).
    status : tuple of str
        ``ok`` or ``failed`` per design.
    reason : tuple of str
        Why a design failed ('' when it did not).
    execution : str
        ``batch`` or ``pool``.
    workers : int
        Processes used.
    wall_time : float
        Wall time of the sweep [s] (this session's part of it, when resumed).
    resumed : int
        Designs read back from the journal instead of run.
    pareto : tuple of str, optional
        Two metrics whose Pareto front the figures draw (both maximised unless prefixed
        with ``-``, minimised).
    """

    config: EngineConfig
    space: DesignSpace
    metrics: tuple[str, ...]
    values: np.ndarray
    status: tuple[str, ...]
    reason: tuple[str, ...]
    execution: str
    workers: int
    wall_time: float
    resumed: int = 0
    pareto: tuple[str, ...] = field(default=())

    def __len__(self) -> int:
        return len(self.space)

    @property
    def columns(self) -> list[str]:
        """The table's columns: ``design``, the keys, the metrics, status and reason."""
        return ["design", *self.space.keys, *self.metrics, *TAIL]

    def to_pandas(self) -> pandas.DataFrame:
        """The table, indexed by ``design``."""
        import pandas as pd

        data: dict[str, Any] = dict(self.space.columns())
        for j, m in enumerate(self.metrics):
            data[m] = self.values[:, j]
        data["status"] = list(self.status)
        data["reason"] = list(self.reason)
        frame = pd.DataFrame(data)
        frame.index.name = "design"
        return frame

    def counts(self) -> dict[str, int]:
        """Designs per status."""
        return {s: self.status.count(s) for s in ("ok", "failed")}

    def to_dict(self) -> dict[str, Any]:
        """summary.json of the sweep (without the table)."""
        ok = np.array([s == "ok" for s in self.status])
        stats = {}
        for j, m in enumerate(self.metrics):
            col = self.values[ok, j]
            stats[m] = (
                {"min": float(col.min()), "max": float(col.max()), "mean": float(col.mean())}
                if col.size
                else None
            )
        return {
            "space": self.space.to_dict(),
            "metrics": list(self.metrics),
            "counts": self.counts(),
            "metric_ranges": stats,
            "execution": self.execution,
            "workers": self.workers,
            "wall_time_s": self.wall_time,
            "resumed_designs": self.resumed,
            "designs_per_minute": 60.0 * (len(self) - self.resumed) / self.wall_time
            if self.wall_time > 0
            else None,
        }

    @property
    def message(self) -> str:
        """The one line the CLI prints."""
        c = self.counts()
        rate = self.to_dict()["designs_per_minute"]
        return (
            f"sweep of {len(self)} designs ({self.space.kind}, {len(self.space.keys)} keys) "
            f"in {self.wall_time:.1f} s ({self.execution}, {self.workers} worker"
            f"{'s' if self.workers != 1 else ''}"
            + (f", {rate:,.0f} designs/min" if rate else "")
            + (f", {self.resumed} resumed" if self.resumed else "")
            + f"): {c['ok']} ok, {c['failed']} failed"
        )

    def plot(self) -> Any:
        """The main-effects figure (matplotlib Figure)."""
        from rotcyl.output.sweep_figures import main_effects_figure

        return main_effects_figure(self)

    def write_into(self, folder: Path) -> None:
        """``sweep.csv``, ``sweep.parquet``, ``summary.json`` and ``figures/``."""
        from rotcyl.output.sweep_figures import write_sweep_figures
        from rotcyl.results import write_json, write_text_atomic

        write_text_atomic(folder / "sweep.csv", table_pieces(self))
        frame = self.to_pandas()
        tmp = folder / ".sweep.parquet.tmp"
        frame.to_parquet(tmp)
        os.replace(tmp, folder / "sweep.parquet")
        write_json(folder / "summary.json", self.to_dict())
        write_sweep_figures(self, folder / "figures")


def _row_text(
    i: int, design: Sequence[float], metrics: Sequence[float], status: str, reason: str
) -> str:
    """One whole row; the reason is always quoted, CSV style (``"`` doubled)."""
    fields = [str(i), *map(repr, map(float, design)), *map(repr, map(float, metrics)), status]
    quoted = '"' + reason.replace("\n", " ").replace('"', '""') + '"'
    return ",".join(fields) + "," + quoted + "\n"


def table_pieces(sweep: Sweep) -> Iterable[str]:
    """sweep.csv in pieces: the header, then one row per design (reason quoted)."""
    yield ",".join(sweep.columns) + "\n"
    for i in range(len(sweep)):
        yield _row_text(i, sweep.space.values[i], sweep.values[i], sweep.status[i], sweep.reason[i])


# --------------------------------------------------------------------------- the journal


def fingerprint(config: EngineConfig, space: DesignSpace, metrics: Sequence[str]) -> str:
    """Hash of what decides the sweep's rows (the config, the designs, the metrics)."""
    digest = hashlib.sha256()
    digest.update(json.dumps(config.to_dict(), sort_keys=True, default=str).encode())
    digest.update(json.dumps(list(space.keys)).encode())
    digest.update(np.ascontiguousarray(space.values).tobytes())
    digest.update(json.dumps(list(metrics)).encode())
    return digest.hexdigest()[:32]


def read_journal(
    path: Path, print_: str, space: DesignSpace, metrics: Sequence[str]
) -> dict[int, tuple[list[float], str, str]]:
    """The finished rows of a journal: ``{design: (metrics, status, reason)}``.

    Raises
    ------
    ConfigError
        A file that is not this sweep's journal (another sweep, or not a journal at all).
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"sweep journal {path} cannot be read ({type(exc).__name__})") from None
    if not lines or not lines[0].startswith(JOURNAL_MAGIC):
        raise ConfigError(f"{path} is not a rotcyl sweep journal: it is left alone")
    if lines[0].split()[-1] != print_:
        raise ConfigError(
            f"sweep journal {path} belongs to another sweep (config, designs or metrics "
            "differ): allowed is resuming the same sweep"
        )
    done: dict[int, tuple[list[float], str, str]] = {}
    k, m = len(space.keys), len(metrics)
    for line in lines[2:]:
        if not line.endswith("\n"):
            break  # a row cut short by a kill: run that design again
        head, _, reason = line.rstrip("\n").partition(',"')
        parts = head.split(",")
        if len(parts) != 1 + k + m + 1:
            break
        i = int(parts[0])
        why = reason[:-1].replace('""', '"')  # the closing quote, then CSV's doubling
        done[i] = ([float(v) for v in parts[1 + k : 1 + k + m]], parts[-1], why)
    return done


class _Journal:
    """Appends whole rows to the journal and flushes each batch to disk."""

    def __init__(self, path: Path | None, header: str, print_: str, fresh: bool) -> None:
        self.fh = None
        if path is None:
            return
        if fresh:
            with open(path, "x", encoding="utf-8") as fh:  # never replaces a file
                fh.write(f"{JOURNAL_MAGIC} {print_}\n{header}")
        self.fh = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed in close()

    def write(self, rows: Iterable[str]) -> None:
        if self.fh is not None:
            self.fh.writelines(rows)
            self.fh.flush()
            os.fsync(self.fh.fileno())

    def close(self) -> None:
        if self.fh is not None:
            self.fh.close()


# --------------------------------------------------------------------------- running


def batchable(config: EngineConfig, keys: Iterable[str]) -> bool:
    """True when the batched rigid kernel can run every design of these keys."""
    return (
        config.pneumatics is None
        and config.simulation.model == "rigid"
        and not config.stiffness.finite()
        and not config.friction.any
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
    progress: ProgressFn | None = None,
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
    progress : callable, optional
        Handed the fraction of designs done [-].

    Raises
    ------
    ConfigError
        Bad metrics, a journal that is not this sweep's, or a config error of the first
        design (a later design's config error is its row's reason).
    """
    metrics = tuple(metrics)
    if not metrics:
        raise ConfigError("a sweep needs at least one metric: allowed is a summary.json path")
    if len(pareto) not in (0, 2) or any(p.lstrip("-") not in metrics for p in pareto):
        raise ConfigError("pareto is invalid: allowed are two of the sweep's metrics (-M: minimised)")
    if not (isinstance(workers, int) and workers >= 1):
        raise ConfigError(f"workers = {workers!r} is invalid: allowed is an integer >= 1")
    n, m = len(space), len(metrics)
    print_ = fingerprint(config, space, metrics)
    done: dict[int, tuple[list[float], str, str]] = {}
    if journal is not None and resume and journal.exists():
        done = read_journal(journal, print_, space, metrics)
    elif journal is not None and journal.exists():
        raise ConfigError(
            f"sweep journal {journal} exists (an interrupted sweep): allowed is resuming it, "
            "or removing it to start again"
        )
    header = ",".join(["design", *space.keys, *metrics, *TAIL]) + "\n"
    todo = [i for i in range(n) if i not in done]
    start = time.perf_counter()
    execution = "batch" if batchable(config, space.keys) else "pool"
    book = _Journal(journal, header, print_, fresh=not done and not (journal and journal.exists()))
    try:
        if todo:
            if execution == "batch":
                _run_batches(config, space, metrics, todo, done, book, progress)
            else:
                _run_pool(config, space, metrics, run, todo, done, book, workers, progress)
    finally:
        book.close()
    wall = time.perf_counter() - start
    values = np.full((n, m), math.nan)
    status, reason = [], []
    for i in range(n):
        vals, st, why = done[i]
        values[i] = vals
        status.append(st)
        reason.append(why)
    return Sweep(
        config=config,
        space=space,
        metrics=metrics,
        values=values,
        status=tuple(status),
        reason=tuple(reason),
        execution=execution,
        workers=1 if execution == "batch" else min(workers, max(len(todo), 1)),
        wall_time=wall,
        resumed=n - len(todo),
        pareto=tuple(pareto),
    )


def _run_batches(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    todo: list[int],
    done: dict[int, tuple[list[float], str, str]],
    book: _Journal,
    progress: ProgressFn | None,
) -> None:
    for lo in range(0, len(todo), CHUNK):
        part = todo[lo : lo + CHUNK]
        values = {k: space.values[part, j] for j, k in enumerate(space.keys)}
        batch = simulate_batch(config, values, chunk=CHUNK)
        rows = []
        for j, i in enumerate(part):
            vals = metric_values(batch.result(j), metrics)
            done[i] = (vals, "ok", "")
            rows.append(_row_text(i, space.values[i], vals, "ok", ""))
        book.write(rows)
        if progress is not None:
            progress((lo + len(part)) / len(todo))


def _design_row(
    task: tuple[EngineConfig, dict[str, float], tuple[str, ...], RunFn, int],
) -> tuple[int, list[float], str, str]:
    """One design in whichever process: ``(index, metrics, status, reason)``."""
    config, design, metrics, run, i = task
    try:
        result = run(config.with_values(design))
    except (ConfigError, RuntimeError, ValueError) as exc:
        return i, [math.nan] * len(metrics), "failed", str(exc).splitlines()[0]
    return i, metric_values(result.result, metrics, result.summary), "ok", ""


def _run_pool(
    config: EngineConfig,
    space: DesignSpace,
    metrics: tuple[str, ...],
    run: RunFn,
    todo: list[int],
    done: dict[int, tuple[list[float], str, str]],
    book: _Journal,
    workers: int,
    progress: ProgressFn | None,
) -> None:
    tasks = [(config, space.design(i), metrics, run, i) for i in todo]
    first = _design_row(tasks[0])  # in this process: a bad metric path raises here, once
    _record(first, space, done, book)
    if progress is not None:
        progress(1 / len(todo))
    rest = tasks[1:]
    if not rest:
        return
    if workers == 1:
        for k, task in enumerate(rest, start=2):
            _record(_design_row(task), space, done, book)
            if progress is not None:
                progress(k / len(todo))
        return
    from rotcyl.studies.map_point import START_METHOD, _die_with_parent

    pool = multiprocessing.get_context(START_METHOD).Pool(
        processes=min(workers, len(rest)), initializer=_quiet_worker, initargs=(_die_with_parent,)
    )
    try:
        for k, row in enumerate(pool.imap_unordered(_design_row, rest), start=2):
            _record(row, space, done, book)
            if progress is not None:
                progress(k / len(todo))
        pool.close()
    except BaseException:
        pool.terminate()
        raise
    finally:
        pool.join()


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
    done: dict[int, tuple[list[float], str, str]],
    book: _Journal,
) -> None:
    i, vals, st, why = row
    done[i] = (vals, st, why)
    book.write([_row_text(i, space.values[i], vals, st, why)])

