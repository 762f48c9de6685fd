"""rotcyl.sweep / rotcyl sweep: the rows against single runs, the samplers, resume, errors."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rotcyl
from helpers import read_csv_exact
from helpers import run as run_cli
from rotcyl.studies.design.journal import read_journal
from rotcyl.studies.design.space import grid, sample
from rotcyl.studies.design.sweep_figures import pareto_front

RIGID = ["simulation.t_end=0.5", "geometry.piston_com_offset=0.01", "load.block_drive_torque=0.3"]
METRICS = ["signals.omega_block.max", "signals.omega_block.mean", "energy_balance_residual"]


def test_batched_rows_equal_single_runs() -> None:
    """Batch path: each row's metrics against rotcyl.simulate of the same design.

    The batched kernel's error control is tighter than a single run's (rtol/sqrt(N)); the
    two differ by the single run's own error, ~1e-10 of the speed at rtol 1e-10 here."""
    cfg = rotcyl.preset("paper", RIGID)
    sw = rotcyl.sweep(
        cfg,
        {"mass.piston_mass": (0.5, 3.0, 3), "initial.omega_block": (10.0, 30.0, 2)},
        metrics=METRICS[:2],
    )
    assert sw.execution == "batch" and len(sw) == 6
    table = sw.to_pandas()
    for i in (0, 3, 5):
        design = {k: float(table.loc[i, k]) for k in ("mass.piston_mass", "initial.omega_block")}
        single = rotcyl.simulate(cfg.with_values(design)).summary["signals"]["omega_block"]
        assert table.loc[i, METRICS[0]] == pytest.approx(single["max"], rel=1e-9)
        assert table.loc[i, METRICS[1]] == pytest.approx(single["mean"], rel=1e-9)


@pytest.mark.slow
def test_pool_rows_equal_single_runs_exactly() -> None:
    """Pool path (the elastic model is not batched): the same code path, so to 1e-12."""
    cfg = rotcyl.preset("steel", ["simulation.t_end=0.05", 'simulation.model="elastic"'])
    sw = rotcyl.sweep(cfg, {"load.output2_torque": (0.0, 2.0, 2)}, metrics=METRICS, workers=2)
    assert sw.execution == "pool"
    table = sw.to_pandas()
    for i in range(2):
        run = rotcyl.simulate(cfg.with_values({"load.output2_torque": float(table.loc[i, "load.output2_torque"])}))
        assert table.loc[i, METRICS[0]] == pytest.approx(
            run.summary["signals"]["omega_block"]["max"], rel=1e-12
        )
        assert table.loc[i, METRICS[2]] == pytest.approx(run.summary["energy_balance_residual"], rel=1e-12, abs=1e-300)


def test_failed_designs_get_a_reason_and_the_sweep_goes_on() -> None:
    """A design the elastic model refuses (a finite spring with no mass behind it)."""
    cfg = rotcyl.preset("steel", ["simulation.t_end=0.02", 'simulation.model="elastic"'])
    sw = rotcyl.sweep(cfg, {"mass.output2_inertia": (0.0, 1.0, 2)}, metrics=METRICS[:1])
    assert sw.status == ("failed", "ok")
    assert "mass.output2_inertia" in sw.reason[0] and sw.reason[1] == ""
    assert np.isnan(sw.values[0, 0]) and np.isfinite(sw.values[1, 0])


def test_grid_and_samplers() -> None:
    g = grid({"a.x": (0.0, 1.0, 3), "b.y": (5.0, 6.0, 2)})
    assert len(g) == 6 and g.values[:, 0].tolist() == [0, 0, 0.5, 0.5, 1, 1]
    lhs = sample({"a.x": (2.0, 4.0), "b.y": (-1.0, 0.0)}, "lhs", 10, seed=3)
    # Latin hypercube: each of the 10 equal strata of each range holds exactly one design
    for j, (lo, hi) in enumerate([(2.0, 4.0), (-1.0, 0.0)]):
        strata = np.floor((lhs.values[:, j] - lo) / (hi - lo) * 10).astype(int)
        assert sorted(strata) == list(range(10))
    for method in ("sobol", "halton"):
        s = sample({"a.x": (2.0, 4.0)}, method, 16, seed=1)
        assert np.all((s.values >= 2.0) & (s.values <= 4.0))
        assert np.array_equal(s.values, sample({"a.x": (2.0, 4.0)}, method, 16, seed=1).values)
        # a low-discrepancy set covers the range: every eighth of it holds 2 of 16 (Sobol')
        # or at least one (Halton) design
        counts = np.bincount(np.floor((s.values[:, 0] - 2.0) / 0.25).astype(int), minlength=8)
        assert counts.min() >= 1


def test_pareto_front_against_brute_force() -> None:
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=300), rng.normal(size=300)
    dominated = {
        i for i in range(300) for j in range(300)
        if a[j] >= a[i] and b[j] >= b[i] and (a[j] > a[i] or b[j] > b[i])
    }
    assert set(pareto_front(a, b).tolist()) == set(range(300)) - dominated


@pytest.mark.slow
def test_journal_resume_equals_uninterrupted(tmp_path: Path) -> None:
    """A journal cut after three rows (and half a fourth) resumes to the same table."""
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.1", 'simulation.model="elastic"'])
    vary = {"load.block_drive_torque": (0.0, 1.0, 6)}
    whole = rotcyl.sweep(cfg, vary, metrics=METRICS[:1])
    journal = tmp_path / "j.csv"
    rotcyl.sweep(cfg, vary, metrics=METRICS[:1], journal=journal)
    lines = journal.read_text().splitlines(keepends=True)
    journal.write_text("".join(lines[:5]) + lines[5][:7])  # magic, header, 3 rows, a cut row
    assert len(read_journal(journal, lines[0].split()[-1], whole.space, whole.metrics)) == 3
    resumed = rotcyl.sweep(cfg, vary, metrics=METRICS[:1], journal=journal, resume=True)
    assert resumed.resumed == 3
    pd.testing.assert_frame_equal(resumed.to_pandas(), whole.to_pandas())
    with pytest.raises(rotcyl.ConfigError, match="exists"):
        rotcyl.sweep(cfg, vary, metrics=METRICS[:1], journal=journal)
    with pytest.raises(rotcyl.ConfigError, match="another sweep"):
        rotcyl.sweep(cfg, {"load.block_drive_torque": (0.0, 2.0, 6)}, metrics=METRICS[:1], journal=journal, resume=True)
    other = tmp_path / "notes.csv"
    other.write_text("a,b\n1,2\n")
    with pytest.raises(rotcyl.ConfigError, match="not a rotcyl sweep journal"):
        rotcyl.sweep(cfg, vary, metrics=METRICS[:1], journal=other, resume=True)
    assert other.read_text() == "a,b\n1,2\n"


@pytest.mark.slow
def test_sigint_then_resume_in_the_cli(tmp_path: Path) -> None:
    """Ctrl-C mid-sweep, then --resume: the final sweep.csv equals an uninterrupted one."""
    args = [
        sys.executable, "-m", "rotcyl.cli", "sweep", "paper",
        "--set", "simulation.t_end=0.3", "--set", 'simulation.model="elastic"',
        # the numpy kernel: the compiled one can finish the sweep before the signal lands
        "--set", 'simulation.kernel="numpy"',
        "--vary", "load.block_drive_torque=0:1:8", "--metrics", "signals.omega_block.max",
        "--no-progress",
    ]
    env = dict(os.environ)
    subprocess.run([*args, "--out", str(tmp_path / "whole")], check=True, env=env, capture_output=True)
    out = tmp_path / "cut"
    journal = tmp_path / ".cut.sweep-journal.csv"
    proc = subprocess.Popen([*args, "--out", str(out)], env=env, stderr=subprocess.PIPE, text=True)
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not journal.exists() or journal.read_text().count("\n") < 4):
        time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert not out.exists() and journal.exists()
    rows = journal.read_text().count("\n") - 2
    assert 2 <= rows < 8
    subprocess.run([*args, "--out", str(out), "--resume"], check=True, env=env, capture_output=True)
    assert (out / "sweep.csv").read_text() == (tmp_path / "whole" / "sweep.csv").read_text()
    assert not journal.exists()


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (["--vary", "mass.piston_mass=1:2"], "allowed is KEY=LOW:HIGH:N"),
        (["--vary", "mass.piston_mass=2:1:3"], "LOW <= HIGH"),
        (["--vary", "mass.piston_mass=1:2:0"], "N must be an integer"),
        (["--vary", "mass.piston_mass=1:2", "--sample", "lhs"], "--sample needs --n"),
        (["--vary", "mass.pistn_mass=1:2:2"], "did you mean 'mass.piston_mass'"),
        ([], "needs --vary"),
        (["--vary", "mass.piston_mass=1:2:2", "--pareto", "a"], "--pareto 'a' is invalid"),
    ],
)
def test_cli_errors_are_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], argv: list[str], match: str
) -> None:
    code, _, err = run_cli(
        capsys, "sweep", "paper", *argv, "--metrics", "signals.omega_block.max",
        "--out", str(tmp_path / "o"),
    )
    assert code == 2 and match in err and len(err.strip().splitlines()) == 1, err
    assert not (tmp_path / "o").exists()


@pytest.mark.slow
def test_cli_writes_the_table_and_figures(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run_cli(
        capsys, "sweep", "paper", "--set", "simulation.t_end=0.2",
        "--vary", "mass.piston_mass=0.5:2", "--vary", "initial.omega_block=10:20",
        "--sample", "lhs", "--n", "12", "--metrics", "signals.omega_block.max,signals.omega_block.amplitude",
        "--pareto", "signals.omega_block.max,-signals.omega_block.amplitude",
        "--out", str(tmp_path / "s"),
    )
    assert code == 0 and "sweep of 12 designs (lhs, 2 keys)" in out
    folder = tmp_path / "s"
    csv_table = read_csv_exact(folder / "sweep.csv", index_col="design", keep_default_na=False)
    parquet = pd.read_parquet(folder / "sweep.parquet")
    assert csv_table["status"].tolist() == ["ok"] * 12
    np.testing.assert_array_equal(csv_table["mass.piston_mass"], parquet["mass.piston_mass"])
    for name in ("main_effects.png", "scatter_matrix.png", "pareto.png"):
        assert (folder / "figures" / name).stat().st_size > 1000


@pytest.mark.slow
def test_dask_cluster_gives_the_local_table() -> None:
    """A LocalCluster of 2 worker processes, reached by its address, for both paths."""
    distributed = pytest.importorskip("distributed")
    rigid = rotcyl.preset("paper", RIGID)
    elastic = rotcyl.preset("paper", ["simulation.t_end=0.1", 'simulation.model="elastic"'])
    vary = {"load.block_drive_torque": (0.0, 1.0, 5)}
    from rotcyl.studies.design.sweep_dask import LOCAL_SCHEDULER

    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
        scheduler_kwargs=LOCAL_SCHEDULER,
    ) as cluster:
        for cfg in (rigid, elastic):
            local = rotcyl.sweep(cfg, vary, metrics=METRICS[:2])
            remote = rotcyl.sweep(cfg, vary, metrics=METRICS[:2], scheduler=cluster.scheduler_address)
            assert remote.execution == f"{local.execution} on dask"
            pd.testing.assert_frame_equal(remote.to_pandas(), local.to_pandas())


def test_bad_scheduler_is_refused() -> None:
    with pytest.raises(rotcyl.ConfigError, match="allowed are 'local' or an address"):
        rotcyl.sweep(
            rotcyl.preset("paper", ["simulation.t_end=0.1"]),
            {"mass.piston_mass": (1.0, 2.0, 2)},
            metrics=METRICS[:1],
            scheduler="nowhere",
        )


def test_a_refused_design_is_a_failed_row_on_the_batch_path_too() -> None:
    """A value out of range fails its row with the config's line, as on the pool path."""
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.2"])
    sw = rotcyl.sweep(cfg, {"mass.piston_mass": (-1.0, 1.0, 3)}, metrics=METRICS[:1])
    assert sw.execution == "batch"
    assert sw.status == ("failed", "ok", "ok")
    assert sw.reason[0].startswith("mass.piston_mass = -1.0 is out of range")
    single = rotcyl.simulate(cfg.with_values({"mass.piston_mass": 1.0}))
    assert sw.values[2, 0] == pytest.approx(single.summary["signals"]["omega_block"]["max"], rel=1e-9)
