"""Output folders never destroy a user's files (the --out rules of the README).

Every refusal is checked to happen before any computation (the model is replaced by one
that fails the test if it is called), to print one line and exit 2, and to leave the
folder byte-for-byte as it was. The runs whose figures are not what a test is about use
``--no-figures`` (a third of a run's time is its seven figures); the figures' folder is
checked by the tests of a user's file among the figures, of the manifest, of the modes
under a umask and of the longest name.
"""

from __future__ import annotations

import hashlib
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from helpers import run, write_config
from rotcyl.output import folder as outdir

SHORT = """
preset = "paper"
[simulation]
t_end = 0.05
output_dt = 0.01
"""

#: Every command that writes a folder, with the arguments it needs besides --out.
COMMANDS = {
    "simulate": ["simulate", "{cfg}"],
    "compare": ["compare", "{cfg}"],
    "paper": ["paper"],
    "modes": ["modes", "{cfg}"],
    "map": ["map", "{cfg}", "--speeds", "50:60:2", "--pressures", "5e5:6e5:2"],
    "flywheel": ["flywheel", "{cfg}", "--cs", "0.01"],
    "tank": ["tank", "{cfg}"],
    "starting-torque": ["starting-torque", "{cfg}"],
    "slider-crank": ["slider-crank", "{cfg}"],
    "balance": ["balance", "{cfg}"],
}


def snapshot(folder: Path) -> dict[str, tuple[int, str, int]]:
    """Every entry under ``folder``: mode, content hash (files) and mtime."""
    out: dict[str, tuple[int, str, int]] = {}
    for p in sorted(folder.rglob("*")):
        st = p.lstat()
        digest = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else ""
        out[str(p.relative_to(folder))] = (st.st_mode, digest, st.st_mtime_ns)
    return out


def user_folder(path: Path) -> Path:
    path.mkdir(parents=True)
    (path / "notes.txt").write_text("my notes\n", encoding="utf-8")
    (path / "sub").mkdir()
    (path / "sub" / "data.csv").write_text("a,b\n1,2\n", encoding="utf-8")
    return path


@pytest.fixture
def no_compute(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every model and study fails the test if it runs: refusals come first."""

    def forbidden(*_a: object, **_k: object) -> None:
        pytest.fail("the computation started before the output folder was checked")

    import rotcyl.api

    for name in (
        "simulate",
        "compare",
        "paper",
        "modes",
        "operating_map",
        "flywheel",
        "tank_run",
        "starting_torque",
        "slider_crank",
        "balance",
    ):
        monkeypatch.setattr(rotcyl.api, name, forbidden)


def config_for(command: str, tmp_path: Path) -> Path:
    text = {
        "modes": SHORT + "[stiffness]\nrod = 1e7\n",
        "map": 'preset = "shop-air"\n',
        "flywheel": 'preset = "shop-air"\n',
        "tank": 'preset = "pneumobil"\n',
        "starting-torque": 'preset = "shop-air"\n',
    }.get(command, SHORT)
    folder = tmp_path / "cfg"
    folder.mkdir(exist_ok=True)
    return write_config(folder, text)


def argv_for(command: str, tmp_path: Path, out: Path | str, *extra: str) -> list[str]:
    cfg = str(config_for(command, tmp_path))
    return [a.format(cfg=cfg) for a in COMMANDS[command]] + ["--out", str(out), *extra]


def assert_refused(code: int, err: str, fragment: str = "") -> None:
    assert code == 2
    lines = err.strip().splitlines()
    assert len(lines) == 1, err
    assert lines[0].startswith("rotcyl: error: --out")
    assert fragment in lines[0]


# --------------------------------------------------------------------------- the rules


@pytest.mark.parametrize("command", sorted(COMMANDS))
@pytest.mark.parametrize("overwrite", [False, True])
def test_every_command_leaves_a_users_folder_untouched(
    command: str, overwrite: bool, tmp_path: Path, capsys, no_compute
) -> None:
    folder = user_folder(tmp_path / "mine")
    before = snapshot(folder)
    extra = ("--overwrite",) if overwrite else ()
    code, _, err = run(capsys, *argv_for(command, tmp_path, folder, *extra))
    assert_refused(code, err, "not a rotcyl output")
    assert snapshot(folder) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["cfg", "mine"]  # no temporaries


@pytest.mark.slow
def test_new_folder_gets_manifest_and_resolved_config(tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "a" / "b" / "run"
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out), "--set", "initial.omega_block=25")
    assert code == 0, err
    names = {p.name for p in out.iterdir()}
    assert {"timeseries.csv", "summary.json", "figures", "rotcyl.json", "config.toml"} <= names
    manifest = json.loads((out / "rotcyl.json").read_text(encoding="utf-8"))
    assert manifest["command_line"][:2] == ["rotcyl", "simulate"]
    assert "--set" in manifest["command_line"]
    assert manifest["config"] == "config.toml"
    assert manifest["config_source"] == str(cfg)
    assert manifest["rotcyl_version"]
    assert manifest["time"].endswith("+00:00")
    listed = set(manifest["files"])
    on_disk = {p.relative_to(out).as_posix() for p in out.rglob("*") if p.is_file()}
    assert listed == on_disk - {"rotcyl.json"}
    assert outdir.rotcyl_output_defect(out) is None
    # the resolved config reproduces the run (the --set included)
    again = tmp_path / "again"
    code, _, err = run(capsys, "simulate", str(out / "config.toml"), "--out", str(again))
    assert code == 0, err
    assert (again / "timeseries.csv").read_bytes() == (out / "timeseries.csv").read_bytes()


@pytest.mark.slow
def test_empty_folder_is_filled(tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "empty"
    out.mkdir()
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures")
    assert code == 0, err
    assert (out / "timeseries.csv").is_file()


@pytest.mark.slow
def test_earlier_output_needs_overwrite(tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "run"
    assert run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures")[0] == 0
    before = snapshot(out)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures", "--set", "initial.omega_block=30")
    assert_refused(code, err, "--overwrite")
    assert snapshot(out) == before
    code, _, err = run(
        capsys, "simulate", str(cfg), "--out", str(out), "--no-figures", "--overwrite", "--set", "initial.omega_block=30"
    )
    assert code == 0, err
    assert "omega_block = 30.0" in (out / "config.toml").read_text(encoding="utf-8")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "run"]


@pytest.mark.slow
def test_failed_overwrite_keeps_the_earlier_output(tmp_path: Path, capsys, monkeypatch) -> None:
    import rotcyl.api

    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "run"
    assert run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures")[0] == 0
    before = snapshot(out)

    def boom(*_a: object, **_k: object) -> None:
        raise RuntimeError("solver failed on purpose")

    monkeypatch.setattr(rotcyl.api, "simulate", boom)
    code, _, _ = run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures", "--overwrite")
    assert code == 1
    assert snapshot(out) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "run"]


@pytest.mark.slow
def test_earlier_output_with_a_users_file_is_refused_whatever_the_flags(
    tmp_path: Path, capsys
) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "run"
    assert run(capsys, "simulate", str(cfg), "--out", str(out))[0] == 0
    (out / "figures" / "my_sketch.png").write_bytes(b"mine")
    before = snapshot(out)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out), "--overwrite")
    assert_refused(code, err, "my_sketch.png")
    assert snapshot(out) == before


@pytest.mark.slow
def test_earlier_output_edited_by_the_user_is_refused(tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "run"
    assert run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures")[0] == 0
    with open(out / "summary.json", "a", encoding="utf-8") as fh:
        fh.write("\n")
    before = snapshot(out)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out), "--no-figures", "--overwrite")
    assert_refused(code, err, "changed since rotcyl wrote it")
    assert snapshot(out) == before


@pytest.mark.parametrize(
    "case",
    ["dot", "dotdot", "empty", "root", "home", "cwd_abs", "file", "symlink", "long", "config_folder"],
)
def test_refused_paths(
    case: str, tmp_path: Path, capsys, monkeypatch: pytest.MonkeyPatch, no_compute
) -> None:
    work = tmp_path / "work" / "inner"
    work.mkdir(parents=True)
    (work / "keep.txt").write_text("x", encoding="utf-8")
    monkeypatch.chdir(work)
    home = tmp_path / "home"
    home.mkdir()
    (home / ".ssh").mkdir()
    monkeypatch.setenv("HOME", str(home))
    cfg = write_config(tmp_path, SHORT)
    target = {
        "dot": ".",
        "dotdot": "..",
        "empty": "",
        "root": "/",
        "home": "~",
        "cwd_abs": str(work),
        "file": str(cfg),
        "symlink": str(tmp_path / "link"),
        "long": str(tmp_path / ("x" * 300)),
        "config_folder": str(tmp_path),
    }[case]
    if case == "symlink":
        (tmp_path / "real").mkdir()
        (tmp_path / "link").symlink_to(tmp_path / "real")
    before = snapshot(tmp_path)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", target, "--overwrite")
    assert_refused(code, err)
    assert snapshot(tmp_path) == before


@pytest.mark.slow
def test_longest_legal_name_is_accepted(tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / ("r" * 250)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out))
    assert code == 0, err
    assert (out / "rotcyl.json").is_file()


def test_read_only_parent_is_refused(tmp_path: Path, capsys, monkeypatch, no_compute) -> None:
    # os.access, as a read-only mount answers it (root ignores mode bits, not a mount)
    parent = tmp_path / "ro"
    parent.mkdir()
    real_access = os.access
    monkeypatch.setattr(
        outdir.os, "access", lambda p, m: False if Path(p) == parent else real_access(p, m)
    )
    cfg = write_config(tmp_path, SHORT)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(parent / "run"))
    assert_refused(code, err, "not writable")
    assert list(parent.iterdir()) == []


def test_read_only_output_folder_is_refused(tmp_path: Path, capsys, monkeypatch) -> None:
    cfg = write_config(tmp_path, SHORT)
    out = tmp_path / "run"
    out.mkdir()
    real_access = os.access
    monkeypatch.setattr(
        outdir.os, "access", lambda p, m: False if Path(p) == out else real_access(p, m)
    )
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(out))
    assert_refused(code, err, "not writable")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml", "run"]


def test_failed_run_leaves_no_folders(tmp_path: Path, capsys, monkeypatch) -> None:
    import rotcyl.api

    def boom(*_a: object, **_k: object) -> None:
        raise RuntimeError("solver failed on purpose")

    monkeypatch.setattr(rotcyl.api, "simulate", boom)
    cfg = write_config(tmp_path, SHORT)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "a" / "b" / "run"))
    assert code == 1
    assert "solver failed on purpose" in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_full_disk_is_one_line_and_leaves_nothing(tmp_path: Path, capsys, monkeypatch) -> None:
    import errno

    import rotcyl.output.writers

    def full(*_a: object, **_k: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(rotcyl.output.writers, "write_text_atomic", full)
    cfg = write_config(tmp_path, SHORT)
    code, _, err = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "new" / "run"))
    assert code == 2
    assert err.strip().splitlines() == [
        f"rotcyl: error: --out {str(tmp_path / 'new' / 'run')!r} cannot be written: "
        "No space left on device"
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


@pytest.mark.parametrize("mask", [0o022, 0o077, 0o002])
@pytest.mark.slow
def test_modes_follow_the_umask(mask: int, tmp_path: Path, capsys) -> None:
    cfg = write_config(tmp_path, SHORT)
    old = os.umask(mask)
    try:
        code, _, err = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "run"))
    finally:
        os.umask(old)
    assert code == 0, err
    out = tmp_path / "run"
    assert out.stat().st_mode & 0o777 == 0o777 & ~mask
    assert (out / "figures").stat().st_mode & 0o777 == 0o777 & ~mask
    for name in ("timeseries.csv", "summary.json", "rotcyl.json", "config.toml"):
        assert (out / name).stat().st_mode & 0o777 == 0o666 & ~mask, name


# --------------------------------------------------------------------------- temporaries


def dead_pid() -> int:
    proc = subprocess.Popen(["true"])
    proc.wait()
    return proc.pid


def test_stale_temporaries_of_rotcyl_are_swept_and_nothing_else(tmp_path: Path) -> None:
    host = os.uname().nodename
    gone = dead_pid()
    stale = tmp_path / f".rotcyl-tmp-{gone}-abc"
    stale.mkdir()
    (stale / outdir.PARTIAL_MARKER).write_text(json.dumps({"pid": gone, "host": host}))
    (stale / "timeseries.csv").write_text("t\n0\n")
    live = tmp_path / f".rotcyl-tmp-{os.getpid()}-def"
    live.mkdir()
    (live / outdir.PARTIAL_MARKER).write_text(json.dumps({"pid": os.getpid(), "host": host}))
    unmarked = tmp_path / f".rotcyl-tmp-{gone}-ghi"  # a user's folder of that name
    unmarked.mkdir()
    (unmarked / "mine.txt").write_text("mine")
    other_host = tmp_path / f".rotcyl-tmp-{gone}-jkl"
    other_host.mkdir()
    (other_host / outdir.PARTIAL_MARKER).write_text(json.dumps({"pid": gone, "host": "elsewhere"}))
    removed = outdir.sweep_stale(tmp_path)
    assert removed == [stale]
    assert live.is_dir() and unmarked.is_dir() and other_host.is_dir()
    assert (unmarked / "mine.txt").read_text() == "mine"


# --------------------------------------------------------------------------- signals


def _children(pid: int) -> set[int]:
    kids: set[int] = set()
    task = Path(f"/proc/{pid}/task")
    for t in task.glob("*"):
        with open(t / "children", encoding="ascii") as fh:
            kids |= {int(x) for x in fh.read().split()}
    return kids


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat", encoding="ascii") as fh:
            return fh.read().split(")")[-1].split()[0] != "Z"
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="needs Linux /proc")
@pytest.mark.parametrize(
    ("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)]
)
@pytest.mark.slow
def test_signals_end_a_map_cleanly(sig: int, code: int, tmp_path: Path) -> None:
    # the numpy kernel: on a warm cache the compiled one can end the map before the signal
    cfg = write_config(tmp_path, 'preset = "shop-air"\n[simulation]\nkernel = "numpy"\n')
    out = tmp_path / "map"
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotcyl.cli", "map", str(cfg), "--out", str(out),
         "--speeds", "20:200:30", "--pressures", "4e5:1e6:3", "--workers", "2", "--no-progress"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    deadline = time.monotonic() + 60.0
    workers: set[int] = set()
    while time.monotonic() < deadline and len(workers) < 2:
        time.sleep(0.2)
        workers = _children(proc.pid)
    assert len(workers) == 2, "the map's workers did not start"
    time.sleep(1.0)  # the workers are computing
    proc.send_signal(sig)
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == code, stderr
    assert stderr.strip().splitlines() == [f"rotcyl: interrupted by {signal.Signals(sig).name}"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]  # no temporaries, no map
    time.sleep(0.5)
    assert not [w for w in workers if _alive(w)], "map workers were left behind"


def test_sigterm_during_simulate_removes_its_temporary(tmp_path: Path) -> None:
    cfg = write_config(tmp_path, 'preset = "shop-air"\n[simulation]\nt_end = 60.0\n')
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotcyl.cli", "simulate", str(cfg), "--out", str(tmp_path / "run")],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    deadline = time.monotonic() + 60.0
    while time.monotonic() < deadline and not list(tmp_path.glob(".rotcyl-tmp-*")):
        time.sleep(0.1)
    assert list(tmp_path.glob(".rotcyl-tmp-*")), "the run did not start"
    proc.send_signal(signal.SIGTERM)
    _, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 143
    assert stderr.strip().splitlines() == ["rotcyl: interrupted by SIGTERM"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


# A signal whose handler runs inside LLVM's ctypes callback (numba compiling a kernel):
# Python drops an exception raised there. The script raises the signal from numba's own
# object-code hook, the very place a cold-cache run was stopped in, and compiles a
# one-line function under the command line's signal policy.
_SIGNAL_IN_COMPILE = """
import signal, sys, time
import numba
from numba.core import codegen
from rotcyl.cli.main import Interrupted, _signals_raise

hook = codegen.JITCodeLibrary._object_compiled_hook.__func__
calls = []

def raising_hook(cls, ll_module, buf):
    calls.append(1)
    if len(calls) == 1:
        signal.raise_signal(signal.{sig})
        sum(range(10_000))  # bytecode for the handler to run at, inside the callback
    return hook(cls, ll_module, buf)

codegen.JITCodeLibrary._object_compiled_hook = classmethod(raising_hook)
try:
    with _signals_raise():
        numba.njit(lambda x: x + 1)(1)
        time.sleep(5.0)
except Interrupted as exc:
    print(f"interrupted by {{signal.Signals(exc.signum).name}}", file=sys.stderr)
    sys.exit(128 + exc.signum)
sys.exit(f"the signal was lost ({{len(calls)}} hook calls)")
"""


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_a_signal_during_kernel_compilation_is_not_lost(sig: int) -> None:
    name = signal.Signals(sig).name
    proc = subprocess.run(
        [sys.executable, "-c", _SIGNAL_IN_COMPILE.format(sig=name)],
        capture_output=True, text=True, timeout=120,
    )
    assert proc.returncode == 128 + sig, proc.stderr
    assert proc.stderr.strip().splitlines() == [f"interrupted by {name}"]  # nothing dropped
