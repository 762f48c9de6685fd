"""The figure of ``rotcyl losses``: each friction couple's loss over a revolution."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.losses.study import LossBreakdown


def plot_loss_breakdown(result: LossBreakdown) -> Figure:
    """Loss per couple over the revolution (bars) and its power against block angle."""
    fig = Figure(figsize=(10.0, 4.2), layout="constrained")
    bars, curves = fig.subplots(1, 2, width_ratios=[1.0, 1.3])
    energy = result.energy
    names = [k for k in energy if energy[k] > 0.0] or list(energy)
    values = [energy[k] for k in names]
    bars.barh(names, values, color="C0")
    for row, (k, v) in enumerate(zip(names, values, strict=True)):
        # at the bar's row number: a category name as a text position is an array to
        # Matplotlib < 3.9, which NumPy >= 1.25 warns about converting to a float
        bars.text(v, row, f" {100 * result.shares[k]:.0f} %", va="center", fontsize="small")
    bars.invert_yaxis()
    bars.set_xlabel("loss per revolution [J]")
    eta = result.efficiency
    eta_text = f"{100 * eta:.1f} %" if eta is not None else "none (no output load)"
    bars.set_title(
        f"simulated efficiency {eta_text}; paper formula {100 * result.paper_efficiency:.1f} %",
        fontsize="medium",
    )
    bars.grid(True, axis="x", alpha=0.3)
    angle = np.degrees(result.phi - result.phi[0])
    for k in names:
        curves.plot(angle, result.power[k], lw=1.2, label=k)
    curves.set_xlabel("block angle from the start of the revolution [deg]")
    curves.set_ylabel("loss power [W]")
    curves.set_xlim(0.0, 360.0)
    curves.set_title(f"at {result.speed:.4g} rad/s", fontsize="medium")
    curves.grid(True, alpha=0.3)
    curves.legend(loc="best", fontsize="small")
    return fig
