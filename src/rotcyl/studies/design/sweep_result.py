"""The result of a sweep: :class:`Sweep`, one row per design, and its table's text; the
rows as they finish (:class:`Rows`) and the failure that stops a sweep needing them all."""

from __future__ import annotations

import math
import os
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.results import Saveable
from rotcyl.studies.design.journal import row_text
from rotcyl.studies.design.space import DesignSpace

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Columns after the keys and the metrics in every row.
TAIL = ("status", "reason")


class DesignFailed(RuntimeError):
    """A design failed in a sweep that needs every design (``require_all``).

    Attributes ``index`` (the design's number) and ``reason`` (its one-line reason).
    """

    def __init__(self, index: int, reason: str) -> None:
        super().__init__(f"design {index} failed: {reason}")
        self.index, self.reason = index, reason


class Rows:
    """The rows of a sweep as they finish, in arrays (a sweep of millions of designs
    holds one float per metric and one flag per design, not a Python object per row).

    Parameters
    ----------
    n, m : int
        Designs and metrics [-].
    require_all : bool
        A failed row stops the sweep (:class:`DesignFailed`).
    """

    def __init__(self, n: int, m: int, require_all: bool = False) -> None:
        self.values = np.full((n, m), math.nan)
        self.have = np.zeros(n, dtype=bool)
        self.failed: dict[int, str] = {}
        self.require_all = require_all

    def put(self, i: int, vals: Sequence[float], status: str, reason: str) -> None:
        """Record design ``i``'s row (a later row of a design replaces an earlier one)."""
        self.values[i] = vals
        self.have[i] = True
        if status == "ok":
            self.failed.pop(i, None)
        else:
            self.failed[i] = reason
            if self.require_all:
                raise DesignFailed(i, reason)

    def row(self, i: int) -> tuple[list[float], str, str]:
        """``(metrics, status, reason)`` of design ``i``."""
        if i in self.failed:
            return self.values[i].tolist(), "failed", self.failed[i]
        return self.values[i].tolist(), "ok", ""

    def missing(self) -> np.ndarray:
        """The designs without a row, in order."""
        return np.flatnonzero(~self.have)

    def statuses(self) -> tuple[str, ...]:
        return tuple("failed" if i in self.failed else "ok" for i in range(self.have.size))

    def reasons(self) -> tuple[str, ...]:
        return tuple(self.failed.get(i, "") for i in range(self.have.size))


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
        ``batch`` or ``pool`` (``... on dask`` on a Dask cluster).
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
    scheduler: str | None = None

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
            "scheduler": self.scheduler,
            "workers": self.workers,
            "wall_time_s": self.wall_time,
            "resumed_designs": self.resumed,
            "designs_per_minute": 60.0 * (len(self) - self.resumed) / self.wall_time
            if self.wall_time > 0
            else None,
        }

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document (without the table)."""
        return self.to_dict()

    @property
    def message(self) -> str:
        """The one line the CLI prints (with the first failed design's reason)."""
        c = self.counts()
        rate = self.to_dict()["designs_per_minute"]
        first = next((i for i, s in enumerate(self.status) if s != "ok"), None)
        return (
            f"sweep of {len(self)} designs ({self.space.kind}, {len(self.space.keys)} keys) "
            f"in {self.wall_time:.1f} s ({self.execution}, {self.workers} worker"
            f"{'s' if self.workers != 1 else ''}"
            + (f", {rate:,.0f} designs/min" if rate else "")
            + (f", {self.resumed} resumed" if self.resumed else "")
            + f"): {c['ok']} ok, {c['failed']} failed"
            + (f" (design {first}: {self.reason[first]})" if first is not None else "")
        )

    def plot(self) -> Any:
        """The main-effects figure (matplotlib Figure)."""
        from rotcyl.studies.design.sweep_figures import main_effects_figure

        return main_effects_figure(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """``sweep.csv``, ``sweep.parquet``, ``summary.json`` and ``figures/``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        write_text_atomic(folder / "sweep.csv", table_pieces(self))
        frame = self.to_pandas()
        tmp = folder / ".sweep.parquet.tmp"
        frame.to_parquet(tmp)
        os.replace(tmp, folder / "sweep.parquet")
        write_json(folder / "summary.json", self.to_dict())
        if figures:
            from rotcyl.studies.design.sweep_figures import write_sweep_figures

            write_sweep_figures(self, folder / "figures")


def table_pieces(sweep: Sweep) -> Iterable[str]:
    """sweep.csv in pieces: the header, then one row per design (reason quoted)."""
    yield ",".join(sweep.columns) + "\n"
    for i in range(len(sweep)):
        yield row_text(i, sweep.space.values[i], sweep.values[i], sweep.status[i], sweep.reason[i])


# --------------------------------------------------------------------------- running
