"""The journal of a sweep: finished rows appended to a CSV file as they finish.

The first line is ``# rotcyl sweep journal <fingerprint>`` (a hash of the config, the
designs and the metrics), the second the header; then one whole row per finished design,
flushed and fsynced batch by batch. A last row cut short (a kill mid-write) is ignored when
the journal is read back, so its design runs again, and cut off before new rows are
appended. Any other damaged line is refused in one line naming it (the journal is kept).
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Iterator, Sequence
from pathlib import Path

import numpy as np

from rotcyl.config.parameters import EngineConfig
from rotcyl.config.text import open_input, quote
from rotcyl.errors import ConfigError
from rotcyl.studies.design.space import DesignSpace

JOURNAL_MAGIC = "# rotcyl sweep journal"


def row_text(
    i: int, design: Sequence[float], metrics: Sequence[float], status: str, reason: str
) -> str:
    """One whole row; the reason is always quoted, CSV style (``"`` doubled)."""
    fields = [str(i), *map(repr, map(float, design)), *map(repr, map(float, metrics)), status]
    quoted = '"' + reason.replace("\n", " ").replace('"', '""') + '"'
    return ",".join(fields) + "," + quoted + "\n"


def fingerprint(config: EngineConfig, space: DesignSpace, metrics: Sequence[str]) -> str:
    """Hash of what decides the sweep's rows (the config, the designs, the metrics)."""
    digest = hashlib.sha256()
    digest.update(json.dumps(config.to_dict(), sort_keys=True, default=str).encode())
    digest.update(json.dumps(list(space.keys)).encode())
    digest.update(np.ascontiguousarray(space.values).tobytes())
    digest.update(json.dumps(list(metrics)).encode())
    return digest.hexdigest()[:32]


#: The longest line a journal row may have [bytes] (numbers and a one-line reason).
MAX_ROW_BYTES = 1 << 16
#: Statuses a row may have.
STATUSES = ("ok", "failed")


def _damaged(path: Path, line: int, why: str) -> ConfigError:
    return ConfigError(
        f"sweep journal {quote(str(path), 120)} line {line} is damaged ({why}): the journal "
        "is kept; allowed is a journal as rotcyl wrote it (remove that line to run its "
        "design again, or the journal to start over)"
    )


def _parse_row(
    path: Path, number: int, raw: bytes, space: DesignSpace, m: int
) -> tuple[int, list[float], str, str]:
    """One whole row: ``(design, metrics, status, reason)``, or a damaged-line error."""
    try:
        line = raw.decode("utf-8").rstrip("\n")
    except UnicodeDecodeError as exc:
        raise _damaged(path, number, f"not UTF-8 at byte {exc.start}") from None
    head, sep, reason = line.partition(',"')
    parts = head.split(",")
    k = len(space.keys)
    if not sep or not reason.endswith('"') or len(parts) != 1 + k + m + 1:
        raise _damaged(path, number, f"expected {k + m + 3} fields, design to reason")
    try:
        i = int(parts[0])
    except ValueError:
        raise _damaged(path, number, f"design number {quote(parts[0], 20)}") from None
    if not 0 <= i < len(space):
        raise _damaged(path, number, f"design number {i} of a sweep of {len(space)}")
    try:
        design = [float(v) for v in parts[1 : 1 + k]]
        metrics = [float(v) for v in parts[1 + k : 1 + k + m]]
    except ValueError:
        raise _damaged(path, number, "a value that is not a number") from None
    if not np.array_equal(np.asarray(design), space.values[i]):
        raise _damaged(path, number, f"the values of design {i} differ from the sweep's")
    status = parts[-1]
    if status not in STATUSES:
        raise _damaged(path, number, f"status {quote(status, 20)}")
    return i, metrics, status, reason[:-1].replace('""', '"')  # CSV's doubled quotes


def journal_rows(
    path: Path, print_: str, space: DesignSpace, metrics: Sequence[str], header: str | None = None
) -> Iterator[tuple[int, list[float], str, str]]:
    """The finished rows of a journal, one by one: ``(design, metrics, status, reason)``.

    The journal is read by the rules of every input file (a regular file, no pipe or
    device: :func:`rotcyl.config.text.open_input`), line by line (a journal of millions
    of rows is never held whole). A last row cut short (a kill mid-write) ends the rows:
    its design runs again.

    Raises
    ------
    ConfigError
        A file that is not this sweep's journal (another sweep, or not a journal at all),
        or a damaged line (naming it; the journal is kept).
    """
    label = f"sweep journal {quote(str(path), 120)}"
    fd = open_input(path, label, "allowed is the journal file rotcyl wrote beside the output folder")
    with os.fdopen(fd, "rb") as fh:
        first = fh.readline(MAX_ROW_BYTES)
        if not first.startswith(JOURNAL_MAGIC.encode()):
            raise ConfigError(f"{path} is not a rotcyl sweep journal: it is left alone")
        if first.split()[-1].decode("utf-8", "replace") != print_:
            raise ConfigError(
                f"sweep journal {path} belongs to another sweep (config, designs or metrics "
                "differ): allowed is resuming the same sweep"
            )
        columns = fh.readline(MAX_ROW_BYTES)
        if header is not None and columns.endswith(b"\n") and columns.decode("utf-8", "replace") != header:
            raise _damaged(path, 2, "its header is not the sweep's columns")
        for number, raw in enumerate(iter(lambda: fh.readline(MAX_ROW_BYTES + 1), b""), start=3):
            if not raw.endswith(b"\n"):
                if len(raw) > MAX_ROW_BYTES:
                    raise _damaged(path, number, f"longer than {MAX_ROW_BYTES} bytes")
                return  # a row cut short by a kill: run that design again
            yield _parse_row(path, number, raw, space, len(metrics))


def read_journal(
    path: Path, print_: str, space: DesignSpace, metrics: Sequence[str]
) -> dict[int, tuple[list[float], str, str]]:
    """The finished rows of a journal: ``{design: (metrics, status, reason)}``
    (:func:`journal_rows`, gathered)."""
    return {i: (vals, st, why) for i, vals, st, why in journal_rows(path, print_, space, metrics)}


def whole_rows_end(path: Path) -> int:
    """The size of the journal up to its last whole row [bytes] (a row cut short by a
    kill is cut off before rows are appended, so no appended row joins it)."""
    with open(path, "rb") as fh:
        fh.seek(0, os.SEEK_END)
        end = fh.tell()
        step = 1 << 16
        while end > 0:
            start = max(0, end - step)
            fh.seek(start)
            block = fh.read(end - start)
            cut = block.rfind(b"\n")
            if cut >= 0:
                return start + cut + 1
            end = start
    return 0


class Journal:
    """Appends whole rows to the journal and flushes each batch to disk."""

    def __init__(self, path: Path | None, header: str, print_: str, fresh: bool) -> None:
        self.fh = None
        self.path, self.fresh, self.rows = path, fresh, 0
        if path is None:
            return
        if fresh:
            with open(path, "x", encoding="utf-8") as fh:  # never replaces a file
                fh.write(f"{JOURNAL_MAGIC} {print_}\n{header}")
        else:
            end = whole_rows_end(path)
            if end < path.stat().st_size:
                os.truncate(path, end)  # the cut-short row of a kill, run again
        self.fh = open(path, "a", encoding="utf-8")  # noqa: SIM115 - closed in close()

    def write(self, rows: Iterable[str]) -> None:
        if self.fh is not None:
            rows = list(rows)
            self.fh.writelines(rows)
            self.rows += len(rows)
            self.fh.flush()
            os.fsync(self.fh.fileno())

    def close(self) -> None:
        if self.fh is not None:
            self.fh.close()

    def discard_if_empty(self) -> None:
        """Remove the journal this sweep created when it holds no row (a user error, an
        unreachable scheduler, an interruption before the first design finished): there
        is nothing to resume, and a header alone would block the next sweep."""
        if self.path is not None and self.fresh and self.rows == 0:
            self.path.unlink(missing_ok=True)
