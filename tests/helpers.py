"""Helpers shared by the command-line tests."""

from __future__ import annotations

from pathlib import Path

import pytest

from rotcyl.cli import main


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
