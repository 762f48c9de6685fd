"""Time series as csv, parquet, netCDF and .mat: read back to the same arrays and units."""

from __future__ import annotations

import hashlib
import tomllib
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from rotcyl.cli import main
from rotcyl.columns import unit_of
from rotcyl.config.parameters import build_config
from rotcyl.errors import ConfigError, OutputError
from rotcyl.output.formats import (
    FORMATS,
    SUFFIXES,
    matlab_name,
    read_timeseries_file,
    write_timeseries_as,
)

pytest.importorskip("xarray")


@pytest.fixture(scope="module", params=["paper", "pneumobil"])
def run(request: pytest.FixtureRequest) -> rotcyl.Run:
    return rotcyl.simulate(rotcyl.preset(request.param, ["simulation.t_end=0.02"]))


@pytest.mark.parametrize("fmt", FORMATS)
@pytest.mark.slow
def test_each_format_reads_back_the_same_arrays_and_units(
    fmt: str, run: rotcyl.Run, tmp_path: Path
) -> None:
    path = write_timeseries_as(tmp_path / f"ts{SUFFIXES[fmt]}", run.result, fmt)
    columns, units, attrs = read_timeseries_file(path)
    assert list(columns) == run.column_names
    for name in run.column_names:  # float64 in every format: bit for bit
        np.testing.assert_array_equal(columns[name], np.asarray(run[name]), err_msg=name)
        assert units[name] == unit_of(name), name
    if fmt != "csv":
        assert attrs["model"] == run.model
        back = build_config(tomllib.loads(attrs["config_toml"])).to_dict()
        assert {**back, "preset": None} == {**run.config.to_dict(), "preset": None}


def test_netcdf_has_units_and_the_config_as_attributes(run: rotcyl.Run, tmp_path: Path) -> None:
    import xarray as xr

    path = run.export(tmp_path / "run.nc")
    with xr.open_dataset(path) as ds:
        assert ds["omega_block"].attrs["units"] == "rad/s"
        assert ds["t"].attrs["units"] == "s"
        assert ds.attrs["config.geometry.stroke"] == run.config.geometry.stroke
        assert ds.attrs["config.simulation.model"] == run.config.simulation.model
        assert ds["omega_block"].dims == ("t",)


def test_mat_names_are_matlab_identifiers(run: rotcyl.Run, tmp_path: Path) -> None:
    from scipy.io import loadmat

    path = run.export(tmp_path / "run.mat")
    raw = loadmat(path, simplify_cells=True)
    names = raw["names"]
    assert set(names.values()) == set(run.column_names)
    for key in names:
        assert key.isidentifier() and key[0].isalpha() and len(key) <= 63
    assert raw["units"]["omega_block"] == "rad/s"
    assert raw["rotcyl"]["model"] == run.model
    assert matlab_name("2nd-order x") == "x2nd_order_x"
    assert len(matlab_name("a" * 80)) == 63


def test_csv_stays_the_default_bit_for_bit(tmp_path: Path) -> None:
    run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.02"]))
    plain = run.save(tmp_path / "plain", figures=False)
    cli = ["simulate", "paper", "--set", "simulation.t_end=0.02", "--no-figures", "--out"]
    assert main([*cli, str(tmp_path / "cli")]) == 0
    digest = [
        hashlib.sha256((f / "timeseries.csv").read_bytes()).hexdigest()
        for f in (plain, tmp_path / "cli")
    ]
    assert digest[0] == digest[1]
    folder = run.save(tmp_path / "nc", figures=False, format="netcdf")
    assert (folder / "timeseries.nc").is_file() and not (folder / "timeseries.csv").exists()
    assert main([*cli, str(tmp_path / "m"), "--format", "mat"]) == 0
    assert (tmp_path / "m" / "timeseries.mat").is_file()
    assert not (tmp_path / "m" / "timeseries.csv").exists()


def test_refusals(tmp_path: Path) -> None:
    run = rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.01"]))
    with pytest.raises(ConfigError, match="format = 'xlsx' is invalid"):
        run.export(tmp_path / "a.nc", format="xlsx")
    with pytest.raises(ConfigError, match="no known suffix"):
        run.export(tmp_path / "a.xlsx")
    mine = tmp_path / "mine.nc"
    mine.write_text("user data")
    with pytest.raises(OutputError, match="exists"):
        run.export(mine)
    assert mine.read_text() == "user data"
    assert run.export(mine, overwrite=True) == mine.absolute()
