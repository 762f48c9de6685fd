"""Sweeps given damaged journals, bad schedulers, hostile designs files and huge spaces.

Oracles: the journal as rotcyl wrote it (its bytes, read back), the uninterrupted table
of the same sweep (resumed tables must equal it), and the memory of a sweep's
bookkeeping measured by ``tracemalloc``.
"""

from __future__ import annotations

import tracemalloc
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

import rotcyl
from rotcyl.studies.design.journal import journal_rows
from rotcyl.studies.design.space import DesignSpace
from rotcyl.studies.design.sweep import run_sweep

METRIC = ["signals.omega_block.max"]
VARY = {"mass.piston_mass": (1.0, 2.0, 4)}


@pytest.fixture(scope="module")
def cfg() -> rotcyl.EngineConfig:
    return rotcyl.preset("paper", ["simulation.t_end=0.05"])


@pytest.fixture(scope="module")
def whole(cfg: rotcyl.EngineConfig) -> rotcyl.Sweep:  # type: ignore[name-defined]
    return rotcyl.sweep(cfg, VARY, metrics=METRIC)


@pytest.fixture()
def journal(cfg: rotcyl.EngineConfig, tmp_path: Path) -> Path:
    path = tmp_path / "j.csv"
    rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=path)
    return path


DAMAGE = {
    "garbage": b"garbage,,,\n",
    "design x": b'x,1.0,20.0,ok,""\n',
    "metric abc": b'1,1.3333333333333333,abc,ok,""\n',
    "binary": b"\x01\xff\xfe\x00\n",
    "design out of range": b'9,1.0,20.0,ok,""\n',
    "other values": b'1,1.5,20.0,ok,""\n',
    "status": b'1,1.3333333333333333,20.0,maybe,""\n',
    "unquoted reason": b"1,1.3333333333333333,20.0,ok,\n",
    "too long": b"1," + b"9" * 70_000 + b"\n",
}


@pytest.mark.parametrize("damage", list(DAMAGE), ids=list(DAMAGE))
def test_a_damaged_journal_line_is_named_and_the_journal_kept(
    cfg: rotcyl.EngineConfig, journal: Path, damage: str
) -> None:
    """Issue 21 item 11: a damaged row was a ValueError traceback."""
    lines = journal.read_bytes().splitlines(keepends=True)
    text = b"".join(lines[:3]) + DAMAGE[damage] + b"".join(lines[3:])
    journal.write_bytes(text)
    with pytest.raises(rotcyl.ConfigError) as raised:
        rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=journal, resume=True)
    message = str(raised.value)
    assert "\n" not in message and "line 4 is damaged" in message and "kept" in message
    assert journal.read_bytes() == text


def test_a_damaged_header_and_a_journal_that_is_not_a_file(cfg: rotcyl.EngineConfig, journal: Path, tmp_path: Path) -> None:
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(lines[0] + b"design,nope,status,reason\n" + b"".join(lines[2:]))
    with pytest.raises(rotcyl.ConfigError, match="line 2 is damaged"):
        rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=journal, resume=True)
    folder = tmp_path / "folder.csv"
    folder.mkdir()
    with pytest.raises(rotcyl.ConfigError, match="is a directory"):
        rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=folder, resume=True)


def test_a_row_cut_short_is_run_again_and_never_joins_the_next(
    cfg: rotcyl.EngineConfig, whole: object, journal: Path
) -> None:
    """A kill mid-write leaves half a row; resuming appends after the last whole one, so
    the journal reads back whole (it used to glue the next row onto the half one)."""
    lines = journal.read_bytes().splitlines(keepends=True)
    journal.write_bytes(b"".join(lines[:4]) + lines[4][:5])
    resumed = rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=journal, resume=True)
    assert resumed.resumed == 2
    pd.testing.assert_frame_equal(resumed.to_pandas(), whole.to_pandas())  # type: ignore[attr-defined]
    text = journal.read_bytes()
    assert text.count(b"\n") == 6 and text.endswith(b"\n")
    print_ = text.split(b"\n", 1)[0].split()[-1].decode()
    rows = list(journal_rows(journal, print_, resumed.space, METRIC))
    assert sorted(r[0] for r in rows) == [0, 1, 2, 3]


@pytest.mark.parametrize("address", ["tcp://[::1", "inproc://x", "ucx://h:1", "tcp://host", "tcp://h:99999", "http://h:1", 5])
def test_a_bad_scheduler_is_one_line_and_leaves_no_journal(cfg: rotcyl.EngineConfig, tmp_path: Path, address: object) -> None:
    """Issue 21 item 10: a traceback, and a header-only journal that blocked the next sweep."""
    journal = tmp_path / "j.csv"
    with pytest.raises(rotcyl.ConfigError) as raised:
        rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=journal, scheduler=address)  # type: ignore[arg-type]
    assert "scheduler" in str(raised.value) and "\n" not in str(raised.value)
    assert not journal.exists()
    assert rotcyl.sweep(cfg, VARY, metrics=METRIC, journal=journal).resumed == 0


def test_an_unreachable_scheduler_is_refused_within_seconds(cfg: rotcyl.EngineConfig, tmp_path: Path) -> None:
    import socket
    import time

    with socket.socket() as s:  # a port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    start = time.monotonic()
    with pytest.raises(rotcyl.ConfigError, match="cannot be reached"):
        rotcyl.sweep(cfg, VARY, metrics=METRIC, scheduler=f"tcp://127.0.0.1:{port}", journal=tmp_path / "j")
    assert time.monotonic() - start < 10.0  # a refused port answers at once; Dask waited 10 s
    assert not (tmp_path / "j").exists()


def test_an_interruption_before_any_row_leaves_no_journal(cfg: rotcyl.EngineConfig, tmp_path: Path) -> None:
    def interrupted(_config: object) -> object:
        raise KeyboardInterrupt

    elastic = cfg.with_values({"simulation.model": "elastic"})
    space = DesignSpace(("load.output2_torque",), np.array([[0.0], [1.0]]), "table", {})
    journal = tmp_path / "j.csv"
    with pytest.raises(KeyboardInterrupt):
        run_sweep(elastic, space, METRIC, interrupted, journal=journal)
    assert not journal.exists()


def test_a_sweep_of_millions_streams_its_designs() -> None:
    """Issue 21 item 12: the pool path built every task (a config, a dict and a tuple per
    design) before the first ran: ~400 bytes a design, 400 MB for a million. Streamed, the
    bookkeeping is the metrics array, a flag and an index per design (17 bytes): < 40 MB
    for a million designs here, where the old tasks alone took ten times that."""
    n = 1_000_000
    cfg = rotcyl.preset("paper", ['simulation.model="elastic"'])
    space = DesignSpace(("load.output2_torque",), np.linspace(0.0, 1.0, n)[:, None], "table", {})
    calls = []

    def interrupted(_config: object) -> object:
        calls.append(1)
        raise KeyboardInterrupt  # the first design: what was built before it is measured

    tracemalloc.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            run_sweep(cfg, space, METRIC, interrupted, workers=2)
        _, peak = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    assert calls == [1]
    assert peak < 40e6, f"{peak / 1e6:.0f} MB"


def test_steady_cycle_designs_need_the_air_drive(cfg: rotcyl.EngineConfig) -> None:
    """Issue 21 item 4: without [pneumatics] the batched path ran plain simulations."""
    for call in (
        lambda: rotcyl.sweep(cfg, {"mass.piston_mass": (0.5, 2.0, 12)}, metrics=METRIC, study="steady-cycle", speed=100.0),
        lambda: rotcyl.sensitivity(cfg, {"mass.piston_mass": (0.5, 2.0)}, METRIC[0], study="steady-cycle", speed=100.0, n=4),
        lambda: rotcyl.optimize(cfg, {"mass.piston_mass": (0.5, 2.0)}, "max:" + METRIC[0], study="steady-cycle", speed=100.0),
    ):
        with pytest.raises(rotcyl.ConfigError, match=r"study = 'steady-cycle' needs a \[pneumatics\] section"):
            call()


def test_a_key_twice_in_a_designs_header_is_refused(cfg: rotcyl.EngineConfig, tmp_path: Path) -> None:
    """Issue 21 item 5: one row became two designs."""
    path = tmp_path / "d.csv"
    path.write_text("mass.piston_mass,mass.piston_mass\n1,2\n")
    with pytest.raises(rotcyl.ConfigError, match="names 'mass.piston_mass' twice"):
        rotcyl.sweep(cfg, designs=path, metrics=METRIC)
    path.write_text("mass.piston_mass\n" + "1" * 200_000 + "\n")
    with pytest.raises(rotcyl.ConfigError, match="allowed are at most 256") as raised:
        rotcyl.sweep(cfg, designs=path, metrics=METRIC)
    assert len(str(raised.value)) < 300


@pytest.mark.slow
def test_ctrl_c_on_a_local_dask_cluster_prints_one_line(tmp_path: Path) -> None:
    """Issue 21 item 16: Dask's WARNING lines (once two tracebacks) came before rotcyl's.
    Ctrl-C reaches the whole process group, as from a terminal."""
    import os
    import signal
    import subprocess
    import sys
    import time

    pytest.importorskip("distributed")
    out = tmp_path / "out"
    journal = tmp_path / ".out.sweep-journal.csv"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotcyl.cli", "sweep", "paper", "--set", "simulation.t_end=0.3",
         "--set", 'simulation.model="elastic"', "--set", 'simulation.kernel="numpy"',
         "--vary", "load.block_drive_torque=0:1:40", "--metrics", METRIC[0], "--out", str(out),
         "--no-figures", "--no-progress", "--scheduler", "local", "--workers", "2"],
        stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True, start_new_session=True,
    )
    deadline = time.monotonic() + 240
    while time.monotonic() < deadline and not (journal.exists() and journal.read_text().count("\n") >= 3):
        time.sleep(0.1)
    os.killpg(proc.pid, signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130, stderr[-2000:]
    assert stderr.strip() == "rotcyl: interrupted by SIGINT", stderr[-2000:]
    assert stdout == "" and not out.exists()


def test_a_local_cluster_beside_another_prints_no_warning(recwarn) -> None:
    """Dask's scheduler serves its health routes on port 8787 unless told otherwise, and
    warns in three lines when another process (another cluster) holds it: the sweep's
    local cluster asks for a free loopback port, so it warns of nothing."""
    import socket

    pytest.importorskip("distributed")
    from distributed import LocalCluster

    from rotcyl.studies.design.sweep_dask import LOCAL_SCHEDULER

    holder = socket.socket()
    try:
        holder.bind(("0.0.0.0", 8787))
        holder.listen()
    except OSError:  # already held: the case itself
        pass
    try:
        with LocalCluster(n_workers=1, threads_per_worker=1, processes=False,
                          dashboard_address=None, scheduler_kwargs=LOCAL_SCHEDULER) as cluster:
            assert cluster.scheduler.http_server.port != 8787
            assert cluster.scheduler.http_server.address == "127.0.0.1"
    finally:
        holder.close()
    assert not [w for w in recwarn if "already in use" in str(w.message)]
