"""Figures of an operating map (:class:`rotcyl.studies.map.study.OperatingMap`).

Built with the object-oriented Matplotlib API on the Agg canvas, as
:mod:`rotcyl.output.plotting`. Pressures are labelled in bar absolute. A failed point is a gap
in its curve; a point that did not reach cyclic steady state is circled in red.

:func:`write_map_figures` draws the figures at once in as many processes as the map had
workers (this one among them), forked where the platform can: a forked process has
Matplotlib imported already, with the figure options of the ``with`` block it was forked
in, so each file is the one this process would have written. Elsewhere, and for a map of
one worker, they are drawn one after the other here.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.ticker import MaxNLocator  # noqa: E402

from rotcyl.output import plotting  # noqa: E402
from rotcyl.studies.map.point import START_METHOD, quiet_worker, worker_pool  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.map.study import OperatingMap


def _rpm_axis(axis: Axes) -> None:
    rpm = axis.secondary_xaxis(
        "top", functions=(lambda x: x * 60 / (2 * np.pi), lambda x: x * 2 * np.pi / 60)
    )
    rpm.set_xlabel("block speed [1/min]")


def _mark_not_converged(axis: Axes, opmap: OperatingMap, name: str) -> None:
    flagged = [p for p in opmap.points if p.status == "not_converged"]
    if flagged:
        axis.plot(
            [p.speed for p in flagged],
            [p.value(name) for p in flagged],
            "o",
            mfc="none",
            mec="C3",
            ms=10,
            label="not converged",
        )


def _per_pressure(opmap: OperatingMap, name: str, ylabel: str, title: str) -> Figure:
    """One curve of the field ``name`` against speed per supply pressure."""
    fig = Figure(figsize=(8.0, 4.8), layout="constrained")
    axis = fig.subplots()
    values = opmap.values(name)
    style = "o-" if opmap.speeds.size > 1 else "o"
    for i, p in enumerate(opmap.pressures):
        axis.plot(opmap.speeds, values[i], style, ms=3.5, label=f"{p / 1e5:.4g} bar (abs)")
    _mark_not_converged(axis, opmap, name)
    axis.set_xlabel("block speed [rad/s]")
    axis.set_ylabel(ylabel)
    axis.set_title(title)
    axis.grid(True, alpha=0.3)
    axis.legend(
        title="supply pressure", loc="upper left", bbox_to_anchor=(1.02, 1.0), fontsize="small"
    )
    _rpm_axis(axis)
    return fig


def plot_torque_speed(opmap: OperatingMap) -> Figure:
    """Mean shaft torque [N m] against block speed [rad/s], one curve per supply pressure."""
    return _per_pressure(opmap, "mean_torque", "mean shaft torque [N m]", "Torque at steady speed")


def plot_power_speed(opmap: OperatingMap) -> Figure:
    """Shaft power [W] against block speed [rad/s], one curve per supply pressure."""
    return _per_pressure(opmap, "shaft_power", "shaft power [W]", "Power at steady speed")


def plot_efficiency_map(opmap: OperatingMap) -> Figure:
    """Exergy efficiency [-] over block speed [rad/s] × supply pressure [bar abs].

    With at least two speeds and two pressures: a filled contour plot (failed points
    masked, the grid points dotted). With a single speed or a single pressure there is no
    area to fill, so it falls back to a line plot against the axis that varies: against
    speed, one curve per pressure (also when both axes hold one value), or against
    pressure at the single speed. A grid without any finite efficiency also gets the
    line plot (empty).
    """
    eta = opmap.values("exergy_efficiency")
    bar = opmap.pressures / 1e5
    fig = Figure(figsize=(7.0, 4.8), layout="constrained")
    axis = fig.subplots()
    finite = eta[np.isfinite(eta)]
    if opmap.speeds.size >= 2 and opmap.pressures.size >= 2 and finite.size:
        lo, hi = float(finite.min()), float(finite.max())
        if hi - lo <= 1e-12 * max(abs(hi), 1.0):
            lo, hi = lo - 1e-3, hi + 1e-3  # a flat map still gets a colour scale
        levels = MaxNLocator(nbins=14).tick_values(lo, hi)
        data = np.ma.masked_invalid(eta)
        filled = axis.contourf(opmap.speeds, bar, data, levels=levels, cmap="viridis")
        lines = axis.contour(opmap.speeds, bar, data, levels=levels[::2], colors="k")
        axis.clabel(lines, fmt="%.3g", fontsize="x-small")
        grid_w, grid_p = np.meshgrid(opmap.speeds, bar)
        axis.plot(grid_w.ravel(), grid_p.ravel(), ".", color="w", ms=2.5, alpha=0.7)
        fig.colorbar(filled, ax=axis, label="exergy efficiency [-]")
        axis.set_xlabel("block speed [rad/s]")
        axis.set_ylabel("supply pressure [bar abs]")
        _rpm_axis(axis)
    elif opmap.speeds.size == 1 and opmap.pressures.size >= 2:
        axis.plot(bar, eta[:, 0], "o-", ms=3.5, label=f"{opmap.speeds[0]:.4g} rad/s")
        axis.set_xlabel("supply pressure [bar abs]")
        axis.set_ylabel("exergy efficiency [-]")
        axis.legend(title="block speed", loc="best", fontsize="small")
        axis.grid(True, alpha=0.3)
    else:
        for i, p in enumerate(bar):
            axis.plot(opmap.speeds, eta[i], "o-", ms=3.5, label=f"{p:.4g} bar (abs)")
        axis.set_xlabel("block speed [rad/s]")
        axis.set_ylabel("exergy efficiency [-]")
        axis.legend(title="supply pressure", loc="best", fontsize="small")
        axis.grid(True, alpha=0.3)
        _rpm_axis(axis)
    axis.set_title("Exergy efficiency at steady speed")
    return fig


#: The files of a map's figures and the :meth:`OperatingMap.plot` kind each shows.
FIGURES: dict[str, str] = {
    "torque_speed.png": "torque",
    "power_speed.png": "power",
    "efficiency_map.png": "efficiency",
}


def _save_share(task: tuple[OperatingMap, Path, list[str]]) -> list[Path]:
    """Draw and save the figures ``names`` of ``opmap`` into ``folder``, one at a time."""
    opmap, folder, names = task
    return [plotting.save(opmap.plot(FIGURES[name]), folder / name) for name in names]


def write_map_figures(opmap: OperatingMap, folder: Path) -> list[Path]:
    """``torque_speed.png``, ``power_speed.png`` and ``efficiency_map.png`` into ``folder``.

    Drawn at once by up to ``opmap.workers`` processes, this one among them (see the
    module docstring). Any failure, an interruption included, terminates the other
    processes and waits for them.

    Returns
    -------
    list of Path
        The files written, in the order above.
    """
    names = list(FIGURES)
    shares = min(len(names), opmap.workers) if START_METHOD == "fork" else 1
    groups = [names[i::shares] for i in range(shares)]
    if shares == 1:
        return _save_share((opmap, folder, names))
    with worker_pool(shares - 1, quiet_worker) as pool:
        theirs = pool.map_async(_save_share, [(opmap, folder, group) for group in groups[1:]])
        done = dict(zip(groups[0], _save_share((opmap, folder, groups[0])), strict=True))
        for group, paths in zip(groups[1:], theirs.get(), strict=True):
            done.update(zip(group, paths, strict=True))
    return [done[name] for name in names]
