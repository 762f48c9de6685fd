"""The figure of a state-space model: its poles and its Bode diagram (Matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from rotcyl.export.state_space import Linearisation

#: Outputs drawn in the Bode diagram (those the model has).
BODE_OUTPUTS = ("omega_block", "omega_out2", "torque_out2_shaft")


def _frequencies(lin: Linearisation) -> np.ndarray:
    """Angular frequencies [rad/s] spanning the poles (or the speed) by a decade each side."""
    mags = np.abs(lin.eigenvalues)
    mags = mags[mags > 1e-9 * max(1.0, float(mags.max(initial=0.0)))]
    low = float(mags.min()) if mags.size else max(abs(lin.speed), 1.0)
    high = float(mags.max()) if mags.size else max(abs(lin.speed), 1.0)
    return np.logspace(np.log10(low) - 1.0, np.log10(high) + 1.0, 600)


def plot_state_space(lin: Linearisation) -> Figure:
    """Poles in the complex plane; gain and phase from ``output2_torque``."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(11, 4.5), layout="constrained")
    poles, gain, phase = fig.subplot_mosaic(
        [["p", "g"], ["p", "f"]], width_ratios=[1, 1.6]
    ).values()
    lam = lin.eigenvalues
    poles.scatter(lam.real, lam.imag / (2 * np.pi), marker="x", color="C3")
    poles.axvline(0.0, color="0.6", lw=0.8)
    # undamped poles sit on the axis: keep a width of 1e-3 of the largest |lambda|
    reach = max(float(np.max(np.abs(lam.real), initial=0.0)), 1e-3 * float(np.max(np.abs(lam))))
    poles.set_xlim(-1.2 * reach, 1.2 * reach) if reach > 0 else None
    poles.set_xlabel("Re λ [1/s]")
    poles.set_ylabel("Im λ / 2π [Hz]")
    poles.set_title(f"poles at {lin.speed:g} rad/s")
    w = _frequencies(lin)
    response = lin.frequency_response(w, "output2_torque")
    for name in BODE_OUTPUTS:
        if name not in lin.outputs:
            continue
        i = lin.outputs.index(name)
        unit = lin.output_units[i]
        g = np.abs(response[i])
        gain.loglog(w / (2 * np.pi), np.where(g > 0, g, np.nan), label=f"{name} [{unit}/(N m)]")
        phase.semilogx(w / (2 * np.pi), np.degrees(np.unwrap(np.angle(response[i]))))
    gain.set_ylabel("gain")
    gain.set_title("from load.output2_torque (the load on output 2)")
    gain.legend(fontsize=8)
    phase.set_ylabel("phase [deg]")
    phase.set_xlabel("frequency [Hz]")
    return fig


def write_state_space_figure(lin: Linearisation, path: Path) -> None:
    """Draw :func:`plot_state_space` into ``path`` (PNG, or the format of
    :func:`rotcyl.output.figure_options.figure_options`)."""
    from rotcyl.output.plotting import save

    save(plot_state_space(lin), path)
