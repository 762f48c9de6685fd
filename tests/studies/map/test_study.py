"""The operating map as a result object: ``operating_map(...)`` -> ``OperatingMap``.

Oracle: the command line. ``OperatingMap.save`` must write the files ``rotcyl map``
writes, with the same contents apart from wall times (a map is deterministic: the same
points from the same config to the last bit, see ``test_pneumatics_map``), and its
``to_pandas()`` must hold the rows and values of that ``map.csv``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from matplotlib.figure import Figure

from helpers import drop_wall_times, files_under, read_csv_exact
from rotcyl.cli import main
from rotcyl.config.parameters import load_config
from rotcyl.errors import ConfigError, SolverError
from rotcyl.studies.map import point as map_point
from rotcyl.studies.map.study import CSV_COLUMNS, OperatingMap, operating_map

SPEEDS = [60.0, 120.0]  # [rad/s], "60:120:2"
PRESSURES = [6.0e5]  # [Pa], "6e5:6e5:1"






def _read_map_csv(path: Path) -> pd.DataFrame:
    """map.csv as written: ``nan`` is NaN, an empty field empty text, floats to round-trip
    precision."""
    frame = read_csv_exact(path, keep_default_na=False, na_values=["nan"])
    return frame.set_index(["supply_pressure_pa", "speed_rad_s"])


@pytest.fixture(scope="module")
def cli_and_api(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, OperatingMap, Path, str]:
    """The CLI's output folder and line, and the API's map of the same config."""
    tmp = tmp_path_factory.mktemp("map")
    cfg = tmp / "c.toml"
    cfg.write_text('preset = "shop-air"\n', encoding="utf-8")
    out = tmp / "cli"
    argv = ["map", str(cfg), "--out", str(out), "--speeds", "60:120:2"]
    argv += ["--pressures", "6e5:6e5:1", "--workers", "1", "--no-progress"]
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        assert main(argv) == 0
    result = operating_map(load_config(cfg), SPEEDS, PRESSURES, workers=1)
    return out, result, tmp, stdout.getvalue().strip()


@pytest.mark.slow
def test_save_writes_the_files_of_the_command(cli_and_api) -> None:
    out, result, tmp, line = cli_and_api
    folder = result.save(tmp / "x")
    assert folder == (tmp / "x").absolute()
    assert files_under(folder) == files_under(out)
    assert {"map.csv", "summary.json", "config.toml", "rotcyl.json"} <= files_under(folder)
    assert {"figures/torque_speed.png", "figures/power_speed.png"} <= files_under(folder)
    for name in ("map.csv", "config.toml"):  # no wall time in them: equal to the byte
        assert (folder / name).read_text() == (out / name).read_text(), name
    api_doc = json.loads((folder / "summary.json").read_text())
    cli_doc = json.loads((out / "summary.json").read_text())
    assert drop_wall_times(api_doc) == drop_wall_times(cli_doc)
    assert f"{cli_doc['message']}; written to {out}" == line  # the library says nothing of files
    assert "written" not in result.message
    assert drop_wall_times(f"{result.message}; written to {out}") == drop_wall_times(line)
    assert result.summary["message"] == result.message
    with pytest.raises(OSError, match="folder"):  # a second save: refused, not overwritten
        result.save(tmp / "x")


def test_result_carries_its_config(cli_and_api) -> None:
    _, result, tmp, _ = cli_and_api
    assert result.config == load_config(tmp / "c.toml")
    assert result.summary["parameters"] == result.config.to_dict()


def test_to_pandas_is_the_map_csv(cli_and_api) -> None:
    out, result, _, _ = cli_and_api
    frame = result.to_pandas()
    table = _read_map_csv(out / "map.csv")
    assert frame.index.names == ["supply_pressure_pa", "speed_rad_s"]
    assert list(frame.index) == [(p, w) for p in PRESSURES for w in SPEEDS]
    assert list(frame.columns) == [c for c in CSV_COLUMNS if c not in frame.index.names]
    pd.testing.assert_frame_equal(frame, table, check_dtype=False, check_exact=True)
    assert frame["mean_torque_nm"].dtype == np.float64 and frame["cycles"].dtype == np.int64
    units = frame.attrs["units"]
    assert units["speed_rad_s"] == "rad/s" and units["supply_pressure_pa"] == "Pa"
    assert units["mean_torque_nm"] == "N m" and units["shaft_power_w"] == "W"
    numeric = [c for c in frame.columns if c not in ("status", "reason", "efficiency_reason")]
    assert set(numeric) <= set(units)


def test_to_pandas_of_failed_and_not_converged_points(shop_map_flagged) -> None:
    """NaN where map.csv has nan, the reasons as text, read back from the file."""
    result, folder = shop_map_flagged
    frame = result.to_pandas()
    table = _read_map_csv(folder / "map.csv")
    pd.testing.assert_frame_equal(frame, table, check_dtype=False, check_exact=True)
    assert list(frame["status"]) == ["not_converged", "failed"]
    assert math.isnan(frame["mean_torque_nm"].iloc[1]) and frame["cycles"].iloc[1] == 0
    assert "step size" in frame["reason"].iloc[1] and frame["reason"].iloc[0].startswith(
        "no cyclic"
    )


@pytest.fixture
def shop_map_flagged(tmp_path: Path, monkeypatch: pytest.MonkeyPatch):
    """A 2-point map, one point not converged (2 revolutions for 1e-9) and one failed."""
    real = map_point.steady_cycle

    def flaky(cfg, omega, **kw):
        if cfg.pneumatics.supply_pressure > 7e5:
            raise SolverError("solve_ivp failed: step size too small (method LSODA)")
        return real(cfg, omega, **kw)

    monkeypatch.setattr(map_point, "steady_cycle", flaky)
    config = load_config(_shop_air_file(tmp_path))
    result = operating_map(config, [100.0], [5e5, 8e5], workers=1, tol=1e-9, max_cycles=2)
    folder = tmp_path / "w"
    folder.mkdir()
    result.write_into(folder)
    return result, folder


def _shop_air_file(tmp_path: Path) -> Path:
    path = tmp_path / "c.toml"
    path.write_text('preset = "shop-air"\n', encoding="utf-8")
    return path


@pytest.mark.parametrize("kind", ["torque", "power", "efficiency"])
def test_plot_returns_a_figure_with_data(cli_and_api, kind: str) -> None:
    _, result, _, _ = cli_and_api
    fig = result.plot() if kind == "torque" else result.plot(kind)
    assert isinstance(fig, Figure)
    lines = [line for ax in fig.axes for line in ax.get_lines() if len(line.get_xdata())]
    assert lines
    assert any(np.isfinite(np.asarray(line.get_ydata(), dtype=float)).any() for line in lines)


def test_plot_torque_is_the_torque_against_speed(cli_and_api) -> None:
    _, result, _, _ = cli_and_api
    line = result.plot().axes[0].get_lines()[0]
    np.testing.assert_array_equal(line.get_xdata(), SPEEDS)
    np.testing.assert_array_equal(line.get_ydata(), result.values("mean_torque")[0])


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ({"tol": 0.0}, "tol = 0.0 is invalid"),
        ({"tol": "1e-4"}, "tol = '1e-4' is invalid"),
        ({"workers": 0}, "workers = 0 is invalid"),
        ({"workers": 1.5}, "workers = 1.5 is invalid"),
        ({"max_cycles": 0}, "max_cycles = 0 is invalid"),
        ({"speeds": [60.0, 0.0]}, "speeds[1] = 0 rad/s is invalid"),
        ({"speeds": []}, "speeds = [] is invalid"),
        ({"speeds": "fast"}, "speeds = 'fast' is invalid"),
        ({"pressures": [1e5]}, "pressures[0] = 100000 Pa is invalid"),
        ({"pressures": [[]]}, "pressures = [[]] is invalid"),
    ],
)
def test_bad_parameter_names_the_parameter(tmp_path: Path, options: dict, needle: str) -> None:
    config = load_config(_shop_air_file(tmp_path))
    args = {"speeds": [60.0], "pressures": [6e5], **options}
    speeds, pressures = args.pop("speeds"), args.pop("pressures")
    with pytest.raises(ConfigError) as info:
        operating_map(config, speeds, pressures, **args)
    message = str(info.value)
    assert message.startswith(needle) and "--" not in message and "\n" not in message


def test_bad_plot_kind_names_the_parameter(cli_and_api) -> None:
    _, result, _, _ = cli_and_api
    with pytest.raises(ConfigError, match=r"^kind = 'heat' is invalid: allowed are 'torque'"):
        result.plot("heat")


@pytest.mark.slow
def test_figure_modules_quiet_without_the_command_line(tmp_path: Path) -> None:
    """plot() imports the figure modules without the CLI having set MPLCONFIGDIR: they set
    it themselves before importing Matplotlib (before: two warnings on a read-only HOME)."""
    home = tmp_path / "home"
    home.mkdir()
    (home / ".config").write_text("")
    (home / ".cache").write_text("")
    drop = ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "PYTHONWARNINGS")
    env = {k: v for k, v in os.environ.items() if k not in drop}
    env.update(HOME=str(home), TMPDIR=str(tmp_path))
    code = "import rotcyl.studies.map.figures, rotcyl.studies.flywheel.figures\n"
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert proc.returncode == 0 and proc.stderr == "", proc.stderr


def test_summary_says_which_kernel_ran(cli_and_api) -> None:
    """summary.json's kernel: the compiled one for the ideal-gas shop-air drive, else numpy."""
    _, result, _, _ = cli_and_api
    assert result.summary["kernel"] == "compiled"
    numpy_cfg = result.config.with_values({"simulation.kernel": "numpy"})
    from rotcyl.coupled.air_pack import choose_kernel

    assert choose_kernel(numpy_cfg) == "numpy"
