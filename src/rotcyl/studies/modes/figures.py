"""Figures of the elastic modes study: mode shapes and the Campbell diagram.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

from typing import Any

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

#: Axis label and unit of each coordinate of a mode shape.
_SHAPE_LABELS: dict[str, str] = {
    "phi_block": "block\nangle [rad]",
    "theta_out1": "output 1\nangle [rad]",
    "theta_out2": "output 2\nangle [rad]",
    "piston_x": "piston\nstroke x [m]",
}


def plot_mode_shapes(analysis: Any) -> Figure:
    """Mode shapes of a :class:`rotcyl.studies.modes.modal.ModalAnalysis`, one panel per mode.

    Each panel shows the shape in the absolute coordinates (block, output and piston
    coordinates [rad, m]), scaled so that its largest mass-weighted entry is 1.
    """
    modes = list(analysis.modes)
    fig = Figure(figsize=(7.0, 1.0 + 2.2 * max(len(modes), 1)), layout="constrained")
    axes = fig.subplots(max(len(modes), 1), 1, squeeze=False)[:, 0]
    names = list(analysis.coordinates)
    for axis, mode in zip(axes, modes, strict=False):
        values = [mode.shape[c] for c in names]
        colors = ["C0" if v >= 0 else "C3" for v in values]
        axis.bar(range(len(names)), values, color=colors)
        axis.axhline(0.0, color="k", lw=0.6)
        axis.set_xticks(range(len(names)), [_SHAPE_LABELS.get(c, c) for c in names])
        axis.set_ylabel("shape [-]")
        lo, hi = mode.band_hz
        axis.set_title(
            f"mode {mode.number} ({mode.spring}): {mode.frequency_hz:.4g} Hz, "
            f"zeta {mode.damping_ratio:.3g}, frozen-angle band {lo:.4g}-{hi:.4g} Hz",
            fontsize="medium",
        )
        axis.grid(True, axis="y", alpha=0.3)
    fig.suptitle(f"Mode shapes about steady rotation at {analysis.speed:.4g} rad/s")
    return fig


def plot_campbell(diagram: Any) -> Figure:
    """Campbell diagram of a :class:`rotcyl.studies.modes.modal.CampbellDiagram`.

    Natural frequencies [Hz] against block speed [rad/s], the engine-order lines
    f = k |Omega| / 2 pi, and the critical speeds marked where they cross.
    """
    fig = Figure(figsize=(7.5, 5.5), layout="constrained")
    axis = fig.subplots()
    w = np.asarray(diagram.speeds)
    f = np.asarray(diagram.frequencies_hz)
    for j in range(f.shape[1]):
        axis.plot(w, f[:, j], lw=2.0, color=f"C{j}", label=f"{diagram.springs[j]} mode")
    finite = f[np.isfinite(f) & (f > 0)]
    top = float(finite.max()) if finite.size else 1.0
    low = float(finite.min()) if finite.size else 1.0
    log = top / low > 20.0  # modes decades apart (a stiff rod above soft shafts)
    for k in diagram.orders:
        line = k * np.abs(w) / (2 * np.pi)
        axis.plot(w, line, "--", color="0.45", lw=0.9)
        axis.annotate(
            f"{k}x",
            (w[-1], line[-1]),
            fontsize="small",
            color="0.3",
            xytext=(-14, 3),
            textcoords="offset points",
        )
    for c in diagram.critical:
        axis.plot(c.speed, c.frequency_hz, "o", mfc="none", mec="k", ms=8)
        axis.annotate(
            f"{c.rpm:.0f} rpm",
            (c.speed, c.frequency_hz),
            textcoords="offset points",
            xytext=(4, -12),
            fontsize="x-small",
        )
    if diagram.critical:
        axis.plot([], [], "o", mfc="none", mec="k", label="critical speed")
    axis.set_xlim(float(w.min()), float(w.max()))
    if log:
        axis.set_yscale("log")
        axis.set_ylim(0.3 * low, 2.0 * top)
    else:
        axis.set_ylim(0.0, 1.15 * top)
    axis.set_xlabel("block speed [rad/s]")
    axis.set_ylabel("frequency [Hz]")
    axis.set_title("Campbell diagram")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper left", fontsize="small")
    rpm = axis.secondary_xaxis(
        "top", functions=(lambda x: x * 60 / (2 * np.pi), lambda x: x * 2 * np.pi / 60)
    )
    rpm.set_xlabel("block speed [1/min]")
    return fig
