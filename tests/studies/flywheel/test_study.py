"""The flywheel study as a result object: ``flywheel_study(...)`` -> ``FlywheelStudy``.

Oracle: the command line. ``FlywheelStudy.save`` must write the files ``rotcyl
flywheel`` writes, with the same contents apart from wall times (the study is
deterministic), and ``to_pandas()`` must hold the rows and values of that
``turning_moment.csv``.

Set-up of ``test_pneumatics_flywheel.test_cli_writes_the_outputs`` (the bare shop-air
engine at a given 150 rad/s) with heavier block damping, 0.2 N m s/rad: the settling
time constant, and with it the free runs, are at their shortest (5 revolutions).
"""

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
from rotcyl.config.parameters import load_config, preset_config
from rotcyl.errors import ConfigError
from rotcyl.studies.flywheel.study import FlywheelStudy, flywheel_study

CONFIG = 'preset = "shop-air"\n[mass]\noutput2_inertia = 0.0\n[damping]\nblock = 0.2\n'
CS = 0.01  # [-]
SPEED = 150.0  # [rad/s]






@pytest.fixture(scope="module")
def cli_and_api(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, FlywheelStudy, Path, str]:
    """The CLI's output folder and line, and the API's study of the same config."""
    tmp = tmp_path_factory.mktemp("flywheel")
    cfg = tmp / "c.toml"
    cfg.write_text(CONFIG, encoding="utf-8")
    out = tmp / "cli"
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        code = main(
            ["flywheel", str(cfg), "--cs", str(CS), "--speed", str(SPEED), "--out", str(out)]
        )
    assert code == 0
    study = flywheel_study(load_config(cfg), CS, SPEED)
    return out, study, tmp, stdout.getvalue().strip()


@pytest.mark.slow
def test_save_writes_the_files_of_the_command(cli_and_api) -> None:
    out, study, tmp, line = cli_and_api
    folder = study.save(tmp / "x")
    assert files_under(folder) == files_under(out)
    expected = {"summary.json", "turning_moment.csv", "config.toml", "rotcyl.json"}
    assert expected | {"figures/turning_moment.png", "figures/flywheel_speed.png"} <= files_under(folder)
    for name in ("turning_moment.csv", "config.toml"):  # no wall time: equal to the byte
        assert (folder / name).read_text() == (out / name).read_text(), name
    api_doc = json.loads((folder / "summary.json").read_text())
    cli_doc = json.loads((out / "summary.json").read_text())
    assert drop_wall_times(api_doc) == drop_wall_times(cli_doc)
    assert study.message == line == cli_doc["message"] == study.summary["message"]
    assert study.summary["wall_time_s"] == study.wall_time > 0.0


def test_result_carries_its_config_and_design(cli_and_api) -> None:
    _, study, tmp, _ = cli_and_api
    assert study.config == load_config(tmp / "c.toml")
    assert study.design.run.revolutions == 5  # the shortest free run (see the module docstring)
    assert study.moment is study.design.moment
    assert study.design.cs_target == CS and study.moment.speed == pytest.approx(SPEED)


def test_to_pandas_is_the_turning_moment_csv(cli_and_api) -> None:
    out, study, _, _ = cli_and_api
    frame = study.to_pandas()
    table = read_csv_exact(out / "turning_moment.csv").set_index("phi")
    assert frame.index.name == "phi" and frame.shape == (720, 3)
    pd.testing.assert_frame_equal(frame, table, check_exact=True)
    assert frame.attrs["units"] == {
        "phi": "rad",
        "net_torque": "N m",
        "fluctuation_energy": "J",
        "pneumatic_torque": "N m",
    }
    assert np.ptp(frame["fluctuation_energy"]) == pytest.approx(study.moment.energy_swing, rel=1e-4)


@pytest.mark.parametrize("kind", ["turning_moment", "speed"])
def test_plot_returns_a_figure_with_data(cli_and_api, kind: str) -> None:
    _, study, _, _ = cli_and_api
    fig = study.plot() if kind == "turning_moment" else study.plot(kind)
    assert isinstance(fig, Figure)
    lines = [line for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata()) > 1]
    assert lines


def test_plot_is_the_turning_moment_diagram(cli_and_api) -> None:
    _, study, _, _ = cli_and_api
    top = study.plot().axes[0]
    net = top.get_lines()[0]
    order = np.argsort(study.moment.phi)
    np.testing.assert_array_equal(net.get_ydata(), study.moment.net_torque[order])
    assert len(net.get_xdata()) == 720


@pytest.mark.parametrize(
    ("cs", "speed", "extra", "needle"),
    [
        (0.0, None, {}, "cs = 0.0 is invalid"),
        (1.5, None, {}, "cs = 1.5 is invalid"),
        ("0.02", None, {}, "cs = '0.02' is invalid"),
        (0.02, -1.0, {}, "speed = -1.0 is invalid"),
        (0.02, float("nan"), {}, "speed = nan is invalid"),
        (0.02, None, {"revolutions": 1}, "revolutions = 1 is invalid"),
    ],
)
def test_bad_parameter_names_the_parameter(cs, speed, extra, needle) -> None:
    config = preset_config("shop-air")
    with pytest.raises(ConfigError) as info:
        flywheel_study(config, cs, speed, **extra)
    message = str(info.value)
    assert message.startswith(needle) and "--" not in message and "\n" not in message


def test_no_pneumatics_is_refused() -> None:
    with pytest.raises(ConfigError, match=r"\[pneumatics\]") as info:
        flywheel_study(preset_config("paper"), 0.02)
    assert "--" not in str(info.value)


def test_bad_plot_kind_names_the_parameter(cli_and_api) -> None:
    _, study, _, _ = cli_and_api
    with pytest.raises(ConfigError, match=r"^kind = 'x' is invalid: allowed are 'turning_moment'"):
        study.plot("x")
