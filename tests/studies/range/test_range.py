"""``rotcyl.range`` and ``rotcyl range`` on a tank small enough to finish in seconds.

The pneumobil preset on a 0.1 L tank (ideal gas: the table's cycles are quick) holding
20 km/h with the PI ``range()`` tunes. Checks: the tank's mass and first law close, the
distance equals the integral of the speed column, the averaged (mean-value) method agrees
with the full run, the speed band stops a run whose tank cannot hold the set pressure,
and the result's files and the command line.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy.integrate import trapezoid

import rotcyl
from rotcyl import ConfigError
from rotcyl.cli import main

TINY = ["tank.volume=1e-4", "pneumatics.gas='ideal'"]
SPEED = 20.0 / 3.6


@pytest.fixture(scope="module")
def full() -> rotcyl.studies.range.RangeResult:
    return rotcyl.range(
        rotcyl.preset("pneumobil", TINY), speed=SPEED, method="full", output_dt=0.002, grace=1.0
    )


@pytest.fixture(scope="module")
def averaged() -> rotcyl.studies.range.RangeResult:
    return rotcyl.range(
        rotcyl.preset("pneumobil", TINY), speed=SPEED, method="averaged", workers=1, grace=1.0
    )


@pytest.mark.slow
def test_full_range_closes_the_tank_and_integrates_the_speed(full) -> None:
    assert full.method == "full" and full.stop == "pressure"
    # the tank's lost mass is the air drawn (two integrated states): solver tolerance
    assert abs(full.tank_mass_residual) < 1e-9
    # first law of the tank from the samples: second order in output_dt (2 ms)
    assert abs(full.tank_energy_residual) < 1e-3
    s = full.series
    assert math.isclose(trapezoid(s["vehicle_speed"], s["t"]), full.distance, rel_tol=1e-4)
    assert math.isclose(s["distance"][-1], full.distance, rel_tol=1e-12)
    final_p = s["p_tank"][-1]
    assert math.isclose(final_p, full.config.tank.minimum_pressure, rel_tol=1e-6)
    # the PI holds the set speed once the grace has passed
    held = s["t"] > full.details["grace_s"]
    assert np.max(np.abs(s["vehicle_speed"][held] - SPEED)) < full.tolerance
    assert 0.0 < full.exergy_share < 1.0 and full.exergy_per_km > 0.0


@pytest.mark.slow
def test_averaged_range_agrees_with_the_full_run(full, averaged) -> None:
    assert averaged.method == "averaged" and averaged.stop == "pressure"
    assert "holds" in averaged.method_reason
    assert abs(averaged.tank_mass_residual) < 1e-9 and abs(averaged.tank_energy_residual) < 1e-6
    s = averaged.series
    assert math.isclose(trapezoid(s["vehicle_speed"], s["t"]), averaged.distance, rel_tol=1e-3)
    # the mean-value engine leaves out the ripple and the chambers' first fills: 2 %
    assert math.isclose(averaged.distance, full.distance, rel_tol=0.02)
    assert math.isclose(averaged.run_time, full.run_time, rel_tol=0.02)
    assert math.isclose(averaged.traction_work, full.traction_work, rel_tol=0.03)
    assert averaged.details["not_converged"] == 0


@pytest.mark.slow
def test_a_tank_that_cannot_hold_the_set_pressure_stops_on_the_speed_band() -> None:
    # a 10 bar tank drained to 1.5 bar: below the ~4 bar that 36 km/h takes, the vehicle
    # slows until it leaves the band, with the tank still above its minimum pressure
    cfg = rotcyl.preset(
        "pneumobil",
        [
            "tank.volume=2e-3",
            "tank.initial_pressure=1e6",
            "pneumatics.gas='ideal'",
            "tank.minimum_pressure=1.5e5",
        ],
    )
    runs = [
        rotcyl.range(
            cfg, speed=10.0, method=m, tolerance=0.1, output_dt=0.005, grace=1.0, workers=1
        )
        for m in ("full", "averaged")
    ]
    for run in runs:
        assert run.stop == "speed"
        s = run.series
        assert s["p_tank"][-1] > 1.5e5 and s["p_supply"][-1] < s["actuator_supply_pressure"][-1]
        assert math.isclose(10.0 - s["vehicle_speed"][-1], 0.1, rel_tol=1e-3)
    assert math.isclose(runs[0].distance, runs[1].distance, rel_tol=0.01)


def test_speed_band_stop_on_the_compiled_stepper_agrees_with_lsoda() -> None:
    """The preset's compiled BDF stepper locates the speed-error event in its own hooks;
    solve_ivp's LSODA (the reference) evaluates the Python event function.

    The same stop to the global error of rtol = 1e-7 (measured 5e-7 apart in time,
    distance and work; 1e-5 would catch a wrong grace, sign or root), each run's tank
    balance closing, and the root on the band: |set - measured| = tolerance at the stop to
    the dense output's error.
    """
    cfg = rotcyl.preset("pneumobil", ["tank.volume=2e-3", "tank.initial_pressure=1e6",
                                      "pneumatics.gas='ideal'", "tank.minimum_pressure=1.5e5"])
    runs = {
        m: rotcyl.range(cfg.with_values({"simulation.method": m}), speed=10.0, method="full",
                        tolerance=0.1, output_dt=0.005, grace=1.0)
        for m in ("BDF", "LSODA")
    }  # fmt: skip
    bdf, lsoda = runs["BDF"], runs["LSODA"]
    assert bdf.details["solver"]["integrator"] == "compiled BDF"
    assert "integrator" not in lsoda.details["solver"]
    assert bdf.stop == lsoda.stop == "speed"
    for key in ("run_time", "distance", "traction_work", "air_used"):
        assert getattr(bdf, key) == pytest.approx(getattr(lsoda, key), rel=1e-5), key
    for run in (bdf, lsoda):
        assert abs(run.tank_mass_residual) < 1e-9
        s = run.series
        assert abs(s["set_vehicle_speed"][-1] - s["vehicle_speed"][-1]) == pytest.approx(0.1, rel=1e-6)


@pytest.mark.slow
def test_range_result_views_and_files(full, tmp_path) -> None:
    frame = full.to_pandas()
    assert frame.index.name == "t" and frame.attrs["units"]["vehicle_speed"] == "m/s"
    summary = json.loads(json.dumps(full.summary))
    assert summary["stop"] == "pressure" and summary["method"] == "full"
    assert full.message.startswith("range (full): ")
    folder = full.save(tmp_path / "out")
    for name in (
        "range.csv",
        "summary.json",
        "timeseries.csv",
        "rotcyl.json",
        "config.toml",
        "figures/range.png",
    ):
        assert (folder / name).exists(), name
    manifest = json.loads((folder / "rotcyl.json").read_text())
    documented = json.dumps(manifest)
    assert '"?"' not in documented  # every column of every CSV has a unit and a meaning


def test_method_auto_says_why_it_chose(tmp_path) -> None:
    cycle = tmp_path / "cycle.csv"
    cycle.write_text("t [s],v [km/h]\n0,0\n10,20\n20,0\n")
    with pytest.raises(
        ConfigError, match=r"^method = 'averaged' is invalid here: the profile comes within"
    ):
        rotcyl.range(rotcyl.preset("pneumobil", TINY), profile=cycle, method="averaged")


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"speed": -1.0}, r"^speed = -1\.0 is invalid: allowed is a number > 0 \[m/s\]"),
        ({"speed": 5.0, "profile": "x.csv"}, r"^profile and speed are both given"),
        ({}, r"^range\(\) needs profile= or speed="),
        ({"speed": 5.0, "method": "fast"}, r"^method = 'fast' is invalid"),
        ({"speed": 5.0, "tolerance": 0.0}, r"^tolerance = 0\.0 is invalid"),
    ],
)
def test_bad_range_arguments_are_one_line(kwargs, match) -> None:
    with pytest.raises(ConfigError, match=match) as exc:
        rotcyl.range(rotcyl.preset("pneumobil", TINY), **kwargs)
    assert "\n" not in str(exc.value)


def test_range_needs_a_tank_and_a_vehicle() -> None:
    with pytest.raises(ConfigError, match=r"needs a \[tank\] section"):
        rotcyl.range(rotcyl.preset("shop-air"), speed=5.0)
    no_vehicle = rotcyl.preset("pneumobil").model_copy(update={"vehicle": None})
    with pytest.raises(ConfigError, match=r"^range\(\) needs a \[vehicle\] section"):
        rotcyl.range(no_vehicle, speed=5.0)


@pytest.mark.slow
def test_command_line_writes_the_folder_and_prints_one_line(tmp_path, capsys) -> None:
    out = tmp_path / "range"
    argv = [
        "pneumobil",
        "--speed",
        str(SPEED),
        "--method",
        "full",
        "--out",
        str(out),
        "--no-figures",
        "--no-progress",
        "--output-dt",
        "0.01",
        *(item for s in TINY for item in ("--set", s)),
    ]
    assert main(["range", *argv]) == 0
    printed = capsys.readouterr().out
    assert printed.count("\n") == 1 and printed.startswith("range (full): ")
    assert (out / "range.csv").exists() and not (out / "figures" / "range.png").exists()
    summary = json.loads((out / "summary.json").read_text())
    assert summary["stop"] == "pressure"


def test_command_line_errors_name_the_flag(tmp_path, capsys) -> None:
    assert main(["range", "pneumobil", "--speed", "-2", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert "--speed -2.0 is invalid" in err and err.count("\n") == 1
    assert not (tmp_path / "o").exists()  # a failed run leaves no folder behind
    argv = ["range", "pneumobil", "--speed", "5", "--profile", "a.csv", "--out", "x"]
    assert main(argv) == 2
    assert "--profile and --speed are both given" in capsys.readouterr().err
