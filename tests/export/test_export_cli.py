"""The export commands, on a parser built here (the lead wires them into rotcyl's)."""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import pytest

from rotcyl.cli.export_commands import COMMANDS, add_subcommands
from rotcyl.parameters import ConfigError
from rotcyl.results import OutputError


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="rotcyl")
    add_subcommands(parser.add_subparsers(dest="command", required=True))
    return parser


def _run(*argv: str) -> int:
    args = _parser().parse_args(list(argv))
    args.argv = list(argv)
    return int(args.func(args))


def test_commands_are_listed() -> None:
    assert sorted(COMMANDS) == ["fmu", "linearise"]


def test_linearise_writes_its_folder(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "ss"
    assert _run("linearise", "steel", "--speed", "50", "--out", str(out), "--no-figures") == 0
    assert "7 states" in capsys.readouterr().out
    doc = json.loads((out / "state_space.json").read_text())
    assert doc["speed"] == 50.0
    assert (out / "config.toml").is_file() and not (out / "figures").exists()
    with pytest.raises(OutputError):  # an earlier output is replaced only with --overwrite
        _run("linearise", "steel", "--out", str(out))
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


def test_bad_input_is_one_line(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="simulation.model = 'elastic'"):
        _run("fmu", "steel", "--out", str(tmp_path / "e.fmu"))
    with pytest.raises(ConfigError, match=r"\[pneumatics\]"):
        _run("linearise", "shop-air", "--out", str(tmp_path / "x"))
    assert not (tmp_path / "x").exists()  # a failed run leaves no folder behind
    with pytest.raises(SystemExit):
        _run("linearise", "steel", "--speed", "fast", "--out", str(tmp_path / "y"))
