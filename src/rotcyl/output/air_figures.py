"""Figures of a compressed-air run: the p–V diagram and the torque against angle.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`.
Speed against time of an air run is ``block_speed.png`` of
:func:`rotcyl.output.plotting.write_run_figures`.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.plotting import save_all  # noqa: E402
from rotcyl.output.sampled import Sampled  # noqa: E402


def _last_revolution(result: Sampled) -> np.ndarray:
    """Mask of the samples of the last full block revolution (all samples if there is none)."""
    phi = result["phi_block"]
    last = phi >= phi[-1] - 2.0 * np.pi
    if phi[-1] - phi[0] < 2.0 * np.pi or np.count_nonzero(last) < 2:
        return np.ones_like(phi, dtype=bool)
    return last


def _last_revolution_columns(result: Sampled, names: Sequence[str]) -> list[np.ndarray]:
    """``names`` over the last full revolution: its dense samples from the solver when the
    run kept them (``PneumaticResult.last_revolution``, whose entry 0 is the restart sample
    before the revolution), else the output samples of that revolution."""
    dense = getattr(result, "last_revolution", None)
    if dense is not None:
        return [np.asarray(dense[n])[1:] for n in names]
    last = _last_revolution(result)
    return [np.asarray(result[n])[last] for n in names]


def plot_pv_diagram(result: Sampled) -> Figure:
    """p–V diagram of each chamber: the whole run pale, its last full revolution bold (from
    the solver's dense samples of that revolution when the run kept them)."""
    fig = Figure(figsize=(7.0, 4.8), layout="constrained")
    axis = fig.subplots()
    for i, color in ((1, "C0"), (2, "C1")):
        v, p = 1e6 * result[f"V{i}"], 1e-5 * result[f"p{i}"]
        axis.plot(v, p, color=color, lw=0.6, alpha=0.3)
        lv, lp = _last_revolution_columns(result, (f"V{i}", f"p{i}"))
        axis.plot(1e6 * lv, 1e-5 * lp, color=color, lw=1.6, label=f"chamber {i} (last revolution)")
    axis.set_xlabel("chamber volume [cm$^3$]")
    axis.set_ylabel("pressure, absolute [bar]")
    axis.set_title("p–V diagram per chamber")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    return fig


def plot_torque_angle(result: Sampled) -> Figure:
    """Pneumatic torque on the block against block angle (the turning-moment diagram)."""
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    axis = fig.subplots()
    angle = np.degrees(np.mod(result["phi_block"], 2.0 * np.pi))
    torque = result["torque_pneumatic"]
    axis.plot(angle, torque, ".", ms=1.0, color="0.7", label="whole run")
    phi_last, torque_last = _last_revolution_columns(result, ("phi_block", "torque_pneumatic"))
    angle_last = np.degrees(np.mod(phi_last, 2.0 * np.pi))
    order = np.argsort(angle_last)
    axis.plot(angle_last[order], torque_last[order], color="C3", lw=1.4, label="last revolution")
    axis.axhline(0.0, color="k", lw=0.6)
    axis.set_xlabel("block angle [deg] (0 = TDC of cylinder 1)")
    axis.set_ylabel("pneumatic torque [N m]")
    axis.set_xlim(0.0, 360.0)
    axis.set_title("Torque against angle")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    return fig




def write_pneumatic_figures(result: Sampled, folder: Path) -> list[Path]:
    """The figures of a compressed-air run: ``pv_diagram.png`` and ``torque_angle.png``.

    Speed against time is ``block_speed.png`` of :func:`write_run_figures`.
    """
    figures = {
        "pv_diagram.png": plot_pv_diagram(result),
        "torque_angle.png": plot_torque_angle(result),
    }
    return save_all(figures, folder)
