"""Every command writes the same files as before the package was laid out by study:
a few outputs against a reference recorded from the previous layout (commit fb9c0a0).

Each command's folder is fingerprinted: its list of files; every number of each CSV (per
column: its sums, extremes and a few rows) and of each JSON document, compared to
:data:`RTOL` of their scale, with what differs run to run left out (wall times; the
manifest's version, commit, command line, time and file hashes); and a SHA-256 of each
TOML document as parsed and of each Markdown file without its rows of wall times. Figures
and report.html are listed, not compared. The numbers are compared to a tolerance, not to
the bit, because the same code rounds differently on different processors (see RTOL).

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
relative: the refinement's own tolerance is 1e-13 of a bin). When the hashes became
numbers (:func:`record`, on an AVX-512 processor with numpy's AVX-512 loops switched off),
every CSV was the same byte for byte as the hashes recorded before, every TOML, Markdown
and JSON document the same, but for those three ``frequency_hz`` (a few units in the last
place: the compiled sums' order on that processor).
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import math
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


#: The numbers of a CSV column or a JSON document are compared to within RTOL of their
#: scale plus ATOL [-, SI units]. The same code gives different last bits on different
#: processors: numpy's vectorised sin, arcsin, exp ... on AVX-512 (1 to 4 units in the
#: last place against the other builds: 2.2e-16 relative on ``slider_rod_angle``), and the
#: spectrum's compiled sums, whose order the compiler picks for the processor
#: (``frequency_hz`` 1 to 15 units, at most 3e-15 relative). RTOL leaves five orders of
#: magnitude above that and is ten thousand times below the tightest solver tolerance of
#: these runs; ATOL covers the columns that are zero with rounding noise (1e-14 N of
#: forces of 40 N), far below any quantity these runs print (the smallest, volumes of
#: 1e-6 m^3, keep 1e-7 of themselves).
RTOL = 1e-10
ATOL = 1e-13
#: Rows of a CSV column kept beside its sums (evenly spaced, the first and last included).
SAMPLES = 8


def _number(text: str) -> float | None:
    try:
        return float(text)
    except ValueError:
        return None


def _csv_fingerprint(text: str) -> dict[str, Any]:
    """A CSV's header, row count and, per column, its sum, sum of |x|, extremes and
    :data:`SAMPLES` values (numbers), or a SHA-256 of its cells (text)."""
    lines = text.splitlines()
    header = lines[0].split(",")
    rows = [line.split(",") for line in lines[1:]]
    columns: dict[str, Any] = {}
    for j, name in enumerate(header):
        cells = [row[j] for row in rows]
        values = [_number(c) for c in cells]
        if not cells or any(v is None for v in values):
            columns[name] = hashlib.sha256("\n".join(cells).encode()).hexdigest()[:16]
            continue
        x = [float(v) for v in values]
        picks = sorted({round(i * (len(x) - 1) / (SAMPLES - 1)) for i in range(SAMPLES)})
        columns[name] = [math.fsum(x), math.fsum(abs(v) for v in x), min(x), max(x),
                         *(x[i] for i in picks)]
    return {"header": header, "rows": len(rows), "columns": columns}


def fingerprints(folder: Path) -> dict[str, Any]:
    """Every file under ``folder``: its numbers (a CSV's :func:`_csv_fingerprint`; a JSON
    document masked), a SHA-256 (TOML as parsed, Markdown without wall times), or
    ``"file"`` for the others (figures, report.html)."""
    found: dict[str, Any] = {}
    for path in sorted(p for p in folder.rglob("*") if p.is_file()):
        name = path.relative_to(folder).as_posix()
        if path.suffix == ".csv":
            found[name] = {"csv": _csv_fingerprint(path.read_text())}
            continue
        if path.suffix == ".json":
            found[name] = {"json": _masked(_without_added_keys(json.loads(path.read_text())))}
            continue
        if path.suffix == ".toml":
            doc = _without_added_keys(tomllib.loads(path.read_text()))
            data = json.dumps(doc, sort_keys=True).encode()
        elif path.suffix == ".md":  # its wall-time rows differ run to run
            lines = path.read_text().splitlines()
            data = "\n".join(x for x in lines if "wall" not in x.lower()).encode()
        else:
            found[name] = "file"
            continue
        found[name] = hashlib.sha256(data).hexdigest()[:16]
    return found


def _close(a: float, b: float, scale: float) -> bool:
    return abs(a - b) <= RTOL * scale + ATOL


def differences(got: Any, want: Any, where: str = "") -> list[str]:
    """Where ``got`` and ``want`` (fingerprints, or parts of them) differ: numbers beyond
    :data:`RTOL` and :data:`ATOL`, anything else at all."""
    if isinstance(want, dict) and set(want) == {"csv"} and isinstance(got, dict):
        return _csv_differences(got.get("csv"), want["csv"], where)
    if isinstance(want, dict) and isinstance(got, dict):
        if set(got) != set(want):
            return [f"{where}: keys {sorted(set(got) ^ set(want))} on one side only"]
        return [d for k in want for d in differences(got[k], want[k], f"{where}/{k}")]
    if isinstance(want, list) and isinstance(got, list):
        if len(got) != len(want):
            return [f"{where}: {len(got)} items, not {len(want)}"]
        return [d for i, (g, w) in enumerate(zip(got, want, strict=True)) for d in differences(g, w, f"{where}[{i}]")]
    numbers = (int, float)
    if isinstance(want, numbers) and isinstance(got, numbers) and not isinstance(want, bool):
        if type(got) is not type(want) or not _close(got, want, max(abs(got), abs(want))):
            return [f"{where}: {got!r}, not {want!r}"]
        return []
    return [] if got == want else [f"{where}: {got!r}, not {want!r}"]


def _csv_differences(got: Any, want: dict[str, Any], where: str) -> list[str]:
    if not isinstance(got, dict) or got["header"] != want["header"] or got["rows"] != want["rows"]:
        return [f"{where}: another header or row count"]
    found = []
    for name, w in want["columns"].items():
        g = got["columns"][name]
        if isinstance(w, str) or isinstance(g, str):
            found += [] if g == w else [f"{where}:{name}: other cells"]
            continue
        scale = max(abs(g[2]), abs(g[3]), abs(w[2]), abs(w[3]))
        # the two sums: each of their rows within the tolerance of one cell
        weights = [want["rows"]] * 2 + [1] * (len(w) - 2)
        if len(g) != len(w) or not all(abs(x - y) <= (RTOL * scale + ATOL) * n
                                       for x, y, n in zip(g, w, weights, strict=True)):
            found.append(f"{where}:{name}: {g}, not {w}")
    return found


@pytest.mark.parametrize("name, argv", COMMANDS, ids=[c[0] for c in COMMANDS])
@pytest.mark.slow
def test_the_command_writes_the_same_files(name: str, argv: list[str], tmp_path: Path) -> None:
    with contextlib.redirect_stdout(io.StringIO()):
        code = main([*argv, "--out", str(tmp_path / name)])
    assert code == 0
    assert differences(fingerprints(tmp_path / name), REFERENCE[name], name) == []


def test_the_fingerprint_sees_a_changed_number(tmp_path: Path) -> None:
    """The check can fail: a CSV number changed beyond the tolerance in a row that is not
    sampled, a changed JSON value or config key are seen; a wall time is not compared, nor
    a change of a few units in the last place (another processor's rounding)."""
    column = [0.1 * i for i in range(100)]
    (tmp_path / "a.csv").write_text("t,x\n" + "".join(f"{i},{x!r}\n" for i, x in enumerate(column)))
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0, "wall_time_s": 3.0}))
    first = fingerprints(tmp_path)
    assert differences(fingerprints(tmp_path), first) == []
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0 + 4e-16, "wall_time_s": 9.0}))
    assert differences(fingerprints(tmp_path), first) == []  # rounding and wall time
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0 + 1e-9}))
    assert differences(fingerprints(tmp_path), first) == ["/s.json/json/x: 1.000000001, not 1.0"]
    (tmp_path / "s.json").write_text(json.dumps({"x": 1.0}))
    nudged = [x * (1 + 3e-16) for x in column]
    (tmp_path / "a.csv").write_text("t,x\n" + "".join(f"{i},{x!r}\n" for i, x in enumerate(nudged)))
    assert differences(fingerprints(tmp_path), first) == []
    changed = [x + (1e-7 if i == 50 else 0.0) for i, x in enumerate(column)]  # row 50 unsampled
    (tmp_path / "a.csv").write_text("t,x\n" + "".join(f"{i},{x!r}\n" for i, x in enumerate(changed)))
    assert [d.split(":")[1] for d in differences(fingerprints(tmp_path), first)] == ["x"]
    (tmp_path / "a.csv").write_text("t,y\n" + "".join(f"{i},{x!r}\n" for i, x in enumerate(column)))
    assert differences(fingerprints(tmp_path), first) == ["/a.csv: another header or row count"]
    # a key added since is left out of a config; a changed value of it is seen
    (tmp_path / "c.toml").write_text("[geometry]\nbore = 0.03\n[load]\noutput2_torque = 0.0\n")
    config = fingerprints(tmp_path)["c.toml"]
    (tmp_path / "c.toml").write_text(
        "[geometry]\nbore = 0.03\n[load]\noutput2_torque = 0.0\nlaw_output = 2\n[vehicle]\nmass = 1.0\n"
    )
    assert fingerprints(tmp_path)["c.toml"] == config
    (tmp_path / "c.toml").write_text("[geometry]\nbore = 0.031\n[load]\noutput2_torque = 0.0\n")
    assert fingerprints(tmp_path)["c.toml"] != config


def record(out: Path) -> None:
    """Write the reference: every command's fingerprints, run in the folder ``out``
    (``python tests/cli/test_same_files.py OUT``; only where a change moves numbers on
    purpose, said in the module docstring)."""
    reference = {}
    for name, argv in COMMANDS:
        with contextlib.redirect_stdout(io.StringIO()):
            assert main([*argv, "--out", str(out / name)]) == 0
        reference[name] = fingerprints(out / name)
    path = Path(__file__).parent / "data" / "same_files.json"
    path.write_text(json.dumps(reference, indent=1, sort_keys=True) + "\n")


if __name__ == "__main__":
    import sys

    record(Path(sys.argv[1]))
