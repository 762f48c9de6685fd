"""Helpers shared by the tests: the command line in-process, configs, oracles."""

from __future__ import annotations

import math
import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from rotcyl.cli import main
from rotcyl.config.air import Pneumatics
from rotcyl.config.parameters import EngineConfig


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    """Run ``rotcyl ARGV`` in-process; returns (exit code, stdout, stderr)."""
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def write_config(tmp_path: Path, text: str) -> Path:
    """Write ``text`` to ``tmp_path/c.toml`` and return its path."""
    path = tmp_path / "c.toml"
    path.write_text(text, encoding="utf-8")
    return path


def quasi_static_drive(
    swept: float,
    cut_off: float,
    wall_heat: float,
    *,
    supply_pressure: float = 6.0e5,
    ambient_pressure: float = 101325.0,
    gas: str = "ideal",
) -> Pneumatics:
    """The drive of the closed-form cycle checks: admission 0 to ``cut_off`` [rad],
    exhaust π to 2π, a huge conductance (1e-7 m^3/(s Pa)), 1e-3 rad port ramps, a dead
    volume of 1e-4 of ``swept`` [m^3], wall heat ``wall_heat`` [W/(m^2 K)]: run slowly,
    its cycles approach the ideal ones (isothermal for a large ``wall_heat``, adiabatic
    for 0)."""
    return Pneumatics(
        supply_pressure=supply_pressure,
        ambient_pressure=ambient_pressure,
        dead_volume=1e-4 * swept,
        admission_start=0.0,
        admission_end=cut_off,
        exhaust_start=math.pi,
        exhaust_end=2.0 * math.pi,
        port_ramp=1e-3,
        supply_conductance=1e-7,
        exhaust_conductance=1e-7,
        wall_heat_coefficient=wall_heat,
        gas=gas,
    )


def quasi_static_config(
    config: EngineConfig,
    swept: float,
    cut_off: float,
    wall_heat: float,
    **options: Any,
) -> EngineConfig:
    """``config`` driven by :func:`quasi_static_drive` (no tank): ``options`` go to it."""
    return config.with_drive(quasi_static_drive(swept, cut_off, wall_heat, **options))


def installed(module: str) -> bool:
    """Whether an optional package is importable (its extra installed), without importing it."""
    import importlib.util

    return importlib.util.find_spec(module) is not None


def needs(module: str) -> pytest.MarkDecorator:
    """Skip a test or case when an optional package is not installed (an extra left out)."""
    return pytest.mark.skipif(not installed(module), reason=f"{module} is not installed")


def read_csv_exact(path: Path, **options: Any) -> Any:
    """``pandas.read_csv`` to round-trip precision: every float as the file writes it.

    Pandas 3 reads so by default (and deprecates the option); pandas 2's default parser
    is off by an ulp in some values, so there the option is passed.
    """
    import pandas as pd

    if int(pd.__version__.split(".")[0]) < 3:
        options["float_precision"] = "round_trip"
    return pd.read_csv(path, **options)


def files_under(folder: Path) -> set[str]:
    """The relative paths (POSIX) of every file under ``folder``."""
    return {p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file()}


def drop_wall_times(doc: Any) -> Any:
    """A JSON document without the keys that name a wall time (they differ run to run):
    ``wall_time_s``, ``compile_seconds`` (loading the compiled kernel) and the like."""
    if isinstance(doc, dict):
        return {
            k: drop_wall_times(v)
            for k, v in doc.items()
            if "wall" not in k and "time_s" not in k and "seconds" not in k
        }
    if isinstance(doc, list):
        return [drop_wall_times(v) for v in doc]
    if isinstance(doc, str):  # a message such as "map of 2 points ... in 1.4 s on 1 worker"
        return re.sub(r"\bin [0-9.]+ (s|min)\b", "in <wall> s", doc)
    return doc


#: every air-path loss on ([leakage], [lines], [heat]), for the shop-air preset's overrides
EVERY_LOSS = [
    "leakage.piston_gap_height=10e-6",
    "leakage.piston_gap_width=0.1005",
    "leakage.piston_gap_length=0.005",
    "leakage.chambers_gap_height=5e-6",
    "leakage.chambers_gap_width=0.02",
    "leakage.chambers_gap_length=0.01",
    "leakage.plate_supply_gap_height=5e-6",
    "leakage.plate_supply_gap_width=0.03",
    "leakage.plate_supply_gap_length=0.008",
    "leakage.plate_chamber_gap_height=5e-6",
    "leakage.plate_chamber_gap_width=0.03",
    "leakage.plate_chamber_gap_length=0.008",
    "lines.exhaust_volume=5e-5",
    "lines.muffler_conductance=1.2e-7",
    "lines.supply_volume=1e-4",
    "lines.supply_line_conductance=4e-8",
    "lines.regulator_droop=1e7",
    "heat.model='annand'",
    "heat.wall='lumped'",
    "heat.wall_heat_capacity=5",
    "heat.wall_conductance=0.5",
    "heat.wall_initial_temperature=320",
]


def hand_J_V(phi, c):
    """Hand-derived reduced inertia and potential (independent of the sympy model)."""
    m = c.mass
    r, e, g = c.geometry.crank_radius, c.geometry.piston_com_offset, c.environment.gravity
    ig = c.transmission.gear_ratio
    J = (
        m.block_inertia
        + m.piston_inertia
        + m.aux_stone_inertia
        + 4 * m.crank_inertia
        + ig**2 * m.output1_inertia
        + m.output2_inertia
        + 4 * r**2 * m.aux_stone_mass
        + m.piston_mass * (4 * r**2 + 4 * r * e * np.cos(phi) + e**2)
    )
    V = g * (
        m.piston_mass * (r * np.sin(2 * phi) + e * np.sin(phi))
        - m.aux_stone_mass * r * np.sin(2 * phi)
    )
    return J, V
