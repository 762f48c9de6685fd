"""Every command writes the same files as before the package was laid out by study:
a few outputs against checksums recorded from the previous layout (commit fb9c0a0).

Each command's folder is fingerprinted: its list of files, and a SHA-256 of each CSV, TOML
and Markdown file byte for byte and of each JSON document, with what differs run to run
left out (wall times; the manifest's version, commit, command line, time and file hashes;
the Markdown rows of wall times). Figures and report.html are listed, not hashed.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import re
from pathlib import Path
from typing import Any

import pytest

from rotcyl.cli import main

REFERENCE = json.loads((Path(__file__).parent / "data" / "same_files.json").read_text())

#: (name, argv after ``rotcyl``) - each writes into ``--out <tmp>/<name>``.
COMMANDS: list[tuple[str, list[str]]] = [
    ("simulate-paper", ["simulate", "paper", "--set", "simulation.t_end=0.3"]),
    ("simulate-air", ["simulate", "shop-air", "--set", "simulation.t_end=0.1", "--no-figures"]),
    ("simulate-elastic", ["simulate", "steel", "--set", "simulation.t_end=0.05", "--no-figures"]),
    ("compare", ["compare", "paper", "--set", "simulation.t_end=0.1", "--no-figures"]),
    ("map", ["map", "shop-air", "--speeds", "20:40:2", "--pressures", "4e5:6e5:2",
             "--workers", "1", "--no-figures", "--no-progress"]),
    ("starting-torque", ["starting-torque", "shop-air", "--no-figures"]),
    ("losses", ["losses", "tribo-steel", "--no-figures"]),
    ("balance", ["balance", "paper", "--set", "simulation.t_end=0.8", "--no-figures"]),
    ("slider-crank", ["slider-crank", "paper", "--no-figures"]),
]


def _masked(doc: Any) -> Any:
    """A JSON document without what differs run to run: wall times, the version."""
    if isinstance(doc, dict):
        return {
            k: _masked(v)
            for k, v in doc.items()
            if "wall" not in k and "time_s" not in k and "seconds" not in k
            and k not in ("rotcyl_version", "commit", "command_line", "time", "files")
        }
    if isinstance(doc, list):
        return [_masked(v) for v in doc]
    if isinstance(doc, str):
        return re.sub(r"\bin [0-9.]+ (s|min)\b", "in <wall> s", doc)
    return doc


def fingerprints(folder: Path) -> dict[str, str]:
    """Every file under ``folder``: a SHA-256 of its deterministic content (CSV and TOML
    as written, JSON masked), or ``"file"`` for the others (figures, report.html)."""
    found: dict[str, str] = {}
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        name = path.relative_to(folder).as_posix()
        if path.suffix in (".csv", ".toml"):
            data = path.read_bytes()
        elif path.suffix == ".md":  # its wall-time rows differ run to run
            lines = path.read_text().splitlines()
            data = "\n".join(x for x in lines if "wall" not in x.lower()).encode()
        elif path.suffix == ".json":
            data = json.dumps(_masked(json.loads(path.read_text())), sort_keys=True).encode()
        else:
            found[name] = "file"
            continue
        found[name] = hashlib.sha256(data).hexdigest()[:16]
    return found


@pytest.mark.parametrize("name, argv", COMMANDS, ids=[c[0] for c in COMMANDS])
def test_the_command_writes_the_same_files(name: str, argv: list[str], tmp_path: Path) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        code = main([*argv, "--out", str(tmp_path / name)])
    assert code == 0
    assert fingerprints(tmp_path / name) == REFERENCE[name]


def test_the_fingerprint_sees_a_changed_number(tmp_path: Path) -> None:
    """The check can fail: one digit more in a CSV, or a changed JSON value, is seen."""
    (tmp_path / "a.csv").write_text("t,x\n0.0,1.0\n")
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0, "wall_time_s": 3.0}))
    first = fingerprints(tmp_path)
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0, "wall_time_s": 9.0}))
    assert fingerprints(tmp_path) == first  # a wall time is not compared
    (tmp_path / "a.csv").write_text("t,x\n0.0,1.01\n")
    assert fingerprints(tmp_path)["a.csv"] != first["a.csv"]
    (tmp_path / "s.json").write_text(json.dumps({"x": 2.0}))
    assert fingerprints(tmp_path)["s.json"] != first["s.json"]
