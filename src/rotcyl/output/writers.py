"""Atomic writers of the text, JSON and timeseries.csv files every result writes, and the
version they carry.

Each file is written to a temporary file in its folder and renamed into place, so a
failed write leaves nothing half-written; output folders as a whole are built by
:mod:`rotcyl.output.folder`.
"""

from __future__ import annotations

import functools
import json
import math
import os
import tempfile
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.lazy_columns import column_blocks
from rotcyl.output.sampled import Sampled


@functools.lru_cache(maxsize=1)
def version() -> str:
    """The installed rotcyl version (read once per process: 35 ms of package metadata)."""
    from importlib import metadata

    try:
        return metadata.version("rotcyl")
    except metadata.PackageNotFoundError:  # pragma: no cover - source tree without install
        return "0+unknown"


def _json_safe(obj: Any) -> Any:
    if isinstance(obj, Mapping):
        return {str(k): _json_safe(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_json_safe(v) for v in obj]
    if isinstance(obj, np.generic):
        obj = obj.item()
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def write_text_atomic(path: Path, text: str | Iterable[str]) -> None:
    """Write a text file via a temporary file in the same folder, then rename.

    ``text`` is the whole text, or an iterable of its pieces written as they come (a
    long table is then never held in memory as one string).
    """
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8", newline="") as fh:
            if isinstance(text, str):
                fh.write(text)
            else:
                fh.writelines(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_json(path: Path, data: Mapping[str, Any]) -> None:
    """Write a JSON document atomically (non-finite floats become null)."""
    write_text_atomic(path, json.dumps(_json_safe(data), indent=2) + "\n")


#: Samples formatted per piece of a streamed timeseries.csv [-].
CSV_ROWS_PER_PIECE = 4096


def timeseries_pieces(result: Sampled) -> Iterator[str]:
    """The timeseries.csv text in pieces: the header row, then blocks of sample rows.

    Every value is ``repr(float)``: the shortest text that reads back to the same double
    (formatted in compiled code, :func:`rotcyl.output.float_text.csv_rows`).
    """
    from rotcyl.output.float_text import csv_rows

    names = result.column_names
    yield ",".join(names) + "\n"
    # lazy columns: every column computed a piece at a time, never held whole
    for piece in column_blocks(result.columns, names, CSV_ROWS_PER_PIECE):
        yield csv_rows(np.column_stack([np.asarray(piece[n], dtype=float) for n in names]))


def timeseries_csv(result: Sampled) -> str:
    """The timeseries.csv text: a header row, then one row per sample."""
    return "".join(timeseries_pieces(result))


def write_timeseries(path: Path, result: Sampled) -> None:
    """Write timeseries.csv atomically, streamed in pieces (:func:`timeseries_pieces`)."""
    write_text_atomic(path, timeseries_pieces(result))


def read_timeseries(path: Path) -> dict[str, FloatArray]:
    """Read a timeseries.csv back into columns."""
    with open(path, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    return {name: data[:, i] for i, name in enumerate(header)}
