"""rotcyl.sensitivity and rotcyl.optimize against analytic answers.

* Ishigami's function f = sin x1 + a sin^2 x2 + b x3^4 sin x1 on [-pi, pi]^3 has the
  closed-form indices (a = 7, b = 0.1): S1 = (0.3139, 0.4424, 0), ST = (0.5576, 0.4424,
  0.2437) (Ishigami & Homma 1990; Sobol' & Levitan 1999). V = a^2/8 + b pi^4/5 + b^2 pi^8/18
  + 1/2, V1 = (1 + b pi^4/5)^2 / 2, V2 = a^2/8, V13 = b^2 pi^8 (1/18 - 1/50).
* On the rigid model a key that enters neither J, V nor c (``geometry.bore``) changes no
  run: its Sobol' indices and Morris mu* are exactly zero.
* Constant J (gravity 0, e = 0): omega_max = omega0 + T t_end / J, so the largest
  omega_max <= W is reached at J* = T t_end / (W - omega0) (hand derivation).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from helpers import run as run_cli
from rotcyl.studies.design.optimize import parse_constraint, parse_objective
from rotcyl.studies.design.sensitivity import analyse

A, B = 7.0, 0.1


def _ishigami(x: np.ndarray) -> np.ndarray:
    return np.sin(x[:, 0]) + A * np.sin(x[:, 1]) ** 2 + B * x[:, 2] ** 4 * np.sin(x[:, 0])


def _ishigami_indices() -> tuple[np.ndarray, np.ndarray]:
    v = A**2 / 8 + B * math.pi**4 / 5 + B**2 * math.pi**8 / 18 + 0.5
    v1 = 0.5 * (1 + B * math.pi**4 / 5) ** 2
    v2 = A**2 / 8
    v13 = B**2 * math.pi**8 * (1 / 18 - 1 / 50)
    return np.array([v1, v2, 0.0]) / v, np.array([v1 + v13, v2, v13]) / v


def test_sobol_indices_of_ishigami_within_their_intervals() -> None:
    s1, st = _ishigami_indices()
    bounds = {f"x{i}": (-math.pi, math.pi) for i in (1, 2, 3)}
    est = analyse(bounds, _ishigami, "sobol", n=4096, seed=2)
    # the bootstrap intervals are 95 %: 1.5 half-widths keeps the test from failing one
    # seed in 20 by chance while staying far below the indices' own size (0.24 to 0.56)
    assert np.all(np.abs(est["S1"] - s1) <= 1.5 * est["S1_conf"] + 1e-3), (est["S1"], s1)
    assert np.all(np.abs(est["ST"] - st) <= 1.5 * est["ST_conf"] + 1e-3), (est["ST"], st)
    assert np.all(est["ST_conf"] < 0.1)


def test_morris_ranks_ishigami() -> None:
    est = analyse(
        {f"x{i}": (-math.pi, math.pi) for i in (1, 2, 3)}, _ishigami, "morris", n=200, seed=1
    )
    # x2 acts alone (sigma ~ mu*); x1 and x3 interact (sigma > 0), x3 has the smallest mu*
    assert est["mu_star"][2] < est["mu_star"][0] and est["mu_star"][2] < est["mu_star"][1]


@pytest.mark.parametrize("method", ["sobol", "morris"])
def test_a_key_outside_the_equations_has_zero_indices(method: str) -> None:
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.3", "geometry.piston_com_offset=0.01"])
    s = rotcyl.sensitivity(
        cfg,
        {"mass.block_inertia": (0.5, 2.0), "geometry.bore": (0.02, 0.05)},
        "signals.omega_block.mean",
        method=method,
        n=16 if method == "sobol" else 8,
    )
    table = s.to_pandas()
    main = "ST" if method == "sobol" else "mu_star"
    assert table.loc["geometry.bore", main] == 0.0
    assert table.loc["mass.block_inertia", main] > 0.0


def _constant_j_case() -> tuple[rotcyl.EngineConfig, float]:
    cfg = rotcyl.preset(
        "paper", ["environment.gravity=0", "simulation.t_end=1", "load.block_drive_torque=2"]
    )
    m, r = cfg.mass, cfg.geometry.crank_radius
    j_rest = (
        m.block_inertia + m.piston_inertia + m.aux_stone_inertia + 4 * m.crank_inertia
        + cfg.transmission.gear_ratio**2 * m.output1_inertia
        + 4 * r**2 * (m.piston_mass + m.aux_stone_mass)
    )
    return cfg, 2.0 * 1.0 / (20.2 - 20.0) - j_rest


@pytest.mark.slow
def test_optimum_of_a_closed_form(tmp_path: Path) -> None:
    cfg, i_star = _constant_j_case()
    opt = rotcyl.optimize(
        cfg,
        {"mass.output2_inertia": (0.1, 20.0)},
        "max:signals.omega_block.max",
        constraints=["signals.omega_block.max<=20.2"],
        tol=1e-8,
        maxiter=100,
    )
    # DE stops when its population's objective spread is 1e-8 of its mean; the inertia
    # then sits within ~1e-5 of the boundary (measured 1.6e-6): 1e-4 is the test's margin
    assert opt.best["mass.output2_inertia"] == pytest.approx(i_star, rel=1e-4)
    assert opt.best_metrics["signals.omega_block.max"] <= 20.2
    folder = opt.save(tmp_path / "opt")
    best = rotcyl.load_config(folder / "best.toml")
    assert best.mass.output2_inertia == opt.best["mass.output2_inertia"]
    assert rotcyl.simulate(best)["omega_block"].max() <= 20.2
    assert (folder / "figures" / "history.png").is_file()
    assert len(opt.to_pandas()) == opt.history.shape[0]


def test_no_feasible_design() -> None:
    cfg, _ = _constant_j_case()
    opt = rotcyl.optimize(
        cfg,
        {"mass.output2_inertia": (0.1, 1.0)},
        "min:signals.omega_block.max",
        constraints=["signals.omega_block.max<=20.0"],
        maxiter=3,
    )
    assert opt.best is None and "no feasible design" in opt.message
    with pytest.raises(rotcyl.ConfigError, match="no feasible design"):
        _ = opt.best_config


@pytest.mark.parametrize(
    ("text", "match"),
    [("a>5", "METRIC>=NUMBER"), ("a>=x", "METRIC>=NUMBER"), ("", "METRIC>=NUMBER")],
)
def test_bad_constraints(text: str, match: str) -> None:
    with pytest.raises(rotcyl.ConfigError, match=match):
        parse_constraint(text)


def test_objectives() -> None:
    assert parse_objective("max:cycle.shaft_power") == ("max", "cycle.shaft_power")
    assert parse_objective("cycle.shaft_power") == ("min", "cycle.shaft_power")
    with pytest.raises(rotcyl.ConfigError, match="min:METRIC or max:METRIC"):
        parse_objective("best:x")


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["sensitivity", "paper", "--metric", "m", "--n", "3", "--vary", "mass.piston_mass=1:2"], "power of 2"),
        (["sensitivity", "paper", "--metric", "m"], "needs --vary"),
        (["optimize", "paper", "--objective", "max:m", "--vary", "mass.piston_mass=2:1"], "LOW <= HIGH"),
        (["optimize", "paper", "--objective", "max:m", "--vary", "mass.piston_mass=1:2", "--constraint", "m=1"], "METRIC>=NUMBER"),
    ],
)
def test_cli_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], match: str) -> None:
    code, _, err = run_cli(capsys, *argv, "--out", str(tmp_path / "o"))
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


def test_cli_sensitivity_writes_its_files(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(
        capsys, "sensitivity", "paper", "--set", "simulation.t_end=0.2",
        "--vary", "mass.block_inertia=1:2", "--vary", "geometry.bore=0.02:0.04",
        "--metric", "signals.omega_block.amplitude", "--n", "8", "--out", str(tmp_path / "s"),
    )
    assert code == 0 and "sobol sensitivity of signals.omega_block.amplitude over 32 designs" in out
    for name in ("sensitivity.csv", "samples.csv", "summary.json", "figures/sensitivity.png"):
        assert (tmp_path / "s" / name).is_file()
    # the paper case (e = 0, equal masses) has constant J and V: the speed amplitude is 0
    # for every design, so there is no variance to share and every index is 0
    table = (tmp_path / "s" / "sensitivity.csv").read_text().splitlines()
    assert table[1].split(",")[1:] == ["0.0"] * 4


def test_sobol_intervals_are_reproducible_for_every_seed_zero_included() -> None:
    """The bootstrap of the confidence intervals is seeded: the same seed gives the same
    intervals, seed 0 (the default) too, and another seed others."""
    bounds = {f"x{i}": (-math.pi, math.pi) for i in (1, 2, 3)}
    first = analyse(bounds, _ishigami, "sobol", n=64, seed=0)
    again = analyse(bounds, _ishigami, "sobol", n=64, seed=0)
    other = analyse(bounds, _ishigami, "sobol", n=64, seed=3)
    assert np.array_equal(first["S1_conf"], again["S1_conf"])
    assert np.array_equal(first["ST_conf"], again["ST_conf"])
    assert not np.array_equal(first["S1_conf"], other["S1_conf"])
