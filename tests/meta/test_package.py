"""A real package: ``python -m build`` makes a wheel and an sdist, and the wheel, installed
into a fresh virtual environment with no repository on its path, runs ``rotcyl paper``.

The fresh environment takes the dependencies from the test environment (one ``.pth`` line
naming its site-packages; the ``.pth`` files there, the editable install of this checkout
among them, are not read), so nothing is downloaded; rotcyl itself comes only from the
wheel. The build runs without isolation, with the setuptools of the test extra; with an
older one it needs the package index, and is skipped when that cannot be reached.
"""

from __future__ import annotations

import os
import subprocess
import sys
import sysconfig
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _build(outdir: Path) -> tuple[Path, Path]:
    import setuptools

    major = int(setuptools.__version__.split(".")[0])
    args = [sys.executable, "-m", "build", "--outdir", str(outdir)]
    if major >= 77:
        args.insert(3, "--no-isolation")
    proc = subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=900)
    if proc.returncode != 0:
        offline = any(
            word in proc.stdout + proc.stderr
            for word in ("No matching distribution", "Could not find a version", "NewConnectionError")
        )
        if offline:
            pytest.skip("python -m build needs setuptools>=77 from the package index, which is unreachable")
        raise AssertionError(proc.stdout[-2000:] + proc.stderr[-2000:])
    (wheel,) = outdir.glob("rotcyl-*.whl")
    (sdist,) = outdir.glob("rotcyl-*.tar.gz")
    return wheel, sdist


@pytest.mark.slow
def test_the_wheel_installs_and_runs_the_paper_case(tmp_path: Path) -> None:
    pytest.importorskip("build", reason="the test extra is not installed")
    wheel, sdist = _build(tmp_path / "dist")
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        metadata = archive.read(next(n for n in names if n.endswith("/METADATA"))).decode()
    assert "rotcyl/presets/paper.toml" in names and "rotcyl/config/materials.toml" in names
    assert any(n.endswith("licenses/LICENSE") or n.endswith("/LICENSE") for n in names)
    assert "License-Expression: MIT" in metadata
    for extra in ("mbs", "app", "dask", "docs", "all"):
        assert f"Provides-Extra: {extra}" in metadata, extra
    assert sdist.stat().st_size > 0

    venv = tmp_path / "fresh"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    site = Path(
        subprocess.run(
            [str(python), "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
            capture_output=True, text=True, check=True,
        ).stdout.strip()
    )
    (site / "test_dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n", encoding="utf-8")
    install = subprocess.run(
        [str(python), "-m", "pip", "install", "--no-deps", "--no-index", "--quiet", str(wheel)],
        capture_output=True, text=True, timeout=600,
    )
    assert install.returncode == 0, install.stderr
    work = tmp_path / "work"
    work.mkdir()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    where = subprocess.run(
        [str(python), "-c", "import rotcyl, sys; print(rotcyl.__file__); print(rotcyl.__version__)"],
        capture_output=True, text=True, cwd=work, env=env, timeout=300,
    )
    assert where.returncode == 0, where.stderr
    location, version = where.stdout.split()
    assert Path(location).is_relative_to(venv), location  # the wheel, not the checkout
    assert not Path(location).is_relative_to(ROOT)
    assert version == "0.1.0"
    paper = subprocess.run(
        [str(venv / "bin" / "rotcyl"), "paper", "--out", "results", "--no-progress"],
        capture_output=True, text=True, cwd=work, env=env, timeout=1800,
    )
    assert paper.returncode == 0, paper.stderr[-2000:]
    for name in ("report.md", "summary.json", "report.html", "rotcyl.json"):
        assert (work / "results" / name).is_file(), name
    assert any((work / "results" / "figures").glob("*.png"))
