"""Figures of a model comparison: runs drawn over each other, and their differences.

Object-oriented Matplotlib (``Figure`` on the Agg canvas), as :mod:`rotcyl.output.plotting`,
whose constant-signal ranges (:data:`rotcyl.output.plotting.FLAT_TOLERANCE`) they share.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()  # before Matplotlib is imported, as rotcyl.output.plotting

import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from rotcyl.output.decimate import plot_line  # noqa: E402
from rotcyl.output.plotting import flat_range, new_axes, run_label, save_all  # noqa: E402
from rotcyl.results import SimulationResult  # noqa: E402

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
    fig, axes = new_axes(None, nrows=len(panels))
    for axis, panel in zip(axes, panels, strict=True):
        columns = _panel_columns(panel)
        for j, column in enumerate(columns):
            for res, (style, width, alpha) in zip(runs, _STYLES, strict=False):
                label = run_label(res)
                if len(columns) > 1:
                    label = f"{_column_name(column)} ({label})"
                plot_line(
                    axis, res.t, res[column], style, lw=width, alpha=alpha, color=f"C{j}",
                    label=label,
                )
        axis.set_ylabel(_panel_label(columns))
        axis.ticklabel_format(useOffset=False, axis="y")
        note = flat_range(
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
    fig.suptitle(title or " and ".join(run_label(r) for r in runs))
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
    fig, axes = new_axes(None, nrows=len(panels))
    for axis, panel in zip(axes, panels, strict=True):
        columns = _panel_columns(panel)
        for j, column in enumerate(columns):
            diff = candidate[column] - reference[column]
            plot_line(axis, reference.t, diff, color=f"C{j}", label=_column_name(column))
        axis.set_ylabel(_panel_label(columns, prefix=r"$\Delta$ "))
        axis.axhline(0.0, color="k", lw=0.6)
        axis.ticklabel_format(style="sci", scilimits=(-2, 3), axis="y")
        note = flat_range(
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
    fig.suptitle(title or f"{run_label(candidate)} $-$ {run_label(reference)}")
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
