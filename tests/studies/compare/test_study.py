"""``rotcyl.studies.compare.study.compare`` -> Comparison: the same files as ``rotcyl compare``, its
per-signal table, its figure and its parameter errors."""

from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import pandas as pd
import pytest
from matplotlib.figure import Figure

from helpers import drop_wall_times, files_under
from rotcyl.cli import main
from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.studies.compare.study import Comparison, compare

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow

#: Short, asymmetric and damped: the block speed varies and both models take < 1 s.
OVERRIDES = [
    "simulation.t_end=0.2",
    "mass.piston_mass=2",
    "geometry.piston_com_offset=0.01",
    "damping.block=0.02",
]






@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[Comparison, Path, Path, str]:
    root = tmp_path_factory.mktemp("study_compare")
    cli_out = root / "cli"
    argv = ["compare", "paper", "--out", str(cli_out)]
    for item in OVERRIDES:
        argv += ["--set", item]
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        code = main(argv)
    assert code == 0
    result = compare(preset_config("paper", OVERRIDES))
    saved = result.save(root / "x")
    return result, cli_out, saved, printed.getvalue().strip()


def test_save_writes_the_files_of_the_command(study) -> None:
    result, cli_out, saved, _ = study
    names = files_under(cli_out)
    assert names == files_under(saved)
    assert {"comparison.json", "comparison.md", "figures/differences.png"} <= names
    for name in ("timeseries_rigid.csv", "timeseries_mbs.csv"):
        assert (saved / name).read_text() == (cli_out / name).read_text(), name
    doc = json.loads((saved / "comparison.json").read_text())
    assert drop_wall_times(doc) == drop_wall_times(json.loads((cli_out / "comparison.json").read_text()))
    # the wall times were measured when computed, not when written
    assert doc == json.loads(json.dumps(result.summary))
    assert doc["total_wall_time_s"] == result.comparison["total_wall_time_s"]

    def no_wall(text: str) -> list[str]:
        return [line for line in text.splitlines() if "wall" not in line.lower()]

    assert no_wall((saved / "comparison.md").read_text()) == no_wall(
        (cli_out / "comparison.md").read_text()
    )


def test_message_is_the_command_line(study) -> None:
    result, cli_out, _, printed = study
    head, tail = result.message.split(" (", 1)
    assert printed == f"{head} written to {cli_out / 'comparison.md'} ({tail}"


def test_to_pandas_is_the_signal_table(study) -> None:
    result, cli_out, _, _ = study
    frame = result.to_pandas()
    doc = json.loads((cli_out / "comparison.json").read_text())
    assert list(frame.index) == list(doc["signals"])
    assert frame.index.name == "signal"
    for name, entry in doc["signals"].items():
        for key in ("max_abs_difference", "max_relative_difference", "relative_scale"):
            assert frame.loc[name, key] == entry[key], (name, key)
        assert frame.loc[name, "mean_mbs"] == entry["mean"]["mbs"]
        assert frame.loc[name, "amplitude_rigid"] == entry["amplitude"]["rigid"]
        assert frame.loc[name, "unit"] == entry["unit"]
    assert (
        isinstance(frame, pd.DataFrame) and frame.attrs["units"]["max_relative_difference"] == "-"
    )


def test_plot_overlays_the_block_speeds(study) -> None:
    result, *_ = study
    fig = result.plot()
    assert isinstance(fig, Figure)
    lines = [line for ax in fig.axes for line in ax.lines]
    assert len(lines) >= 2 and all(len(line.get_xdata()) > 1 for line in lines[:2])


def test_pneumatic_config_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"\[pneumatics\]") as err:
        compare(preset_config("shop-air"))
    assert "--" not in str(err.value) and "config" in str(err.value)
