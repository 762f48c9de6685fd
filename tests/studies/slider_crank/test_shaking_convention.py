"""One sign convention for the shaking force in every file: BY the frame ON the engine.

Files: ``timeseries.csv`` (``rotcyl simulate``), ``shaking.csv`` (``rotcyl balance``, the
run before balancing) and ``slider_crank.csv`` (``rotcyl slider-crank``, both engines).

Oracles (docs/conventions.md, section 6; README "Shaking forces and balancing"):

* at constant speed Omega, without gravity and with e = 0, the Tusi engine's first moment
  about E is S = (m_p - m_s) r e(2 phi), so the frame holds its moving parts with
  F = S'' = -(m_p - m_s) r (2 Omega)^2 e(2 phi): at phi = 0 a force along -x of
  (m_p - m_s) 4 r Omega^2 (the piston unit, the heavier slider, is at A = (2r, 0) then);
* with gravity, a revolution at constant speed has no mean acceleration, so the frame
  carries the weight: the mean of the z-component is +(sum of the moving masses) g, on
  the Tusi engine (m_p + m_s) g and on the slider-crank (piston + rod) g.

The paper preset runs at an exactly constant 20 rad/s in both set-ups (J constant for
e = 0; V constant without gravity, or with equal masses).
"""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import numpy as np
import pytest

from helpers import run as run_cli
from rotcyl.config.parameters import preset_config

OMEGA = 20.0  # [rad/s] the paper preset's speed
REVOLUTION = 2.0 * math.pi / OMEGA  # [s]


def read(path: Path) -> dict[str, np.ndarray]:
    rows = list(csv.DictReader(io.StringIO(path.read_text(encoding="utf-8"))))
    return {k: np.array([float(r[k]) for r in rows]) for k in rows[0]}


def files(tmp: Path, capsys, sets: list[str]) -> dict[str, dict[str, np.ndarray]]:
    """The three files' block angle and shaking force x, z of one revolution."""
    set_args = [a for s in sets for a in ("--set", s)]
    run = ["--set", f"simulation.t_end={REVOLUTION}", "--set", "simulation.output_dt=0.0005"]
    out: dict[str, dict[str, np.ndarray]] = {}
    assert run_cli(capsys, "simulate", "paper", *set_args, *run, "--out", str(tmp / "s"), "--no-figures")[0] == 0
    ts = read(tmp / "s" / "timeseries.csv")
    out["timeseries.csv"] = {"phi": ts["phi_block"], "x": ts["shaking_force_x"], "z": ts["shaking_force_z"]}
    assert run_cli(capsys, "balance", "paper", *set_args, *run, "--out", str(tmp / "b"), "--no-figures")[0] == 0
    sh = read(tmp / "b" / "shaking.csv")
    out["shaking.csv"] = {
        "phi": sh["phi_block_before"], "x": sh["shaking_force_x_before"], "z": sh["shaking_force_z_before"]
    }
    argv = ["slider-crank", "paper", *set_args, "--speed", str(OMEGA), "--points", "720"]
    assert run_cli(capsys, *argv, "--out", str(tmp / "c"), "--no-figures")[0] == 0
    sc = read(tmp / "c" / "slider_crank.csv")
    out["slider_crank.csv"] = {"phi": sc["angle"], "x": sc["tusi_shaking_force_x"], "z": sc["tusi_shaking_force_z"]}
    out["slider_crank.csv, slider-crank"] = {
        "phi": sc["angle"], "x": sc["slider_shaking_force_x"], "z": sc["slider_shaking_force_z"]
    }
    return out  # fmt: skip


def test_every_file_has_the_frame_on_the_engine(tmp_path: Path, capsys) -> None:
    sets = ["environment.gravity=0", "mass.aux_stone_mass=0.4"]
    cfg = preset_config("paper", sets)
    m = cfg.mass
    r = cfg.geometry.crank_radius
    amplitude = (m.piston_mass - m.aux_stone_mass) * r * (2.0 * OMEGA) ** 2  # 18 N
    for name, f in files(tmp_path, capsys, sets).items():
        if name.endswith("slider-crank"):
            continue  # its own mechanism: below, by its weight
        # constant speed to the solver tolerance: the closed form to 1e-6 of its size
        np.testing.assert_allclose(f["x"], -amplitude * np.cos(2.0 * f["phi"]), atol=1e-6 * amplitude, err_msg=name)
        np.testing.assert_allclose(f["z"], -amplitude * np.sin(2.0 * f["phi"]), atol=1e-6 * amplitude, err_msg=name)


def test_every_file_has_the_frame_carry_the_weight(tmp_path: Path, capsys) -> None:
    cfg = preset_config("paper")
    m, g = cfg.mass, cfg.environment.gravity
    weights = {
        "tusi": (m.piston_mass + m.aux_stone_mass) * g,
        # the slider-crank's rod is the auxiliary stone's mass (rotcyl slider-crank)
        "slider": (m.piston_mass + m.aux_stone_mass) * g,
    }
    for name, f in files(tmp_path, capsys, []).items():
        if name.endswith("slider-crank"):
            # one revolution of 720 uniform angles: the mean of the periodic inertia
            # force of its piston and rod vanishes to rounding, the weight stays
            assert np.mean(f["z"]) == pytest.approx(weights["slider"], rel=1e-9), name
            assert np.mean(f["x"]) == pytest.approx(0.0, abs=1e-9 * weights["slider"]), name
            continue
        # equal masses, e = 0: S = 0, so the frame carries the weight alone at every sample
        np.testing.assert_allclose(f["z"], weights["tusi"], rtol=1e-9, err_msg=name)
        np.testing.assert_allclose(f["x"], 0.0, atol=1e-9 * weights["tusi"], err_msg=name)
