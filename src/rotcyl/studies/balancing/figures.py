"""Figures of the shaking loads: one run's against angle, and the balancing study's orders
before and after and its force locus.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.plotting import save_all  # noqa: E402
from rotcyl.results import SimulationResult  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.balancing.study import BalanceStudy


def plot_orders(table: dict[str, list[float]]) -> Figure:
    """Bars of the forward and backward force circles and of the moment, by order."""
    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    k = np.asarray(table["order"], dtype=float)
    width = 0.2
    for axis, items, unit in (
        (
            top,
            (
                ("forward_before", "forward, as configured", -1.5, "C0"),
                ("backward_before", "backward, as configured", -0.5, "C9"),
                ("forward_after", "forward, balanced", 0.5, "C3"),
                ("backward_after", "backward, balanced", 1.5, "C1"),
            ),
            "N",
        ),
        (
            bottom,
            (
                ("moment_before", "as configured", -0.5, "C0"),
                ("moment_after", "balanced", 0.5, "C3"),
            ),
            "N m",
        ),
    ):
        for name, label, shift, color in items:
            axis.bar(k + shift * width, table[name], width, label=label, color=color)
        axis.set_ylabel(f"amplitude [{unit}]")
        axis.grid(True, axis="y", alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    top.set_title("Shaking force by order of the block speed (crank order = order / 2)")
    bottom.set_title("Shaking moment about O by order")
    bottom.set_xlabel("order of the block speed [-]")
    bottom.set_xticks(k)
    return fig


def _last(result: SimulationResult, name: str) -> np.ndarray:
    phi = result["phi_block"]
    mask = np.abs(phi - phi[-1]) <= 2.0 * np.pi
    return np.asarray(result[name])[mask]


def plot_locus(before: SimulationResult, after: SimulationResult) -> Figure:
    """The tip of the shaking force over the last revolution, before and after."""
    fig = Figure(figsize=(6.0, 6.0), layout="constrained")
    axis = fig.subplots()
    for run, label, color in ((before, "as configured", "C0"), (after, "balanced", "C3")):
        axis.plot(
            _last(run, "shaking_force_x"), _last(run, "shaking_force_z"), color=color, label=label
        )
    axis.set_aspect("equal", adjustable="datalim")
    axis.set_xlabel("shaking force x [N]")
    axis.set_ylabel("shaking force z [N]")
    axis.set_title("Shaking force BY the frame ON the engine, last revolution")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    return fig




def write_balance_figures(study: BalanceStudy, folder: Path) -> list[Path]:
    """``shaking_orders.png`` and ``shaking_locus.png`` into ``folder``; their paths."""
    return save_all(
        {
            "shaking_orders.png": plot_orders(study.orders_table()),
            "shaking_locus.png": plot_locus(study.before, study.after),
        },
        folder,
    )
