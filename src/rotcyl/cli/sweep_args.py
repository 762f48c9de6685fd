"""The arguments of ``rotcyl sweep``: ``--vary KEY=A:B[:N]`` and ``--metrics M1,M2``."""

from __future__ import annotations

import math
from pathlib import Path

from rotcyl.cli.library import ConfigError, quote


def parse_vary(items: list[str], sampled: bool) -> dict[str, tuple[float, ...]]:
    """``["mass.piston_mass=0.5:2:4", ...]`` as ``{key: (low, high, n)}``.

    With ``sampled`` (``--sample``) each item is ``KEY=LOW:HIGH``; else ``KEY=LOW:HIGH:N``.
    """
    want = "KEY=LOW:HIGH" if sampled else "KEY=LOW:HIGH:N"
    out: dict[str, tuple[float, ...]] = {}
    for item in items:
        key, sep, spec = item.partition("=")
        parts = spec.split(":")
        if not sep or not key.strip() or len(parts) != (2 if sampled else 3):
            raise ConfigError(f"--vary {quote(item)} is invalid: allowed is {want}")
        try:
            lo, hi = float(parts[0]), float(parts[1])
        except ValueError:
            raise ConfigError(f"--vary {quote(item)} is invalid: LOW and HIGH must be numbers") from None
        if not (math.isfinite(lo) and math.isfinite(hi) and lo <= hi):
            raise ConfigError(f"--vary {quote(item)} is invalid: allowed is finite LOW <= HIGH")
        if key.strip() in out:
            raise ConfigError(f"--vary {quote(key)} is given twice: allowed is once per key")
        if sampled:
            out[key.strip()] = (lo, hi)
            continue
        try:
            n = int(parts[2])
        except ValueError:
            n = 0
        if n < 1:
            raise ConfigError(f"--vary {quote(item)} is invalid: N must be an integer >= 1")
        out[key.strip()] = (lo, hi, n)
    return out


def parse_list(text: str | None, option: str, count: int | None = None) -> list[str]:
    """A comma-separated list (``--metrics``, ``--pareto``), stripped, none empty."""
    if text is None:
        return []
    items = [t.strip() for t in text.split(",")]
    if not all(items) or (count is not None and len(items) != count):
        allowed = f"{count} comma-separated names" if count else "comma-separated names"
        raise ConfigError(f"{option} {quote(text)} is invalid: allowed are {allowed}")
    return items


def journal_path(out: str) -> Path:
    """The journal of the sweep into ``out``: a hidden file beside the output folder."""
    folder = Path(out).absolute()
    return folder.parent / f".{folder.name}.sweep-journal.csv"
