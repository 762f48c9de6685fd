"""Outputs of an operating map: ``map.csv``, its DataFrame, ``summary.json``, the message,
and ``write_map`` (compute and write, as ``rotcyl map``).

The views of :class:`rotcyl.studies.map.study.OperatingMap` (``to_pandas``, ``summary``,
``message``, ``write_into``) call the functions here.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.air_pack import choose_kernel
from rotcyl.output.writers import version
from rotcyl.progress import progress_bar
from rotcyl.studies.map.study import (
    CSV_COLUMNS,
    METRIC_COLUMNS,
    RESIDUAL_COLUMNS,
    START_METHOD,
    MapPoint,
    OperatingMap,
    Status,
    operating_map,
)

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Unit of each numeric ``map.csv`` column (``"-"``: a ratio or a count).
CSV_UNITS: dict[str, str] = {
    "speed_rad_s": "rad/s",
    "speed_rpm": "1/min",
    "supply_pressure_pa": "Pa",
    "cycles": "-",
    "cyclic_change": "-",
    "mean_torque_nm": "N m",
    "shaft_power_w": "W",
    "indicated_work_j": "J",
    "shaft_work_j": "J",
    "air_mass_per_cycle_kg": "kg",
    "free_air_consumption_nl_min": "NL/min",
    "exergy_efficiency": "-",
    "isothermal_efficiency": "-",
    "mechanical_efficiency": "-",
    **{name: "-" for name in RESIDUAL_COLUMNS},
}

#: Index levels of :func:`map_frame`, in order.
INDEX_COLUMNS: tuple[str, str] = ("supply_pressure_pa", "speed_rad_s")


def map_csv(opmap: OperatingMap) -> str:
    """The ``map.csv`` text: a header of :data:`CSV_COLUMNS`, one row per point.

    Numbers are written with full precision (``repr``); a failed point has ``nan``, and
    so have the efficiencies of a revolution without air (``efficiency_reason`` says so).
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for pt in opmap.points:
        row = _row(pt)
        writer.writerow([_text(row[c]) for c in CSV_COLUMNS])
    return buf.getvalue()


def _text(value: Any) -> str:
    """A CSV field: text as it is, an integer in decimal, a float with full precision."""
    if isinstance(value, str):
        return value
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


def _row(pt: MapPoint) -> dict[str, Any]:
    """The ``map.csv`` row of a point as Python values (floats, int, text)."""
    row: dict[str, Any] = {
        "speed_rad_s": pt.speed,
        "speed_rpm": pt.speed * 60.0 / (2.0 * math.pi),
        "supply_pressure_pa": pt.supply_pressure,
        "status": pt.status,
        "cycles": pt.cycles,
        "cyclic_change": pt.cyclic_change,
        "reason": pt.reason,
    }
    row.update({col: pt.value(field) for col, field in METRIC_COLUMNS.items()})
    row.update({col: pt.value(col) for col in RESIDUAL_COLUMNS})
    row["efficiency_reason"] = (pt.metrics.efficiency_reason if pt.metrics else None) or ""
    return row


def map_frame(opmap: OperatingMap) -> pandas.DataFrame:
    """The ``map.csv`` table as a DataFrame indexed by (supply pressure, speed).

    Index levels :data:`INDEX_COLUMNS` (``supply_pressure_pa`` [Pa], ``speed_rad_s``
    [rad/s]), pressure-major; columns the rest of :data:`CSV_COLUMNS` in order, with the
    values the CSV holds (NaN for ``nan``, empty text for an empty field).
    ``attrs["units"]`` has the unit of every numeric column and index level.
    """
    import pandas as pd

    rows = [_row(pt) for pt in opmap.points]
    columns = [c for c in CSV_COLUMNS if c not in INDEX_COLUMNS]
    index = pd.MultiIndex.from_tuples(
        [tuple(r[c] for c in INDEX_COLUMNS) for r in rows], names=list(INDEX_COLUMNS)
    )
    frame = pd.DataFrame({c: [r[c] for r in rows] for c in columns}, index=index)
    frame["cycles"] = frame["cycles"].astype("int64")
    frame.attrs["units"] = dict(CSV_UNITS)
    return frame


def _bar(pressure: float) -> str:
    """``6 bar`` (absolute) for a pressure in [Pa]."""
    return f"{pressure / 1e5:.4g} bar"


def _best(points: Sequence[MapPoint], name: str) -> MapPoint | None:
    """The point with the largest finite ``name`` (None if there is none)."""
    finite = [p for p in points if math.isfinite(p.value(name))]
    return max(finite, key=lambda p: p.value(name)) if finite else None


def _point_doc(pt: MapPoint | None) -> dict[str, Any] | None:
    if pt is None:
        return None
    return {
        "speed_rad_s": pt.speed,
        "supply_pressure_pa": pt.supply_pressure,
        "status": pt.status,
        "mean_torque_nm": pt.value("mean_torque"),
        "shaft_power_w": pt.value("shaft_power"),
        "exergy_efficiency": pt.value("exergy_efficiency"),
        "isothermal_efficiency": pt.value("isothermal_efficiency"),
        "free_air_consumption_nl_min": pt.value("free_air_consumption"),
        "efficiency_reason": pt.metrics.efficiency_reason if pt.metrics else None,
    }


def map_message(opmap: OperatingMap) -> str:
    """The one-line report of a map (what ``rotcyl map`` prints)."""
    n_w, n_p = opmap.speeds.size, opmap.pressures.size
    text = (
        f"map of {len(opmap.points)} point{'s' if len(opmap.points) != 1 else ''} "
        f"({n_w} speed{'s' if n_w != 1 else ''} x {n_p} pressure{'s' if n_p != 1 else ''}) "
        f"in {opmap.wall_time:.1f} s on {opmap.workers} worker{'s' if opmap.workers != 1 else ''}"
    )
    peak = _best(opmap.points, "shaft_power")
    if peak is not None:
        text += (
            f"; peak power {peak.value('shaft_power'):.4g} W at {peak.speed:.4g} rad/s, "
            f"{_bar(peak.supply_pressure)}"
        )
    flagged = [
        f"{count} {label}"
        for count, label in (
            (opmap.count("not_converged"), "not converged"),
            (opmap.count("failed"), "failed"),
        )
        if count
    ]
    if flagged:
        text += f"; {', '.join(flagged)} (see map.csv)"
    return text


def map_summary(opmap: OperatingMap, config: EngineConfig | None = None) -> dict[str, Any]:
    """The ``summary.json`` document of a map (``config``: default the map's own).

    Keys: ``grid``, ``tolerance``, ``max_cycles``, ``workers``, ``kernel`` (the right-hand
    side the points ran on, ``simulation.kernel``), ``wall_time_s``,
    ``counts``, ``peak_power`` (per pressure: the speed of the largest shaft power),
    ``peak_efficiency`` (the point of the largest exergy efficiency), ``residuals``
    (the worst balance residuals over the points), ``failed`` and ``not_converged``
    (the points with their reasons), ``message``, ``parameters`` (the resolved config)
    and ``rotcyl_version``.
    """
    n_w = opmap.speeds.size
    per_pressure = []
    for i, p in enumerate(opmap.pressures):
        row = opmap.points[i * n_w : (i + 1) * n_w]
        best = _point_doc(_best(row, "shaft_power"))
        per_pressure.append({"supply_pressure_pa": float(p), "peak": best})

    def listed(status: Status) -> list[dict[str, Any]]:
        return [
            {
                "speed_rad_s": pt.speed,
                "supply_pressure_pa": pt.supply_pressure,
                "cycles": pt.cycles,
                "cyclic_change": pt.cyclic_change,
                "reason": pt.reason,
            }
            for pt in opmap.points
            if pt.status == status
        ]

    return {
        "rotcyl_version": version(),
        "grid": {
            "speeds_rad_s": opmap.speeds.tolist(),
            "supply_pressures_pa": opmap.pressures.tolist(),
            "n_speeds": int(n_w),
            "n_pressures": int(opmap.pressures.size),
            "points": len(opmap.points),
            "order": "pressure-major (all speeds at the first pressure, then the next)",
        },
        "tolerance": opmap.tolerance,
        "max_cycles": opmap.max_cycles,
        "workers": opmap.workers,
        "start_method": START_METHOD if opmap.workers > 1 else None,
        "kernel": choose_kernel(opmap.config),  # every point's: the drive's keys decide it
        "wall_time_s": opmap.wall_time,
        "counts": {s: opmap.count(s) for s in ("ok", "not_converged", "failed")},
        "peak_power": per_pressure,
        "peak_efficiency": _point_doc(_best(opmap.points, "exergy_efficiency")),
        "residuals": opmap.worst_residuals(),
        "failed": listed("failed"),
        "not_converged": listed("not_converged"),
        "message": map_message(opmap),
        "parameters": (opmap.config if config is None else config).to_dict(),
    }


def _points(values: ArrayLike) -> list[float]:
    """The values of a grid axis as a list (one for a scalar; empty for no numbers)."""
    try:
        return [float(v) for v in np.atleast_1d(np.asarray(values, dtype=float))]
    except (TypeError, ValueError):
        return []


def write_map(
    config: EngineConfig,
    folder: Path,
    speeds: ArrayLike,
    pressures: ArrayLike,
    *,
    workers: int | None = None,
    tol: float = 1e-4,
    max_cycles: int = 40,
    progress: bool = True,
) -> dict[str, Any]:
    """Compute the operating map and write ``map.csv``, ``summary.json`` and ``figures/``.

    What ``rotcyl map`` calls: :func:`operating_map`, then
    :meth:`~rotcyl.studies.map.study.OperatingMap.write_into`.

    Figures: ``torque_speed.png`` and ``power_speed.png`` (one curve per pressure) and
    ``efficiency_map.png`` (see :func:`rotcyl.studies.map.figures.plot_efficiency_map`).

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``.
    folder : Path
        Output folder (created if missing).
    speeds, pressures, workers, tol, max_cycles
        As :func:`operating_map`.
    progress : bool
        A progress bar on stderr, drawn only when stderr is a terminal.

    Returns
    -------
    dict
        The summary document (:func:`map_summary`); ``["message"]`` is the one-line report.

    Raises
    ------
    ConfigError, SolverError
        As :func:`operating_map`.
    """
    n_points = len(_points(speeds)) * len(_points(pressures))
    with progress_bar("map", n_points, "points", enabled=progress) as bar:
        opmap = operating_map(
            config,
            speeds,
            pressures,
            workers=workers,
            tol=tol,
            max_cycles=max_cycles,
            progress=bar,
        )
    opmap.write_into(Path(folder))
    return {**opmap.summary, "message": opmap.message}
