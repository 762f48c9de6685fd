"""Figures of the strength study: stress histories, the safe operating envelope, the trade.

Built with the object-oriented Matplotlib API on the Agg canvas (no pyplot state), as
:mod:`rotcyl.output.plotting`; this module is imported only when a figure is drawn.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.plotting import wrap_to_width  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.strength.envelope import StrengthEnvelope
    from rotcyl.studies.strength.study import StrengthReport
    from rotcyl.studies.strength.trade import TradeStudy

#: The panels of the stress-history figure: (title, unit label, scale, history names).
PANELS: tuple[tuple[str, str, float, tuple[str, ...]], ...] = (
    ("rod: axial force at the roots (tension > 0)", "force [kN]", 1e-3,
     ("rod_force_1_n", "rod_force_2_n")),
    ("rod: bending moment at the roots", "moment [N m]", 1.0,
     ("rod_moment_1_nm", "rod_moment_2_nm")),
    ("pins: bending stress at the root, worst point", "stress [MPa]", 1e-6,
     ("pin_A_stress_pa", "pin_B_stress_pa")),
    ("crank: web corners and shaft (von Mises)", "stress [MPa]", 1e-6,
     ("crank_web_A_stress_pa", "crank_web_B_stress_pa", "crank_shaft_stress_pa")),
    ("stones: Hertz peak pressure on the groove", "pressure [MPa]", 1e-6,
     ("rod_stone_pressure_pa", "aux_stone_pressure_pa", "piston_1_pressure_pa",
      "piston_2_pressure_pa")),
    ("bearings: radial load", "force [N]", 1.0, ("block_bearing_load_n", "crank_bearing_load_n")),
)


def _label(name: str) -> str:
    for suffix in ("_n", "_nm", "_pa", "_m"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
            break
    return name.replace("_", " ")


def plot_stress_histories(report: StrengthReport) -> Figure:
    """Each part's load or stress against the block angle over the revolution."""
    hist = report.histories
    panels = [p for p in PANELS if any(n in hist for n in p[3])]
    fig = Figure(figsize=(8.0, 1.2 + 2.0 * max(len(panels), 1)), layout="constrained")
    axes = fig.subplots(max(len(panels), 1), 1, sharex=True, squeeze=False)[:, 0]
    angle = np.degrees(hist["phi_rad"] - hist["phi_rad"][0])
    for axis, (title, unit, scale, names) in zip(axes, panels, strict=False):
        for name in names:
            if name in hist:
                axis.plot(angle, hist[name] * scale, lw=1.3, label=_label(name))
        axis.set_title(title, fontsize="medium")
        axis.set_ylabel(unit)
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("block angle from the start of the revolution [deg]")
    axes[-1].set_xlim(0.0, 360.0)
    fig.suptitle(wrap_to_width(report.message, 8.0, 8.5), fontsize="small")
    return fig


def _parts_markers(axis: Axes, x: np.ndarray, y: np.ndarray, labels: np.ndarray) -> None:
    """A marker per point, one colour per limiting part, with a legend."""
    markers = "osD^v<>ph*"
    for i, name in enumerate(sorted({str(s) for s in labels.ravel() if s})):
        mask = labels == name
        axis.plot(x[mask], y[mask], markers[i % len(markers)], color=f"C{i}", ms=5,
                  mec="k", mew=0.4, ls="none", label=name)


def plot_envelope(env: StrengthEnvelope) -> Figure:
    """The minimum safety factor and the shortest bearing life over the map, the margin's
    contour, and the part that limits each point."""
    factor = env.values("min_safety_factor")
    life = env.values("shortest_life_hours")
    labels = env.labels()
    speeds = env.speeds
    fig = Figure(figsize=(11.0, 4.6), layout="constrained")
    left, right = fig.subplots(1, 2)
    if env.pressures is None:
        for axis, data, name in ((left, factor[0], "minimum safety factor [-]"),
                                 (right, life[0], "shortest bearing life [h]")):
            axis.plot(speeds, data, "-", color="0.4", lw=1.0)
            _parts_markers(axis, speeds, data, labels[0])
            axis.set_xlabel("block speed [rad/s]")
            axis.set_ylabel(name)
            axis.grid(True, alpha=0.3)
        left.axhline(env.margin, color="k", lw=1.6, ls="--", label=f"margin {env.margin:g}")
        if np.any(np.isfinite(life) & (life > 0)):
            right.set_yscale("log")
        left.legend(loc="best", fontsize="small", title="limited by")
    else:
        bars = env.pressures / 1e5
        grid_s, grid_p = np.meshgrid(speeds, bars)
        shown = np.where(np.isfinite(factor), factor, np.nan)
        _field(left, grid_s, grid_p, shown, "minimum safety factor [-]", env.margin)
        _parts_markers(left, grid_s, grid_p, labels)
        left.legend(loc="upper right", fontsize="x-small", title="limited by")
        with np.errstate(divide="ignore", invalid="ignore"):
            log_life = np.where(np.isfinite(life) & (life > 0), np.log10(life), np.nan)
        _field(right, grid_s, grid_p, log_life, "log10 shortest bearing life [h]", None)
        if np.any(np.isfinite(shown)):
            _margin_line(right, grid_s, grid_p, shown, env.margin)
        for axis in (left, right):
            axis.set_xlabel("block speed [rad/s]")
            axis.set_ylabel("supply pressure [bar abs]")
    left.set_title(f"safety factor; the margin {env.margin:g} dashed", fontsize="medium")
    right.set_title("shortest rolling-bearing life", fontsize="medium")
    fig.suptitle(wrap_to_width(env.message, 11.0, 8.5), fontsize="small")
    return fig


def _field(axis: Axes, x: np.ndarray, y: np.ndarray, z: np.ndarray, label: str,
           margin: float | None) -> None:
    finite = np.isfinite(z)
    if finite.sum() >= 4 and x.shape[0] > 1 and x.shape[1] > 1:
        lo, hi = float(np.nanmin(z)), float(np.nanmax(z))
        levels = np.linspace(lo, hi if hi > lo else lo + 1.0, 12)
        filled = axis.contourf(x, y, z, levels=levels, cmap="viridis")
        axis.figure.colorbar(filled, ax=axis, label=label)
    else:
        mesh = axis.scatter(x.ravel(), y.ravel(), c=z.ravel(), cmap="viridis", s=60)
        axis.figure.colorbar(mesh, ax=axis, label=label)
    if margin is not None:
        _margin_line(axis, x, y, z, margin)


def _margin_line(axis: Axes, x: np.ndarray, y: np.ndarray, z: np.ndarray, margin: float) -> None:
    finite = np.isfinite(z)
    if finite.sum() >= 4 and x.shape[0] > 1 and x.shape[1] > 1:
        lo, hi = float(np.nanmin(z)), float(np.nanmax(z))
        if lo < margin < hi:
            filled = np.where(finite, z, hi)
            line = axis.contour(x, y, filled, levels=[margin], colors="k", linewidths=1.8,
                                linestyles="--")
            axis.clabel(line, fmt=f"margin {margin:g}", fontsize="x-small")


def plot_trade(trade: TradeStudy) -> Figure:
    """Moving mass against the minimum safety factor, coloured by efficiency, the Pareto
    front marked and labelled."""
    frame = trade.to_pandas()
    fig = Figure(figsize=(8.5, 5.0), layout="constrained")
    axis = fig.subplots()
    mass = frame["moving_mass_kg"].to_numpy(float)
    factor = frame["min_safety_factor"].to_numpy(float)
    eff = frame["mechanical_efficiency"].to_numpy(float)
    colour = np.where(np.isfinite(eff), eff, np.nan)
    shown = axis.scatter(mass, factor, c=colour, cmap="viridis", s=50, edgecolors="k",
                         linewidths=0.4)
    if np.any(np.isfinite(colour)):
        fig.colorbar(shown, ax=axis, label="mechanical efficiency [-]")
    pareto = frame["pareto"].to_numpy(bool)
    axis.plot(mass[pareto], factor[pareto], "o", ms=13, mfc="none", mec="C3", mew=1.5,
              label="Pareto front")
    for label, xm, yf, on in zip(frame.index, mass, factor, pareto, strict=True):
        if on or len(frame) <= 12:
            axis.annotate(str(label), (xm, yf), fontsize="x-small", xytext=(4, 4),
                          textcoords="offset points")
    axis.set_xlabel("moving mass: piston unit and stone [kg]")
    axis.set_ylabel("minimum safety factor [-]")
    if np.all(factor[np.isfinite(factor)] > 0) and np.isfinite(factor).any():
        ratio = np.nanmax(factor) / max(np.nanmin(factor), 1e-300)
        if math.isfinite(ratio) and ratio > 20:
            axis.set_yscale("log")
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best", fontsize="small")
    axis.set_title(wrap_to_width(trade.message, 7.5, 8.5), fontsize="small")
    return fig
