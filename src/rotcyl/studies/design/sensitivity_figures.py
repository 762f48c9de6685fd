"""The figure of a sensitivity study (:class:`rotcyl.studies.design.sensitivity.Sensitivity`).

Sobol': first-order (S1) and total (ST) index of each key as bars with their 95 %
bootstrap intervals. Morris: mu* with its interval against sigma, one point per key
(keys far from the origin matter; above the diagonal, through interactions or
non-linearity).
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
    from rotcyl.studies.design.sensitivity import Sensitivity


def sensitivity_figure(study: Sensitivity) -> Figure:
    """Bars of S1 and ST (Sobol') or mu* against sigma (Morris)."""
    keys = list(study.bounds)
    v = study.values
    fig = Figure(figsize=(max(5.0, 1.2 * len(keys) + 2.0), 4.2), layout="constrained")
    ax = fig.subplots()
    if study.method == "sobol":
        x = np.arange(len(keys))
        ax.bar(x - 0.18, v["S1"], 0.36, yerr=v["S1_conf"], capsize=3, label="first order S1")
        ax.bar(x + 0.18, v["ST"], 0.36, yerr=v["ST_conf"], capsize=3, label="total ST")
        ax.set_xticks(x, keys, rotation=20, ha="right")
        ax.set_ylabel("index [-]")
        ax.axhline(0.0, color="k", lw=0.6)
    else:
        ax.errorbar(v["sigma"], v["mu_star"], yerr=v["mu_star_conf"], fmt="o", capsize=3)
        for k, sx, sy in zip(keys, v["sigma"], v["mu_star"], strict=True):
            ax.annotate(k, (sx, sy), textcoords="offset points", xytext=(4, 4), fontsize=8)
        top = float(max(np.max(v["sigma"]), np.max(v["mu_star"]), 1e-300))
        ax.plot([0, top], [0, top], "k--", lw=0.6)
        unit = axis_label(study.metric).removeprefix(study.metric).strip() or "[-]"
        ax.set_xlabel(f"sigma (spread of the elementary effects) {unit}")
        ax.set_ylabel(wrap_to_width(f"mu* (mean |elementary effect|) {unit}", 3.0))
    width = fig.get_figwidth() - 1.0  # the axes' width, about
    title = f"{study.method} sensitivity of {study.metric} ({len(study.sweep)} designs)"
    ax.set_title(wrap_to_width(title, width, 12.0))
    ax.grid(True, alpha=0.3)
    if study.method == "sobol":
        ax.legend()
    return fig


def write_sensitivity_figures(study: Sensitivity, folder: Path) -> list[Path]:
    """``sensitivity.png`` into ``folder``."""
    return save_all({"sensitivity.png": sensitivity_figure(study)}, folder)
