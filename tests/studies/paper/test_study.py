"""``rotcyl.studies.paper.study.paper`` -> PaperCase: the same files as ``rotcyl paper``, the Section-5
table, the block-speed figure and the parameter errors."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pytest
from matplotlib.figure import Figure

from helpers import drop_wall_times, files_under
from rotcyl.cli import main
from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.studies.paper.data import PAPER_ROWS
from rotcyl.studies.paper.study import PaperCase, paper

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[PaperCase, Path, Path]:
    """One ``rotcyl paper`` (both models, about 3 s) and one ``paper()``, saved."""
    root = tmp_path_factory.mktemp("study_paper")
    cli_out = root / "cli"
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["paper", "--out", str(cli_out)]) == 0
    result = paper()
    return result, cli_out, result.save(root / "x")


def test_save_writes_the_files_of_the_command(study) -> None:
    result, cli_out, saved = study
    names = files_under(cli_out)
    assert names == files_under(saved)
    assert {"report.md", "summary.json", "figures/block_speed_vs_multibody.png"} <= names
    assert (saved / "report.md").read_text() == (cli_out / "report.md").read_text()
    doc = json.loads((saved / "summary.json").read_text())
    assert drop_wall_times(doc) == drop_wall_times(json.loads((cli_out / "summary.json").read_text()))
    assert doc == json.loads(json.dumps(result.summary))
    assert result.config == preset_config("paper")


def test_message(study) -> None:
    result, *_ = study
    assert result.message.startswith("paper report: Lagrange and multibody run; ")
    assert "\n" not in result.message


def test_to_pandas_is_the_section_5_table(study) -> None:
    result, _, saved = study
    frame = result.to_pandas()
    rows = json.loads((saved / "summary.json").read_text())["paper_comparison"]
    assert list(frame.index) == [row.quantity for row in PAPER_ROWS]
    assert {"paper_matlab", "paper_simpack", "rotcyl_Lagrange", "rotcyl_multibody"} <= set(
        frame.columns
    )
    for row in rows:
        for key in ("paper_matlab", "paper_simpack", "rotcyl_Lagrange", "rotcyl_multibody"):
            assert frame.loc[row["quantity"], key] == row[key], (row["quantity"], key)
    assert frame.attrs["units"]["block angular velocity, mean [rad/s]"] == "rad/s"
    assert frame.attrs["units"]["piston velocity amplitude, x [m/s]"] == "m/s"


def test_plot_is_the_block_speed(study) -> None:
    result, *_ = study
    fig = result.plot()
    assert isinstance(fig, Figure)
    lines = [line for ax in fig.axes for line in ax.lines]
    assert len(lines) == 2 and len(lines[0].get_ydata()) > 1


def test_bad_with_multibody_names_the_parameter() -> None:
    with pytest.raises(ConfigError) as err:
        paper(with_multibody="no")  # type: ignore[arg-type]
    text = str(err.value)
    assert text.startswith("with_multibody = ") and "--" not in text


def test_compute_modules_do_not_import_matplotlib() -> None:
    """report.py imported rotcyl.output.plotting (and with it Matplotlib) at module level."""
    import subprocess
    import sys

    code = (
        "import sys, rotcyl.studies.paper.study, rotcyl.studies.compare.study, rotcyl.studies.modes.modal, "
        "rotcyl.studies.modes.study; print('matplotlib' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
