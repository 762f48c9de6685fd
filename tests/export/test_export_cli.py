"""The export commands through ``rotcyl``'s own command line (exit codes, one line)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from rotcyl.cli import main
from rotcyl.cli.commands import commands


def _run(*argv: str) -> int:
    return main(list(argv))


def test_commands_are_listed() -> None:
    names = [c.name for c in commands()]
    assert "fmu" in names and "linearise" in names


def test_linearise_writes_its_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "ss"
    assert _run("linearise", "steel", "--speed", "50", "--out", str(out), "--no-figures") == 0
    assert "7 states" in capsys.readouterr().out
    doc = json.loads((out / "state_space.json").read_text())
    assert doc["speed"] == 50.0
    assert (out / "config.toml").is_file() and not (out / "figures").exists()
    capsys.readouterr()
    # an earlier output is replaced only with --overwrite
    assert _run("linearise", "steel", "--out", str(out)) == 2
    assert "--overwrite" in capsys.readouterr().err
    assert _run("linearise", "steel", "--out", str(out), "--overwrite", "--no-figures") == 0


def test_fmu_writes_the_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    pytest.importorskip("pythonfmu")
    out = tmp_path / "engine.fmu"
    code = _run(
        "fmu",
        "paper",
        "--out",
        str(out),
        "--output",
        "omega_block",
        "--set",
        "load.output2_torque=1",
    )
    assert code == 0 and out.is_file()
    assert "1 inputs, 1 outputs" in capsys.readouterr().out


def test_bad_input_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert _run("fmu", "steel", "--out", str(tmp_path / "e.fmu")) == 2
    err = capsys.readouterr().err
    assert "simulation.model = 'elastic'" in err and len(err.strip().splitlines()) == 1
    assert _run("linearise", "shop-air", "--out", str(tmp_path / "x")) == 2
    err = capsys.readouterr().err
    assert "[pneumatics]" in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "x").exists()  # a failed run leaves no folder behind
    with pytest.raises(SystemExit) as exit_:
        _run("linearise", "steel", "--speed", "fast", "--out", str(tmp_path / "y"))
    assert exit_.value.code == 2
    assert "--speed 'fast' is invalid" in capsys.readouterr().err
