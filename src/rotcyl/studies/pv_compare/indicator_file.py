"""Reading a measured indicator record: (angle or volume, pressure) of one chamber, from CSV.

The reader is tolerant in form and strict in meaning:

* Lines starting with ``#`` and blank lines are skipped; the delimiter is the header's:
  a comma, semicolon, tab or spaces; with a semicolon or tab a decimal comma is read too.
* The first row names the columns. A column's unit is stated either in the name
  (``angle [deg]``, ``angle (rad)``, ``p/bar``, ``pressure_kPa``) or in a units row right
  below the header (a row that is not all numbers).
* Recognised columns: an angle (``angle``, ``phi``, ``theta``, ``crank``, ``ca``) in
  ``deg`` or ``rad``; a volume (``volume``, ``v``) in ``m^3``, ``cm^3``/``cc``/``ml``,
  ``l``/``dm^3`` or ``mm^3``; a pressure (``pressure``, ``p``) in ``Pa``, ``kPa``, ``MPa``,
  ``bar``, ``psi``, absolute (also ``bara``, ``bar abs``, ``psia``), or gauge when the
  unit says so (``barg``, ``bar(g)``, ``kPa gauge``, ``psig``), to which the ambient
  pressure is added. Angles may also be ``°``, ``°CA``, ``degrees``, ``radians``.
* An angle column must state its unit (degrees or radians are not guessed). The file
  needs a pressure column and an angle or volume column, and at least 8 rows of finite
  numbers; absolute pressures must be positive, volumes positive.

Anything else is refused with one :class:`~rotcyl.errors.ConfigError` line naming the
file and what is allowed.

The form (delimiter, header, units row, comments, finite numbers) is read by
:func:`rotcyl.csv_table.read_table`, the one reader of rotcyl's measured tables (the
identification records, load and speed files share it); :func:`read_indicator` gives its
columns their meaning, and :func:`unit_factor` the SI factor of its units.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.text import quote
from rotcyl.csv_table import read_table
from rotcyl.errors import ConfigError

_ANGLE_NAMES = ("angle", "phi", "theta", "crank_angle", "crank", "ca")
_VOLUME_NAMES = ("volume", "v")
_PRESSURE_NAMES = ("pressure", "p")
_ANGLE_UNITS = {
    "deg": math.pi / 180.0,
    "degree": math.pi / 180.0,
    "degrees": math.pi / 180.0,
    "°": math.pi / 180.0,
    "°ca": math.pi / 180.0,
    "degca": math.pi / 180.0,
    "rad": 1.0,
    "radian": 1.0,
    "radians": 1.0,
}
_VOLUME_UNITS = {
    "m^3": 1.0,
    "m3": 1.0,
    "cm^3": 1e-6,
    "cm3": 1e-6,
    "cc": 1e-6,
    "ml": 1e-6,
    "l": 1e-3,
    "dm^3": 1e-3,
    "dm3": 1e-3,
    "mm^3": 1e-9,
    "mm3": 1e-9,
}
_PRESSURE_UNITS = {"pa": 1.0, "kpa": 1e3, "mpa": 1e6, "bar": 1e5, "psi": 6894.757293168}
_GAUGE = re.compile(r"^(?P<unit>[a-z]+?)\s*(?:\(g\)|g|\s+gauge|_gauge|gauge)$")
_ABSOLUTE = re.compile(r"^(?P<unit>[a-z]+?)\s*(?:\(a\)|a|\s+abs|_abs|abs)$")
#: Rows a record needs at least.
MIN_ROWS = 8


@dataclass(frozen=True)
class IndicatorRecord:
    """A measured indicator record, in SI.

    Attributes
    ----------
    path : str
        The file it came from.
    angle : ndarray or None
        Angle from the chamber's TDC [rad], as recorded (not wrapped).
    volume : ndarray or None
        Chamber volume [m^3].
    pressure : ndarray
        Absolute pressure [Pa].
    """

    path: str
    angle: FloatArray | None
    volume: FloatArray | None
    pressure: FloatArray

    @property
    def rows(self) -> int:
        """Samples in the record."""
        return int(self.pressure.size)


def _pressure_unit(unit: str) -> tuple[str, bool] | None:
    """``(unit, gauge)`` of a pressure unit (``"barg"`` -> ("bar", True)); None if not one."""
    if unit in _PRESSURE_UNITS:
        return unit, False
    for pattern, gauge in ((_GAUGE, True), (_ABSOLUTE, False)):
        match = pattern.match(unit)
        if match and match["unit"] in _PRESSURE_UNITS:
            return match["unit"], gauge
    return None


def _unit_kind(unit: str) -> str:
    if unit in _ANGLE_UNITS:
        return "angle"
    if unit in _VOLUME_UNITS:
        return "volume"
    if _pressure_unit(unit) is not None:
        return "pressure"
    return ""


def unit_factor(unit: str) -> tuple[str, float, bool] | None:
    """``(kind, SI factor, gauge)`` of an angle, volume or pressure unit; None if not one.

    ``"deg"`` -> ("angle", pi/180, False); ``"barg"`` -> ("pressure", 1e5, True).
    """
    kind = _unit_kind(unit)
    if kind == "angle":
        return kind, _ANGLE_UNITS[unit], False
    if kind == "volume":
        return kind, _VOLUME_UNITS[unit], False
    if kind == "pressure":
        base, gauge = _pressure_unit(unit) or (unit, False)
        return kind, _PRESSURE_UNITS[base], gauge
    return None


def _kind(name: str) -> str:
    key = name.replace(" ", "_")
    for kind, names in (
        ("angle", _ANGLE_NAMES),
        ("volume", _VOLUME_NAMES),
        ("pressure", _PRESSURE_NAMES),
    ):
        if key in names:
            return kind
    return ""


def read_indicator(path: str | Path, ambient_pressure: float) -> IndicatorRecord:
    """Read a measured indicator record (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    ambient_pressure : float
        Added to gauge pressures [Pa].

    Returns
    -------
    IndicatorRecord

    Raises
    ------
    ConfigError
        One line naming the file and what is wrong with it.
    """
    table = read_table(path, None, _unit_kind, "angle [deg],pressure [bar]", MIN_ROWS)
    where, header, units = table.where, table.header, table.units
    columns: dict[str, int] = {}
    for j, name in enumerate(table.names):
        kind = _kind(name)
        if kind and kind not in columns:
            columns[kind] = j
    if "pressure" not in columns:
        raise ConfigError(
            f"{where} has no pressure column: allowed names are 'pressure' or 'p' "
            f"(found {', '.join(header)})"
        )
    if "angle" not in columns and "volume" not in columns:
        raise ConfigError(
            f"{where} has no angle or volume column: allowed names are 'angle' (phi, theta, "
            f"crank) or 'volume' (v) (found {', '.join(header)})"
        )
    data = table.numbers(list(columns.values()))
    out: dict[str, FloatArray | None] = {"angle": None, "volume": None}
    for i, (kind, j) in enumerate(columns.items()):
        unit = units[j].strip()
        out[kind] = data[:, i] * _factor(where, kind, header[j], unit)
    pressure = out.pop("pressure")
    assert pressure is not None
    p_unit = _pressure_unit(units[columns["pressure"]].strip())
    if p_unit is not None and p_unit[1]:  # gauge
        pressure = pressure + ambient_pressure
    if not np.all(pressure > 0.0):
        raise ConfigError(f"{where}: an absolute pressure is <= 0: allowed are pressures > 0 Pa")
    if out["volume"] is not None and not np.all(out["volume"] > 0.0):
        raise ConfigError(f"{where}: a volume is <= 0: allowed are volumes > 0")
    return IndicatorRecord(
        path=str(path), angle=out["angle"], volume=out["volume"], pressure=pressure
    )


def _factor(where: str, kind: str, header: str, unit: str) -> float:
    """SI factor of a column's unit; a missing or unknown unit is refused."""
    table = {"angle": _ANGLE_UNITS, "volume": _VOLUME_UNITS, "pressure": _PRESSURE_UNITS}[kind]
    allowed = {
        "angle": "deg or rad",
        "volume": "m^3, cm^3 (cc, ml), l (dm^3) or mm^3",
        "pressure": "Pa, kPa, MPa, bar or psi (absolute; add g or (g) for gauge)",
    }[kind]
    if not unit:
        raise ConfigError(
            f"{where}: column {quote(header)} states no unit: allowed is {allowed}, in the "
            f"header ('{kind} [unit]') or in a units row below it"
        )
    key = unit
    if kind == "pressure" and _pressure_unit(unit) is not None:
        key = _pressure_unit(unit)[0]
    if key not in table:
        raise ConfigError(
            f"{where}: column {quote(header)} has the unit {quote(unit)}: allowed is {allowed}"
        )
    return table[key]
