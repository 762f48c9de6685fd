"""Metrics a design cannot give, metrics no design of a study gives, and bad objectives.

* A design whose run has the metric but cannot give it (an efficiency of a revolution
  that is not steady: ``null`` in summary.json; a cycle metric of a run without a
  complete revolution) is a failed row with that reason; its other metrics are kept and
  the sweep goes on. For the optimiser it is a violation (finite, ranked), never scipy's
  "map-like callable" message; if no design of the first generation gives the
  objective, the optimisation stops there with the reason and the study that gives it.
* A metric that no design of the chosen study can give is refused before any design
  runs, in one line naming the study that gives it.
* A constraint whose bound is not a number, and an objective that is not a metric, are
  one-line user errors (exit 2 from the command line).
* Sensitivity says how many model runs it takes, and about how long, before the others
  run; it stops at the first design that fails; and it says when its sample is too small
  for the indices to mean anything.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from helpers import run as run_cli
from rotcyl.results import Outcome, Run
from rotcyl.studies.design.optimize import Constraint, penalised_objective, run_optimize
from rotcyl.studies.design.sensitivity import analyse, run_sensitivity, sample_warning
from rotcyl.studies.design.space import from_table
from rotcyl.studies.design.sweep import run_sweep

NOT_STEADY = "not steady: the mechanical energy changed by 30 J over the revolution"


@pytest.fixture(scope="module")
def short_run() -> Run:
    return rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.1"]))


def cycle_run(short_run: Run, steady_from: float):
    """A run whose summary has the air cycle of a design: steady when its block inertia
    is at least ``steady_from`` (the others are still speeding up)."""
    calls: list[float] = []

    def run(config: rotcyl.EngineConfig) -> Run:
        j = config.mass.block_inertia
        calls.append(j)
        steady = j >= steady_from
        cycle = {
            "complete": True,
            "shaft_power": 100.0 * j,
            "exergy_efficiency": 0.1 * j if steady else None,
            "steady": steady,
            "efficiency_reason": None if steady else NOT_STEADY,
        }
        return Run(short_run.result, {"cycle": cycle}, Outcome())

    run.calls = calls  # type: ignore[attr-defined]
    return run


def test_a_metric_the_design_cannot_give_is_a_failed_row_with_its_reason(short_run) -> None:
    space = from_table({"mass.block_inertia": np.array([1.0, 2.0, 3.0])})
    metrics = ("cycle.shaft_power", "cycle.exergy_efficiency")
    sweep = run_sweep(rotcyl.preset("shop-air"), space, metrics, cycle_run(short_run, 2.0))
    assert sweep.status == ("failed", "ok", "ok")
    assert sweep.reason[0] == f"cycle.exergy_efficiency is not available: {NOT_STEADY}"
    np.testing.assert_array_equal(sweep.values[0], [100.0, math.nan])  # the power is kept
    np.testing.assert_allclose(sweep.values[1:], [[200.0, 0.2], [300.0, 0.3]])
    assert (
        "1 failed (design 0: cycle.exergy_efficiency is not available: not steady" in sweep.message
    )


def test_a_run_without_a_complete_revolution_gives_no_cycle_metric(short_run) -> None:
    def run(_config):
        reason = "no complete revolution in the run (the run holds no full forward revolution)"
        return Run(short_run.result, {"cycle": {"complete": False, "reason": reason}}, Outcome())

    space = from_table({"mass.block_inertia": np.array([1.0, 2.0])})
    sweep = run_sweep(rotcyl.preset("shop-air"), space, ["cycle.shaft_power"], run)
    assert sweep.status == ("failed", "failed")
    assert sweep.reason[0].startswith("cycle.shaft_power is not available: no complete revolution")


def test_a_path_no_run_has_is_still_refused(short_run) -> None:
    space = from_table({"mass.block_inertia": np.array([1.0])})
    with pytest.raises(rotcyl.ConfigError, match="'cycle.nope' is not a number of this run"):
        run_sweep(rotcyl.preset("shop-air"), space, ["cycle.nope"], cycle_run(short_run, 0.0))


def test_penalty_of_a_metric_the_design_cannot_give_is_a_finite_violation() -> None:
    power = Constraint("cycle.shaft_power", ">=", 500.0)
    # a violation of 1 per metric the design lacks; an objective it lacks counts 0 besides
    assert penalised_objective(math.nan, [(power, 600.0)]) == pytest.approx(1e6)
    assert penalised_objective(-0.3, [(power, math.nan)]) == pytest.approx(-0.3 + 1e6)
    assert penalised_objective(math.nan, [(power, math.nan)]) == pytest.approx(2e6)
    # a design that gives everything: the exact penalty of its relative violation
    assert penalised_objective(-0.3, [(power, 250.0)]) == pytest.approx(-0.3 + 0.5e6)
    assert penalised_objective(-0.3, [(power, 600.0)]) == -0.3


def test_optimiser_ranks_designs_that_lack_the_objective_as_infeasible(short_run) -> None:
    run = cycle_run(short_run, 2.0)
    opt = run_optimize(
        rotcyl.preset("shop-air"),
        {"mass.block_inertia": (1.0, 3.0)},
        "max:cycle.exergy_efficiency",
        run,
        popsize=4,
        maxiter=3,
    )
    assert opt.best is not None and opt.best["mass.block_inertia"] >= 2.0
    frame = opt.to_pandas()
    lacking = frame["cycle.exergy_efficiency"].isna()
    assert lacking.any() and np.isfinite(frame["penalised_objective"]).all()
    assert (
        frame.loc[lacking, "penalised_objective"].min()
        > frame.loc[~lacking, "penalised_objective"].max()
    )


def test_no_design_of_the_first_generation_gives_the_objective(short_run) -> None:
    run = cycle_run(short_run, math.inf)  # never steady
    with pytest.raises(rotcyl.ConfigError) as info:
        run_optimize(
            rotcyl.preset("shop-air"),
            {"mass.block_inertia": (1.0, 3.0)},
            "max:cycle.exergy_efficiency",
            run,
            popsize=3,
            maxiter=5,
            hint="the steady-cycle study gives it",
        )
    text = str(info.value)
    assert text.startswith("no design of the first generation (")
    assert (
        f"gives cycle.exergy_efficiency: cycle.exergy_efficiency is not available: {NOT_STEADY}"
        in text
    )
    assert text.endswith("; the steady-cycle study gives it") and "\n" not in text
    assert len(run.calls) == len(set(run.calls)) < 10  # stopped after the first generation


def test_the_readme_case_names_the_steady_cycle_study(tmp_path: Path, capsys) -> None:
    """The example of the review: 0.5 s runs from rest never reach a steady revolution."""
    argv = [
        "optimize", "shop-air", "--set", "simulation.t_end=0.3",
        "--vary", "pneumatics.admission_end=1:2.8",
        "--objective", "max:cycle.exergy_efficiency", "--constraint", "cycle.shaft_power>=500",
        "--popsize", "2", "--maxiter", "1", "--out", str(tmp_path / "o"),
    ]  # fmt: skip
    code, _, err = run_cli(capsys, *argv)
    assert code == 2 and len(err.strip().splitlines()) == 1, err
    assert "map-like" not in err and "gives cycle.exergy_efficiency" in err
    assert "(--study steady-cycle --speed W [rad/s])" in err and "study='" not in err
    assert not (tmp_path / "o").exists()
    with pytest.raises(rotcyl.ConfigError, match=r"\(study='steady-cycle', speed=W \[rad/s\]\)"):
        rotcyl.optimize(
            rotcyl.preset("shop-air", ["simulation.t_end=0.3"]),
            {"pneumatics.admission_end": (1.0, 2.8)},
            "max:cycle.exergy_efficiency",
            popsize=2,
            maxiter=1,
        )


@pytest.mark.parametrize(
    ("preset", "metric", "study", "match"),
    [
        ("paper", "cycle.shaft_power", "simulate", r"no \[pneumatics\] section, so no design"),
        ("shop-air", "cycle.converged", "simulate", r"only the steady-cycle study gives it"),
        ("shop-air", "energy_balance_residual", "steady-cycle", r"study='simulate' give it"),
    ],
)
def test_a_metric_no_design_of_the_study_gives_is_refused_before_any_run(
    monkeypatch, preset: str, metric: str, study: str, match: str
) -> None:
    import rotcyl.api.design as design

    def no_run(*_args, **_kwargs):
        raise AssertionError("a design ran")

    monkeypatch.setattr(design, "simulate", no_run)
    monkeypatch.setattr(design, "_steady_cycle_run", no_run)
    speed = 100.0 if study == "steady-cycle" else None
    cfg = rotcyl.preset(preset)
    calls = [
        lambda: rotcyl.sweep(cfg, {"mass.block_inertia": (1, 2, 2)}, metrics=[metric], study=study, speed=speed),
        lambda: rotcyl.sensitivity(cfg, {"mass.block_inertia": (1, 2)}, metric, n=2, study=study, speed=speed),
        lambda: rotcyl.optimize(cfg, {"mass.block_inertia": (1, 2)}, f"max:{metric}", study=study, speed=speed),
        lambda: rotcyl.optimize(
            cfg, {"mass.block_inertia": (1, 2)}, "max:signals.omega_block.max",
            constraints=[f"{metric}>=1"], study=study, speed=speed,
        ),
    ]  # fmt: skip
    for call in calls:
        with pytest.raises(rotcyl.ConfigError, match=match):
            call()


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--constraint", "signals.omega_block.max>=1-2"], "'1-2' is not a number"),
        (["--constraint", "signals.omega_block.max<=1e"], "'1e' is not a number"),
        (["--objective", "max:signals.nope.max"], "metric 'signals.nope.max' is not a number"),
        (["--constraint", "signals.nope.max>=1"], "metric 'signals.nope.max' is not a number"),
    ],
)
def test_bad_objectives_and_constraints_are_one_line(tmp_path: Path, capsys, argv, match) -> None:
    base = [
        "optimize",
        "paper",
        "--set",
        "simulation.t_end=0.1",
        "--vary",
        "mass.block_inertia=1:2",
    ]
    if "--objective" not in argv:
        base += ["--objective", "max:signals.omega_block.max"]
    code, _, err = run_cli(
        capsys, *base, *argv, "--popsize", "2", "--maxiter", "1", "--out", str(tmp_path / "o")
    )
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
    assert "map-like" not in err and "Traceback" not in err
    assert not (tmp_path / "o").exists()


def test_sensitivity_announces_its_runs_and_stops_at_the_first_failure(short_run) -> None:
    said: list[str] = []
    run = cycle_run(short_run, math.inf)  # no design gives the efficiency
    with pytest.raises(RuntimeError) as info:
        run_sensitivity(
            rotcyl.preset("shop-air"),
            {"mass.block_inertia": (1.0, 3.0)},
            "cycle.exergy_efficiency",
            run,
            n=8,
            announce=said.append,
            hint="the steady-cycle study gives it",
        )
    assert len(run.calls) == 1  # not 24: the indices need every design
    assert str(info.value).startswith("sensitivity needs every design: design 0 of 24 failed (")
    assert str(info.value).endswith(", or: the steady-cycle study gives it")
    assert said and said[0].startswith(
        "sobol sensitivity of cycle.exergy_efficiency: 24 model runs"
    )
    assert "the first took " in said[0] and " on 1 worker" in said[0]


def test_sensitivity_prints_its_runs_on_stderr(capsys) -> None:
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.1", "load.block_drive_torque=1"])
    rotcyl.sensitivity(cfg, {"mass.block_inertia": (1.0, 3.0)}, "signals.omega_block.max", n=4)
    err = capsys.readouterr().err
    assert err.startswith("rotcyl: sobol sensitivity of signals.omega_block.max: 12 model runs")
    rotcyl.sensitivity(
        cfg, {"mass.block_inertia": (1.0, 3.0)}, "signals.omega_block.max", n=4, announce=False
    )
    assert capsys.readouterr().err == ""


def _ishigami(x: np.ndarray) -> np.ndarray:
    return np.sin(x[:, 0]) + 7.0 * np.sin(x[:, 1]) ** 2 + 0.1 * x[:, 2] ** 4 * np.sin(x[:, 0])


@pytest.mark.parametrize("method", ["sobol", "morris"])
def test_a_sample_too_small_for_the_indices_is_said(method: str) -> None:
    """Ishigami's function: at N = 8 the intervals are wide (a Sobol' one near 0.5), at
    N = 4096 (Morris: 200 trajectories) well inside the limits."""
    bounds = {f"x{i}": (-math.pi, math.pi) for i in (1, 2, 3)}
    small = analyse(bounds, _ishigami, method, n=8, seed=3)
    large = analyse(bounds, _ishigami, method, n=4096 if method == "sobol" else 200, seed=3)
    warning = sample_warning(method, 8, small)
    assert warning.startswith("the sample is too small for these indices to mean much: ")
    assert sample_warning(method, 4096, large) == ""


def test_the_warning_is_in_the_message_and_the_summary() -> None:
    cfg = rotcyl.preset(
        "paper",
        ["simulation.t_end=0.2", "load.block_drive_torque=1", "geometry.piston_com_offset=0.01"],
    )
    s = rotcyl.sensitivity(
        cfg,
        {"mass.block_inertia": (1.0, 3.0), "mass.piston_mass": (0.5, 3.0)},
        "signals.omega_block.amplitude",
        n=4,
        announce=False,
    )
    assert s.warning and s.warning in s.message and s.summary["warning"] == s.warning
