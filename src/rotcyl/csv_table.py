"""Reading a small measured table from CSV: a header with units, then rows of numbers.

The one reader of rotcyl's input tables: measured indicator records
(:mod:`rotcyl.studies.pv_compare.indicator_file`), identification records
(:mod:`rotcyl.studies.identify.records`), load time series (``load.load_file``) and speed
profiles (``control.profile_file``). It is tolerant in form and strict in meaning:

* Lines starting with ``#`` and blank lines are skipped (the comment lines are kept apart,
  for a caller that reads a table of options from them); the delimiter is the header's:
  a comma, semicolon, tab or spaces; with a semicolon or tab a decimal comma is read too.
* The first row names the columns. A column's unit is stated either in the name
  (``time [s]``, ``torque (N m)``, ``p/bar``, ``speed_kmh``) or in a units row right below
  the header (a row that is not all numbers).

What the columns mean and which units are allowed is the caller's: this module only
splits the text. Every problem is one :class:`~rotcyl.errors.ConfigError` line naming the
file.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError


@dataclass(frozen=True)
class CsvTable:
    """The text of a table, split into cells.

    Attributes
    ----------
    header : tuple of str
        The header's cells, as written.
    names : tuple of str
        Column names, lower case, without their units.
    units : tuple of str
        Each column's unit, lower case (``""`` when none is stated).
    rows : tuple of tuple of str
        The data rows' cells (every row has as many as the header).
    where : str
        How messages name the file (``"measured file 'x.csv'"``).
    comments : tuple of str
        The comment lines, ``#`` and what comes before it removed, in order.
    """

    header: tuple[str, ...]
    names: tuple[str, ...]
    units: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    where: str
    comments: tuple[str, ...] = ()

    def numbers(self, columns: Sequence[int]) -> FloatArray:
        """The ``columns`` (indices) as floats, shape (rows, len(columns)).

        Raises
        ------
        ConfigError
            A cell that is not a finite number (its data row named).
        """
        data = []
        for k, cells in enumerate(self.rows):
            values = [number(cells[j]) for j in columns]
            if any(v is None or not math.isfinite(v) for v in values):
                raise ConfigError(
                    f"{self.where}: data row {k + 1} holds a value that is not a finite number"
                )
            data.append(values)
        return np.array(data, dtype=float).reshape(len(data), len(columns))


def delimiter(header: str) -> str | None:
    """The header's delimiter: comma, semicolon or tab; None for spaces."""
    for sep in (",", ";", "\t"):
        if sep in header:
            return sep
    return None


def split(line: str, sep: str | None) -> list[str]:
    """The cells of ``line`` (a decimal comma read as a point with ``;`` or tab)."""
    cells = line.split(sep) if sep is not None else line.split()
    if sep in (";", "\t"):  # a decimal comma goes with these delimiters
        cells = [c.replace(",", ".") for c in cells]
    return [c.strip() for c in cells]


def number(cell: str) -> float | None:
    """``cell`` as a float, or None when it is not a number."""
    try:
        return float(cell)
    except ValueError:
        return None


def name_and_unit(header: str, is_unit: Callable[[str], bool]) -> tuple[str, str]:
    """``"angle [deg]"`` -> ("angle", "deg"); ``"p/bar"`` -> ("p", "bar"); no unit: "".

    ``"p_bar"`` and ``"p bar"`` split at the last ``_`` or space only where ``is_unit``
    accepts what follows (so ``"crank_angle"`` stays one name).
    """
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
            if is_unit(unit.strip()):
                return name.strip(), unit.strip()
    return text, ""


def bare_unit(cell: str) -> str:
    """A units-row cell without its brackets: ``"[deg]"`` -> ``"deg"`` (``"bar(g)"`` kept)."""
    text = " ".join(cell.strip().lower().split())
    match = re.fullmatch(r"[\[(](.*)[\])]", text)
    return match[1].strip() if match else text


def read_table(
    path: str | Path,
    where: str | None,
    is_unit: Callable[[str], object],
    example: str,
    min_rows: int,
) -> CsvTable:
    """Read ``path`` into a :class:`CsvTable` (module docstring).

    Parameters
    ----------
    path : str or Path
        The CSV file (UTF-8, a byte-order mark allowed).
    where : str or None
        How messages name the file (None: ``measured file 'NAME'``).
    is_unit : callable
        Whether a word is a unit the caller knows (for names like ``p_bar``; a true value).
    example : str
        A header the caller accepts, shown when the file has none.
    min_rows : int
        Data rows the file needs at least.

    Raises
    ------
    ConfigError
        Unreadable, empty, no header, a row of the wrong length, too few rows.
    """
    if where is None:
        where = f"measured file {quote(Path(path).name)}"
    try:
        text = Path(path).read_text(encoding="utf-8-sig")
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{where} cannot be read: {exc.__class__.__name__}: {exc}") from None
    kept = [ln for ln in text.splitlines() if ln.strip()]
    comments = tuple(ln.lstrip()[1:] for ln in kept if ln.lstrip().startswith("#"))
    lines = [ln for ln in kept if not ln.lstrip().startswith("#")]
    if not lines:
        raise ConfigError(f"{where} is empty: allowed is a header row and at least {min_rows} rows")
    sep = delimiter(lines[0])
    header = split(lines[0], sep)
    if all(number(c) is not None for c in header):
        raise ConfigError(
            f"{where} has no header row: allowed is a first row naming the columns, e.g. "
            f"{quote(example)}"
        )
    names, units = zip(*(name_and_unit(h, lambda u: bool(is_unit(u))) for h in header), strict=True)
    unit_list = list(units)
    body = lines[1:]
    if body and not all(number(c) is not None for c in split(body[0], sep)):
        row = [bare_unit(c) for c in split(body[0], sep)]
        if len(row) != len(header):
            raise ConfigError(
                f"{where}: the units row has {len(row)} cells, the header {len(header)}"
            )
        unit_list = [u or r for u, r in zip(unit_list, row, strict=True)]
        body = body[1:]
    rows = []
    for k, line in enumerate(body):
        cells = split(line, sep)
        if len(cells) != len(header):
            raise ConfigError(
                f"{where}: data row {k + 1} has {len(cells)} cells, the header {len(header)}"
            )
        rows.append(tuple(cells))
    if len(rows) < min_rows:
        raise ConfigError(f"{where} has {len(rows)} data rows: allowed is at least {min_rows}")
    return CsvTable(
        header=tuple(header),
        names=tuple(names),
        units=tuple(u.strip() for u in unit_list),
        rows=tuple(rows),
        where=where,
        comments=comments,
    )
