"""The figure of an optimisation (:class:`rotcyl.studies.design.optimize.Optimum`).

Top: the objective metric of every evaluated design against its generation (feasible
designs blue, infeasible grey) and the best feasible value so far. Bottom: each key of the
designs against the generation, the best design marked.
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
    from rotcyl.studies.design.optimize import Optimum


def history_figure(opt: Optimum) -> Figure:
    """Objective and keys of every evaluation by generation."""
    table = opt.to_pandas()
    sense, metric = opt.objective
    keys = list(opt.bounds)
    fig = Figure(figsize=(7.0, 2.4 * (1 + len(keys)) + 0.4), layout="constrained")
    axes = fig.subplots(1 + len(keys), 1, sharex=True, squeeze=False)[:, 0]
    gen = table["generation"].to_numpy()
    feasible = np.isfinite(table["penalised_objective"].to_numpy())
    for c in opt.constraints:
        v = table[c.metric].to_numpy()
        feasible &= np.array([c.violation(x) == 0.0 for x in v])
    obj = table[metric].to_numpy()
    axes[0].plot(gen[~feasible], obj[~feasible], ".", color="0.7", ms=3, label="infeasible")
    axes[0].plot(gen[feasible], obj[feasible], ".", color="tab:blue", ms=3, label="feasible")
    if np.any(feasible):
        best = []
        for g in np.unique(gen):
            sel = feasible & (gen <= g)
            if np.any(sel):
                best.append((g, obj[sel].min() if sense == "min" else obj[sel].max()))
        bg, bv = zip(*best, strict=True)
        axes[0].step(bg, bv, where="post", color="tab:red", label="best feasible")
    axes[0].set_ylabel(wrap_to_width(f"{axis_label(metric)} ({sense})", 2.0))
    axes[0].legend(fontsize=8)
    for ax, k in zip(axes[1:], keys, strict=True):
        ax.plot(gen, table[k].to_numpy(), ".", ms=3, color="tab:green")
        if opt.best is not None:
            ax.axhline(opt.best[k], color="tab:red", lw=0.8)
        ax.set_ylabel(wrap_to_width(axis_label(k), 2.0))
    axes[-1].set_xlabel("generation")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    return fig


def write_optimize_figures(opt: Optimum, folder: Path) -> list[Path]:
    """``history.png`` into ``folder``."""
    return save_all({"history.png": history_figure(opt)}, folder)
