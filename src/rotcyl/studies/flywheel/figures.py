"""Figures of ``rotcyl flywheel``: the turning-moment diagram and the speed with a flywheel.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.plotting import save_all  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.flywheel.study import FlywheelDesign, FreeRun
    from rotcyl.studies.flywheel.turning_moment import TurningMoment

#: Revolutions shown in the speed figure.
SHOWN_REVOLUTIONS = 2


def plot_turning_moment(moment: TurningMoment) -> Figure:
    """Net torque on the block against angle with its mean, and E(φ) with ΔE marked."""
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    order = np.argsort(moment.phi)
    deg = np.degrees(moment.phi[order])
    top.plot(deg, moment.net_torque[order], color="C3", lw=1.4, label="net torque $T_{net}$")
    top.plot(deg, moment.pneumatic_torque[order], color="0.6", lw=0.9, label="pneumatic torque")
    top.axhline(moment.mean_torque, color="k", ls="--", lw=0.9, label="mean of $T_{net}$")
    top.set_ylabel("torque on the block [N m]")
    top.set_title(f"Turning-moment diagram at {moment.speed:.4g} rad/s")
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")

    energy = moment.energy[order]
    bottom.plot(deg, energy, color="C0", lw=1.4, label="fluctuation energy $E$")
    e_max, e_min = float(np.max(moment.energy)), float(np.max(moment.energy)) - moment.energy_swing
    for level in (e_max, e_min):
        bottom.axhline(level, color="0.5", ls=":", lw=0.9)
    x = math.degrees(moment.phi_energy_max)
    bottom.annotate(
        "",
        xy=(x, e_min),
        xytext=(x, e_max),
        arrowprops={"arrowstyle": "<->", "color": "k", "lw": 1.0},
    )
    bottom.text(x, 0.5 * (e_max + e_min), f"  ΔE = {moment.energy_swing:.4g} J", va="center")
    bottom.set_xlabel("block angle [deg] (0 = TDC of cylinder 1)")
    bottom.set_ylabel("E [J]")
    bottom.set_xlim(0.0, 360.0)
    bottom.grid(True, alpha=0.3)
    bottom.legend(loc="best", fontsize="small")
    return fig


def last_revolutions(run: FreeRun, count: int) -> tuple[np.ndarray, np.ndarray]:
    """Block angle [deg] (0 = TDC of cylinder 1) over the last ``count`` whole turns that
    the run covers, from 0 to 360·count, and the speed there [rad/s]."""
    phi, omega = run.result["phi_block"], run.result["omega_block"]
    start = 2.0 * math.pi * (math.floor(phi[-1] / (2.0 * math.pi)) - count)
    start = max(start, 2.0 * math.pi * math.ceil(phi[0] / (2.0 * math.pi)))
    keep = (phi >= start) & (phi <= start + 2.0 * math.pi * count)
    return np.degrees(phi[keep] - start), omega[keep]


def plot_flywheel_speed(design: FlywheelDesign) -> Figure:
    """Block speed over the last revolutions with and without the flywheel, and the ±Cs/2 band."""
    fig = Figure(figsize=(7.0, 4.8), layout="constrained")
    axis = fig.subplots()
    run = design.run
    count = min(SHOWN_REVOLUTIONS, run.revolutions)
    mean = run.omega_mean
    axis.axhspan(
        mean * (1.0 - 0.5 * design.cs_target),
        mean * (1.0 + 0.5 * design.cs_target),
        color="C2",
        alpha=0.15,
        label=f"target band mean·(1 ± Cs/2), Cs = {design.cs_target:g}",
    )
    if design.without is not None:
        x, w = last_revolutions(design.without, count)
        axis.plot(x, w, color="0.5", lw=1.0, label=f"without flywheel (Cs {design.cs_without:.4g})")
    x, w = last_revolutions(run, count)
    label = (
        f"with {design.flywheel['output2']:.3g} kg m$^2$ on output 2"
        if design.added_inertia > 0.0
        else "as it is (no flywheel needed)"
    )
    axis.plot(x, w, color="C0", lw=1.4, label=f"{label} (Cs {run.speed_fluctuation:.4g})")
    axis.axhline(mean, color="k", ls="--", lw=0.8)
    axis.set_xlabel(f"block angle over {count} revolutions [deg] (0 = TDC of cylinder 1)")
    axis.set_ylabel("block speed [rad/s]")
    axis.set_xlim(0.0, 360.0 * count)
    axis.ticklabel_format(useOffset=False, axis="y")
    axis.set_title("Free run: speed fluctuation")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize="small", ncol=2)
    return fig


def write_flywheel_figures(design: FlywheelDesign, folder: Path) -> list[Path]:
    """``turning_moment.png`` and ``flywheel_speed.png`` into ``folder``; returns their paths."""
    figures = {
        "turning_moment.png": plot_turning_moment(design.moment),
        "flywheel_speed.png": plot_flywheel_speed(design),
    }
    return save_all(figures, folder)
