"""A feature whose optional extra is missing says so in one line, with the pip install.

The missing import is simulated in a fresh interpreter: ``sys.modules[name] = None`` makes
every ``import name`` raise ImportError, as if the package were not installed.
"""

from __future__ import annotations

import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _without(modules: list[str], argv: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    code = (
        "import sys\n"
        f"for name in {modules!r}:\n"
        "    sys.modules[name] = None\n"
        "from rotcyl.cli import main\n"
        f"sys.exit(main({argv!r}))\n"
    )
    return subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=cwd, timeout=300
    )


@pytest.mark.parametrize(
    ("modules", "argv", "extra"),
    [
        (["dash", "plotly"], ["app", "--port", "0"], "app"),
        (["exudyn"], ["simulate", "paper", "--set", "simulation.model=mbs", "--out", "o"], "mbs"),
        (["exudyn"], ["compare", "paper", "--out", "o"], "mbs"),
        (["exudyn"], ["paper", "--out", "o"], "mbs"),
        (["distributed"], ["sweep", "paper", "--vary", "geometry.bore=0.02:0.03:2",
                           "--metrics", "energy_balance_residual", "--scheduler", "local",
                           "--out", "o"], "dask"),
        (["pythonfmu"], ["fmu", "paper", "--out", "o"], "fmu"),
        (["xarray"], ["simulate", "paper", "--set", "simulation.t_end=0.05", "--format", "netcdf",
                      "--out", "o"], "netcdf"),
    ],
)
@pytest.mark.slow
def test_a_missing_extra_is_one_line_with_the_install(
    tmp_path: Path, modules: list[str], argv: list[str], extra: str
) -> None:
    proc = _without(modules, argv, tmp_path)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert f"pip install 'rotcyl[{extra}]'" in lines[0]
    assert "not installed" in lines[0]
    assert sorted(p.name for p in tmp_path.iterdir()) == []  # no output, no temporary


@pytest.mark.slow
def test_the_base_install_runs_a_rigid_and_an_air_model_without_the_extras(tmp_path: Path) -> None:
    """With none of the extras importable, rigid and compressed-air runs still work."""
    blocked = ["exudyn", "dash", "plotly", "distributed", "imageio_ffmpeg"]
    for config in ("paper", "shop-air"):
        proc = _without(
            blocked,
            ["simulate", config, "--set", "simulation.t_end=0.05", "--out", f"o-{config}"],
            tmp_path,
        )
        assert proc.returncode == 0, proc.stderr
        assert (tmp_path / f"o-{config}" / "timeseries.csv").is_file()


def test_the_python_error_is_an_import_and_a_config_error() -> None:
    code = (
        "import sys\nsys.modules['exudyn'] = None\nimport rotcyl\n"
        "try:\n    rotcyl.simulate(rotcyl.preset('paper', ['simulation.model=mbs']))\n"
        "except ImportError as exc:\n"
        "    assert isinstance(exc, rotcyl.ConfigError) and exc.extra == 'mbs'\n"
        "    print(exc)\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    assert "pip install 'rotcyl[mbs]'" in proc.stdout


def _reached(extras: dict[str, list[str]], name: str) -> set[str]:
    """The extras that ``pip install 'rotcyl[name]'`` installs, through nested ``rotcyl[...]``."""
    found = {name}
    for requirement in extras[name]:
        if requirement.startswith("rotcyl["):
            for inner in requirement[len("rotcyl["):-1].split(","):
                found |= _reached(extras, inner.strip())
    return found


def test_the_extras_are_declared() -> None:
    """The extras the hints name exist in pyproject.toml, and ``test`` installs them all."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extras = project["optional-dependencies"]
    from rotcyl.extras import EXTRAS

    for name in [*EXTRAS, "docs", "all"]:
        assert name in extras, name
    assert "rotcyl[all]" in extras["test"]
    for name in [*EXTRAS, "docs"]:
        assert name in _reached(extras, "all"), name
    base = " ".join(project["dependencies"]).lower()
    for heavy in ("exudyn", "dash", "plotly", "distributed", "mkdocs"):
        assert heavy not in base, heavy
    assert project["license"] == "MIT"
    assert (ROOT / "LICENSE").read_text(encoding="utf-8").startswith("MIT License")


def test_make_paper_installs_the_extras_the_paper_case_needs() -> None:
    # `make paper` on a fresh clone: the paper case runs the multibody model (exudyn),
    # which the base install leaves out; the target's install must bring its extra
    text = (ROOT / "Makefile").read_text(encoding="utf-8")
    lines = text.splitlines()
    at = lines.index("$(STAMP): pyproject.toml | $(PY)")
    install = lines[at + 1]
    assert "pip install" in install and "[mbs" in install, install
    assert "paper: $(STAMP)" in text
