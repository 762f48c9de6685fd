"""Figures of the slider-crank comparison: side force, friction, shaking orders, inertia and torque.

Each takes the :class:`~rotcyl.studies.slider_crank.study.SliderCrankComparison` and draws
from its columns and summary; nothing is computed again.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.studies.slider_crank.study import SliderCrankComparison

_SLIDER, _TUSI = "C0", "C3"


def plot_side_force(cmp: SliderCrankComparison) -> Figure:
    """Piston side force against angle: the slider-crank's wall force and its gas part
    -F tan(beta), the Tusi piston unit's lateral load and its cylinder guide's share."""
    c = cmp.columns
    deg = c["angle_deg"]
    fig = Figure(figsize=(7.5, 4.4), layout="constrained")
    ax = fig.subplots()
    lam = cmp.slider.rod_ratio
    ax.plot(
        deg,
        c["slider_side_force"],
        color=_SLIDER,
        lw=1.5,
        label=f"slider-crank wall, lambda {lam:.3g}",
    )
    ax.plot(
        deg,
        c["slider_side_force_gas"],
        color=_SLIDER,
        lw=1.0,
        ls="--",
        label="slider-crank gas part -F tan(beta)",
    )
    ax.plot(
        deg,
        c["tusi_piston_lateral"],
        color=_TUSI,
        lw=1.5,
        label="Tusi piston unit, lateral (guide + pin)",
    )
    ax.plot(
        deg,
        c["tusi_guide_piston_normal"],
        color=_TUSI,
        lw=1.0,
        ls=":",
        label=f"Tusi cylinder guide ({cmp.split} split)",
    )
    ax.axhline(0.0, color="k", lw=0.6)
    ax.set_xlim(0.0, 360.0)
    ax.set_xlabel("crank angle theta = block angle phi [deg]")
    ax.set_ylabel("force across the cylinder axis [N]")
    ax.set_title(f"Piston side force at {cmp.speed:.4g} rad/s")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    return fig


def plot_friction(cmp: SliderCrankComparison) -> Figure:
    """Mean friction loss of each couple of both engines [W]."""
    s = cmp.results["slider_crank"]["power_loss"]
    t = cmp.results["tusi"]["power_loss"]
    names = [f"slider: {k}" for k in s] + [f"Tusi: {k}" for k in t]
    values = list(s.values()) + list(t.values())
    colours = [_SLIDER] * len(s) + [_TUSI] * len(t)
    fig = Figure(figsize=(7.5, 4.4), layout="constrained")
    ax = fig.subplots()
    ax.barh(np.arange(len(values)), values, color=colours)
    ax.set_yticks(np.arange(len(values)), names)
    ax.invert_yaxis()
    ax.set_xlabel("mean friction loss over a revolution [W]")
    ax.set_title("Friction loss per couple (same coefficients)")
    ax.grid(True, axis="x", alpha=0.3)
    return fig


def plot_shaking_orders(cmp: SliderCrankComparison) -> Figure:
    """Shaking force amplitude by harmonic order of the output revolution."""
    s = np.asarray(cmp.results["slider_crank"]["shaking_orders"][1:])
    t = np.asarray(cmp.results["tusi"]["shaking_orders"][1:])
    k = np.arange(1, s.size + 1)
    fig = Figure(figsize=(7.0, 4.2), layout="constrained")
    ax = fig.subplots()
    ax.bar(k - 0.2, s, width=0.4, color=_SLIDER, label="slider-crank")
    ax.bar(k + 0.2, t, width=0.4, color=_TUSI, label="Tusi")
    ax.set_xticks(k)
    ax.set_xlabel("order (per revolution of the output shaft)")
    ax.set_ylabel("shaking force amplitude [N]")
    ax.set_title("Shaking force on the frame by order")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize="small")
    return fig


def plot_inertia_torque(cmp: SliderCrankComparison) -> Figure:
    """Reduced moment of inertia and the delivered torque of both engines against angle."""
    c = cmp.columns
    deg = c["angle_deg"]
    fig = Figure(figsize=(7.5, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    top.plot(deg, c["slider_reduced_inertia"], color=_SLIDER, label="slider-crank")
    top.plot(deg, c["tusi_reduced_inertia"], color=_TUSI, label="Tusi")
    top.set_ylabel("reduced inertia J [kg m^2]")
    top.grid(True, alpha=0.3)
    top.legend(fontsize="small")
    bottom.plot(deg, c["slider_shaft_torque"], color=_SLIDER, label="slider-crank")
    bottom.plot(deg, c["tusi_shaft_torque"], color=_TUSI, label="Tusi")
    bottom.axhline(0.0, color="k", lw=0.6)
    bottom.set_ylabel("delivered torque [N m]")
    bottom.set_xlabel("crank angle theta = block angle phi [deg]")
    bottom.set_xlim(0.0, 360.0)
    bottom.grid(True, alpha=0.3)
    top.set_title(f"Reduced inertia and torque at a constant {cmp.speed:.4g} rad/s")
    return fig


def figures(cmp: SliderCrankComparison) -> dict[str, Figure]:
    """The comparison's figures by file name (without ``.png``)."""
    return {
        "side_force": plot_side_force(cmp),
        "friction_loss": plot_friction(cmp),
        "shaking_orders": plot_shaking_orders(cmp),
        "inertia_torque": plot_inertia_torque(cmp),
    }
