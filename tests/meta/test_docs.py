"""The documentation site: its generated pages are complete, and ``mkdocs build --strict``
builds it (the gallery scripts run).

The pages are made by ``docs/hooks/rotcyl_pages.py`` from the code; these tests call its
functions directly (the site build itself is the slow test at the end).
"""

from __future__ import annotations

import importlib.util
import json
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

import rotcyl
from rotcyl import columns, metrics
from rotcyl.config.keys import key_docs

ROOT = Path(__file__).resolve().parents[2]
HOOK = ROOT / "docs" / "hooks" / "rotcyl_pages.py"


@pytest.fixture(scope="module")
def pages() -> ModuleType:
    spec = importlib.util.spec_from_file_location("rotcyl_pages", HOOK)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_every_public_name_is_in_the_reference(pages: ModuleType) -> None:
    text = pages.reference_markdown()
    assert len(rotcyl.__all__) > 50
    for name in rotcyl.__all__:
        assert f"### `rotcyl.{name}`" in text, name
        obj = getattr(rotcyl, name)
        assert f"::: {obj.__module__}.{obj.__qualname__}" in text, name


def test_an_undocumented_public_name_fails_the_reference(pages: ModuleType, monkeypatch) -> None:
    def undocumented() -> None:
        pass

    monkeypatch.setattr(rotcyl, "undocumented", undocumented, raising=False)
    monkeypatch.setattr(pages, "public_names", lambda: ["simulate", "undocumented"])
    with pytest.raises(RuntimeError, match="without a docstring: undocumented"):
        pages.reference_markdown()


def test_every_config_key_is_on_the_configuration_page(pages: ModuleType) -> None:
    text = pages.configuration_markdown()
    blocks = dict(re.findall(r"### `\[(\w+)\]`\n(.*?)(?=\n### |\Z)", text, re.S))
    for doc in key_docs().values():
        block = blocks[doc.section]
        row = next((r for r in block.splitlines() if r.startswith(f"| `{doc.name}` |")), None)
        assert row is not None, doc.key
        cells = [c.strip() for c in row.split(" | ")]
        if doc.kind in ("number", "integer"):
            assert cells[1] == doc.unit.replace("|", "\\|"), doc.key
        assert cells[-1].rstrip(" |"), f"{doc.key} has no meaning"


def test_every_command_and_option_is_on_the_cli_page(pages: ModuleType) -> None:
    from rotcyl.cli.main import build_parser

    text = pages.cli_markdown()
    parser = build_parser()
    sub = next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")
    for name, command in sub.choices.items():
        section = text.split(f"### `rotcyl {name}`", 1)
        assert len(section) == 2, name
        body = section[1].split("\n### ", 1)[0]
        for action in command._actions:
            for flag in action.option_strings:
                if flag not in ("-h", "--help"):
                    assert flag in body, f"rotcyl {name} {flag}"


def test_every_registered_column_and_metric_is_on_the_columns_page(pages: ModuleType) -> None:
    """The page lists the whole registry; with the test of the written files against the
    registry (tests/test_columns.py), every written column is on the page."""
    text = pages.columns_markdown() + pages.metrics_markdown()
    for name in columns.COLUMNS:
        assert f"| `{name}` |" in text, name
    for file_name, table in columns.STUDY_COLUMNS.items():
        assert f"### `{file_name}`" in text, file_name
        for name in table:
            assert f"| `{name}` |" in text, (file_name, name)
    for file_name, table in metrics.DESIGN_COLUMNS.items():
        for name in table:
            assert f"| `{name}` |" in text, (file_name, name)
    for path in metrics.SUMMARY_METRICS:
        assert f"| `{path}` |" in text, path
    for stat in metrics.STATISTICS:
        assert f"`signals.<column>.{stat}`" in text, stat


def _summary_paths(doc: dict, prefix: str = "") -> list[str]:
    from rotcyl.studies.design.metrics import _numeric_paths

    return [p for p in _numeric_paths(doc, prefix) if not p.startswith("signals.")]


@pytest.mark.slow
def test_every_number_a_metric_can_name_has_a_unit_and_meaning() -> None:
    """Each number of the summaries of the models, the drive, the air path, a tank, friction,
    the steady cycle and a system (vehicle, load law, controller) (what ``sweep``, ``sensitivity`` and ``optimize`` accept) is in
    :data:`rotcyl.metrics.SUMMARY_METRICS` or its patterns."""
    from rotcyl.api.design import _steady_cycle_run

    runs = {
        "rigid": rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.35"])),
        "friction": rotcyl.simulate(rotcyl.preset("tribo-steel", ["simulation.t_end=0.2"])),
        "air": rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.6"])),
        "elastic": rotcyl.simulate(rotcyl.preset("steel", ["simulation.t_end=0.02"])),
        "path": rotcyl.simulate(
            rotcyl.load_config(ROOT / "docs/examples/shop-air-losses.toml", ["simulation.t_end=0.2"])
        ),
        "steady": _steady_cycle_run(rotcyl.preset("shop-air"), 150.0),
        # the engine in a system: a vehicle, a generator on output 1 and a PI on the supply
        "system": rotcyl.simulate(
            rotcyl.preset("pneumobil", ["simulation.t_end=0.05", "pneumatics.gas='ideal'"]).with_values(
                {
                    "control.actuator": "supply_pressure", "control.speed": "20 km/h",
                    "control.proportional_gain": 1.37e6, "control.integral_gain": 6.9e5,
                    "control.actuator_min": "1.5 bar", "control.actuator_max": "6 bar",
                    "load.law_output": 1, "load.generator_constant": 0.01,
                }
            )
        ),
    }
    missing = sorted(
        {f"{name}: {p}" for name, r in runs.items() for p in _summary_paths(r.summary) if metrics.metric_info(p) is None}
    )
    assert missing == []
    for column in [*runs["air"].column_names, *runs["system"].column_names]:
        for stat in metrics.STATISTICS:
            assert metrics.metric_info(f"signals.{column}.{stat}") is not None, column


def test_the_notebook_is_the_quick_start(pages: ModuleType) -> None:
    """``quickstart.ipynb`` holds the cells of ``quickstart.py`` (written from it)."""
    import nbformat

    notebook = nbformat.read(pages.NOTEBOOK, as_version=4)
    nbformat.validate(notebook)
    expected = pages.script_cells(pages.QUICKSTART.read_text(encoding="utf-8"))
    assert [(c.cell_type, c.source) for c in notebook.cells] == expected


def test_every_study_has_a_gallery_script(pages: ModuleType) -> None:
    scripts = {p.stem for p in pages.gallery_scripts()}
    for study in (
        "paper_case", "compare_models", "modes_campbell", "operating_map", "flywheel_sizing",
        "tank_run", "starting_torque", "design_sweep", "slider_crank", "balancing",
        "friction_losses", "pv_measured", "strength_check", "state_space", "identify_bench",
        "vehicle_range",
    ):
        assert study in scripts, study
    for path in pages.gallery_scripts():
        title, text, code = pages._script_text(path)
        assert title and text and "import rotcyl" in code, path.name


def test_every_page_of_the_site_is_in_the_navigation() -> None:
    import yaml

    config = yaml.safe_load((ROOT / "mkdocs.yml").read_text(encoding="utf-8").replace("!!python", "#"))

    def walk(node: object) -> list[str]:
        if isinstance(node, str):
            return [node]
        if isinstance(node, list):
            return [p for item in node for p in walk(item)]
        if isinstance(node, dict):
            return [p for value in node.values() for p in walk(value)]
        return []

    nav = set(walk(config["nav"]))
    pages_on_disk = {
        p.relative_to(ROOT / "docs").as_posix() for p in (ROOT / "docs").rglob("*.md")
    }
    assert pages_on_disk - nav == set()
    assert {p for p in nav if not p.startswith("gallery/")} - pages_on_disk == set()


@pytest.mark.slow
def test_mkdocs_builds_the_site_strictly(tmp_path: Path) -> None:
    """``make docs``: ``mkdocs build --strict`` (a broken link, a warning, a failing gallery
    script or an undocumented public name fails it)."""
    pytest.importorskip("mkdocs", reason="the docs extra is not installed")
    pytest.importorskip("mkdocstrings", reason="the docs extra is not installed")
    site = tmp_path / "site"
    proc = subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "--site-dir", str(site)],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=1800,
        env={**__import__("os").environ, "NO_MKDOCS_2_WARNING": "1"},
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "WARNING" not in proc.stderr, proc.stderr[-3000:]
    for page in ("index.html", "cli/index.html", "configuration/index.html", "columns/index.html",
                 "reference/index.html", "gallery/index.html", "gallery/quickstart/index.html"):
        assert (site / page).is_file(), page
    html = (site / "reference" / "index.html").read_text(encoding="utf-8")
    assert "rotcyl.simulate" in html and "doc-function" in html
    assert any((site / "gallery").rglob("*.png")), "the gallery drew no figure"
    shutil.rmtree(site)


def test_the_gallery_runner_reports_each_script_alone(tmp_path: Path) -> None:
    """The gallery's scripts run in forks of one warm process: each in its own output
    folder with its environment, what it prints and its exit code reported in order, a
    failure with its traceback, and nothing one script changes seen by the next."""
    scripts = {
        "prints.py": "import os, pathlib\nprint('out', pathlib.Path.cwd() == pathlib.Path("
                     "os.environ['ROTCYL_GALLERY_OUT']))\nimport matplotlib\n"
                     "matplotlib.rcParams['lines.linewidth'] = 9.0\n",
        "fails.py": "raise ValueError('broken on purpose')\n",
        "exits.py": "import sys\nsys.exit(3)\n",
        "fresh.py": "import matplotlib\nprint(matplotlib.rcParams['lines.linewidth'], "
                    "matplotlib.get_backend().lower())\n",
    }
    tasks = []
    for i, (name, text) in enumerate(scripts.items()):
        (tmp_path / name).write_text(text)
        for folder in (f"out{i}", f"log{i}"):
            (tmp_path / folder).mkdir()
        tasks.append({"script": str(tmp_path / name), "out": str(tmp_path / f"out{i}"),
                      "log": str(tmp_path / f"log{i}")})
    proc = subprocess.run(
        [sys.executable, str(HOOK.with_name("gallery_runner.py"))],
        input=json.dumps({"tasks": tasks, "timeout": 120}),
        capture_output=True, text=True, timeout=300, check=True,
    )
    results = json.loads(proc.stdout)
    assert [r["code"] for r in results] == [0, 1, 3, 0]
    assert results[0]["stdout"] == "out True\n"
    assert "ValueError: broken on purpose" in results[1]["stderr"]
    assert results[3]["stdout"] == "1.5 agg\n"  # the first script's change stayed in its fork
