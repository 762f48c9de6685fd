"""Every command writes the same files as before the package was laid out by study:
a few outputs against checksums recorded from the previous layout (commit fb9c0a0).

Each command's folder is fingerprinted: its list of files, and a SHA-256 of each CSV and
Markdown file byte for byte and of each TOML and JSON document, with what differs run to
run left out (wall times; the manifest's version, commit, command line, time and file
hashes; the Markdown rows of wall times). Figures and report.html are listed, not hashed.

The keys added since (the config's load laws, ``[vehicle]`` and ``[control]``, all at
their defaults in these runs, and the solver record's ``event``) are left out of the TOML and JSON documents, so that every number
the earlier layout wrote is still compared; the reference was recorded by the layout that
matched fb9c0a0 file for file, with these keys left out the same way. It is re-recorded
only where a later change moved numbers on purpose: the shaking-force sign, the balance
and map summaries (issue 20); the spectrum's peak refined to rounding (summary.json's
``frequency_hz``, within 4e-9 relative of the zero-padded peak) and LSODA's own step loop
for the air runs (timeseries.csv and map.csv within 2e-10 of each column's scale on the
shop-air run; flows through zero within 2e-7), both inside the solvers' tolerances;
and the spectrum's moments summed by a compiled loop instead of matrix products (the
three ``simulate`` runs' ``frequency_hz``, 1 to 15 units in the last place, at most 3e-15
relative: the refinement's own tolerance is 1e-13 of a bin).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import re
import tomllib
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
    (
        "map",
        [
            "map",
            "shop-air",
            "--speeds",
            "20:40:2",
            "--pressures",
            "4e5:6e5:2",
            "--workers",
            "1",
            "--no-figures",
            "--no-progress",
        ],
    ),
    ("starting-torque", ["starting-torque", "shop-air", "--no-figures"]),
    ("losses", ["losses", "tribo-steel", "--no-figures"]),
    ("balance", ["balance", "paper", "--set", "simulation.t_end=0.8", "--no-figures"]),
    ("slider-crank", ["slider-crank", "paper", "--no-figures"]),
]


#: Config keys added after the reference was recorded: sections, and keys of [load].
ADDED_SECTIONS = ("vehicle", "control")
ADDED_LOAD_KEYS = (
    "law_output",
    "torque_speed",
    "torque_speed_table",
    "torque_speed_extrapolate",
    "load_file",
    "generator_constant",
    "generator_efficiency",
)

#: Keys a run's solver record gained since (what ended a system run; None here).
ADDED_SOLVER_KEYS = ("event",)


def _without_added_keys(doc: Any) -> Any:
    """``doc`` with the config keys added since the reference left out, wherever a config
    appears in it (a config.toml, or the parameters of a summary.json)."""
    if isinstance(doc, dict):
        is_config = "geometry" in doc and "load" in doc
        out = {}
        for k, v in doc.items():
            if is_config and k in ADDED_SECTIONS:
                continue
            if is_config and k == "load" and isinstance(v, dict):
                v = {key: x for key, x in v.items() if key not in ADDED_LOAD_KEYS}
            if k == "solver" and isinstance(v, dict):
                v = {key: x for key, x in v.items() if key not in ADDED_SOLVER_KEYS}
            out[k] = _without_added_keys(v)
        return out
    if isinstance(doc, list):
        return [_without_added_keys(v) for v in doc]
    return doc


def _masked(doc: Any) -> Any:
    """A JSON document without what differs run to run: wall times, the version."""
    if isinstance(doc, dict):
        return {
            k: _masked(v)
            for k, v in doc.items()
            if "wall" not in k
            and "time_s" not in k
            and "seconds" not in k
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
        if path.suffix == ".csv":
            data = path.read_bytes()
        elif path.suffix == ".toml":
            doc = _without_added_keys(tomllib.loads(path.read_text()))
            data = json.dumps(doc, sort_keys=True).encode()
        elif path.suffix == ".md":  # its wall-time rows differ run to run
            lines = path.read_text().splitlines()
            data = "\n".join(x for x in lines if "wall" not in x.lower()).encode()
        elif path.suffix == ".json":
            doc = _masked(_without_added_keys(json.loads(path.read_text())))
            data = json.dumps(doc, sort_keys=True).encode()
        else:
            found[name] = "file"
            continue
        found[name] = hashlib.sha256(data).hexdigest()[:16]
    return found


@pytest.mark.parametrize("name, argv", COMMANDS, ids=[c[0] for c in COMMANDS])
@pytest.mark.slow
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
    # a key added since is left out of a config; a changed value of it is seen
    (tmp_path / "c.toml").write_text("[geometry]\nbore = 0.03\n[load]\noutput2_torque = 0.0\n")
    config = fingerprints(tmp_path)["c.toml"]
    (tmp_path / "c.toml").write_text(
        "[geometry]\nbore = 0.03\n[load]\noutput2_torque = 0.0\nlaw_output = 2\n[vehicle]\nmass = 1.0\n"
    )
    assert fingerprints(tmp_path)["c.toml"] == config
    (tmp_path / "c.toml").write_text("[geometry]\nbore = 0.031\n[load]\noutput2_torque = 0.0\n")
    assert fingerprints(tmp_path)["c.toml"] != config
