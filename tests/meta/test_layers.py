"""The package is laid out by role, and its imports run one way.

Layers, bottom to top. A module may import its own layer and those below, at every level:
at module level and inside functions alike (only imports for a type checker, under
``if TYPE_CHECKING:``, are left out)::

     0  arrays, columns_system, kinematics, progress, errors, extras, signals,
        lazy_columns, air (the physics: gas, flow, chamber, ...)
     1  config (the configuration), columns and metrics (units and meanings of the
        columns, config keys and metric names), csv_table and series_file (the measured
        tables it reads)
     2  air.valve, air.path, air.shop_air (the physics on a config), loads
     3  output (what every result shares: folders, writers, plotting, the mechanism drawing,
        the animation)
     4  results, summary, run_folder (the result types, a run's summary, a run read back)
     5  rigid, mbs, conventional
     6  elastic
     7  coupled
     8  models (the choice of model)
     9  studies (each a package: its computation, result, files and figures), export (FMU,
        state space)
    10  api
    11  cli, app (the interactive page), the package's face (rotcyl/__init__)

Also: Matplotlib is imported only by figure modules (the ``figures`` and ``*_figures``
modules, and output's plotting, mechanism, sketch_layer, animation and animation_files), never as a side effect of
importing another module (checked in a fresh interpreter); command-line flags
(``"--x"``) appear only under ``cli/``; no import circle spans two packages but at most
one; no module is over 800 lines; the layout page (docs/layout.md) names the tree as it is.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import installed

ROOT = Path(__file__).resolve().parents[2]
SRC = ROOT / "src" / "rotcyl"

LAYERS: dict[str, int] = {
    "rotcyl.arrays": 0,
    "rotcyl.columns": 1,
    "rotcyl.kinematics": 0,
    "rotcyl.progress": 0,
    "rotcyl.errors": 0,
    "rotcyl.extras": 0,
    "rotcyl.signals": 0,
    "rotcyl.spectrum_peak": 0,
    "rotcyl.spectrum_kernels": 0,
    "rotcyl.lazy_columns": 0,
    "rotcyl.air": 0,
    "rotcyl.columns_system": 0,
    "rotcyl.config": 1,
    "rotcyl.metrics": 1,
    "rotcyl.csv_table": 1,
    "rotcyl.series_file": 1,
    "rotcyl.air.valve": 2,
    "rotcyl.air.path": 2,
    "rotcyl.air.shop_air": 2,
    "rotcyl.loads": 2,
    "rotcyl.output": 3,
    "rotcyl.results": 4,
    "rotcyl.summary": 4,
    "rotcyl.run_folder": 4,
    "rotcyl.rigid": 5,
    "rotcyl.mbs": 5,
    "rotcyl.conventional": 5,
    "rotcyl.elastic": 6,
    "rotcyl.coupled": 7,
    "rotcyl.models": 8,
    "rotcyl.studies": 9,
    "rotcyl.export": 9,
    "rotcyl.api": 10,
    "rotcyl.cli": 11,
    "rotcyl.app": 11,
    "rotcyl": 11,
}
#: Modules that draw with Matplotlib (and so may import it at module level).
FIGURE_MODULES = (
    "rotcyl.output.plotting",
    "rotcyl.output.mechanism",
    "rotcyl.output.animation",
    "rotcyl.output.animation_files",  # writes the drawn frames
    "rotcyl.output.sketch_layer",  # the mechanism's moving parts, made or moved
)
#: The longest a module may be [lines]; over 400 it says why at its top.
MAX_LINES = 800
#: The longest the command line's entry module may be [lines]: the commands are a table,
#: each in its own module under ``cli/commands/`` (issue 22).
MAX_CLI_MAIN_LINES = 500
#: Import circles that may span more than one package (issue 22: at most one).
MAX_CROSS_PACKAGE_CIRCLES = 1


def module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def layer(module: str) -> int:
    """The layer of ``module``: that of its longest listed prefix."""
    parts = module.split(".")
    for n in range(len(parts), 0, -1):
        prefix = ".".join(parts[:n])
        if prefix in LAYERS:
            return LAYERS[prefix]
    raise KeyError(module)


def is_figure_module(module: str) -> bool:
    last = module.rsplit(".", 1)[-1]
    return module in FIGURE_MODULES or last == "figures" or last.endswith("_figures")


MODULES = sorted(SRC.rglob("*.py"))
KNOWN = {module_name(p) for p in MODULES}
PATHS = {module_name(p): p for p in MODULES}


def _is_type_checking(node: ast.If) -> bool:
    return "TYPE_CHECKING" in ast.unparse(node.test)


def _imports(node: ast.AST, here: str, is_package: bool, out: set[str]) -> None:
    for child in ast.iter_child_nodes(node):
        if isinstance(child, ast.If) and _is_type_checking(child):
            for other in child.orelse:
                _imports(other, here, is_package, out)
            continue
        if isinstance(child, ast.Import):
            out |= {a.name for a in child.names}
        elif isinstance(child, ast.ImportFrom):
            base = child.module or ""
            if child.level:
                package = here if is_package else here.rpartition(".")[0]
                for _ in range(child.level - 1):
                    package = package.rpartition(".")[0]
                base = f"{package}.{base}" if base else package
            submodules = {f"{base}.{a.name}" for a in child.names}
            if not submodules <= KNOWN:  # names from the module, not submodules of it
                out.add(base)
            out |= submodules & KNOWN
        else:
            _imports(child, here, is_package, out)


def imports(path: Path, top_level: bool = False) -> set[str]:
    """Modules ``path`` imports: at every level, or only at module level (``top_level``);
    ``if TYPE_CHECKING:`` blocks left out."""
    tree = ast.parse(path.read_text(encoding="utf-8"))
    here, found = module_name(path), set()
    if top_level:
        tree = ast.Module(
            body=[n for n in tree.body if isinstance(n, ast.Import | ast.ImportFrom | ast.If)],
            type_ignores=[],
        )
    _imports(tree, here, path.name == "__init__.py", found)
    return found


def rotcyl_module(name: str) -> str | None:
    """The module of this tree that ``name`` loads (its longest known prefix)."""
    while name and name not in KNOWN:
        name = name.rpartition(".")[0]
    return name or None


def graph() -> dict[str, set[str]]:
    """Every module's imports of this tree's modules, at every level."""
    found: dict[str, set[str]] = {}
    for name, path in PATHS.items():
        targets = {rotcyl_module(n) for n in imports(path) if n.split(".")[0] == "rotcyl"}
        found[name] = {t for t in targets if t is not None and t != name}
    return found


def circles(edges: dict[str, set[str]]) -> list[list[str]]:
    """The import circles: strongly connected components of more than one module."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[list[str]] = []

    def visit(v: str) -> None:  # Tarjan's algorithm
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(edges[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    return found


def package_of(module: str) -> str:
    return module if PATHS[module].name == "__init__.py" else module.rpartition(".")[0]


def test_every_module_has_a_layer() -> None:
    for path in MODULES:
        layer(module_name(path))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_imports_run_one_way(path: Path) -> None:
    """No import from a lower layer to a higher one, at module level or inside a function."""
    here = module_name(path)
    for name in imports(path):
        target = rotcyl_module(name) if name.split(".")[0] == "rotcyl" else None
        if target is not None:
            assert layer(target) <= layer(here), f"{here} (layer {layer(here)}) imports {target}"
        if not here.startswith("rotcyl.cli"):
            assert name.split(".")[0] != "argparse", f"{here} imports {name}"
            assert not name.startswith("rotcyl.cli"), f"{here} imports {name}"


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_matplotlib_only_in_figure_modules(path: Path) -> None:
    """Only a figure module imports Matplotlib at module level; others, inside a method."""
    here = module_name(path)
    if is_figure_module(here):
        return
    top = {n.split(".")[0] for n in imports(path, top_level=True)}
    assert "matplotlib" not in top, f"{here} imports Matplotlib at module level"


def test_the_import_graph_reads_imports_inside_functions() -> None:
    """The graph sees a function's import (the run's figures, imported by ``Run.plot``)."""
    assert "rotcyl.output.plotting" not in imports(PATHS["rotcyl.results"], top_level=True)
    assert "rotcyl.output.plotting" in graph()["rotcyl.results"]


def test_no_circle_spans_two_packages() -> None:
    """Import circles (at every level) stay inside one package, but at most one."""
    crossing = [c for c in circles(graph()) if len({package_of(m) for m in c}) > 1]
    assert len(crossing) <= MAX_CROSS_PACKAGE_CIRCLES, crossing


def test_circle_finder_finds_a_circle() -> None:
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


#: Modules that import an extra's package at the top: ``{module: package}``.
NEEDS_AN_EXTRA = {"rotcyl.export.fmu_slave": "pythonfmu"}


@pytest.mark.slow
def test_importing_a_module_loads_neither_matplotlib_nor_the_cli() -> None:
    """Import every module but the figure modules, the command line and the page in a fresh
    interpreter: neither Matplotlib nor ``rotcyl.cli`` may be loaded as a side effect.
    (argparse is checked in the source only: scipy, sympy and pydantic import it.)"""
    plain = [
        m
        for m in sorted(KNOWN)
        if not is_figure_module(m)
        and not m.startswith(("rotcyl.cli", "rotcyl.app"))
        and m != "rotcyl.cli"
        and (m not in NEEDS_AN_EXTRA or installed(NEEDS_AN_EXTRA[m]))
    ]
    code = (
        "import importlib, json, sys\n"
        f"for m in {plain!r}:\n"
        "    importlib.import_module(m)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib' "
        "or m.startswith('rotcyl.cli') or (m.startswith('rotcyl.') and "
        "m.rsplit('.', 1)[-1].endswith('figures')))\n"
        "print(json.dumps(bad))\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, timeout=300, check=True
    )
    assert json.loads(proc.stdout.strip().splitlines()[-1]) == []


FLAG = re.compile(r"""["']--[a-z]""")


def test_flags_appear_only_in_the_command_line() -> None:
    outside = []
    for path in MODULES:
        if module_name(path).startswith("rotcyl.cli"):
            continue
        for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
            if FLAG.search(line):
                outside.append(f"{path.relative_to(SRC)}:{number}: {line.strip()}")
    assert outside == []


def test_modules_stay_readable() -> None:
    """No module over 400 lines without a reason written at its top, none over 800."""
    long, too_long = [], []
    for path in MODULES:
        text = path.read_text(encoding="utf-8")
        lines = text.count("\n")
        if lines > 400 and "Longer than 400 lines:" not in text[:3000]:
            long.append(f"{path.relative_to(SRC)} ({lines} lines)")
        if lines > MAX_LINES or (
            module_name(path) == "rotcyl.cli.main" and lines > MAX_CLI_MAIN_LINES
        ):
            too_long.append(f"{path.relative_to(SRC)} ({lines} lines)")
    assert long == []
    assert too_long == []


#: The page of the documentation that names the tree (the README links to it).
LAYOUT_PAGE = ROOT / "docs" / "layout.md"


def _layout() -> str:
    """The indented block of the layout page (``docs/layout.md``)."""
    text = LAYOUT_PAGE.read_text(encoding="utf-8")
    return "\n".join(line for line in text.splitlines() if line.startswith("    "))


def test_the_layout_page_names_the_tree() -> None:
    """Every package and top-level module of ``src/rotcyl`` (and every study) is in the
    layout page, and every folder and module it names exists."""
    layout = _layout()
    named_folders = set(re.findall(r"(?<![\w./-])([a-z_]+)/", layout))
    named_files = set(re.findall(r"(?<![\w./-])([a-z_]+\.py)\b", layout))
    packages = {p.parent.name for p in SRC.glob("*/__init__.py")}
    studies = {p.parent.name for p in (SRC / "studies").glob("*/__init__.py")}
    top_files = {p.name for p in SRC.glob("*.py")} - {"__init__.py"}
    assert packages - named_folders == set(), "packages missing from docs/layout.md"
    assert studies - named_folders == set(), "studies missing from docs/layout.md"
    assert top_files - named_files == set(), "modules missing from docs/layout.md"
    existing = {p.parent.name for p in SRC.rglob("__init__.py")}
    existing |= {"src", "rotcyl", "presets", "docs", "examples", "tests", "hooks", "gallery"}
    existing |= {p.name for p in (ROOT / "tests").iterdir() if p.is_dir()}
    assert named_folders - existing == set(), "docs/layout.md names folders that do not exist"
    every_file = {p.name for p in SRC.rglob("*.py")} | {
        p.name for p in (ROOT / "docs").rglob("*.py")
    }
    assert named_files - every_file == set(), "docs/layout.md names modules that do not exist"


def test_the_layout_page_names_each_entry_once() -> None:
    """Each folder or module the layout page lists (at the start of its line) is listed once."""
    from collections import Counter

    entries = re.findall(r"^ {4,}([a-z_]+/|[a-z_]+\.py)(?=\s)", _layout(), re.M)
    twice = sorted(name for name, count in Counter(entries).items() if count > 1)
    assert twice == []
