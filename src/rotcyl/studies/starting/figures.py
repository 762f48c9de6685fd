"""The starting-torque figure: static torque of the air against block angle, and the
angles from which the engine does not start.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402


def plot_starting_torque(
    phi: np.ndarray, torque: np.ndarray, load: np.ndarray, starts: np.ndarray, pressure: float
) -> Figure:
    """Static starting torque against block angle, the load at rest, and the no-start zones."""
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    axis = fig.subplots()
    angle = np.degrees(phi)
    axis.plot(angle, torque, color="C3", lw=1.4, label=f"air at rest, {pressure / 1e5:g} bar")
    axis.plot(angle, load, color="k", lw=1.0, ls="--", label="load at rest")
    axis.fill_between(
        angle,
        0.0,
        1.0,
        where=~starts,
        transform=axis.get_xaxis_transform(),
        color="0.85",
        label="no start",
    )
    for dead in (0.0, 180.0):
        axis.axvline(dead, color="0.4", lw=0.6, ls=":")
    axis.axhline(0.0, color="k", lw=0.6)
    axis.set_xlabel("block angle [deg] (0, 180 = dead centres)")
    axis.set_ylabel("torque on the block [N m]")
    axis.set_xlim(0.0, 360.0)
    axis.set_title("Static starting torque")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    return fig
