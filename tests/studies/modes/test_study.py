"""``rotcyl.studies.modes.modal.modes`` -> ModesStudy: the same files as ``rotcyl modes``, its
table, its figure and its parameter errors."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from helpers import drop_wall_times, files_under, read_csv_exact
from rotcyl.cli import main
from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.studies.modes.modal import modes
from rotcyl.studies.modes.study import ModesStudy

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow

SPEEDS = "0:150:31"






@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[ModesStudy, Path, Path, str]:
    root = tmp_path_factory.mktemp("study_modes")
    cli_out = root / "cli"
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(["modes", "steel", "--out", str(cli_out), "--speeds", SPEEDS])
    assert code == 0
    result = modes(preset_config("steel"), np.linspace(0.0, 150.0, 31))
    saved = result.save(root / "x")
    return result, cli_out, saved, printed.getvalue().strip()


def test_save_writes_the_files_of_the_command(study) -> None:
    result, cli_out, saved, _ = study
    names = files_under(cli_out)
    assert names == files_under(saved)
    for name in ("modes.csv", "campbell.csv", "critical_speeds.csv", "figures/campbell.png"):
        assert name in names
    for name in ("modes.csv", "campbell.csv", "critical_speeds.csv"):
        assert (saved / name).read_text() == (cli_out / name).read_text(), name
    doc = json.loads((saved / "modes.json").read_text())
    assert drop_wall_times(doc) == drop_wall_times(json.loads((cli_out / "modes.json").read_text()))
    assert doc == json.loads(json.dumps(result.summary))
    assert result.config == preset_config("steel")


def test_message_is_the_command_line(study) -> None:
    result, cli_out, _, printed = study
    assert printed == f"{result.message}; written to {cli_out}"
    assert result.message.startswith(f"modes at {result.analysis.speed:g} rad/s: ")


def test_to_pandas_is_modes_csv(study) -> None:
    result, cli_out, _, _ = study
    frame = result.to_pandas()
    csv = read_csv_exact(cli_out / "modes.csv", index_col="mode")
    assert list(frame.index) == list(csv.index) == [1, 2, 3]
    assert list(frame.columns) == list(csv.columns)
    pd.testing.assert_frame_equal(frame, csv, check_dtype=False, check_exact=True)
    assert frame.attrs["units"]["frequency_hz"] == "Hz"
    assert frame.attrs["units"]["shape_piston_x"] == "m"


def test_plot_is_the_campbell_diagram(study) -> None:
    result, *_ = study
    fig = result.plot()
    assert isinstance(fig, Figure)
    assert any(ax.lines for ax in fig.axes)


@pytest.mark.parametrize(
    "speeds",
    [[10.0], [0.0, 50.0, 20.0], [0.0, float("nan")], [[0.0, 1.0], [2.0, 3.0]], ["a", "b"]],
)
def test_bad_speeds_name_the_parameter(speeds) -> None:
    with pytest.raises(ConfigError) as err:
        modes(preset_config("steel"), speeds)
    text = str(err.value)
    assert text.startswith("speeds = ") and "--" not in text and "\n" not in text


def test_pneumatic_config_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"\[pneumatics\]") as err:
        modes(preset_config("shop-air"))
    assert "--" not in str(err.value)
