"""The figure of ``rotcyl range``: speed and set point, actuator and tank, distance.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`,
imported when a figure is drawn (never when the study runs).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from rotcyl.studies.range.result import RangeResult

_ACTUATOR_LABEL = {
    "actuator_supply_pressure": ("regulator set pressure [MPa]", 1e-6),
    "actuator_cutoff": ("cut-off angle [deg]", 180.0 / np.pi),
    "actuator_drive_torque": ("drive torque [N m]", 1.0),
}


def plot_range(run: RangeResult) -> Figure:
    """Vehicle speed with its set point and band; actuator and tank pressure; distance."""
    from rotcyl.output.plotting import Figure  # sets Matplotlib's config folder first

    s = run.series
    t = s["t"]
    fig = Figure(figsize=(7.5, 8.0), layout="constrained")
    top, mid, bottom = fig.subplots(3, 1, sharex=True)
    kmh = 3.6
    top.plot(t, s["vehicle_speed"] * kmh, color="C0", lw=1.0, label="vehicle speed")
    top.plot(t, s["set_vehicle_speed"] * kmh, color="k", ls="--", lw=0.9, label="set speed")
    band = run.tolerance * kmh
    top.fill_between(
        t,
        (s["set_vehicle_speed"] * kmh) - band,
        (s["set_vehicle_speed"] * kmh) + band,
        color="0.85",
        label=f"tolerance ±{band:.3g} km/h",
    )
    top.set_ylabel("speed [km/h]")
    top.set_title(f"Range ({run.method}): {run.distance / 1e3:.4g} km, stopped by {run.stop}")
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    units = []
    for name, (label, factor) in _ACTUATOR_LABEL.items():
        if name in s:
            mid.plot(t, s[name] * factor, color="C3", lw=1.0, label=label)
            units.append(label[label.index("[") :])
    mid.plot(t, s["p_supply"] * 1e-6, color="C1", lw=0.9, ls=":", label="supply pressure [MPa]")
    # the axis names the unit of each curve on it (one unit when the actuator is a pressure)
    shown = units if units and units != ["[MPa]"] else []
    mid.set_ylabel(f"actuator {', '.join(shown)}, supply [MPa]" if shown else "actuator, supply [MPa]")
    twin = mid.twinx()
    twin.plot(t, s["p_tank"] * 1e-6, color="C2", lw=1.2, label="tank pressure [MPa]")
    twin.set_ylabel("tank pressure [MPa]", color="C2")
    mid.grid(True, alpha=0.3)
    mid.legend(loc="upper right", fontsize="small")
    bottom.plot(t, s["distance"] * 1e-3, color="C4", lw=1.2)
    bottom.set_ylabel("distance [km]")
    bottom.set_xlabel("time [s]")
    bottom.grid(True, alpha=0.3)
    return fig
