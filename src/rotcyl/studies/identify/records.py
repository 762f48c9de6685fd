"""Measured records of an identification: what each kind of file holds, read in SI.

A record is a CSV file read by the same parser as ``pv-compare``
(:func:`rotcyl.csv_table.read_table`: a header naming the columns, a unit for
every column, ``#`` comments). Its kind, options (``kind``, ``name``, ``sigma``,
``sigma_<column>``, ``speed``, ``chamber``) and config overrides come from a ``[record]``
table in the comment header or from the caller, who wins
(:mod:`~rotcyl.studies.identify.record_options`). The kinds and their columns (names
matched case-insensitively; ``docs/identify.md`` has them all):

* ``coastdown``: time ``t`` and the block speed (``omega``, ``n``, ...) or an encoder
  angle (``angle``, ``encoder``, ...), never decreasing, compared from its first sample;
* ``torque_speed``: block ``speed`` and the mean shaft ``torque`` and/or the air flow
  (``air_flow`` in mass flow units, ``free_air`` in NL/min): each row a steady cycle;
* ``indicator``: ``angle`` from the chamber's TDC and ``pressure`` at the option ``speed``;
* ``timeseries``: time ``t`` and any columns of ``timeseries.csv`` by name and unit.

A ``sigma`` column (one channel) or ``sigma_<column>`` columns give each value's noise;
otherwise the option ``sigma``, or an estimate from the residuals. Refused, in one line
naming the file: no kind, a column without its unit, a value that is not a number, a
time, speed or angle that does not increase, a sigma <= 0.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.columns import column_info
from rotcyl.config.text import quote
from rotcyl.csv_table import CsvTable as Table
from rotcyl.csv_table import read_table
from rotcyl.errors import ConfigError
from rotcyl.studies.identify.record_options import record_table, split_options
from rotcyl.studies.identify.units import allowed_units, si_unit, unit_kind

Kind = Literal["coastdown", "torque_speed", "indicator", "timeseries"]
KINDS: tuple[str, ...] = ("coastdown", "torque_speed", "indicator", "timeseries")

_TIME = ("t", "time")
_SPEED = ("omega", "omega_block", "speed", "n", "block_speed", "w")
_ANGLE = ("angle", "phi", "phi_block", "theta", "encoder", "crank_angle", "ca")
_TORQUE = ("torque", "mean_torque", "shaft_torque")
_FLOW = ("air_flow", "mass_flow", "mdot", "air_mass_flow")
_FREE_AIR = ("free_air", "free_air_consumption", "air_consumption")
_PRESSURE = ("pressure", "p")
#: The model quantities each kind compares (a timeseries: any ``timeseries.csv`` column).
_CHANNELS = {
    "coastdown": ("omega_block", "phi_block"),
    "torque_speed": ("mean_torque", "air_flow", "free_air_consumption"),
    "indicator": ("p",),
}


@dataclass(frozen=True)
class Channel:
    """One measured quantity of a record, in SI.

    Attributes
    ----------
    name : str
        The model quantity it is compared with: ``omega_block``, ``phi_block`` (from the
        first sample), ``mean_torque``, ``air_flow``, ``free_air_consumption``, ``p``
        (indicator), or a ``timeseries.csv`` column.
    column : str
        The file's header cell.
    unit : str
        SI unit of ``values`` and ``sigma``.
    values : ndarray
        Measured values [unit].
    sigma : ndarray or None
        Standard deviation of each value's noise [unit]; None: estimated by the fit.
    """

    name: str
    column: str
    unit: str
    values: FloatArray = field(repr=False)
    sigma: FloatArray | None = field(repr=False, default=None)


@dataclass(frozen=True)
class Record:
    """A measured record: its kind, abscissa, channels, config overrides and options.

    Attributes
    ----------
    name : str
        Its name in files (``residuals_<name>.csv``) and scoped keys (``NAME:key``).
    path : str
        The file it came from (``""`` for a record built in Python).
    kind : {"coastdown", "torque_speed", "indicator", "timeseries"}
    x_name, x_unit : str
        The abscissa: ``t`` [s], ``speed`` [rad/s] or ``angle`` [rad].
    x : ndarray
        Its values, strictly increasing [x_unit].
    channels : tuple of Channel
    overrides : dict
        Config keys set for this record only (``{"mass.output2_inertia": 0.05}``).
    speed : float or None
        Indicator records: the block speed of the measurement [rad/s].
    chamber : int
        Indicator records: the chamber (1 or 2).
    """

    name: str
    path: str
    kind: Kind
    x_name: str
    x_unit: str
    x: FloatArray = field(repr=False)
    channels: tuple[Channel, ...] = ()
    overrides: dict[str, Any] = field(default_factory=dict)
    speed: float | None = None
    chamber: int = 1

    def __post_init__(self) -> None:
        """Check a record however it was made (read from a file, or built in Python)."""
        who = f"record {quote(self.name)}"
        if self.kind not in KINDS:
            raise ConfigError(
                f"{who}: kind {self.kind!r} is invalid: allowed are {', '.join(KINDS)}"
            )
        x = np.asarray(self.x, dtype=float)
        if x.ndim != 1 or x.size < 1 or not np.all(np.isfinite(x)) or np.any(np.diff(x) <= 0):
            raise ConfigError(
                f"{who}: x is invalid: allowed is a strictly increasing 1-D array of numbers"
            )
        if not self.channels:
            raise ConfigError(f"{who} has no channel: allowed is at least one measured quantity")
        allowed = _CHANNELS.get(self.kind)
        for chan in self.channels:
            known = chan.name in allowed if allowed else column_info(chan.name) is not None
            if not known:
                raise ConfigError(
                    f"{who}: channel {quote(chan.name)} is not one a {self.kind} record compares"
                )
            values = np.asarray(chan.values, dtype=float)
            sigma = None if chan.sigma is None else np.asarray(chan.sigma, dtype=float)
            if values.shape != x.shape or not np.all(np.isfinite(values)):
                raise ConfigError(
                    f"{who}: channel {quote(chan.name)} is invalid: allowed are {x.size} finite values"
                )
            if sigma is not None and (sigma.shape != x.shape or not np.all(sigma > 0.0)):
                raise ConfigError(
                    f"{who}: the sigma of channel {quote(chan.name)} is invalid: allowed are "
                    f"{x.size} values > 0"
                )
        if self.kind == "indicator" and not (self.speed is not None and self.speed > 0.0):
            raise ConfigError(
                f"{who} (indicator): speed = {self.speed!r} is invalid: allowed is > 0 [rad/s]"
            )

    @property
    def points(self) -> int:
        """Measured values over all channels [-]."""
        return sum(int(c.values.size) for c in self.channels)


def _find(table: Table, names: tuple[str, ...]) -> int | None:
    for j, name in enumerate(table.names):
        if name.replace(" ", "_") in names:
            return j
    return None


def _si(table: Table, j: int, si: str, ambient: float, values: FloatArray) -> FloatArray:
    """Column ``j``'s values in the SI unit ``si``, or a ConfigError naming the column."""
    unit, header = table.units[j], table.header[j]
    if not unit:
        raise ConfigError(
            f"{table.where}: column {quote(header)} states no unit: allowed is "
            f"{allowed_units(si)}, in the header ('name [unit]') or in a units row below it"
        )
    found = si_unit(unit)
    if found is None or found[0] != si:
        raise ConfigError(
            f"{table.where}: column {quote(header)} has the unit {quote(unit)}: allowed is "
            f"{allowed_units(si)}"
        )
    out = values * found[1]
    return out + ambient if found[2] else out


def _sigma(
    table: Table, options: Mapping[str, Any], column: int, si: str, single: bool, data: Any
) -> FloatArray | None:
    """The noise of channel ``column``: a sigma column, else an option, else None."""
    name = table.names[column].replace(" ", "_")
    j = _find(table, (f"sigma_{name}",) + (("sigma",) if single else ()))
    n = len(table.rows)
    if j is not None:
        sigma = _si(table, j, si, 0.0, data(j))
    else:
        value = options.get(f"sigma_{name}", options.get("sigma") if single else None)
        if value is None:
            return None
        found = si_unit(table.units[column]) or (si, 1.0, False)
        try:
            sigma = np.full(n, float(value) * found[1])
        except (TypeError, ValueError):
            raise ConfigError(
                f"{table.where}: sigma = {value!r} is invalid: allowed is a number > 0"
            ) from None
    if not np.all(np.isfinite(sigma) & (sigma > 0.0)):
        raise ConfigError(
            f"{table.where}: a sigma of column {quote(table.header[column])} is <= 0: allowed are sigma > 0"
        )
    return sigma


def _increasing(table: Table, what: str, values: FloatArray, strict: bool = True) -> None:
    step = np.diff(values)
    bad = np.flatnonzero(step <= 0.0 if strict else step < 0.0)
    if bad.size:
        word = "does not increase" if strict else "decreases"
        raise ConfigError(
            f"{table.where}: the {what} {word} at data row {int(bad[0]) + 2}: allowed is "
            f"a {'strictly increasing' if strict else 'never decreasing'} {what}"
        )


def _channels(table: Table, kind: str) -> tuple[int, str, str, list[tuple[int, str, str]]]:
    """``(x column, x name, x SI unit, [(column, channel name, SI unit), ...])``."""
    where = table.where
    found = ", ".join(table.header)
    if kind == "torque_speed":
        x = _find(table, _SPEED)
        chans = [
            (j, n, u)
            for names, n, u in (
                (_TORQUE, "mean_torque", "N m"),
                (_FLOW, "air_flow", "kg/s"),
                (_FREE_AIR, "free_air_consumption", "NL/min"),
            )
            if (j := _find(table, names)) is not None
        ]
        if x is None or not chans:
            raise ConfigError(
                f"{where} (torque_speed) needs a 'speed' column and a 'torque' or air-flow "
                f"('air_flow', 'free_air') column (found {found})"
            )
        return x, "speed", "rad/s", chans
    if kind == "indicator":
        x, p = _find(table, _ANGLE), _find(table, _PRESSURE)
        if x is None or p is None:
            raise ConfigError(
                f"{where} (indicator) needs an 'angle' and a 'pressure' column: allowed is an "
                f"angle from the chamber's TDC (a volume alone cannot be compared point by "
                f"point) (found {found})"
            )
        return x, "angle", "rad", [(p, "p", "Pa")]
    x = _find(table, _TIME)
    if x is None:
        raise ConfigError(f"{where} ({kind}) needs a time column 't' (found {found})")
    if kind == "coastdown":
        speed, angle = _find(table, _SPEED), _find(table, _ANGLE)
        if (speed is None) == (angle is None):
            raise ConfigError(
                f"{where} (coastdown) needs one block-speed column ('omega') or one encoder "
                f"angle column ('angle'), not {'both' if speed is not None else 'neither'} "
                f"(found {found})"
            )
        if speed is not None:
            return x, "t", "s", [(speed, "omega_block", "rad/s")]
        return x, "t", "s", [(angle, "phi_block", "rad")]
    chans = []
    for j, name in enumerate(table.names):
        if j == x or name.startswith("sigma"):
            continue
        raw = " ".join(table.header[j].split())[: len(name)]
        info = column_info(raw)
        if info is None:
            raise ConfigError(
                f"{where} (timeseries): column {quote(table.header[j])} is not a column of "
                "timeseries.csv: allowed are its names (omega_block, p1, torque_out2_shaft, ...)"
            )
        chans.append((j, raw, info.unit))
    if not chans:
        raise ConfigError(f"{where} (timeseries) has no column besides the time (found {found})")
    return x, "t", "s", chans


def read_record(
    path: str | Path,
    options: Mapping[str, Any] | None = None,
    *,
    kind: str | None = None,
    sigma: float | None = None,
    ambient_pressure: float = 101325.0,
) -> Record:
    """Read one measured record (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file.
    options : mapping, optional
        Options and dotted config overrides; they win over the file's ``[record]`` table.
    kind : str, optional
        The kind of a record that names none.
    sigma : float, optional
        The noise of a single-channel record that gives none, in its column's unit.
    ambient_pressure : float
        Added to gauge pressures [Pa].

    Raises
    ------
    ConfigError
        One line naming the file and what is wrong.
    """
    table = read_table(path, None, unit_kind, "t [s],omega [rpm]", 1)
    file_options, file_overrides = split_options(table.where, record_table(table))
    given_options, given_overrides = split_options(table.where, options or {})
    opts = {**file_options, **given_options}
    overrides = {**file_overrides, **given_overrides}
    chosen = opts.get("kind", kind)
    if chosen is None:
        raise ConfigError(
            f'{table.where} names no kind: allowed are {", ".join(KINDS)}, as kind = "..." '
            "in its [record] table or a kind option"
        )
    if chosen not in KINDS:
        raise ConfigError(
            f"{table.where}: kind {chosen!r} is invalid: allowed are {', '.join(KINDS)}"
        )
    if sigma is not None and "sigma" not in opts:
        opts["sigma"] = sigma
    x_col, x_name, x_si, chans = _channels(table, chosen)
    columns = [x_col, *(j for j, _, _ in chans)]
    data = table.numbers(columns)

    def raw(j: int) -> FloatArray:
        return table.numbers([j])[:, 0]

    x = _si(table, x_col, x_si, 0.0, data[:, 0])
    _increasing(table, {"t": "time", "speed": "speed", "angle": "angle"}[x_name], x)
    channels = []
    for i, (j, name, si) in enumerate(chans, start=1):
        values = _si(table, j, si, ambient_pressure if si == "Pa" else 0.0, data[:, i])
        if name == "phi_block":
            _increasing(table, "encoder angle", values, strict=False)
        single = len(chans) == 1
        channels.append(
            Channel(name, table.header[j], si, values, _sigma(table, opts, j, si, single, raw))
        )
    return _record(table, Path(path), chosen, x_name, x_si, x, channels, opts, overrides)


def _record(
    table: Table,
    path: Path,
    kind: str,
    x_name: str,
    x_unit: str,
    x: FloatArray,
    channels: list[Channel],
    opts: Mapping[str, Any],
    overrides: dict[str, Any],
) -> Record:
    name = str(opts.get("name", path.stem))
    if not re.fullmatch(r"[A-Za-z0-9_.-]{1,64}", name):
        raise ConfigError(
            f"{table.where}: record name {quote(name)} is invalid: allowed are 1 to 64 letters, "
            "digits, '_', '-' and '.' (set name = ... in its [record] table)"
        )
    speed, chamber = opts.get("speed"), opts.get("chamber", 1)
    if kind == "indicator":
        if not isinstance(speed, int | float) or isinstance(speed, bool) or not speed > 0:
            raise ConfigError(
                f"{table.where} (indicator): speed = {speed!r} is invalid: allowed is the block "
                "speed of the measurement > 0 [rad/s], as speed = ... in its [record] table"
            )
        if chamber not in (1, 2) or isinstance(chamber, bool):
            raise ConfigError(
                f"{table.where}: chamber = {chamber!r} is invalid: allowed are 1 and 2"
            )
    return Record(
        name=name,
        path=str(path),
        kind=kind,
        x_name=x_name,
        x_unit=x_unit,
        x=x,  # type: ignore[arg-type]
        channels=tuple(channels),
        overrides=dict(overrides),
        speed=float(speed) if kind == "indicator" else None,
        chamber=int(chamber),
    )
