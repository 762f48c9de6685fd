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
  numbers; absolute pressures must be positive (at most :data:`MAX_PRESSURE`), volumes
  positive (at most :data:`MAX_VOLUME`), angles within :data:`MAX_REVOLUTIONS` revolutions.
* The file is read by the rules of every input file
  (:func:`rotcyl.config.text.read_input_text`: a regular UTF-8 file of at most 64 MiB, no
  directory, device or pipe), every cell at most 256 characters.

Anything else is refused with one :class:`~rotcyl.errors.ConfigError` line naming the
file and what is allowed.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.text import MAX_TABLE_BYTES, check_cells, quote, read_input_text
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
#: Columns a record's header may have at most [-].
MAX_COLUMNS = 64
#: Largest absolute pressure of a record [Pa] (10 kbar: 100 times the largest supply).
MAX_PRESSURE = 1.0e9
#: Largest volume of a record [m^3] (ten times the largest dead volume of a config).
MAX_VOLUME = 10.0
#: Revolutions from TDC a record's angle may reach [-] (a record is one cycle or a few;
#: beyond, the angle modulo 2 pi loses its digits).
MAX_REVOLUTIONS = 100
#: The largest angle of a record [rad].
MAX_ANGLE = MAX_REVOLUTIONS * 2.0 * math.pi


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


def _delimiter(header: str) -> str | None:
    """The header's delimiter: comma, semicolon or tab; None for spaces."""
    for sep in (",", ";", "\t"):
        if sep in header:
            return sep
    return None


def _split(line: str, sep: str | None) -> list[str]:
    cells = line.split(sep) if sep is not None else line.split()
    if sep in (";", "\t"):  # a decimal comma goes with these delimiters
        cells = [c.replace(",", ".") for c in cells]
    return [c.strip() for c in cells]


def _number(cell: str) -> float | None:
    try:
        return float(cell)
    except ValueError:
        return None


def _name_and_unit(header: str) -> tuple[str, str]:
    """``"angle [deg]"`` -> ("angle", "deg"); ``"p_bar"``, ``"p/bar"`` -> ("p", "bar"); no unit: ""."""
    text = " ".join(header.strip().lower().split())
    match = re.fullmatch(r"(.+?)\s*[\[(](.+)[\])]", text)
    if match:
        return match[1].strip(), match[2].strip()
    if "/" in text:
        name, unit = text.split("/", 1)
        return name.strip(), unit.strip()
    for sep in ("_", " "):
        if sep in text:
            name, unit = text.rsplit(sep, 1)
            if _unit_kind(unit.strip()):
                return name.strip(), unit.strip()
    return text, ""


def _bare_unit(cell: str) -> str:
    """A units-row cell without its brackets: ``"[deg]"`` -> ``"deg"`` (``"bar(g)"`` kept)."""
    text = " ".join(cell.strip().lower().split())
    match = re.fullmatch(r"[\[(](.*)[\])]", text)
    return match[1].strip() if match else text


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
    where = f"measured file {quote(Path(path).name or str(path))}"
    allowed = (
        f"allowed is a regular CSV file of at most {MAX_TABLE_BYTES} bytes: a header row and "
        f"at least {MIN_ROWS} rows"
    )
    text = read_input_text(path, where, MAX_TABLE_BYTES, allowed, kind="CSV text")
    numbered = [
        (n, ln)
        for n, ln in enumerate(text.splitlines(), start=1)
        if ln.strip() and not ln.lstrip().startswith("#")
    ]
    if not numbered:
        raise ConfigError(f"{where} is empty: allowed is a header row and at least {MIN_ROWS} rows")
    sep = _delimiter(numbered[0][1])
    rows = []
    for n, ln in numbered:
        cells = _split(ln, sep)
        check_cells(cells, where, n)
        rows.append(cells)
    lines = [ln for _, ln in numbered]
    header = rows[0]
    if len(header) > MAX_COLUMNS:
        raise ConfigError(
            f"{where} has {len(header)} columns in its header: allowed are at most {MAX_COLUMNS}"
        )
    if all(_number(c) is not None for c in header):
        raise ConfigError(
            f"{where} has no header row: allowed is a first row naming the columns, e.g. "
            "'angle [deg],pressure [bar]'"
        )
    names, units = zip(*(_name_and_unit(h) for h in header), strict=True)
    units = list(units)
    body = lines[1:]
    if body and not all(_number(c) is not None for c in rows[1]):
        row = [_bare_unit(c) for c in rows[1]]
        if len(row) != len(header):
            raise ConfigError(
                f"{where}: the units row has {len(row)} cells, the header {len(header)}"
            )
        units = [u or r for u, r in zip(units, row, strict=True)]
        body = body[1:]
    first = len(lines) - len(body)  # the rows of data
    columns: dict[str, int] = {}
    for j, name in enumerate(names):
        kind = _kind(name)
        if kind and kind not in columns:
            columns[kind] = j
    if "pressure" not in columns:
        raise ConfigError(
            f"{where} has no pressure column: allowed names are 'pressure' or 'p' "
            f"(found {quote(', '.join(header))})"
        )
    if "angle" not in columns and "volume" not in columns:
        raise ConfigError(
            f"{where} has no angle or volume column: allowed names are 'angle' (phi, theta, "
            f"crank) or 'volume' (v) (found {quote(', '.join(header))})"
        )
    data = []
    for k, cells in enumerate(rows[first:]):
        if len(cells) != len(header):
            raise ConfigError(
                f"{where}: data row {k + 1} has {len(cells)} cells, the header {len(header)}"
            )
        values = [_number(cells[j]) for j in columns.values()]
        if any(v is None or not math.isfinite(v) for v in values):
            raise ConfigError(
                f"{where}: data row {k + 1} holds a value that is not a finite number"
            )
        data.append(values)
    if len(data) < MIN_ROWS:
        raise ConfigError(f"{where} has {len(data)} data rows: allowed is at least {MIN_ROWS}")
    table = np.array(data, dtype=float)
    out: dict[str, FloatArray | None] = {"angle": None, "volume": None}
    for i, (kind, j) in enumerate(columns.items()):
        unit = units[j].strip()
        with np.errstate(over="ignore"):  # 1e308 bar is inf Pa, refused below
            out[kind] = table[:, i] * _factor(where, kind, header[j], unit)
    pressure = out.pop("pressure")
    assert pressure is not None
    p_unit = _pressure_unit(units[columns["pressure"]].strip())
    if p_unit is not None and p_unit[1]:  # gauge
        pressure = pressure + ambient_pressure
    _check_range(where, "an absolute pressure", pressure, MAX_PRESSURE, "Pa")
    if out["volume"] is not None:
        _check_range(where, "a volume", out["volume"], MAX_VOLUME, "m^3")
    if out["angle"] is not None and not np.all(np.abs(out["angle"]) <= MAX_ANGLE):
        raise ConfigError(
            f"{where}: an angle is beyond {MAX_ANGLE:.6g} rad: allowed are angles within "
            f"{MAX_REVOLUTIONS} revolutions of TDC (one cycle, or a few)"
        )
    return IndicatorRecord(
        path=str(path), angle=out["angle"], volume=out["volume"], pressure=pressure
    )


def _check_range(where: str, what: str, values: FloatArray, high: float, unit: str) -> None:
    """Refuse a value <= 0 or above ``high`` (after the unit: ``1e308 bar`` is inf Pa)."""
    bad = ~((values > 0.0) & (values <= high))
    if np.any(bad):
        value = float(values[np.argmax(bad)])
        state = "is <= 0" if value <= 0.0 else "is too large" if value <= math.inf else "is not finite"
        raise ConfigError(
            f"{where}: {what} {state} ({value:.6g} {unit}): allowed are values > 0 and at most "
            f"{high:g} {unit}"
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
