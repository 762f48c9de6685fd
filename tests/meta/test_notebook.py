"""The quick-start notebook runs end to end in a Jupyter kernel (nbclient)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

NOTEBOOK = Path(__file__).resolve().parents[2] / "docs" / "examples" / "quickstart.ipynb"


@pytest.mark.slow
def test_the_notebook_executes(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    nbformat = pytest.importorskip("nbformat", reason="the docs extra is not installed")
    nbclient = pytest.importorskip("nbclient", reason="the docs extra is not installed")
    pytest.importorskip("ipykernel", reason="the docs extra is not installed")
    monkeypatch.setenv("ROTCYL_QUICKSTART_OUT", str(tmp_path / "out"))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    notebook = nbformat.read(NOTEBOOK, as_version=4)
    client = nbclient.NotebookClient(
        notebook, timeout=600, kernel_name="python3", resources={"metadata": {"path": str(tmp_path)}}
    )
    client.execute()
    errors = [o for c in notebook.cells if c.cell_type == "code" for o in c.get("outputs", []) if o.output_type == "error"]
    assert errors == []
    printed = "".join(
        o.get("text", "") for c in notebook.cells if c.cell_type == "code" for o in c.outputs
        if o.output_type == "stream"
    )
    assert "files go to" in printed and str(tmp_path / "out") in printed
    # the run's files, written by the last cells into the folder the notebook was given
    assert (tmp_path / "out" / "shop-air-bore29" / "timeseries.csv").is_file()
    assert os.listdir(tmp_path) == ["out"] or set(os.listdir(tmp_path)) <= {"out", ".ipynb_checkpoints"}
