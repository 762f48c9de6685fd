"""``--gas-force FILE``: a gas-force or pressure profile over one revolution, from a CSV file.

The file has a header row and one row per block angle: ``phi`` [rad] and either
``force`` [N] (the net gas force on the piston unit along +u) or ``p1``, ``p2`` [Pa]
(the chamber pressures, giving (p2 - p1) A with the config's bore). The angles are taken
modulo 2 pi and interpolated linearly and periodically.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from rotcyl.cli.library import ConfigError

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.cli.library import FloatArray


def read_gas_profile(
    path: str | Path, bore: float, option: str = "--gas-force"
) -> Callable[[FloatArray], FloatArray]:
    """The profile in ``path`` as F(phi) [N] on the piston unit along +u.

    Raises
    ------
    ConfigError
        One line naming ``option`` and the file: unreadable, no ``phi`` with ``force`` or
        ``p1`` and ``p2``, a non-number, fewer than 4 distinct angles.
    """
    where = f"{option} {path}"
    allowed = "allowed is a CSV with a header phi,force [rad, N] or phi,p1,p2 [rad, Pa]"
    try:
        with open(path, encoding="utf-8", newline="") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"{where} cannot be read ({type(exc).__name__}): {allowed}") from None
    if not rows:
        raise ConfigError(f"{where} is empty: {allowed}")
    header = [h.strip() for h in rows[0]]
    names = ["phi", "force"] if "force" in header else ["phi", "p1", "p2"]
    if not set(names) <= set(header):
        raise ConfigError(f"{where} has the columns {header}: {allowed}")
    index = [header.index(n) for n in names]
    values = []
    for number, row in enumerate(rows[1:], start=2):
        if not any(cell.strip() for cell in row):
            continue
        try:
            values.append([float(row[i]) for i in index])
        except (ValueError, IndexError):
            raise ConfigError(
                f"{where} line {number} is not {len(names)} numbers: {allowed}"
            ) from None
    data = np.asarray(values, dtype=float).reshape(-1, len(names))
    if not np.all(np.isfinite(data)):
        raise ConfigError(f"{where} holds a non-finite number: {allowed}")
    phi = np.mod(data[:, 0], 2.0 * math.pi)
    force = data[:, 1] if len(names) == 2 else (data[:, 2] - data[:, 1]) * 0.25 * math.pi * bore**2
    phi, keep = np.unique(phi, return_index=True)
    if phi.size < 4:
        raise ConfigError(f"{where} has {phi.size} distinct angles: allowed are at least 4")
    force = force[keep]

    def profile(angle: FloatArray) -> FloatArray:
        return np.interp(np.mod(angle, 2.0 * math.pi), phi, force, period=2.0 * math.pi)

    return profile
