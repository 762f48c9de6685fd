"""Outputs of an operating map: ``map.csv``, ``summary.json``, the message, and ``write_map``."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from numpy.typing import ArrayLike

from rotcyl.parameters import EngineConfig
from rotcyl.pneumatics.opmap import (
    CSV_COLUMNS,
    METRIC_COLUMNS,
    RESIDUAL_COLUMNS,
    START_METHOD,
    MapPoint,
    OperatingMap,
    Status,
    operating_map,
)
from rotcyl.results import version, write_json, write_text_atomic


def map_csv(opmap: OperatingMap) -> str:
    """The ``map.csv`` text: a header of :data:`CSV_COLUMNS`, one row per point.

    Numbers are written with full precision (``repr``); a failed point has ``nan``, and
    so have the efficiencies of a revolution without air (``efficiency_reason`` says so).
    """
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(CSV_COLUMNS)
    for pt in opmap.points:
        row: dict[str, str] = {
            "speed_rad_s": repr(pt.speed),
            "speed_rpm": repr(pt.speed * 60.0 / (2.0 * math.pi)),
            "supply_pressure_pa": repr(pt.supply_pressure),
            "status": pt.status,
            "cycles": str(pt.cycles),
            "cyclic_change": repr(pt.cyclic_change),
            "reason": pt.reason,
        }
        row.update({col: repr(pt.value(field)) for col, field in METRIC_COLUMNS.items()})
        row.update({col: repr(pt.value(col)) for col in RESIDUAL_COLUMNS})
        row["efficiency_reason"] = (pt.metrics.efficiency_reason if pt.metrics else None) or ""
        writer.writerow([row[c] for c in CSV_COLUMNS])
    return buf.getvalue()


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
        " written"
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


def map_summary(opmap: OperatingMap, config: EngineConfig) -> dict[str, Any]:
    """The ``summary.json`` document of a map.

    Keys: ``grid``, ``tolerance``, ``max_cycles``, ``workers``, ``wall_time_s``,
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
        "wall_time_s": opmap.wall_time,
        "counts": {s: opmap.count(s) for s in ("ok", "not_converged", "failed")},
        "peak_power": per_pressure,
        "peak_efficiency": _point_doc(_best(opmap.points, "exergy_efficiency")),
        "residuals": opmap.worst_residuals(),
        "failed": listed("failed"),
        "not_converged": listed("not_converged"),
        "message": map_message(opmap),
        "parameters": config.to_dict(),
    }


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

    Figures: ``torque_speed.png`` and ``power_speed.png`` (one curve per pressure) and
    ``efficiency_map.png`` (see :func:`rotcyl.pneumatics.opmap_figures.plot_efficiency_map`).

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``.
    folder : Path
        Output folder (created if missing).
    speeds, pressures, workers, tol, max_cycles
        As :func:`operating_map`.
    progress : bool
        Progress line on stderr.

    Returns
    -------
    dict
        The summary document (:func:`map_summary`); ``["message"]`` is the one-line report.

    Raises
    ------
    ConfigError, SolverError
        As :func:`operating_map`.
    """
    from rotcyl.pneumatics.opmap_figures import write_map_figures

    opmap = operating_map(
        config,
        speeds,
        pressures,
        workers=workers,
        tol=tol,
        max_cycles=max_cycles,
        progress=progress,
    )
    folder = Path(folder)
    doc = map_summary(opmap, config)
    write_text_atomic(folder / "map.csv", map_csv(opmap))
    write_map_figures(opmap, folder / "figures")
    write_json(folder / "summary.json", doc)
    return doc
