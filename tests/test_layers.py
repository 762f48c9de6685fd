"""The package is laid out by role, and its imports run one way.

Layers, bottom to top (a module may import its own layer and those below, at module
level; a result's views may import ``rotcyl.output`` inside a method, when called)::

    0  arrays, config_text, columns, kinematics, progress, air (physics only)
    1  parameters, config_sections, config_losses, config_checks, config_parts, config_materials
    2  results, lazy_columns, air.shop_air, loads
    3  rigid, mbs, conventional
    4  elastic
    5  coupled
    6  studies
    7  output (and studies.strength.figures, the strength study's figures)
    8  api
    9  cli, app (the interactive page), the package's face (rotcyl/__init__)

Also: nothing below ``output`` imports Matplotlib, argparse, ``rotcyl.output`` or
``rotcyl.cli`` (read from the source, and checked again by importing every module in a
fresh interpreter), and command-line flags (``"--x"``) appear only under ``cli/``.
"""

from __future__ import annotations

import ast
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "rotcyl"

LAYERS: dict[str, int] = {
    "rotcyl.arrays": 0,
    "rotcyl.config_text": 0,
    "rotcyl.columns": 0,
    "rotcyl.kinematics": 0,
    "rotcyl.progress": 0,
    "rotcyl.air": 0,
    "rotcyl.parameters": 1,
    "rotcyl.config_sections": 1,
    "rotcyl.config_checks": 1,
    "rotcyl.config_losses": 1,
    "rotcyl.config_materials": 1,
    "rotcyl.config_parts": 1,
    "rotcyl.results": 2,
    "rotcyl.lazy_columns": 2,
    "rotcyl.air.shop_air": 2,
    "rotcyl.loads": 2,
    "rotcyl.rigid": 3,
    "rotcyl.mbs": 3,
    "rotcyl.conventional": 3,
    "rotcyl.elastic": 4,
    "rotcyl.coupled": 5,
    "rotcyl.studies": 6,
    "rotcyl.studies.strength.figures": 7,  # the strength study's figures (Matplotlib)
    "rotcyl.output": 7,
    "rotcyl.api": 8,
    "rotcyl.cli": 9,
    "rotcyl.app": 9,
    "rotcyl": 9,
}
OUTPUT_LAYER = LAYERS["rotcyl.output"]
FORBIDDEN_BELOW_OUTPUT = ("matplotlib", "argparse", "rotcyl.output", "rotcyl.cli")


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


MODULES = sorted(SRC.rglob("*.py"))
KNOWN = {module_name(p) for p in MODULES}


def module_level_imports(path: Path) -> set[str]:
    """Modules imported at module level (``if TYPE_CHECKING:`` blocks left out)."""
    found: set[str] = set()
    for node in ast.parse(path.read_text(encoding="utf-8")).body:
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            submodules = {f"{node.module}.{a.name}" for a in node.names}
            if not submodules <= KNOWN:  # names from the module, not submodules of it
                found.add(node.module)
            found |= submodules & KNOWN
    return found




def test_every_module_has_a_layer() -> None:
    for path in MODULES:
        layer(module_name(path))


@pytest.mark.parametrize("path", MODULES, ids=lambda p: module_name(p))
def test_imports_run_one_way(path: Path) -> None:
    here = module_name(path)
    for name in module_level_imports(path):
        if name.startswith("rotcyl") and name in KNOWN:
            assert layer(name) <= layer(here), f"{here} (layer {layer(here)}) imports {name}"
        if layer(here) < OUTPUT_LAYER:
            top = name.split(".")[0]
            assert top not in ("matplotlib", "argparse"), f"{here} imports {name}"
            assert not name.startswith(("rotcyl.output", "rotcyl.cli")), f"{here} imports {name}"


def test_nothing_below_output_loads_matplotlib_or_the_cli() -> None:
    """Import every module below ``output`` in a fresh interpreter; neither Matplotlib nor
    ``rotcyl.output`` nor ``rotcyl.cli`` may be loaded as a side effect. (argparse is
    checked in the source only: scipy, sympy and pydantic import it themselves.)"""
    below = [module_name(p) for p in MODULES if layer(module_name(p)) < OUTPUT_LAYER]
    code = (
        "import importlib, json, sys\n"
        f"for m in {below!r}:\n"
        "    importlib.import_module(m)\n"
        "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'matplotlib' "
        "or m.startswith(('rotcyl.output', 'rotcyl.cli')))\n"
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
    """No module over 400 lines without a reason written at its top."""
    long = []
    for path in MODULES:
        text = path.read_text(encoding="utf-8")
        if text.count("\n") > 400 and "Longer than 400 lines:" not in text[:3000]:
            long.append(f"{path.relative_to(SRC)} ({text.count(chr(10))} lines)")
    assert long == []
