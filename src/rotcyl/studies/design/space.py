"""The designs of a sweep: a full grid, a quasi-random or Latin-hypercube sample, or a table.

A :class:`DesignSpace` is a table of N designs over K dotted config keys (``mass.piston_mass``).
Samples come from :mod:`scipy.stats.qmc` on the unit cube, scaled to the ranges:
``lhs`` (Latin hypercube), ``sobol`` (scrambled Sobol'; N should be a power of 2 for its
balance properties, which is warned about, not enforced) and ``halton`` (scrambled). The
seed makes every sample reproducible.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.errors import ConfigError

SampleMethod = Literal["lhs", "sobol", "halton"]
SAMPLE_METHODS: tuple[str, ...] = ("lhs", "sobol", "halton")
#: Most designs one sweep may hold [-] (a table of 10 million rows is ~1 GB of CSV).
MAX_DESIGNS = 10_000_000


@dataclass(frozen=True)
class DesignSpace:
    """N designs over K config keys.

    Attributes
    ----------
    keys : tuple of str
        Dotted config keys, one per column of ``values``.
    values : ndarray
        Shape (N, K): design i sets ``keys[k]`` to ``values[i, k]`` (SI units).
    kind : str
        ``grid``, ``lhs``, ``sobol``, ``halton`` or ``table``.
    bounds : dict of str to (float, float)
        The range of each key (for a table: its min and max).
    seed : int or None
        The sample's seed.
    """

    keys: tuple[str, ...]
    values: FloatArray
    kind: str
    bounds: dict[str, tuple[float, float]]
    seed: int | None = None

    def __len__(self) -> int:
        return int(self.values.shape[0])

    def design(self, i: int) -> dict[str, float]:
        """The i-th design as ``{key: value}``."""
        return {k: float(v) for k, v in zip(self.keys, self.values[i], strict=True)}

    def columns(self) -> dict[str, FloatArray]:
        """``{key: values}``, one array of N per key."""
        return {k: self.values[:, j] for j, k in enumerate(self.keys)}

    def to_dict(self) -> dict[str, object]:
        """The space for summary.json."""
        return {
            "kind": self.kind,
            "designs": len(self),
            "keys": list(self.keys),
            "bounds": {k: list(b) for k, b in self.bounds.items()},
            "seed": self.seed,
        }


def check_range(key: str, spec: object, strict: bool = False) -> tuple[float, float]:
    """``(low, high)`` of the range ``spec`` of ``key``: two finite numbers, low <= high
    (``strict``: low < high). A boolean or a string is not a number (the config's guard,
    :func:`rotcyl.config.numbers.plain_number`).

    Raises
    ------
    ConfigError
        ``range of KEY = ... is invalid: allowed is LOW:HIGH with finite LOW < HIGH``.
    """
    from rotcyl.config.numbers import plain_number
    from rotcyl.config.text import quote

    order = "LOW < HIGH" if strict else "LOW <= HIGH"
    allowed = f"LOW:HIGH with finite {order}"
    try:
        ends = tuple(spec) if not isinstance(spec, str | bytes) else ()
    except TypeError:  # not a sequence at all
        ends = ()
    if len(ends) != 2:
        raise ConfigError(f"range of {key} = {quote(spec)} is invalid: allowed is {allowed}")
    lo, hi = (plain_number(f"range of {key}", v, allowed) for v in ends)
    if not (lo < hi or (lo == hi and not strict)):
        raise ConfigError(f"range of {key} = {lo:g}:{hi:g} is invalid: allowed is {allowed}")
    return lo, hi


def _check_count(n: int) -> None:
    if not 1 <= n <= MAX_DESIGNS:
        raise ConfigError(
            f"the sweep has {n} designs: allowed are 1 to {MAX_DESIGNS} (fewer values per key, "
            "or fewer sampled designs)"
        )


def grid(vary: Mapping[str, tuple[float, float, int]]) -> DesignSpace:
    """The full grid: each key at N_k evenly spaced values from LOW to HIGH.

    Parameters
    ----------
    vary : mapping of str to (float, float, int)
        ``{key: (low, high, n)}``; n = 1 gives ``low`` alone.

    Raises
    ------
    ConfigError
        An empty mapping, a bad range or count, or more than :data:`MAX_DESIGNS` designs.
    """
    if not vary:
        raise ConfigError("a sweep needs at least one key to vary: allowed is KEY=LOW:HIGH:N")
    axes = []
    for key, spec in vary.items():
        if len(spec) != 3:
            raise ConfigError(
                f"{key} needs LOW:HIGH:N on a grid: allowed is three numbers (or a sample "
                "method with LOW:HIGH)"
            )
        lo, hi = check_range(key, tuple(spec[:2]))
        n = spec[2]
        if isinstance(n, bool) or not (isinstance(n, int | np.integer) and 1 <= n <= MAX_DESIGNS):
            raise ConfigError(f"N of {key} = {n!r} is invalid: allowed is an integer >= 1")
        axes.append(np.linspace(lo, hi, int(n)) if n > 1 else np.array([lo]))
    _check_count(math.prod(a.size for a in axes))
    values = np.array(list(itertools.product(*axes)), dtype=float)
    bounds = {k: check_range(k, tuple(spec[:2])) for k, spec in vary.items()}
    return DesignSpace(tuple(vary), values, "grid", bounds)


def sample(
    vary: Mapping[str, Sequence[float]], method: str, n: int, seed: int = 0
) -> DesignSpace:
    """N designs drawn by ``method`` from the box of the ranges.

    Parameters
    ----------
    vary : mapping of str to (float, float)
        ``{key: (low, high)}``.
    method : {"lhs", "sobol", "halton"}
        The sampler of :mod:`scipy.stats.qmc`.
    n : int
        Number of designs.
    seed : int
        Seed of the (scrambled) sampler.
    """
    from scipy.stats import qmc

    if not vary:
        raise ConfigError("a sweep needs at least one key to vary: allowed is KEY=LOW:HIGH")
    if method not in SAMPLE_METHODS:
        raise ConfigError(
            f"sample method {method!r} is invalid: allowed are {', '.join(SAMPLE_METHODS)}"
        )
    _check_count(n)
    lows, highs = [], []
    for key, spec in vary.items():
        if len(spec) != 2:
            raise ConfigError(f"{key} needs a range to sample: allowed is two numbers LOW, HIGH")
        lo, hi = check_range(key, spec)
        lows.append(lo)
        highs.append(hi)
    d = len(vary)
    if method == "lhs":
        sampler: qmc.QMCEngine = qmc.LatinHypercube(d=d, seed=seed)
    elif method == "sobol":
        sampler = qmc.Sobol(d=d, scramble=True, seed=seed)
    else:
        sampler = qmc.Halton(d=d, scramble=True, seed=seed)
    import warnings

    with warnings.catch_warnings():  # Sobol' balance needs 2^m points: documented, not enforced
        warnings.simplefilter("ignore", UserWarning)
        unit = sampler.random(n)
    lo_a, hi_a = np.array(lows), np.array(highs)
    values = lo_a + unit * (hi_a - lo_a)
    bounds = {k: (lo, hi) for k, lo, hi in zip(vary, lows, highs, strict=True)}
    return DesignSpace(tuple(vary), values, method, bounds, seed)


def from_table(table: Mapping[str, ArrayLike]) -> DesignSpace:
    """Designs given as columns ``{key: values}`` of one length."""
    if not table:
        raise ConfigError("a designs table needs at least one column: allowed is KEY columns")
    arrays = {}
    from rotcyl.config.numbers import number_array
    from rotcyl.config.text import quote

    for key, raw in table.items():
        where = f"designs column {quote(key)}"
        a = number_array(where, raw, "finite numbers, one per design")
        if a.ndim != 1:
            raise ConfigError(f"{where} is invalid: allowed is one number per design")
        arrays[key] = a
    sizes = {a.size for a in arrays.values()}
    if len(sizes) != 1:
        raise ConfigError("designs columns have different lengths: allowed is one per design")
    _check_count(sizes.pop())
    values = np.column_stack(list(arrays.values()))
    bounds = {k: (float(a.min()), float(a.max())) for k, a in arrays.items()}
    return DesignSpace(tuple(arrays), values, "table", bounds)


def read_designs(path: Path) -> DesignSpace:
    """A designs table from a CSV file: a header of dotted keys, one row per design.

    The file is read by the rules of every input file
    (:func:`rotcyl.config.text.read_input_text`: a regular UTF-8 file of at most
    :data:`~rotcyl.config.text.MAX_TABLE_BYTES`, every cell at most
    :data:`~rotcyl.config.text.MAX_CELL_CHARS` characters). Lines starting with ``#`` and
    blank lines are skipped.

    Raises
    ------
    ConfigError
        One line naming the file (and the line and column of a bad cell): unreadable, too
        large, not a regular file, not UTF-8, a key given twice or empty in the header, a
        row of another length, a cell that is not a number.
    """
    from rotcyl.config.text import MAX_TABLE_BYTES, csv_rows, quote, read_input_text

    label = f"designs file {quote(str(path), 120)}"
    allowed = (
        f"allowed is a regular CSV file of at most {MAX_TABLE_BYTES} bytes: a header of keys "
        "and one row per design"
    )
    text = read_input_text(path, label, MAX_TABLE_BYTES, allowed, kind="CSV text")
    rows = [
        (line, r)
        for line, r in csv_rows(text, label)
        if r and any(c.strip() for c in r) and not r[0].lstrip().startswith("#")
    ]
    if len(rows) < 2:
        raise ConfigError(f"{label}: allowed is a header of keys and at least one row")
    header = [h.strip() for h in rows[0][1]]
    for column, key in enumerate(header, start=1):
        if not key:
            raise ConfigError(f"{label}: column {column} of the header names no key: {allowed}")
        if header.index(key) != column - 1:
            raise ConfigError(
                f"{label}: the header names {quote(key)} twice (columns "
                f"{header.index(key) + 1} and {column}): allowed is each key once"
            )
    table: dict[str, list[float]] = {h: [] for h in header}
    for line, row in rows[1:]:
        if len(row) != len(header):
            raise ConfigError(
                f"{label} line {line} has {len(row)} fields: allowed is {len(header)}"
            )
        for h, text_ in zip(header, row, strict=True):
            try:
                table[h].append(float(text_))
            except ValueError:
                raise ConfigError(
                    f"{label} line {line}, column {quote(h)}: {quote(text_)} is not a number"
                ) from None
    return from_table(table)
