"""The journal of a sweep: finished rows appended to a CSV file as they finish.

The first line is ``# rotcyl sweep journal <fingerprint>`` (a hash of the config, the
designs and the metrics), the second the header; then one whole row per finished design,
flushed and fsynced batch by batch. A row cut short (a kill mid-write) and anything after
it are ignored when the journal is read back, so those designs run again.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Sequence
from pathlib import Path

import numpy as np

from rotcyl.config.parameters import EngineConfig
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


def read_journal(
    path: Path, print_: str, space: DesignSpace, metrics: Sequence[str]
) -> dict[int, tuple[list[float], str, str]]:
    """The finished rows of a journal: ``{design: (metrics, status, reason)}``.

    Raises
    ------
    ConfigError
        A file that is not this sweep's journal (another sweep, or not a journal at all).
    """
    try:
        lines = path.read_text(encoding="utf-8").splitlines(keepends=True)
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"sweep journal {path} cannot be read ({type(exc).__name__})") from None
    if not lines or not lines[0].startswith(JOURNAL_MAGIC):
        raise ConfigError(f"{path} is not a rotcyl sweep journal: it is left alone")
    if lines[0].split()[-1] != print_:
        raise ConfigError(
            f"sweep journal {path} belongs to another sweep (config, designs or metrics "
            "differ): allowed is resuming the same sweep"
        )
    done: dict[int, tuple[list[float], str, str]] = {}
    k, m = len(space.keys), len(metrics)
    for line in lines[2:]:
        if not line.endswith("\n"):
            break  # a row cut short by a kill: run that design again
        head, _, reason = line.rstrip("\n").partition(',"')
        parts = head.split(",")
        if len(parts) != 1 + k + m + 1:
            break
        i = int(parts[0])
        why = reason[:-1].replace('""', '"')  # the closing quote, then CSV's doubling
        done[i] = ([float(v) for v in parts[1 + k : 1 + k + m]], parts[-1], why)
    return done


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
        """Remove the journal this sweep created when it holds no row (a user error)."""
        if self.path is not None and self.fresh and self.rows == 0:
            self.path.unlink(missing_ok=True)
