"""Time series from CSV: a load torque (``load.load_file``) or a speed profile (``control.profile_file``).

A file is a table read by :func:`rotcyl.csv_table.read_table` (comma, semicolon, tab or
spaces; units in the header, ``time [s]``, or in a units row below it) with

* a time column (``t`` or ``time``) in ``s``, ``ms``, ``min`` or ``h``;
* a torque column (``torque``, ``load``, ``load_torque``, ``moment``) in ``N m`` (also
  written ``Nm``, ``N.m``, ``N*m``, ``N·m``), ``kN m`` or ``N mm``; or
* a speed column (``speed``, ``v``, ``velocity``, ``vehicle_speed``, ``omega``,
  ``omega_block``, ``block_speed``, ``n``): a vehicle speed in ``m/s``, ``km/h`` (``kmh``,
  ``kph``) or ``mph``, or a block speed in ``rad/s``, ``rpm`` (``1/min``, ``r/min``) or
  ``deg/s``. The unit says which of the two the profile is.

The times must increase strictly and start at or before 0. Units are never guessed: a
column without one is refused. Every problem is one
:class:`~rotcyl.config_text.ConfigError` line naming the file and what is allowed.

The files are read again only when they change (size and modification time): a config
is validated often (every ``with_values``), the file's content stays the same.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.text import quote
from rotcyl.csv_table import read_table
from rotcyl.errors import ConfigError

#: SI factors of the time units [s].
TIME_UNITS = {"s": 1.0, "sec": 1.0, "ms": 1e-3, "min": 60.0, "h": 3600.0}
#: SI factors of the torque units [N m].
TORQUE_UNITS = {
    **{u: 1.0 for u in ("n m", "nm", "n.m", "n*m", "n·m", "n-m")},
    **{u: 1e3 for u in ("kn m", "knm", "kn.m", "kn*m", "kn·m")},
    **{u: 1e-3 for u in ("n mm", "nmm", "n.mm", "n*mm", "n·mm")},
}
#: SI factors of the vehicle-speed units [m/s].
LINEAR_SPEED_UNITS = {
    "m/s": 1.0,
    "km/h": 1.0 / 3.6,
    "kmh": 1.0 / 3.6,
    "kph": 1.0 / 3.6,
    "mph": 0.44704,
}
#: SI factors of the block-speed units [rad/s].
ANGULAR_SPEED_UNITS = {
    "rad/s": 1.0,
    "rpm": math.pi / 30.0,
    "1/min": math.pi / 30.0,
    "r/min": math.pi / 30.0,
    "deg/s": math.pi / 180.0,
}

_TIME_NAMES = ("t", "time")
_TORQUE_NAMES = ("torque", "load", "load_torque", "moment")
_SPEED_NAMES = (
    "speed",
    "v",
    "velocity",
    "vehicle_speed",
    "omega",
    "omega_block",
    "block_speed",
    "n",
)
#: Rows a series needs at least [-].
MIN_ROWS = 2

SpeedKind = Literal["vehicle_speed", "block_speed"]


@dataclass(frozen=True)
class Series:
    """A time series in SI.

    Attributes
    ----------
    path : str
        The file it came from.
    t : ndarray
        Time [s], strictly increasing, ``t[0] <= 0``.
    value : ndarray
        Torque [N m], vehicle speed [m/s] or block speed [rad/s].
    kind : str
        ``"torque"``, ``"vehicle_speed"`` or ``"block_speed"``.
    """

    path: str
    t: FloatArray
    value: FloatArray
    kind: str


def _is_unit(unit: str) -> bool:
    return any(
        unit in table
        for table in (TIME_UNITS, TORQUE_UNITS, LINEAR_SPEED_UNITS, ANGULAR_SPEED_UNITS)
    )


def _column(names: tuple[str, ...], wanted: tuple[str, ...]) -> int | None:
    for j, name in enumerate(names):
        if name.replace(" ", "_") in wanted:
            return j
    return None


def _factor(
    where: str, header: str, unit: str, tables: dict[str, dict[str, float]]
) -> tuple[str, float]:
    """(kind, SI factor) of ``unit`` among ``tables`` ({kind: {unit: factor}})."""
    allowed = " or ".join(", ".join(t) for t in tables.values())
    if not unit:
        raise ConfigError(
            f"{where}: column {quote(header)} states no unit: allowed is {allowed}, in the "
            "header ('time [s]') or in a units row below it"
        )
    for kind, table in tables.items():
        if unit in table:
            return kind, table[unit]
    raise ConfigError(
        f"{where}: column {quote(header)} has the unit {quote(unit)}: allowed is {allowed}"
    )


@functools.lru_cache(maxsize=32)
def _read(path: str, size: int, mtime_ns: int, what: str, label: str) -> Series:
    where = f"{label} {quote(Path(path).name)}"
    value_names = _TORQUE_NAMES if what == "torque" else _SPEED_NAMES
    example = "time [s],torque [N m]" if what == "torque" else "time [s],speed [km/h]"
    table = read_table(path, where, _is_unit, example, MIN_ROWS)
    j_t = _column(table.names, _TIME_NAMES)
    j_v = _column(table.names, value_names)
    if j_t is None or j_v is None:
        missing = (
            "time ('t' or 'time')"
            if j_t is None
            else (f"{what} ({', '.join(repr(n) for n in value_names)})")
        )
        raise ConfigError(f"{where} has no {missing} column (found {', '.join(table.header)})")
    _, f_t = _factor(where, table.header[j_t], table.units[j_t], {"time": TIME_UNITS})
    tables = (
        {"torque": TORQUE_UNITS}
        if what == "torque"
        else {"vehicle_speed": LINEAR_SPEED_UNITS, "block_speed": ANGULAR_SPEED_UNITS}
    )
    kind, f_v = _factor(where, table.header[j_v], table.units[j_v], tables)
    data = table.numbers([j_t, j_v])
    t, value = data[:, 0] * f_t, data[:, 1] * f_v
    if not np.all(np.diff(t) > 0.0):
        k = int(np.argmax(np.diff(t) <= 0.0)) + 2
        raise ConfigError(
            f"{where}: the time of data row {k} does not increase: allowed are strictly increasing times"
        )
    if not t[0] <= 0.0:
        raise ConfigError(f"{where} starts at t = {t[0]:g} s: allowed is a first time <= 0 s")
    t.setflags(write=False)
    value.setflags(write=False)
    return Series(path=path, t=t, value=value, kind=kind)


def read_series(path: str | Path, what: Literal["torque", "speed"], label: str) -> Series:
    """Read a torque or speed series (module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    what : {"torque", "speed"}
        The column to read besides the time.
    label : str
        How messages name the file (``"load.load_file"``).

    Raises
    ------
    ConfigError
        One line naming the file and what is wrong with it.
    """
    p = Path(path)
    try:
        st = p.stat()
    except OSError as exc:
        raise ConfigError(
            f"{label} {quote(str(path))} cannot be read: {exc.strerror or exc}"
        ) from None
    if not p.is_file():
        raise ConfigError(f"{label} {quote(str(path))} is not a file: allowed is a CSV file")
    return _read(str(p), st.st_size, st.st_mtime_ns, what, label)
