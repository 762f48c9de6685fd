"""Figures of a sweep (:class:`rotcyl.studies.design.sweep.Sweep`).

* ``main_effects.png``: each metric against each varied key, every design a dot, with the
  mean of the metric in ten equal bins of the key (the key's main effect);
* ``scatter_matrix.png``: every pair of keys and metrics (at most 6 variables: the first
  keys and metrics), histograms on the diagonal;
* ``pareto.png`` (when two metrics are named): the designs in that metric plane with their
  Pareto front (non-dominated designs; ``-M`` is minimised, ``M`` maximised).

Failed designs are left out of every figure. At most :data:`MAX_POINTS` designs are drawn
(an evenly strided subset; the table holds them all).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.metrics import axis_label  # noqa: E402
from rotcyl.output.plotting import save_all, wrap_to_width  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.design.sweep_result import Sweep

MAX_POINTS = 20_000
MAX_MATRIX = 6


def _ok(sweep: Sweep) -> tuple[np.ndarray, np.ndarray]:
    """Keys and metric values of the designs that ran, strided to MAX_POINTS."""
    ok = np.array([s == "ok" for s in sweep.status], dtype=bool)
    x, y = sweep.space.values[ok], sweep.values[ok]
    stride = max(1, len(x) // MAX_POINTS)
    return x[::stride], y[::stride]


def main_effects_figure(sweep: Sweep) -> Figure:
    """Each metric (rows) against each key (columns), with binned means."""
    x, y = _ok(sweep)
    keys, metrics = sweep.space.keys, sweep.metrics
    fig = Figure(figsize=(3.2 * len(keys) + 0.8, 2.6 * len(metrics) + 0.6), layout="constrained")
    axes = np.atleast_2d(fig.subplots(len(metrics), len(keys), squeeze=False))
    for i, m in enumerate(metrics):
        for j, k in enumerate(keys):
            ax = axes[i, j]
            ax.plot(x[:, j], y[:, i], ".", ms=2, alpha=0.4, color="tab:blue")
            if len(x) >= 10 and np.ptp(x[:, j]) > 0:
                edges = np.linspace(x[:, j].min(), x[:, j].max(), 11)
                idx = np.clip(np.digitize(x[:, j], edges) - 1, 0, 9)
                centres, means = [], []
                for b in range(10):
                    sel = idx == b
                    if np.any(sel):
                        centres.append(0.5 * (edges[b] + edges[b + 1]))
                        means.append(float(np.mean(y[sel, i])))
                ax.plot(centres, means, "-o", color="tab:red", ms=3, label="bin mean")
            if i == len(metrics) - 1:
                ax.set_xlabel(wrap_to_width(axis_label(k), 3.0))
            if j == 0:
                ax.set_ylabel(wrap_to_width(axis_label(m), 2.3))
            ax.grid(True, alpha=0.3)
    fig.suptitle(f"main effects: {len(x)} designs ({sweep.space.kind})")
    return fig


def scatter_matrix_figure(sweep: Sweep) -> Figure:
    """Pairwise scatter of the first keys and metrics (histograms on the diagonal)."""
    x, y = _ok(sweep)
    names = [*sweep.space.keys, *sweep.metrics][:MAX_MATRIX]
    data = np.column_stack([x, y])[:, : len(names)]
    n = len(names)
    fig = Figure(figsize=(2.2 * n + 0.6, 2.2 * n + 0.6), layout="constrained")
    axes = fig.subplots(n, n, squeeze=False)
    for i in range(n):
        for j in range(n):
            ax = axes[i, j]
            if i == j:
                ax.hist(data[:, i], bins=20, color="tab:gray")
            else:
                ax.plot(data[:, j], data[:, i], ".", ms=2, alpha=0.4)
            if i == n - 1:
                ax.set_xlabel(wrap_to_width(axis_label(names[j]), 2.0, 7.0), fontsize=7)
            if j == 0:
                ax.set_ylabel(wrap_to_width(axis_label(names[i]), 2.0, 7.0), fontsize=7)
            ax.tick_params(labelsize=6)
    fig.suptitle("scatter matrix")
    return fig


def pareto_front(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Indices of the non-dominated points when both ``a`` and ``b`` are maximised.

    A point is dominated when another is at least as large in both and larger in one.
    Sorted by ``a`` descending, a point is on the front when its ``b`` beats every ``b``
    before it (ties in ``a`` sorted by ``b`` descending).
    """
    order = np.lexsort((-b, -a))
    front, best = [], -np.inf
    for k in order:
        if b[k] > best:
            front.append(k)
            best = b[k]
    return np.array(front, dtype=int)


def pareto_figure(sweep: Sweep) -> Figure:
    """The designs in the plane of the two Pareto metrics, with the front."""
    x, y = _ok(sweep)
    (pa, pb) = sweep.pareto
    ia, ib = sweep.metrics.index(pa.lstrip("-")), sweep.metrics.index(pb.lstrip("-"))
    sa, sb = (-1.0 if pa.startswith("-") else 1.0), (-1.0 if pb.startswith("-") else 1.0)
    front = pareto_front(sa * y[:, ia], sb * y[:, ib])
    fig = Figure(figsize=(6.0, 4.5), layout="constrained")
    ax = fig.subplots()
    ax.plot(y[:, ia], y[:, ib], ".", ms=3, alpha=0.4, label="designs")
    pts = front[np.argsort(y[front, ia])]
    ax.plot(y[pts, ia], y[pts, ib], "-o", color="tab:red", ms=4, label=f"Pareto front ({len(pts)})")
    ax.set_xlabel(f"{axis_label(pa.lstrip('-'))} ({'min' if sa < 0 else 'max'})")
    ax.set_ylabel(f"{axis_label(pb.lstrip('-'))} ({'min' if sb < 0 else 'max'})")
    ax.grid(True, alpha=0.3)
    ax.legend()
    return fig


def write_sweep_figures(sweep: Sweep, folder: Path) -> list[Path]:
    """Write the sweep's figures into ``folder``; none when no design ran."""
    if not any(s == "ok" for s in sweep.status):
        return []
    figures = {
        "main_effects.png": main_effects_figure(sweep),
        "scatter_matrix.png": scatter_matrix_figure(sweep),
    }
    if sweep.pareto:
        figures["pareto.png"] = pareto_figure(sweep)
    return save_all(figures, folder)
