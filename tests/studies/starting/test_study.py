"""The starting-torque study as a result object: ``starting_torque(...)`` -> ``StartingTorque``.

Oracle: the command line. ``StartingTorque.save`` must write the files ``rotcyl
starting-torque`` writes, with the same contents (the study is deterministic and has no
wall time), and ``to_pandas()`` must hold the rows and values of that
``starting_torque.csv``.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from helpers import files_under, read_csv_exact
from rotcyl.cli import main
from rotcyl.config.parameters import load_config, preset_config
from rotcyl.errors import ConfigError
from rotcyl.studies.starting.study import StartingTorque, starting_torque

SHOP_AIR = "src/rotcyl/presets/shop-air.toml"
POINTS = 360
PRESSURE = 5.0e5  # [Pa]




@pytest.fixture(scope="module", params=["ambient", "isothermal"])
def cli_and_api(
    request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory
) -> tuple[Path, StartingTorque, Path, str]:
    """The CLI's output folder and line, and the API's study of the same config."""
    closed = request.param
    tmp = tmp_path_factory.mktemp("starting")
    out = tmp / "cli"
    stdout = io.StringIO()
    argv = ["starting-torque", SHOP_AIR, "--out", str(out), "--points", str(POINTS)]
    argv += ["--pressure", str(PRESSURE), "--closed", closed]
    with contextlib.redirect_stdout(stdout):
        code = main(argv)
    assert code == 0
    study = starting_torque(load_config(SHOP_AIR), pressure=PRESSURE, points=POINTS, closed=closed)
    return out, study, tmp, stdout.getvalue().strip()


@pytest.mark.slow
def test_save_writes_the_files_of_the_command(cli_and_api) -> None:
    out, study, tmp, line = cli_and_api
    folder = study.save(tmp / "x")
    expected = {
        "starting_torque.csv",
        "summary.json",
        "figures/starting_torque.png",
        "config.toml",
        "rotcyl.json",
        "report.html",
    }
    assert files_under(folder) == files_under(out) == expected
    for name in ("starting_torque.csv", "config.toml"):
        assert (folder / name).read_text() == (out / name).read_text(), name
    api_doc = json.loads((folder / "summary.json").read_text())
    assert api_doc == json.loads((out / "summary.json").read_text()) == study.summary
    assert study.message == line == api_doc["message"]
    assert api_doc["points"] == POINTS and api_doc["supply_pressure"] == PRESSURE


def test_result_holds_the_study(cli_and_api) -> None:
    _, study, _, _ = cli_and_api
    assert study.config == load_config(SHOP_AIR)
    assert study.phi.size == study.torque.size == study.load_at_rest.size == POINTS
    assert study.phi[1] == pytest.approx(2.0 * math.pi / POINTS, rel=1e-15)
    assert study.bands and study.summary["no_start_bands_deg"] == [
        [math.degrees(a), math.degrees(b)] for a, b in study.bands
    ]
    np.testing.assert_array_equal(study.starts, study.torque - study.load_at_rest > 0.0)


def test_to_pandas_is_the_csv(cli_and_api) -> None:
    out, study, _, _ = cli_and_api
    frame = study.to_pandas()
    csv = read_csv_exact(out / "starting_torque.csv")
    assert frame.index.name == "phi"
    assert list(frame.columns) == [c for c in csv.columns if c != "phi_rad"]
    assert frame.shape[0] == csv.shape[0] == POINTS
    # %.17g round-trips; phi_deg is written to 6 digits
    np.testing.assert_array_equal(frame.index.to_numpy(), csv["phi_rad"].to_numpy())
    for name in ("torque_nm", "load_at_rest_nm", "net_torque_nm", "starts", "p1_pa", "p2_pa"):
        np.testing.assert_array_equal(frame[name].to_numpy(), csv[name].to_numpy(), name)
    np.testing.assert_allclose(frame["phi_deg"], csv["phi_deg"], rtol=5e-6, atol=1e-12)
    assert frame.attrs["units"]["phi"] == "rad" and frame.attrs["units"]["torque_nm"] == "N m"


def test_plot_is_the_starting_torque_figure(cli_and_api) -> None:
    from matplotlib.figure import Figure

    _, study, _, _ = cli_and_api
    fig = study.plot()
    assert isinstance(fig, Figure)
    (axis,) = fig.get_axes()
    np.testing.assert_array_equal(axis.lines[0].get_ydata(), study.torque)
    np.testing.assert_array_equal(axis.lines[0].get_xdata(), np.degrees(study.phi))


@pytest.mark.parametrize(
    ("options", "needle"),
    [
        ({"pressure": 9.0e4}, "pressure = 90000 is invalid"),
        ({"points": 3}, "points = 3 is invalid"),
        ({"points": 10.5}, "points = 10.5 is invalid"),
        ({"closed": "vacuum"}, "closed = 'vacuum' is invalid"),
    ],
)
def test_bad_parameter_names_it(options: dict[str, Any], needle: str) -> None:
    with pytest.raises(ConfigError) as info:
        starting_torque(preset_config("shop-air"), **options)
    message = str(info.value)
    assert needle in message and "--" not in message and "\n" not in message


def test_needs_pneumatics() -> None:
    with pytest.raises(ConfigError, match=r"\[pneumatics\]") as info:
        starting_torque(preset_config("paper"))
    assert "--" not in str(info.value)
