"""Figures of a run: ``plot_*(result, ax=None) -> Figure``.

Figures are built with the object-oriented Matplotlib API (``matplotlib.figure.Figure``
on the Agg canvas): no pyplot state, no windows, nothing global. Before Matplotlib is
imported, :func:`matplotlib_config_dir` points ``MPLCONFIGDIR`` at a private folder when
the default one cannot be written (a read-only HOME), so that no run prints Matplotlib's
warnings about it.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import Any

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.results import SimulationResult  # noqa: E402


def _axes(ax: Axes | None, nrows: int = 1) -> tuple[Figure, list[Axes]]:
    if ax is not None:
        return ax.figure, [ax]  # type: ignore[return-value]
    fig = Figure(figsize=(7.0, 2.6 + 1.9 * nrows), layout="constrained")
    axes = fig.subplots(nrows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, list(axes)


def _label(result: SimulationResult) -> str:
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


def _flat_range(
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
    results: SimulationResult | Sequence[SimulationResult],
    ax: Axes | None = None,
    labels: Sequence[str] | None = None,
) -> Figure:
    """Angular velocity of the functional block against time (the paper's Fig. 9)."""
    runs = [results] if isinstance(results, SimulationResult) else list(results)
    names = list(labels) if labels is not None else [_label(res) for res in runs]
    fig, (axis,) = _axes(ax)
    for res, name, style in zip(runs, names, ("-", "--", ":", "-."), strict=False):
        axis.plot(res.t, res["omega_block"], style, label=name)
    axis.set_xlabel("time [s]")
    axis.set_ylabel("block angular velocity [rad/s]")
    axis.ticklabel_format(useOffset=False, axis="y")
    note = _flat_range(axis, [res["omega_block"] for res in runs], unit="rad/s")
    axis.set_title(_with_note("Functional block", note))
    axis.grid(True, alpha=0.3)
    axis.legend(loc="best")
    return fig


#: A run of more than this many block revolutions draws its piston velocity over the last
#: :data:`SHOWN_REVOLUTIONS` only: drawn whole, thousands of cycles fill the panel solid.
MAX_DRAWN_REVOLUTIONS = 10
#: Revolutions at the end of a long run that the piston-velocity figure shows.
SHOWN_REVOLUTIONS = 3


def _last_revolutions(result: SimulationResult, count: float) -> tuple[np.ndarray, float]:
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


def plot_piston_velocity(result: SimulationResult, ax: Axes | None = None) -> Figure:
    """Ground-frame velocity of the piston unit's centre of mass, x and z (Figs. 10-11).

    A run of more than :data:`MAX_DRAWN_REVOLUTIONS` block revolutions (a run-up, a long
    run) is drawn over its last :data:`SHOWN_REVOLUTIONS` revolutions, as the title says.
    """
    fig, (axis,) = _axes(ax)
    shown, revolutions = _last_revolutions(result, SHOWN_REVOLUTIONS)
    title = f"Piston unit ({_label(result)})"
    if revolutions <= MAX_DRAWN_REVOLUTIONS:
        shown[:] = True
    else:
        title += f", last {SHOWN_REVOLUTIONS} of {revolutions:.4g} revolutions"
    axis.plot(result.t[shown], result["piston_vx"][shown], label="$v_x$")
    axis.plot(result.t[shown], result["piston_vz"][shown], label="$v_z$")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("piston velocity [m/s]")
    axis.set_title(title)
    axis.grid(True, alpha=0.3)
    axis.legend(loc="upper right")
    return fig


def plot_output_speeds(result: SimulationResult, ax: Axes | None = None) -> Figure:
    """Angular velocities of output 1 (gearbox) and output 2 (plain shaft) (Fig. 12)."""
    fig, (axis,) = _axes(ax)
    axis.plot(result.t, result["omega_out1"], label="output 1 (gearbox)")
    axis.plot(result.t, result["omega_out2"], label="output 2 (block shaft)")
    axis.set_xlabel("time [s]")
    axis.set_ylabel("angular velocity [rad/s]")
    axis.set_title(f"Outputs ({_label(result)})")
    top = float(np.max(result["omega_out2"]))
    axis.set_ylim(0.0, 1.15 * max(top, float(np.max(result["omega_out1"])), 1e-9))
    axis.grid(True, alpha=0.3)
    axis.legend(loc="lower right")
    return fig


def plot_switchboard(result: SimulationResult) -> Figure:
    """Switchboard (turning block) speed: mean and swing in time, and its ripple over angle (Fig. 13)."""
    fig = Figure(figsize=(7.0, 6.0), layout="constrained")
    top, bottom = fig.subplots(2, 1)
    w = result["omega_block"]
    mean, amp = float(np.mean(w)), 0.5 * float(np.ptp(w))
    top.plot(result.t, w, label="switchboard")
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
    note = _flat_range(top, [w], unit="rad/s")
    top.set_title(_with_note(f"Switchboard ({_label(result)})", note))
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    angle = np.degrees(np.mod(result["phi_block"], 2 * np.pi))
    order = np.argsort(angle)
    bottom.plot(angle[order], (w - mean)[order], ".", ms=1.5)
    bottom.set_xlabel("block angle [deg]")
    bottom.set_ylabel("speed - mean [rad/s]")
    bottom.set_title(_flat_range(bottom, [w - mean], abs(mean), "rad/s"), fontsize="medium")
    bottom.set_xlim(0, 360)
    bottom.grid(True, alpha=0.3)
    return fig


#: The energy columns of the energy figure and of the balance E_k + E_p + E_d - W.
ENERGY_COLUMNS = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")


def plot_energy(result: SimulationResult) -> Figure:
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
        top.plot(result.t, c[key], label=label)
    top.set_ylabel("energy [J]")
    terms = [c[k] for k in ENERGY_COLUMNS]
    note = _flat_range(top, terms, unit="J")
    top.set_title(_with_note(f"Energy ({_label(result)})", note))
    top.grid(True, alpha=0.3)
    top.legend(loc="best", fontsize="small")
    total = (
        c["energy_kinetic"] + c["energy_potential"] + c["energy_dissipated"] - c["work_external"]
    )
    bottom.plot(result.t, total - total[0], color="C3")
    bottom.set_xlabel("time [s]")
    bottom.set_ylabel("$E_k+E_p+E_d-W-E_0$ [J]")
    # the balance residual is round-off on the scale of the energies that flowed
    scale = max(float(np.max(np.abs(v))) for v in terms)
    note = _flat_range(bottom, [total - total[0]], scale, "J")
    bottom.set_title(_with_note("Energy balance residual", note), fontsize="medium")
    bottom.grid(True, alpha=0.3)
    return fig


def save(fig: Figure, path: Path, dpi: int = 120) -> None:
    """Save a figure (PNG) and release it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    fig.clear()


def save_all(figures: dict[str, Figure], folder: Path) -> list[Path]:
    """Save each figure as ``folder / name`` (see :func:`save`); returns the paths."""
    paths = []
    for name, fig in figures.items():
        save(fig, folder / name)
        paths.append(folder / name)
    return paths


def write_run_figures(result: SimulationResult, folder: Path) -> list[Path]:
    """The standard figures of one run into ``folder``; returns their paths."""
    figures = {
        "block_speed.png": plot_block_speed(result),
        "piston_velocity.png": plot_piston_velocity(result),
        "output_speeds.png": plot_output_speeds(result),
        "switchboard.png": plot_switchboard(result),
        "energy.png": plot_energy(result),
    }
    return save_all(figures, folder)


# --------------------------------------------------------------------------- compressed-air drive


def _last_revolution(result: SimulationResult) -> np.ndarray:
    """Mask of the samples of the last full block revolution (all samples if there is none)."""
    phi = result["phi_block"]
    last = phi >= phi[-1] - 2.0 * np.pi
    if phi[-1] - phi[0] < 2.0 * np.pi or np.count_nonzero(last) < 2:
        return np.ones_like(phi, dtype=bool)
    return last


def _last_revolution_columns(result: SimulationResult, names: Sequence[str]) -> list[np.ndarray]:
    """``names`` over the last full revolution: its dense samples from the solver when the
    run kept them (``PneumaticResult.last_revolution``, whose entry 0 is the restart sample
    before the revolution), else the output samples of that revolution."""
    dense = getattr(result, "last_revolution", None)
    if dense is not None:
        return [np.asarray(dense[n])[1:] for n in names]
    last = _last_revolution(result)
    return [np.asarray(result[n])[last] for n in names]


def plot_pv_diagram(result: SimulationResult) -> Figure:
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


def plot_torque_angle(result: SimulationResult) -> Figure:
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


def write_pneumatic_figures(result: SimulationResult, folder: Path) -> list[Path]:
    """The figures of a compressed-air run: ``pv_diagram.png`` and ``torque_angle.png``.

    Speed against time is ``block_speed.png`` of :func:`write_run_figures`.
    """
    figures = {
        "pv_diagram.png": plot_pv_diagram(result),
        "torque_angle.png": plot_torque_angle(result),
    }
    return save_all(figures, folder)


# --------------------------------------------------------------------------- model comparison

#: Legend name, axis label, quantity and unit of the columns the comparison figures show.
_COLUMN_LABELS: dict[str, tuple[str, str, str, str]] = {
    "omega_block": ("block", "block speed", "angular velocity", "rad/s"),
    "omega_crank": ("crank", "crank speed", "angular velocity", "rad/s"),
    "omega_out1": ("output 1", "output 1 speed", "angular velocity", "rad/s"),
    "omega_out2": ("output 2", "output 2 speed", "angular velocity", "rad/s"),
    "piston_vx": ("piston $v_x$", "piston $v_x$", "velocity", "m/s"),
    "piston_vz": ("piston $v_z$", "piston $v_z$", "velocity", "m/s"),
    "energy_kinetic": ("kinetic", "kinetic energy", "energy", "J"),
    "energy_potential": ("potential", "potential energy", "energy", "J"),
    "energy_dissipated": ("dissipated", "dissipated energy", "energy", "J"),
    "work_external": ("external work", "external work", "energy", "J"),
}

#: Line style, width and opacity of the first, second and third run of an overlay: the
#: reference wide and pale, the others thin on top of it, so that both stay visible.
_STYLES: tuple[tuple[str, float, float], ...] = (
    ("-", 3.0, 0.45),
    ("--", 1.3, 1.0),
    (":", 1.3, 1.0),
)


def _column_info(column: str) -> tuple[str, str, str, str]:
    return _COLUMN_LABELS.get(column, (column, column, column, ""))


def _quantity_scale(runs: Sequence[SimulationResult], column: str) -> float:
    """Largest |value| over the runs of every known column of ``column``'s quantity and unit.

    The scale a constant or a difference is measured against: e.g. the largest of all
    energies for an energy, so that zero dissipated energy beside a kinetic energy of 1.6 kJ
    is drawn on the kJ scale.
    """
    _, _, quantity, unit = _column_info(column)
    same = [c for c, info in _COLUMN_LABELS.items() if info[2:] == (quantity, unit)]
    same = same or [column]
    values = [
        float(np.max(np.abs(res[c])))
        for res in runs
        for c in same
        if c in res.columns and np.size(res[c]) and np.all(np.isfinite(res[c]))
    ]
    return max(values, default=0.0)


def _column_name(column: str) -> str:
    return _column_info(column)[0]


def _panel_columns(panel: str | Sequence[str]) -> list[str]:
    return [panel] if isinstance(panel, str) else list(panel)


def _panel_label(columns: list[str], prefix: str = "") -> str:
    """y label of a panel: ``name [unit]`` for one column, ``quantity [unit]`` for several."""
    _, label, quantity, unit = _column_info(columns[0])
    text = label if len(columns) == 1 else quantity
    return f"{prefix}{text} [{unit}]" if unit else prefix + text


def plot_overlay(
    results: Sequence[SimulationResult],
    panels: Sequence[str | Sequence[str]],
    title: str | None = None,
) -> Figure:
    """Signals of several runs drawn over each other, one panel per entry of ``panels``.

    Parameters
    ----------
    results : sequence of SimulationResult
        Runs on any time grids; the first (the reference) is drawn wide and pale, the next
        dashed on top of it, then dotted.
    panels : sequence of str or sequence of str
        Each entry is one panel: a column name, or several columns of one unit.
    title : str, optional
        Figure title; default the models' names.

    Returns
    -------
    Figure
        One panel per entry, sharing the time axis [s].
    """
    runs = list(results)
    fig, axes = _axes(None, nrows=len(panels))
    for axis, panel in zip(axes, panels, strict=True):
        columns = _panel_columns(panel)
        for j, column in enumerate(columns):
            for res, (style, width, alpha) in zip(runs, _STYLES, strict=False):
                label = _label(res)
                if len(columns) > 1:
                    label = f"{_column_name(column)} ({label})"
                axis.plot(
                    res.t, res[column], style, lw=width, alpha=alpha, color=f"C{j}", label=label
                )
        axis.set_ylabel(_panel_label(columns))
        axis.ticklabel_format(useOffset=False, axis="y")
        note = _flat_range(
            axis,
            [res[column] for res in runs for column in columns],
            _quantity_scale(runs, columns[0]),
            _column_info(columns[0])[3],
        )
        if note:
            axis.set_title(f"{_panel_label(columns).split(' [')[0]}: {note}", fontsize="medium")
        axis.grid(True, alpha=0.3)
        axis.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or " and ".join(_label(r) for r in runs))
    return fig


def plot_differences(
    candidate: SimulationResult,
    reference: SimulationResult,
    panels: Sequence[str | Sequence[str]],
    title: str | None = None,
) -> Figure:
    """Candidate minus reference over time, one panel per entry of ``panels``.

    Parameters
    ----------
    candidate, reference : SimulationResult
        Two runs on the same time grid.
    panels : sequence of str or sequence of str
        Each entry is one panel: a column name, or several columns of one unit.
    title : str, optional
        Figure title; default ``"<candidate> - <reference>"``.

    Returns
    -------
    Figure
        One panel per entry, the difference in the column's unit against time [s].

    Raises
    ------
    ValueError
        When the two time grids differ in length.
    """
    if candidate.t.shape != reference.t.shape:
        raise ValueError(
            f"time grids differ: {candidate.t.size} against {reference.t.size} samples"
        )
    fig, axes = _axes(None, nrows=len(panels))
    for axis, panel in zip(axes, panels, strict=True):
        columns = _panel_columns(panel)
        for j, column in enumerate(columns):
            diff = candidate[column] - reference[column]
            axis.plot(reference.t, diff, color=f"C{j}", label=_column_name(column))
        axis.set_ylabel(_panel_label(columns, prefix=r"$\Delta$ "))
        axis.axhline(0.0, color="k", lw=0.6)
        axis.ticklabel_format(style="sci", scilimits=(-2, 3), axis="y")
        note = _flat_range(
            axis,
            [candidate[column] - reference[column] for column in columns],
            _quantity_scale([reference], columns[0]),
            _column_info(columns[0])[3],
        )
        if note:
            axis.set_title(
                f"{_panel_label(columns, prefix='difference of ').split(' [')[0]}: {note}",
                fontsize="medium",
            )
        axis.grid(True, alpha=0.3)
        if len(columns) > 1:
            axis.legend(loc="best", fontsize="small")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle(title or f"{_label(candidate)} $-$ {_label(reference)}")
    return fig


def write_comparison_figures(
    candidate: SimulationResult, reference: SimulationResult, folder: Path
) -> list[Path]:
    """Overlay and difference figures of two runs into ``folder``; returns their paths."""
    both = [reference, candidate]
    figures = {
        "overlay_block_speed.png": plot_overlay(both, ["omega_block"], "Functional block"),
        "overlay_piston_velocity.png": plot_overlay(
            both, ["piston_vx", "piston_vz"], "Piston unit, centre-of-mass velocity"
        ),
        "overlay_output_speeds.png": plot_overlay(both, ["omega_out1", "omega_out2"], "Outputs"),
        "overlay_energy.png": plot_overlay(
            both,
            ["energy_kinetic", ("energy_potential", "energy_dissipated", "work_external")],
            "Energy",
        ),
        "differences.png": plot_differences(
            candidate,
            reference,
            [
                "omega_block",
                "omega_crank",
                ("omega_out1", "omega_out2"),
                ("piston_vx", "piston_vz"),
            ],
        ),
    }
    return save_all(figures, folder)


# --------------------------------------------------------------------------- elastic modes

#: Axis label and unit of each coordinate of a mode shape.
_SHAPE_LABELS: dict[str, str] = {
    "phi_block": "block\nangle [rad]",
    "theta_out1": "output 1\nangle [rad]",
    "theta_out2": "output 2\nangle [rad]",
    "piston_x": "piston\nstroke x [m]",
}


def plot_mode_shapes(analysis: Any) -> Figure:
    """Mode shapes of a :class:`rotcyl.studies.modes.ModalAnalysis`, one panel per mode.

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
    """Campbell diagram of a :class:`rotcyl.studies.modes.CampbellDiagram`.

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


def plot_columns(result: SimulationResult, columns: Sequence[str]) -> Figure:
    """Each of ``columns`` against time, one panel per unit, labelled with its unit."""
    from rotcyl.columns import column_info

    groups: dict[str, list[str]] = {}
    for name in columns:
        info = column_info(name)
        groups.setdefault(info.unit if info is not None else "", []).append(name)
    fig, axes = _axes(None, nrows=len(groups))
    for ax, (unit, names) in zip(axes, groups.items(), strict=True):
        for name in names:
            ax.plot(result.t, result[name], label=name)
        ax.set_ylabel(f"[{unit}]" if unit else "")
        ax.legend(loc="best", fontsize="small")
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("t [s]")
    axes[0].set_title(f"{_label(result)} run", fontsize="medium")
    return fig
