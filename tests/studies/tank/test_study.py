"""The tank run as a result object: ``tank_run(config, method=...)`` -> ``TankRun``.

Oracle: the command line. ``TankRun.save`` must write the files ``rotcyl tank`` writes,
with the same contents apart from wall times, and ``to_pandas()`` must hold the rows and
values of that ``tank.csv``.

The tank is the one of ``test_pneumatics_tank.test_tank_run_to_depletion``: 0.2 L at
1.2 MPa down to the 0.6 MPa of the regulator, 1.4 g of air, four to five revolutions
(the full run costs 4–6 s), held isothermal (G = 1e5 W/K) so that the averaged method's
response table has a single temperature node. The averaged method's cost is its pilot
(the running-speed search, 10–20 s on the shared cores): it is computed once, and the
command line is run with that computation handed to it, so that the comparison is of
what the two write from one run.
"""

from __future__ import annotations

import contextlib
import dataclasses
import io
import json
import sys
from typing import Any

import numpy as np
import pytest

import rotcyl.studies.tank.run as tank_module
from helpers import drop_wall_times, files_under, read_csv_exact
from rotcyl.cli import main
from rotcyl.config.parameters import load_config
from rotcyl.errors import ConfigError
from rotcyl.studies.tank.balance import SERIES_COLUMNS, TankRun
from rotcyl.studies.tank.run import tank_run

TINY_TANK = """preset = "shop-air"
[simulation]
t_end = 5.0
[tank]
volume = 2.0e-4
initial_pressure = 1.2e6
regulator_pressure = 6.0e5
minimum_pressure = 6.0e5
heat_conductance = 1.0e5
"""






def _cli(*argv: str) -> str:
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        code = main(list(argv))
    assert code == 0
    return buf.getvalue().strip()


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """Per method: the API's run, the CLI's output folder and line."""
    tmp = tmp_path_factory.mktemp("tank")
    cfg = tmp / "tiny.toml"
    cfg.write_text(TINY_TANK, encoding="utf-8")
    config = load_config(cfg)
    out: dict[str, Any] = {"tmp": tmp, "config": config}
    avg = tank_run(config, method="averaged")
    computed = dataclasses.replace(avg, wall_time=float("nan"))
    with pytest.MonkeyPatch.context() as mp:  # the CLI's averaged run is the one above
        mp.setattr(tank_module, "tank_averaged", lambda *a, **k: computed)
        line = _cli("tank", str(cfg), "--out", str(tmp / "cli-averaged"))
    out["averaged"] = (avg, tmp / "cli-averaged", line)
    full = tank_run(config, method="full")
    line = _cli("tank", str(cfg), "--method", "full", "--out", str(tmp / "cli-full"))
    out["full"] = (full, tmp / "cli-full", line)
    return out


@pytest.mark.parametrize("method", ["averaged", "full"])
@pytest.mark.slow
def test_save_writes_the_files_of_the_command(runs: dict[str, Any], method: str) -> None:
    run, cli_out, line = runs[method]
    folder = run.save(runs["tmp"] / f"api-{method}")
    assert files_under(folder) == files_under(cli_out)
    expected = {"summary.json", "tank.csv", "config.toml", "rotcyl.json", "figures/tank_run.png"}
    expected.add("report.html")
    if method == "full":
        expected.add("timeseries.csv")
    assert files_under(folder) == expected
    for name in sorted(expected & {"tank.csv", "timeseries.csv", "config.toml"}):
        assert (folder / name).read_text() == (cli_out / name).read_text(), name
    api_doc = json.loads((folder / "summary.json").read_text())
    cli_doc = json.loads((cli_out / "summary.json").read_text())
    assert drop_wall_times(api_doc) == drop_wall_times(cli_doc)
    assert run.message == line == cli_doc["message"] == run.summary["message"]
    assert run.summary["wall_time_s"] == run.wall_time > 0.0
    assert run.method == method and run.depleted and not run.stalled
    assert run.config == runs["config"]


@pytest.mark.parametrize("method", ["averaged", "full"])
def test_to_pandas_is_the_tank_csv(runs: dict[str, Any], method: str) -> None:
    run, cli_out, _ = runs[method]
    frame = run.to_pandas()
    csv = read_csv_exact(cli_out / "tank.csv", index_col="t")
    assert frame.index.name == "t" and list(frame.columns) == list(csv.columns)
    assert frame.shape == csv.shape and frame.shape[0] == run.series.t.size
    np.testing.assert_array_equal(frame.index.to_numpy(), csv.index.to_numpy())
    np.testing.assert_array_equal(frame.to_numpy(), csv.to_numpy())  # repr() round-trips
    assert frame.attrs["units"] == SERIES_COLUMNS


def test_plot_is_the_tank_figure(runs: dict[str, Any]) -> None:
    from matplotlib.figure import Figure

    run: TankRun = runs["averaged"][0]
    fig = run.plot()
    assert isinstance(fig, Figure)
    axes = fig.get_axes()
    assert len(axes) == 4  # pressure (and temperature twin), speed, power
    assert all(ax.lines for ax in axes)
    np.testing.assert_array_equal(axes[0].lines[0].get_xdata(), run.series.t)


@pytest.mark.slow
def test_module_does_not_import_matplotlib() -> None:
    import subprocess

    code = "import sys, rotcyl.studies.tank.run; print('matplotlib' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ({"method": "quick"}, "method = 'quick' is invalid"),
        ({"pressure_nodes": 1}, "pressure_nodes = 1 is invalid"),
        ({"temperature_nodes": 0}, "temperature_nodes = 0 is invalid"),
        ({"samples": 1}, "samples = 1 is invalid"),
    ],
)
def test_bad_parameter_names_it(runs: dict[str, Any], options: dict, needle: str) -> None:
    with pytest.raises(ConfigError) as info:
        tank_run(runs["config"], **options)
    message = str(info.value)
    assert needle in message and "--" not in message and "\n" not in message


def test_full_run_too_short_names_no_flag(runs: dict[str, Any]) -> None:
    """It used to advise ``--method averaged``."""
    config = runs["config"].with_values({"simulation.t_end": 0.02, "initial.omega_block": 270.0})
    with pytest.raises(ConfigError) as info:
        tank_run(config, method="full")
    message = str(info.value)
    assert "simulation.t_end = 0.02" in message and "method='averaged'" in message
    assert "--" not in message


def test_needs_a_tank(runs: dict[str, Any]) -> None:
    config = runs["config"].model_copy(update={"tank": None})
    with pytest.raises(ConfigError, match=r"\[tank\]"):
        tank_run(config)
