"""The FMU's target (``rotcyl fmu --out``, ``export_fmu(path=)``) given hostile paths.

A pipe or a device is refused before it is opened (checking a pipe for rotcyl's mark
would wait for a writer for ever); a user's file is never replaced, with or without
``--overwrite``; a full disk is one line and leaves neither a temporary nor the folders
the export made. Each is one line on stderr with exit code 2, the flag said as ``--out``.
"""

from __future__ import annotations

import errno
import os
import signal
from pathlib import Path

import pytest

from helpers import run


@pytest.fixture(autouse=True)
def _bounded() -> None:
    """A refusal that waits (a pipe opened) fails in 20 s instead of hanging the suite."""
    pytest.importorskip("pythonfmu")

    def ring(*_: object) -> None:
        raise TimeoutError("no answer within 20 s")

    previous = signal.signal(signal.SIGALRM, ring)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def _one_line(capsys: pytest.CaptureFixture[str], *argv: str, says: str) -> str:
    code, out, err = run(capsys, *argv)
    assert code == 2 and out == "", err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err
    assert err.startswith("rotcyl: error: --out ") and says in err, err
    return err


def test_a_pipe_or_a_device_is_refused_without_waiting(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pipe = tmp_path / "p.fmu"
    os.mkfifo(pipe)
    _one_line(capsys, "fmu", "paper", "--out", str(pipe), says="not a regular file")
    device = tmp_path / "zero.fmu"
    device.symlink_to("/dev/zero")
    _one_line(capsys, "fmu", "paper", "--out", str(device), "--overwrite", says="not a regular file")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["p.fmu", "zero.fmu"]


def test_a_users_file_is_kept_with_or_without_overwrite(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    mine = tmp_path / "notes.fmu"
    mine.write_text("written by rotcyl fmu? no: my notes\n")
    for extra in ((), ("--overwrite",)):
        _one_line(capsys, "fmu", "paper", "--out", str(mine), *extra, says="not an FMU rotcyl wrote")
    assert mine.read_text() == "written by rotcyl fmu? no: my notes\n"
    assert [p.name for p in tmp_path.iterdir()] == ["notes.fmu"]


def test_a_full_disk_is_one_line_and_leaves_nothing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    import rotcyl.export.fmu as fmu

    def full(*_a: object, **_k: object) -> None:
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(fmu.os, "replace", full)
    target = tmp_path / "new" / "deeper" / "engine.fmu"
    _one_line(capsys, "fmu", "paper", "--out", str(target), says="No space left on device")
    assert list(tmp_path.iterdir()) == []  # no temporary, not the folders made for it
