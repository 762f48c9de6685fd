"""Helpers of the identification tests: synthetic records made by rotcyl itself.

A module of its own name (not ``conftest``): the test files import it by that name, which
no other folder's helpers share.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: The true engine of the coast-down tests: the paper's mechanism (equal piston and stone
#: masses, so the reduced inertia J is constant), a viscous block damper and a constant
#: resisting torque on output 2 (a dry-friction-like loss while the shaft turns forward).
TRUE = {
    "mass.block_inertia": 1.0,
    "damping.block": 2.0,
    "load.output2_torque": 2.0,
}
#: A short record: 6 s from 20 rad/s down to 3.9 rad/s, 121 samples (a rigid run of a few
#: milliseconds). The speed must fall far: over a narrow speed range a viscous loss b ω
#: and a constant torque T look alike (the fit says so: over 3 s, down to 9 rad/s, the
#: three keys come out strongly correlated).
SETTINGS = ["simulation.t_end=6", "simulation.output_dt=0.05"]
#: The known flywheel of the second coast-down (output 2 carries 10 kg m^2 instead of 1:
#: the reduced inertia J goes from 8.25 to 17.25 kg m^2).
FLYWHEEL = {"mass.output2_inertia": 10.0}


def true_config(**extra: float):
    import rotcyl

    return rotcyl.preset("paper", SETTINGS).with_values({**TRUE, **extra})


def write_csv(
    path: Path, columns: Mapping[str, Any], record: Mapping[str, Any] | None = None
) -> Path:
    """A record file: an optional ``[record]`` table in the comments, then the columns."""
    lines = []
    if record is not None:
        lines.append("# [record]")
        for key, value in record.items():
            text = f'"{value}"' if isinstance(value, str) else repr(value)
            lines.append(f"# {key} = {text}")
    lines.append(",".join(columns))
    for row in zip(*columns.values(), strict=True):
        lines.append(",".join(repr(float(v)) for v in row))
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def coastdown_csv(
    path: Path,
    config,
    overrides: Mapping[str, float] | None = None,
    noise: float = 0.0,
    seed: int = 0,
    sigma_option: bool = False,
) -> Path:
    """The coast-down of ``config`` (with ``overrides``) as a record file, in rad/s."""
    import rotcyl

    run = rotcyl.simulate(config.with_values(dict(overrides or {})))
    omega = run["omega_block"].copy()
    if noise:
        omega += np.random.default_rng(seed).normal(0.0, noise, omega.size)
    record: dict[str, Any] = {"kind": "coastdown", **(overrides or {})}
    if sigma_option:
        record["sigma"] = noise
    return write_csv(path, {"t [s]": run["t"], "omega [rad/s]": omega}, record)
