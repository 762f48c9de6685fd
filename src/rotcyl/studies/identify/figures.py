"""The figures of an identification: each record's fit, the correlation matrix, the profile.

Object-oriented Matplotlib (``Figure`` on the Agg canvas, no pyplot state), imported when a
figure is drawn (:func:`_new_figure`), as the figure modules of :mod:`rotcyl.output`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # pragma: no cover
    from matplotlib.figure import Figure

    from rotcyl.studies.identify.keys import FitParameter
    from rotcyl.studies.identify.profile import Profile
    from rotcyl.studies.identify.result import Identification

#: Display scale and unit of the channels shown in other than SI units.
_DISPLAY = {"Pa": (1e-5, "bar"), "kg/s": (1e3, "g/s")}
_X_LABEL = {"t": "time [s]", "speed": "block speed [rad/s]", "angle": "angle from TDC [deg]"}


def _new_figure(**kwargs: Any) -> Figure:
    from rotcyl.output.mplconfig import matplotlib_config_dir

    matplotlib_config_dir()  # before Matplotlib is imported
    from matplotlib.figure import Figure

    return Figure(layout="constrained", **kwargs)


def plot_record(ident: Identification, name: str) -> Figure:
    """One record: measured points, the model at the start and at the estimate, residuals."""
    rec = next((r for r in ident.records if r.name == name), None)
    if rec is None:
        raise ValueError(
            f"plot({name!r}): no such record; allowed: {', '.join(r.name for r in ident.records)}"
        )
    channels = [c for c in ident.channels() if c.record == name]
    fig = _new_figure(figsize=(7.5, 2.2 + 2.6 * len(channels)))
    axes = np.atleast_1d(
        fig.subplots(2 * len(channels), 1, sharex=True, height_ratios=[3, 1.3] * len(channels))
    )
    x = np.degrees(rec.x) if rec.x_name == "angle" else rec.x
    for k, ch in enumerate(channels):
        factor, unit = _DISPLAY.get(ch.unit, (1.0, ch.unit))
        top, bottom = axes[2 * k], axes[2 * k + 1]
        xs = x[ch.index]
        top.plot(xs, ch.measured * factor, ".", color="C3", ms=3, label="measured")
        top.plot(xs, ch.initial * factor, "--", color="0.5", lw=1.0, label="model at the start")
        top.plot(xs, ch.fitted * factor, "-", color="C0", lw=1.3, label="model at the estimate")
        label = (
            "phi_block - phi_block(0)"
            if ch.name == "phi_block" and rec.kind == "coastdown"
            else ch.name
        )
        top.set_ylabel(f"{label} [{unit}]")
        top.grid(True, alpha=0.3)
        top.legend(loc="best", fontsize="small")
        bottom.plot(xs, ch.residual * factor, ".", color="C0", ms=3)
        band = float(np.median(ch.sigma)) * factor
        bottom.axhspan(-2 * band, 2 * band, color="C0", alpha=0.12, lw=0, label="±2 sigma")
        bottom.axhline(0.0, color="0.3", lw=0.8)
        bottom.set_ylabel(f"residual [{unit}]")
        bottom.grid(True, alpha=0.3)
        bottom.legend(loc="upper right", fontsize="x-small")
    axes[-1].set_xlabel(_X_LABEL[rec.x_name])
    axes[0].set_title(f"record {rec.name} ({rec.kind})", fontsize="medium")
    return fig


def plot_correlation(ident: Identification) -> Figure:
    """The correlation matrix of the estimates, each cell annotated."""
    corr = ident.uncertainty.correlation
    keys = ident.keys
    p = len(keys)
    fig = _new_figure(figsize=(2.5 + 0.9 * p, 1.8 + 0.8 * p))
    ax = fig.subplots()
    image = ax.imshow(np.nan_to_num(corr, nan=0.0), vmin=-1.0, vmax=1.0, cmap="RdBu_r")
    for i in range(p):
        for j in range(p):
            value = corr[i, j]
            text = "n/a" if not np.isfinite(value) else f"{value:+.3f}"
            dark = np.isfinite(value) and abs(value) > 0.6
            ax.text(
                j,
                i,
                text,
                ha="center",
                va="center",
                fontsize="small",
                color="white" if dark else "black",
            )
    ax.set_xticks(range(p), keys, rotation=35, ha="right", fontsize="small")
    ax.set_yticks(range(p), keys, fontsize="small")
    fig.colorbar(image, ax=ax, label="correlation [-]")
    cond = ident.uncertainty.condition_number
    ax.set_title(f"correlation of the estimates\n(condition number {cond:.3g})", fontsize="medium")
    return fig


def plot_profile(profile: Profile, params: Sequence[FitParameter]) -> Figure:
    """Δ of the profile against the held value, with the threshold and the interval."""
    unit = next((p.unit for p in params if p.key == profile.key), "")
    fig = _new_figure(figsize=(6.5, 4.2))
    ax = fig.subplots()
    ax.plot(profile.values, profile.delta, "o-", color="C0", ms=4, label="profile")
    ax.axhline(profile.threshold, color="C3", lw=1.0, ls="--", label="95 % threshold")
    for bound in (profile.lower, profile.upper):
        if np.isfinite(bound):
            ax.axvline(bound, color="C3", lw=0.8, alpha=0.6)
    ax.set_xlabel(f"{profile.key} [{unit}]")
    ax.set_ylabel("(S - S_min) / s^2 [-]")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="small")
    ax.set_title(f"profile of {profile.key}", fontsize="medium")
    return fig
