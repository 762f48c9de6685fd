"""The files of the strength study's folders: CSV tables, ``summary.json``, figures.

Writers only: they take a result and write it, computing nothing again. Every CSV
column's unit and meaning is in :data:`rotcyl.columns.STUDY_COLUMNS` (``strength.csv``,
``stress_history.csv``, ``envelope.csv``, ``trade.csv``, ``materials.csv``), which the
folder's manifest and ``report.html`` show. Numbers are written as ``repr(float)``; an
infinite factor (nothing loads the part) as ``inf``, and one that does not apply empty.
``summary.json`` writes an infinite value as ``"inf"``.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.columns import file_column_info
from rotcyl.output.writers import version, write_json, write_text_atomic

if TYPE_CHECKING:  # pragma: no cover
    import pandas

    from rotcyl.studies.strength.checks import PartCheck
    from rotcyl.studies.strength.study import StrengthReport

#: Columns of ``strength.csv``, in order.
STRENGTH_COLUMNS: tuple[str, ...] = (
    "part",
    "check",
    "material",
    "section",
    "peak_force_n",
    "peak_moment_nm",
    "max_stress_pa",
    "mean_stress_pa",
    "alternating_stress_pa",
    "static_safety_factor",
    "fatigue_safety_factor",
    "buckling_safety_factor",
    "contact_safety_factor",
    "bearing_safety_factor",
    "safety_factor",
    "limited_by",
    "life_revolutions",
    "life_hours",
    "surface_factor",
    "size_factor",
    "reliability_factor",
    "endurance_limit_pa",
)

#: What the study assumes, in summary.json (the manual page explains each).
ASSUMPTIONS: tuple[str, ...] = (
    "loads: the rigid model's reaction columns over one revolution at constant block speed",
    "rod: each half's root at the rod stone; pistons and rod masses from [parts] scaled to "
    "mass.piston_mass; the rod stone carries the guide load unless piston_guide = 'pistons'",
    "pins: cantilevers from the crank web, load at mid-overhang; bending at the root",
    "crank: web arms at the shaft's surface (corners, torsion added), shaft at bearing E",
    "stones: two end contacts N/2 +- M/stone_length, Hertz line contact of the crowned flank",
    "fatigue: Marin factors (Shigley), von Mises amplitude and mean from the cycle's extremes",
    "rolling bearings: ISO 281 equivalent load and L10 with a1 (a_ISO = 1)",
)


def _cell(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, bool | int | np.integer):
        return str(int(value))
    value = float(value)
    if math.isnan(value):
        return ""
    if math.isinf(value):
        return "inf" if value > 0 else "-inf"
    return repr(value)


def csv_text(header: Sequence[str], rows: Iterable[Sequence[Any]]) -> str:
    """A CSV table (text cells quoted where they need it, numbers as ``repr``)."""
    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(header)
    for row in rows:
        writer.writerow([_cell(v) for v in row])
    return out.getvalue()


def units_of(file_name: str, columns: Iterable[str]) -> dict[str, str]:
    """The unit of each column of a study file, from :mod:`rotcyl.columns`."""
    out = {}
    for c in columns:
        info = file_column_info(file_name, c)
        out[c] = info.unit if info is not None else ""
    return out


def json_number(value: Any) -> Any:
    """A JSON-ready value: ``inf`` as ``"inf"``, NaN as None, numpy scalars as Python's."""
    if isinstance(value, Mapping):
        return {str(k): json_number(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_number(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float):
        if math.isnan(value):
            return None
        if math.isinf(value):
            return "inf" if value > 0 else "-inf"
    return value


def check_row(c: PartCheck) -> list[Any]:
    """One row of ``strength.csv`` (the Marin factors empty where no fatigue is checked)."""
    marin = c.details.get("marin", {})
    return [
        c.part, c.check, c.material, c.section, c.peak_force, c.peak_moment, c.max_stress,
        c.mean_stress, c.alternating_stress, c.static_factor, c.fatigue_factor,
        c.buckling_factor, c.contact_factor, c.bearing_factor, c.safety_factor, c.limited_by,
        c.life_revolutions, c.life_hours, marin.get("surface"), marin.get("size"),
        marin.get("reliability"), marin.get("endurance_limit"),
    ]


def strength_csv(report: StrengthReport) -> str:
    """The ``strength.csv`` text: one row per part."""
    return csv_text(STRENGTH_COLUMNS, (check_row(c) for c in report.checks))


def history_columns(report: StrengthReport) -> dict[str, np.ndarray]:
    """The columns of ``stress_history.csv``: the angle in rad and deg, then each history."""
    phi = report.histories["phi_rad"]
    out = {"phi_rad": phi, "phi_deg": np.degrees(phi)}
    out.update({k: v for k, v in report.histories.items() if k != "phi_rad"})
    return out


def history_csv(report: StrengthReport) -> str:
    """The ``stress_history.csv`` text: one row per angle of the revolution."""
    cols = history_columns(report)
    block = np.column_stack(list(cols.values())).tolist()
    return csv_text(list(cols), block)


def strength_frame(report: StrengthReport) -> pandas.DataFrame:
    """``strength.csv`` as a DataFrame indexed by ``part`` (units in ``attrs["units"]``)."""
    import pandas as pd

    frame = pd.DataFrame([check_row(c) for c in report.checks], columns=list(STRENGTH_COLUMNS))
    frame = frame.set_index("part")
    frame.attrs["units"] = units_of("strength.csv", STRENGTH_COLUMNS)
    return frame


def _check_doc(c: PartCheck) -> dict[str, Any]:
    return {
        "check": c.check,
        "material": c.material,
        "section": c.section,
        "peak_force_n": c.peak_force,
        "peak_moment_nm": c.peak_moment,
        "max_stress_pa": c.max_stress,
        "mean_stress_pa": c.mean_stress,
        "alternating_stress_pa": c.alternating_stress,
        "factors": c.factors(),
        "safety_factor": c.safety_factor,
        "limited_by": c.limited_by,
        "life_revolutions": c.life_revolutions,
        "life_hours": c.life_hours,
        "details": c.details,
    }


def strength_summary(report: StrengthReport) -> dict[str, Any]:
    """The ``summary.json`` document of a strength report."""
    rev = report.revolution
    parts = report.config.parts
    weakest, life = report.weakest, report.shortest_life
    doc = {
        "rotcyl_version": version(),
        "speed_rad_s": rev.speed,
        "speed_rpm": rev.speed * 30.0 / math.pi,
        "supply_pressure_pa": rev.supply_pressure,
        "source": rev.source,
        "converged": rev.converged,
        "cycles": rev.cycles,
        "mechanical_efficiency": rev.mechanical_efficiency,
        "weakest_part": None if weakest is None else weakest.part,
        "limited_by": None if weakest is None else weakest.limited_by,
        "margin": report.margin,
        "shortest_life_part": None if life is None else life.part,
        "shortest_life_hours": None if life is None else life.life_hours,
        "criterion": None if parts is None else parts.criterion,
        "surface": None if parts is None else parts.surface,
        "reliability": None if parts is None else parts.reliability,
        "piston_guide": None if parts is None else parts.piston_guide,
        "parts": {c.part: _check_doc(c) for c in report.checks},
        "masses": None if report.masses is None else dict(report.masses.__dict__),
        "assumptions": list(ASSUMPTIONS),
        "wall_time_s": report.wall_time,
        "message": report.message,
    }
    return json_number(doc)


def write_strength(report: StrengthReport, folder: Path, figures: bool = True) -> None:
    """``strength.csv``, ``stress_history.csv``, ``summary.json`` and the figure."""
    write_text_atomic(folder / "strength.csv", strength_csv(report))
    write_text_atomic(folder / "stress_history.csv", history_csv(report))
    write_json(folder / "summary.json", report.summary)
    if figures:
        from rotcyl.output import plotting

        plotting.save(report.plot(), folder / "figures" / "stress_histories.png")
