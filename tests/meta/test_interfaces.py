"""Every error names only its own interface: Python parameters in the library, flags in the CLI.

Three checks:

* the library's source: no message text outside ``cli/`` names a command-line flag
  (``--overwrite``, ``--speed``); the few texts written for both interfaces (the
  manifest's and report.html's note on figures, and the one place that picks its words
  by the interface that named a folder) are listed with their reason;
* the library at run time: each error a user can meet through the Python API (a list of
  cases, one per kind) names no flag and no command (``rotcyl map needs``);
* the command line: each error of the same kinds, through ``rotcyl ...``, is one line on
  stderr that names no Python parameter or call (``overwrite=True``, ``operating_map()``,
  ``study='steady-cycle'``, ``rotcyl.preset(...)``).
"""

from __future__ import annotations

import ast
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import rotcyl
from helpers import installed, needs
from helpers import run as run_cli

SRC = Path(__file__).resolve().parents[2] / "src" / "rotcyl"
#: A command-line flag in a text: ``--out``, ``--no-figures`` (not ``x--y``, not ``---``).
FLAG = re.compile(r"(?<![\w-])--[a-z]")
#: Words of the Python interface that a command-line message must not use.
PYTHON_WORDS = re.compile(
    r"\w\(\)|=True\b|=False\b|\bstudy='|\bspeed=W\b|rotcyl\.\w+\(|\boverwrite=|\bfigures="
)
#: A command named in a library message (``rotcyl map needs ...``).
COMMAND = re.compile(r"\brotcyl (map|simulate|flywheel|tank|sweep|optimize|sensitivity)\b")

#: Texts outside cli/ that name a flag on purpose, and why.
BOTH_INTERFACES = {
    ("output/folder.py", "add --overwrite to replace it"): "replace_hint: the words of the "
    "interface that named the folder (an option --out, else overwrite=True)",
    ("output/folder.py", "not drawn (figures=False, --no-figures)"): "the manifest of a "
    "folder either interface wrote",
    (
        "output/report_html.py",
        "<h2>Figures</h2><p id='no-figures'>Figures were not drawn: this folder was "
        "written with --no-figures (figures=False).</p>",
    ): "report.html of a folder either interface wrote",
}


def _docstrings(tree: ast.AST) -> set[int]:
    """ids of the docstring constants of a module, its classes and functions."""
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Module | ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                out.add(id(body[0].value))
    return out


def library_texts() -> list[tuple[str, int, str]]:
    """Every string constant of the library outside cli/, docstrings left out."""
    found = []
    for path in sorted(SRC.rglob("*.py")):
        rel = path.relative_to(SRC).as_posix()
        if rel.startswith("cli/"):
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"))
        skip = _docstrings(tree)
        for node in ast.walk(tree):
            if (
                isinstance(node, ast.Constant)
                and isinstance(node.value, str)
                and id(node) not in skip
            ):
                found.append((rel, node.lineno, node.value))
    return found


@pytest.mark.slow
def test_no_library_text_names_a_flag() -> None:
    named = [
        f"{rel}:{line}: {text!r}"
        for rel, line, text in library_texts()
        if FLAG.search(text) and (rel, text) not in BOTH_INTERFACES
    ]
    assert named == []


@pytest.mark.slow
def test_the_texts_for_both_interfaces_are_still_there() -> None:
    texts = {(rel, text) for rel, _, text in library_texts()}
    assert set(BOTH_INTERFACES) <= texts


def _saved_run(tmp: Path) -> Any:
    run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.05"]))
    run.save(tmp / "run")
    return run


#: (name, call(tmp) raising, the error type, a piece of its message).
LIBRARY_CASES: list[tuple[str, Callable[[Path], Any], type[Exception], str]] = [
    ("save into an earlier output", lambda tmp: _saved_run(tmp).save(tmp / "run"), OSError, "overwrite=True"),
    ("a key out of range", lambda _: rotcyl.preset("paper", ["geometry.stroke=-1"]), rotcyl.ConfigError, "geometry.stroke"),
    ("map without air", lambda _: rotcyl.operating_map(rotcyl.preset("paper"), [50.0], [6e5]), rotcyl.ConfigError, "operating_map() needs"),
    ("map tolerance", lambda _: rotcyl.operating_map(rotcyl.preset("shop-air"), [50.0], [6e5], tol=0.0), rotcyl.ConfigError, "tol = 0.0"),
    ("flywheel Cs", lambda _: rotcyl.flywheel(rotcyl.preset("shop-air"), 0.0), rotcyl.ConfigError, "cs"),
    ("sweep sample needs n", lambda _: rotcyl.sweep(rotcyl.preset("paper"), {"mass.piston_mass": (1, 2)}, metrics=["signals.omega_block.max"], sample="lhs"), rotcyl.ConfigError, "sample needs n"),
    ("sweep too many designs", lambda _: rotcyl.sweep(rotcyl.preset("paper"), {"mass.piston_mass": (1, 2)}, metrics=["signals.omega_block.max"], sample="lhs", n=10**9), rotcyl.ConfigError, "fewer sampled designs"),
    ("sensitivity n", lambda _: rotcyl.sensitivity(rotcyl.preset("paper"), {"mass.piston_mass": (1, 2)}, "signals.omega_block.max", n=3), rotcyl.ConfigError, "n = 3"),
    ("steady-cycle metric", lambda _: rotcyl.sweep(rotcyl.preset("shop-air"), {"geometry.bore": (0.03, 0.04, 2)}, metrics=["cycle.converged"]), rotcyl.ConfigError, "study='steady-cycle', speed=W"),
    ("constraint bound", lambda _: rotcyl.optimize(rotcyl.preset("paper"), {"mass.piston_mass": (1, 2)}, "max:signals.omega_block.max", constraints=["signals.omega_block.max>=1-2"]), rotcyl.ConfigError, "is not a number"),
    ("modes of an air config", lambda _: rotcyl.modes(rotcyl.preset("shop-air")), rotcyl.ConfigError, "pneumatics"),
    ("animation into an earlier file", lambda tmp: _animate_twice(tmp), OSError, "overwrite=True"),
    ("FMU onto an earlier FMU", lambda tmp: _fmu_twice(tmp), OSError, "overwrite=True"),
    ("a fitted key that is none", lambda tmp: rotcyl.identify(rotcyl.preset("paper"), [(_coastdown(tmp), {"kind": "coastdown"})], {"geometry.nope": (0, 1)}), rotcyl.ConfigError, "not a config key"),
    ("starting torque closed", lambda _: rotcyl.starting_torque(rotcyl.preset("shop-air"), closed="open"), rotcyl.ConfigError, "closed"),
]  # fmt: skip


def _coastdown(tmp: Path) -> Path:
    path = tmp / "coast.csv"
    path.write_text("t [s],omega [rad/s]\n0,20\n0.1,19\n0.2,18\n", encoding="utf-8")
    return path


def _fmu_twice(tmp: Path) -> Any:
    rotcyl.export_fmu(rotcyl.preset("paper"), tmp / "e.fmu")
    return rotcyl.export_fmu(rotcyl.preset("paper"), tmp / "e.fmu")


def _animate_twice(tmp: Path) -> Any:
    movie = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.02"])).animate(
        speed=0.1, fps=10
    )
    movie.save(tmp / "m.html")
    return movie.save(tmp / "m.html")


def _cases(cases: list[tuple[Any, ...]]) -> list[Any]:
    """The cases as parameters, the FMU's skipped without pythonfmu (the fmu extra)."""
    return [
        pytest.param(*c, id=c[0], marks=needs("pythonfmu") if "FMU" in c[0] else ())
        for c in cases
    ]


@pytest.mark.parametrize(("name", "call", "kind", "piece"), _cases(LIBRARY_CASES))
@pytest.mark.slow
def test_library_errors_name_python_parameters(tmp_path, name, call, kind, piece) -> None:
    with pytest.raises(kind) as info:
        call(tmp_path)
    text = str(info.value)
    assert piece in text, text
    assert not FLAG.search(text), text
    assert not COMMAND.search(text), text
    assert "\n" not in text


#: (name, argv, exit code, a piece of stderr); each run with --out under the test folder.
CLI_CASES: list[tuple[str, list[str], int, str]] = [
    ("simulate into an earlier output", ["simulate", "paper", "--set", "simulation.t_end=0.05", "--out", "{tmp}/run"], 2, "add --overwrite"),
    ("a key out of range", ["simulate", "paper", "--set", "geometry.stroke=-1", "--out", "{tmp}/x"], 2, "geometry.stroke"),
    ("map without air", ["map", "paper", "--speeds", "50:50:1", "--pressures", "6e5:6e5:1", "--out", "{tmp}/x"], 2, "rotcyl map needs"),
    ("map tolerance", ["map", "shop-air", "--speeds", "50:50:1", "--pressures", "6e5:6e5:1", "--tol", "0", "--out", "{tmp}/x"], 2, "--tol"),
    ("flywheel Cs", ["flywheel", "shop-air", "--cs", "0", "--out", "{tmp}/x"], 2, "--cs"),
    ("steady-cycle metric", ["sweep", "shop-air", "--vary", "geometry.bore=0.03:0.04:2", "--metrics", "cycle.converged", "--out", "{tmp}/x"], 2, "--study steady-cycle --speed W"),
    ("constraint bound", ["optimize", "paper", "--vary", "mass.piston_mass=1:2", "--objective", "max:signals.omega_block.max", "--constraint", "signals.omega_block.max>=1-2", "--out", "{tmp}/x"], 2, "is not a number"),
    ("modes of an air config", ["modes", "shop-air", "--out", "{tmp}/x"], 2, "pneumatics"),
    ("sensitivity n", ["sensitivity", "paper", "--vary", "mass.piston_mass=1:2", "--metric", "signals.omega_block.max", "--n", "3", "--out", "{tmp}/x"], 2, "--n"),
    ("FMU onto an earlier FMU", ["fmu", "paper", "--out", "{tmp}/e.fmu"], 2, "--out '"),
    ("animate into an earlier file", ["animate", "{tmp}/run", "--speed", "0.1", "--fps", "10", "--out", "{tmp}/m.html"], 2, "add --overwrite"),
]  # fmt: skip


@pytest.fixture(scope="module")
def earlier(tmp_path_factory) -> Path:
    """A folder with an earlier run and an earlier animation of it."""
    from rotcyl.cli import main

    tmp = tmp_path_factory.mktemp("earlier")
    assert main(["simulate", "paper", "--set", "simulation.t_end=0.05", "--out", f"{tmp}/run"]) == 0
    argv = ["animate", f"{tmp}/run", "--speed", "0.1", "--fps", "10", "--out", f"{tmp}/m.html"]
    assert main(argv) == 0
    if installed("pythonfmu"):
        assert main(["fmu", "paper", "--out", f"{tmp}/e.fmu"]) == 0
    return tmp


@pytest.mark.parametrize(("name", "argv", "code", "piece"), _cases(CLI_CASES))
@pytest.mark.slow
def test_cli_errors_name_flags(earlier, capsys, name, argv, code, piece) -> None:
    capsys.readouterr()
    try:
        got, _, err = run_cli(capsys, *[a.format(tmp=earlier) for a in argv])
    except SystemExit as exc:  # argparse's own one-line errors
        got, err = int(exc.code), capsys.readouterr().err
    assert got == code, err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("rotcyl"), err
    assert piece in err, err
    assert not PYTHON_WORDS.search(err), err


def test_the_python_words_pattern_finds_them() -> None:
    for text in ("needs operating_map() here", "pass overwrite=True", "study='steady-cycle'",
                 "rotcyl.preset('shop-air')", "figures=False"):  # fmt: skip
        assert PYTHON_WORDS.search(text), text
    assert not PYTHON_WORDS.search("rotcyl: error: --out 'x' is refused: add --overwrite")
    assert np.all([FLAG.search(t) for t in ("--out", "add --overwrite")])
    assert not FLAG.search("a -- b") and not FLAG.search("x--y")
