"""Figures of a run: ``plot_*(result, ax=None) -> Figure``.

Figures are built with the object-oriented Matplotlib API (``matplotlib.figure.Figure``
on the Agg canvas): no pyplot state, no windows, nothing global. A line against time is
handed to Matplotlib reduced to what the figure's pixel columns show
(:func:`rotcyl.output.decimate.plot_line`). Before Matplotlib is
imported, :func:`matplotlib_config_dir` points ``MPLCONFIGDIR`` at a private folder when
the default one cannot be written (a read-only HOME), so that no run prints Matplotlib's
warnings about it. The figures of the air drive, of a comparison and of the modes study
are in :mod:`rotcyl.output.air_figures`, :mod:`rotcyl.studies.compare.figures` and
:mod:`rotcyl.studies.modes.figures`; they share this module's helpers.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.lazy_columns import transient  # noqa: E402
from rotcyl.output.decimate import plot_line  # noqa: E402
from rotcyl.output.figure_options import figure_path, saved_format  # noqa: E402
from rotcyl.output.sampled import Sampled  # noqa: E402


def new_axes(ax: Axes | None, nrows: int = 1) -> tuple[Figure, list[Axes]]:
    if ax is not None:
        return ax.figure, [ax]  # type: ignore[return-value]
    fig = Figure(figsize=(7.0, 2.6 + 1.9 * nrows), layout="constrained")
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


def run_label(result: Sampled) -> str:
    return {"rigid": "rotcyl Lagrange", "mbs": "rotcyl multibody"}.get(result.model, result.model)


#: A signal whose peak-to-peak range is at most this fraction of its scale (the larger of
#: its own largest |value| and the scale of its quantity) is drawn as constant [-]: 1e-9 is
#: above the round-off of the integrations (rtol 1e-10, 1e-16 per operation) and below
#: every physical variation the figures are for (the paper case's mbs speed ripple of
#: ~1e-9 rad/s at 20 rad/s is round-off and index-3 noise, not a motion).
FLAT_TOLERANCE = 1.0e-9
#: Half-height of the y range a constant signal is drawn on, as a fraction of the larger
#: of its level and its quantity's scale [-].
FLAT_HALF_RANGE = 0.01


def flat_range(
    axis: Axes, values: Sequence[np.ndarray], scale: float = 0.0, unit: str = ""
) -> str:
    """Draw constant signals on a sensible range instead of magnifying their round-off.

    When every finite value of ``values`` lies within a peak-to-peak range of at most
    :data:`FLAT_TOLERANCE` times max(largest |value|, ``scale``), the y range is set to
    the signals' level +- :data:`FLAT_HALF_RANGE` x max(|level|, ``scale``) (+-1 in the
    unit when both are zero).

    Parameters
    ----------
    axis : Axes
        The panel the signals are drawn on.
    values : sequence of ndarray
        The signals of the panel [any unit].
    scale : float
        Scale of the quantity [same unit], e.g. the largest reference value of a difference.
    unit : str
        Unit, for the note.

    Returns
    -------
    str
        ``"constant to 1e-09 of <ref> <unit>"`` when the signals are constant, else ``""``.
    """
    finite = [np.asarray(v, dtype=float) for v in values]
    finite = [v[np.isfinite(v)] for v in finite]
    finite = [v for v in finite if v.size]
    if not finite:
        return ""
    lo = min(float(v.min()) for v in finite)
    hi = max(float(v.max()) for v in finite)
    ref = max(abs(lo), abs(hi), abs(scale))
    if not hi - lo <= FLAT_TOLERANCE * ref:
        return ""
    level = 0.5 * (lo + hi)
    half = FLAT_HALF_RANGE * max(abs(level), abs(scale)) or 1.0
    axis.set_ylim(level - half, level + half)
    return f"constant to {FLAT_TOLERANCE:.0e} of {ref:.4g} {unit}".rstrip()


def _with_note(title: str, note: str) -> str:
    return f"{title} ({note})" if note else title


def plot_block_speed(
    results: Sampled | Sequence[Sampled],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Figure:
    """Angular velocity of the functional block against time (the paper's Fig. 9)."""
    runs = list(results) if isinstance(results, Sequence) else [results]
    names = list(labels) if labels is not None else [run_label(res) for res in runs]
    fig, (axis,) = new_axes(ax)
    for res, name, style in zip(runs, names, ("-", "--", ":", "-."), strict=False):
        plot_line(axis, res.t, res["omega_block"], style, label=name)
    axis.set_xlabel("time [s]")
    axis.set_ylabel("block angular velocity [rad/s]")
    axis.ticklabel_format(useOffset=False, axis="y")
    note = flat_range(axis, [res["omega_block"] for res in runs], unit="rad/s")
    axis.set_title(_with_note("Functional block", note))
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best")
    return fig


#: A run of more than this many block revolutions draws its piston velocity over the last
#: :data:`SHOWN_REVOLUTIONS` only: drawn whole, thousands of cycles fill the panel solid.
MAX_DRAWN_REVOLUTIONS = 10
#: Revolutions at the end of a long run that the piston-velocity figure shows.
SHOWN_REVOLUTIONS = 3


def last_revolutions(result: Sampled, count: float) -> tuple[np.ndarray, float]:
    """Mask of the samples within ``count`` revolutions of the end, and the run's revolutions.

    The mask starts after the last sample whose block angle is more than ``count`` x 2 pi
    from the final one, so it holds for either direction of rotation.
    """
    phi = np.asarray(result["phi_block"], dtype=float)
    revolutions = float(np.max(np.abs(phi - phi[0]))) / (2.0 * np.pi)
    far = np.flatnonzero(np.abs(phi - phi[-1]) > count * 2.0 * np.pi)
    mask = np.zeros(phi.size, dtype=bool)
    mask[(far[-1] + 1 if far.size else 0) :] = True
    return mask, revolutions


def plot_piston_velocity(result: Sampled, ax: Axes | None = None) -> Figure:
    """Ground-frame velocity of the piston unit's centre of mass, x and z (Figs. 10-11).

    A run of more than :data:`MAX_DRAWN_REVOLUTIONS` block revolutions (a run-up, a long
    run) is drawn over its last :data:`SHOWN_REVOLUTIONS` revolutions, as the title says.
    """
    fig, (axis,) = new_axes(ax)
    shown, revolutions = last_revolutions(result, SHOWN_REVOLUTIONS)
    title = f"Piston unit ({run_label(result)})"
    if revolutions <= MAX_DRAWN_REVOLUTIONS:
        shown[:] = True
    else:
        title += f", last {SHOWN_REVOLUTIONS} of {revolutions:.4g} revolutions"
    plot_line(axis, result.t[shown], result["piston_vx"][shown], label="$v_x$")
    plot_line(axis, result.t[shown], result["piston_vz"][shown], label="$v_z$")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("piston velocity [m/s]")
    axis.set_title(title)
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper right")
    return fig


def plot_output_speeds(result: Sampled, ax: Axes | None = None) -> Figure:
    """Angular velocities of output 1 (gearbox) and output 2 (plain shaft) (Fig. 12)."""
    fig, (axis,) = new_axes(ax)
    plot_line(axis, result.t, result["omega_out1"], label="output 1 (gearbox)")
    plot_line(axis, result.t, result["omega_out2"], label="output 2 (block shaft)")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("angular velocity [rad/s]")
    axis.set_title(f"Outputs ({run_label(result)})")
    top = float(np.max(result["omega_out2"]))
    axis.set_ylim(0.0, 1.15 * max(top, float(np.max(result["omega_out1"])), 1e-9))
    axis.grid(True, alpha=0.3)
    axis.legend(loc="lower right")
    return fig


def plot_switchboard(result: Sampled) -> Figure:
    """Switchboard (turning block) speed: mean and swing in time, and its ripple over angle (Fig. 13)."""
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1)
    w = result["omega_block"]
    mean, amp = float(np.mean(w)), 0.5 * float(np.ptp(w))
    plot_line(top, result.t, w, label="switchboard")
    top.axhline(mean, color="k", lw=0.8, ls="--", label=f"mean {mean:.4f} rad/s")
    top.axhspan(
        mean - amp,
        mean + amp,
        color="C0",
        alpha=0.12,
        label=f"amplitude (half pk-pk) {amp:.3g} rad/s",
    )
    top.set_xlabel("time [s]")
    top.set_ylabel("angular velocity [rad/s]")
    top.ticklabel_format(useOffset=False, axis="y")
    note = flat_range(top, [w], unit="rad/s")
    top.set_title(_with_note(f"Switchboard ({run_label(result)})", note))
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    angle = np.degrees(np.mod(result["phi_block"], 2 * np.pi))
    order = np.argsort(angle)
    bottom.plot(angle[order], (w - mean)[order], ".", ms=1.5)
    bottom.set_xlabel("block angle [deg]")
    bottom.set_ylabel("speed - mean [rad/s]")
    bottom.set_title(flat_range(bottom, [w - mean], abs(mean), "rad/s"), fontsize="medium")
    bottom.set_xlim(0, 360)
    bottom.grid(True, alpha=0.3)
    return fig


#: The energy columns of the energy figure and of the balance E_k + E_p + E_d - W.
ENERGY_COLUMNS = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")


def plot_energy(result: Sampled) -> Figure:
    """Energy bookkeeping: the energy terms, and the balance residual over time."""
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    c = result.columns
    for key, label in (
        ("energy_kinetic", "kinetic"),
        ("energy_potential", "potential"),
        ("energy_dissipated", "dissipated"),
        ("work_external", "external work"),
    ):
        plot_line(top, result.t, c[key], label=label)
    top.set_ylabel("energy [J]")
    terms = [c[k] for k in ENERGY_COLUMNS]
    note = flat_range(top, terms, unit="J")
    top.set_title(_with_note(f"Energy ({run_label(result)})", note))
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    total = (
        c["energy_kinetic"] + c["energy_potential"] + c["energy_dissipated"] - c["work_external"]
    )
    plot_line(bottom, result.t, total - total[0], color="C3")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("$E_k+E_p+E_d-W-E_0$ [J]")
    # the balance residual is round-off on the scale of the energies that flowed
    scale = max(float(np.max(np.abs(v))) for v in terms)
    note = flat_range(bottom, [total - total[0]], scale, "J")
    bottom.set_title(_with_note("Energy balance residual", note), fontsize="medium")
    bottom.grid(True, alpha=0.3)
    return fig

def plot_shaking(result: Sampled) -> Figure:
    """Shaking force components and moment against the block angle over the last
    revolution (the whole run if it is shorter)."""
    fig = Figure(figsize=(8.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1, sharex=True)
    phi = np.degrees(np.asarray(result["phi_block"], dtype=float))
    last = np.abs(result["phi_block"] - result["phi_block"][-1]) <= 2.0 * np.pi
    for axis, names, unit in (
        (top, ("shaking_force_x", "shaking_force_z"), "N"),
        (bottom, ("shaking_moment",), "N m"),
    ):
        for name, color in zip(names, ("C0", "C3"), strict=False):
            values = np.asarray(result[name], dtype=float)
            axis.plot(phi[last], values[last], color=color, lw=1.4, label=name)
        axis.set_ylabel(f"[{unit}]")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    top.set_title("Shaking force BY the frame ON the engine, last revolution")
    bottom.set_title("Shaking moment about O, +phi sense")
    bottom.set_xlabel("block angle [deg]")
    return fig


#: Average width of a character of Matplotlib's default font (DejaVu Sans), as a fraction
#: of the font size, with some margin (measured 0.52 to 0.56 on rotcyl's labels).
CHARACTER_WIDTH = 0.6


def wrap_to_width(text: str, width_in: float, fontsize_pt: float = 10.0) -> str:
    """``text`` broken into lines that fit ``width_in`` inches at ``fontsize_pt`` points.

    For titles and labels whose text is not known in advance (a result's message, a metric
    name with its unit): they wrap instead of running off their figure.
    """
    import textwrap

    chars = max(10, int(width_in * 72.0 / (CHARACTER_WIDTH * fontsize_pt)))
    return "\n".join(textwrap.wrap(text, chars, break_on_hyphens=False)) or text


def save(fig: Figure, path: Path, dpi: int | None = None) -> Path:
    """Save a figure and release it; returns the file written.

    The format and resolution are those of :func:`rotcyl.output.figure_options.figure_options`
    (PNG at 120 dpi outside it): ``x.png`` is written as ``x.svg`` or ``x.pdf`` in those
    formats. ``dpi`` overrides the resolution.
    """
    fmt, default_dpi = saved_format()
    target = figure_path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    # no date in SVG and PDF files, so that the same figure gives the same bytes
    metadata = {"svg": {"Date": None}, "pdf": {"CreationDate": None}}.get(fmt)
    fig.savefig(target, dpi=dpi or default_dpi, format=fmt, metadata=metadata)
    fig.clear()
    return target


def save_all(figures: dict[str, Figure], folder: Path) -> list[Path]:
    """Save each figure as ``folder / name`` (see :func:`save`); returns the paths."""
    return [save(fig, folder / name) for name, fig in figures.items()]


def write_run_figures(result: Sampled, folder: Path) -> list[Path]:
    """The standard figures of one run into ``folder``; returns their paths."""
    makers: dict[str, Callable[[Sampled], Figure]] = {
        "block_speed.png": plot_block_speed,
        "piston_velocity.png": plot_piston_velocity,
        "output_speeds.png": plot_output_speeds,
        "switchboard.png": plot_switchboard,
        "energy.png": plot_energy,
        "mechanism.png": plot_initial_mechanism,
    }
    if "shaking_force_x" in result.columns:

        makers["shaking.png"] = plot_shaking
    # one figure at a time, each keeping none of the (lazy) columns it read
    paths = []
    for name, make in makers.items():
        with transient(result.columns):
            figure = make(result)
        paths.append(save(figure, folder / name))
    return paths


def plot_initial_mechanism(result: Sampled) -> Figure:
    """The mechanism to scale at the run's first block angle, chambers shaded by their
    pressures for a compressed-air run (:func:`rotcyl.output.mechanism.plot_mechanism`)."""
    from rotcyl.output.mechanism import plot_mechanism

    columns = result.columns
    pressures = None
    if "p1" in columns and "p2" in columns:
        pressures = (float(columns["p1"][0]), float(columns["p2"][0]))
    return plot_mechanism(result.config, float(columns["phi_block"][0]), pressures=pressures)


def plot_columns(result: Sampled, columns: Sequence[str]) -> Figure:
    """Each of ``columns`` against time, one panel per unit, labelled with its unit."""
    from rotcyl.columns import column_info

    groups: dict[str, list[str]] = {}
    for name in columns:
        info = column_info(name)
        groups.setdefault(info.unit if info is not None else "", []).append(name)
    fig, axes = new_axes(None, nrows=len(groups))
    for ax, (unit, names) in zip(axes, groups.items(), strict=True):
        for name in names:
            plot_line(ax, result.t, result[name], label=name)
        ax.set_ylabel(f"[{unit}]" if unit else "")
        ax.legend(loc="best", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{run_label(result)} run", fontsize="medium")
    return fig
