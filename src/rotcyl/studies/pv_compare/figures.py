"""The figure of ``rotcyl pv-compare``: a measured p-V loop over the simulated one.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

import math

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402


def plot_pv_compare(
    measured_volume: np.ndarray,
    measured_pressure: np.ndarray,
    measured_angle: np.ndarray | None,
    sim_angle: np.ndarray,
    sim_volume: np.ndarray,
    sim_pressure: np.ndarray,
    chamber: int,
    speed: float,
) -> Figure:
    """p-V loops of both (and, with measured angles, pressure against angle).

    Parameters
    ----------
    measured_volume, measured_pressure : ndarray
        The record [m^3], [Pa] (absolute).
    measured_angle : ndarray or None
        Its angles from the chamber's TDC [rad].
    sim_angle, sim_volume, sim_pressure : ndarray
        The simulated revolution [rad], [m^3], [Pa].
    chamber : int
        The chamber (1 or 2).
    speed : float
        Block speed [rad/s].
    """
    panels = 2 if measured_angle is not None else 1
    fig = Figure(figsize=(6.0 * panels, 4.4), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, panels))
    rpm = speed * 30.0 / math.pi
    order = np.argsort(sim_angle)
    axis = axes[0]
    loop_v = np.append(sim_volume[order], sim_volume[order][0])
    loop_p = np.append(sim_pressure[order], sim_pressure[order][0])
    axis.plot(loop_v * 1e6, loop_p / 1e5, color="C0", lw=1.4, label="simulated")
    axis.plot(
        measured_volume * 1e6,
        measured_pressure / 1e5,
        color="C3",
        lw=0.0,
        marker=".",
        ms=3,
        label="measured",
    )
    axis.set_xlabel(f"volume of chamber {chamber} [cm^3]")
    axis.set_ylabel("absolute pressure [bar]")
    axis.set_title(f"p-V loop at {rpm:.0f} rpm")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    if measured_angle is not None:
        axis = axes[1]
        axis.plot(
            np.degrees(sim_angle[order]),
            sim_pressure[order] / 1e5,
            color="C0",
            lw=1.4,
            label="simulated",
        )
        axis.plot(
            np.degrees(np.mod(measured_angle, 2.0 * math.pi)),
            measured_pressure / 1e5,
            color="C3",
            lw=0.0,
            marker=".",
            ms=3,
            label="measured",
        )
        axis.set_xlabel(f"angle from the TDC of cylinder {chamber} [deg]")
        axis.set_ylabel("absolute pressure [bar]")
        axis.set_xlim(0.0, 360.0)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    return fig
