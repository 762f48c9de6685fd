"""Record files: units, the [record] table, options, sigma, the encoder angle; refusals in one line."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from identify_helpers import coastdown_csv, write_csv
from rotcyl.errors import ConfigError
from rotcyl.studies.identify.records import read_record


def test_units_are_converted_and_the_record_table_is_read(tmp_path) -> None:
    path = tmp_path / "bench.csv"
    path.write_text(
        "# Coast-down of the bench engine\n"
        "# [record]\n"
        '# kind = "coastdown"\n'
        "# sigma = 2.0            # rpm, the column's unit\n"
        "# mass.output2_inertia = 0.05\n"
        "time [ms];n [rpm]\n"
        "0;1200,0\n"
        "500;1100,0\n"
        "1000;1010,5\n",
        encoding="utf-8",
    )
    rec = read_record(path)
    assert rec.kind == "coastdown" and rec.name == "bench"
    assert rec.x.tolist() == [0.0, 0.5, 1.0]
    (chan,) = rec.channels
    assert chan.name == "omega_block" and chan.unit == "rad/s"
    assert chan.values[0] == pytest.approx(1200 * math.pi / 30)
    assert chan.values[2] == pytest.approx(1010.5 * math.pi / 30)  # decimal comma with ';'
    assert chan.sigma.tolist() == pytest.approx([2 * math.pi / 30] * 3)
    assert rec.overrides == {"mass.output2_inertia": 0.05}


def test_options_win_over_the_file_and_sigma_columns_are_read(tmp_path) -> None:
    path = write_csv(
        tmp_path / "ts.csv",
        {
            "speed [rad/s]": [60, 100],
            "torque [N m]": [8.0, 6.8],
            "sigma_torque [N m]": [0.1, 0.2],
            "free_air [NL/min]": [300.0, 500.0],
        },
        {"kind": "timeseries", "pneumatics.supply_pressure": 6e5},
    )
    rec = read_record(
        path,
        {
            "kind": "torque_speed",
            "name": "brake",
            "sigma_free_air": 5.0,
            "pneumatics.supply_pressure": 7e5,
        },
    )
    assert (rec.kind, rec.name, rec.x_name) == ("torque_speed", "brake", "speed")
    torque, air = rec.channels
    assert (torque.name, air.name) == ("mean_torque", "free_air_consumption")
    assert torque.sigma.tolist() == [0.1, 0.2] and air.sigma.tolist() == [5.0, 5.0]
    assert rec.overrides == {"pneumatics.supply_pressure": 7e5}


def test_an_encoder_record_is_fitted_in_angle(tmp_path, truth) -> None:
    """The encoder's zero is not the dead centre: the angle counts from its first sample,
    and the initial speed is the fitter's derivative of it (then fitted)."""
    run = rotcyl.simulate(truth)
    angle = np.degrees(run["phi_block"]) + 123.0  # the encoder reads in degrees, offset
    path = write_csv(
        tmp_path / "enc.csv", {"t [s]": run["t"], "encoder [deg]": angle}, {"kind": "coastdown"}
    )
    rec = read_record(path)
    assert rec.channels[0].name == "phi_block"
    ident = rotcyl.identify(truth.with_values({"damping.block": 1.4}), [path], ["damping.block"])
    assert ident.values["damping.block"] == pytest.approx(2.0, rel=1e-6)
    assert ident.values["enc:initial.omega_block"] == pytest.approx(20.0, rel=1e-6)


def test_a_timeseries_record_of_another_column(tmp_path, truth) -> None:
    run = rotcyl.simulate(truth)
    path = write_csv(
        tmp_path / "torque.csv",
        {"t [s]": run["t"], "torque_out2_shaft [N m]": run["torque_out2_shaft"]},
        {"kind": "timeseries"},
    )
    ident = rotcyl.identify(truth.with_values({"damping.block": 2.6}), [path], ["damping.block"])
    assert ident.values["damping.block"] == pytest.approx(2.0, rel=1e-6)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("t,omega [rad/s]\n0,20\n1,19\n", "column 't' states no unit"),
        ("t [s],omega [rad/s]\n0,20\n1,nan\n", "not a finite number"),
        ("t [s],omega [rad/s]\n0,20\n1,19\n1,18\n", "the time does not increase at data row 3"),
        ("t [s],omega [furlong]\n0,20\n1,19\n", "has the unit 'furlong'"),
        ("t [s],omega [rad/s],angle [rad]\n0,20,0\n1,19,1\n", "not both"),
        ("t [s],x [m]\n0,20\n1,19\n", "needs one block-speed column"),
    ],
)
def test_bad_files_are_refused_in_one_line(tmp_path, text, needle) -> None:
    path = tmp_path / "bad.csv"
    path.write_text('# [record]\n# kind = "coastdown"\n' + text, encoding="utf-8")
    with pytest.raises(ConfigError) as err:
        read_record(path)
    message = str(err.value)
    assert "\n" not in message and needle in message and "bad.csv" in message, message


def test_a_file_without_a_kind_or_with_an_unknown_option(tmp_path) -> None:
    path = write_csv(tmp_path / "x.csv", {"t [s]": [0, 1], "omega [rad/s]": [20, 19]})
    with pytest.raises(ConfigError, match="names no kind"):
        read_record(path)
    assert read_record(path, kind="coastdown").kind == "coastdown"
    with pytest.raises(ConfigError, match="record option 'colour' is unknown"):
        read_record(path, {"colour": "red"}, kind="coastdown")


def test_fewer_points_than_parameters_is_refused(tmp_path, truth) -> None:
    path = write_csv(
        tmp_path / "short.csv",
        {"t [s]": [0.0, 0.5], "omega [rad/s]": [20, 19]},
        {"kind": "coastdown"},
    )
    with pytest.raises(ConfigError) as err:
        rotcyl.identify(truth, [path], ["mass.block_inertia", "damping.block"])
    assert "has 2 measured values: allowed are at least as many as the parameters" in str(err.value)


def test_two_records_of_one_name_are_refused(tmp_path, truth) -> None:
    a = coastdown_csv(tmp_path / "a.csv", truth)
    with pytest.raises(ConfigError, match="two records are named 'a'"):
        rotcyl.identify(truth, [a, a], ["damping.block"])
