"""Each record kind's prediction against an independent route to the same quantity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from identify_helpers import write_csv
from rotcyl.studies.identify.records import read_record
from rotcyl.studies.identify.residuals import predict, record_model

J = 8.2528125  # the paper mechanism's reduced inertia (test_identify_statistics)


def test_non_uniform_times_are_read_off_by_the_spline(tmp_path) -> None:
    """Times that are no grid: the run sampled 8 times finer and a cubic spline; against
    the closed form ω0 exp(-b t / J) of the paper mechanism with a viscous block damper.
    The spline's error (h = 3 ms, h^4 ω'''' / 384 ~ 1e-13) stays below the solver's 1e-10."""
    cfg = rotcyl.preset("paper", ["damping.block=2", "simulation.t_end=3"])
    k = np.arange(41)
    t = 0.07 * k + 0.02 * np.sin(k) ** 2
    omega = 20.0 * np.exp(-2.0 * t / J)
    path = write_csv(
        tmp_path / "odd.csv", {"t [s]": t, "omega_block [rad/s]": omega}, {"kind": "timeseries"}
    )
    model = record_model(cfg, read_record(path))
    assert not model.exact
    assert np.max(np.abs(predict(model, {}) - omega)) < 1e-8
    ident = rotcyl.identify(cfg.with_values({"damping.block": 1.4}), [path], ["damping.block"])
    assert ident.values["damping.block"] == pytest.approx(2.0, rel=1e-6)


def test_a_coastdown_drops_the_air_drive(tmp_path) -> None:
    """A coast-down on a compressed-air config is the mechanism alone (the air is off):
    the shop-air engine's block damper and its 2 N m load, from 50 rad/s."""
    cfg = rotcyl.preset("shop-air", ["simulation.t_end=0.5", "simulation.output_dt=0.01"])
    mech = rotcyl.preset(
        "shop-air", ["simulation.t_end=0.5", "simulation.output_dt=0.01", "initial.omega_block=50"]
    )
    run = rotcyl.simulate(_mechanism(mech))
    path = write_csv(
        tmp_path / "coast.csv",
        {"t [s]": run["t"], "omega [rad/s]": run["omega_block"]},
        {"kind": "coastdown"},
    )
    model = record_model(cfg, read_record(path))
    assert model.config.pneumatics is None
    assert np.max(np.abs(predict(model, {}) - run["omega_block"])) < 1e-6 * 50.0


def _mechanism(config):
    from rotcyl.config.parameters import build_config

    data = config.to_dict()
    data.pop("pneumatics")
    data.pop("preset", None)
    return build_config(data)


def test_torque_speed_against_the_operating_map(tmp_path) -> None:
    """The steady points of a torque-speed record against the map's (its own point
    solver, converged to 1e-4 between revolutions)."""
    cfg = rotcyl.preset("shop-air")
    speeds = [60.0, 120.0]
    grid = rotcyl.operating_map(cfg, speeds, [6.0e5], workers=1).to_pandas()
    torque = grid["mean_torque_nm"].to_numpy()
    flow = grid["air_mass_per_cycle_kg"].to_numpy() * np.array(speeds) / (2 * math.pi)
    path = write_csv(
        tmp_path / "brake.csv",
        {"speed [rad/s]": speeds, "torque [N m]": torque, "air_flow [kg/s]": flow},
        {"kind": "torque_speed", "pneumatics.supply_pressure": 6.0e5},
    )
    model = record_model(cfg, read_record(path))
    predicted = predict(model, {})
    # the map stops when a revolution changes the work by < 1e-4; the cycle converges
    # geometrically (about tenfold a revolution), so it sits within ~1e-5 of the periodic
    # state that identify reaches to 1e-6 (measured: 1e-6)
    assert predicted[:2] == pytest.approx(torque, rel=1e-5)
    assert predicted[2:] == pytest.approx(flow, rel=1e-5)


def test_indicator_against_pv_compare(tmp_path) -> None:
    """An indicator record's prediction is pv-compare's simulated pressure at its angles."""
    cfg = rotcyl.preset("shop-air")
    angle = np.arange(0.0, 360.0, 7.5)
    p = 1.0e5 + 4.0e5 * np.exp(-(((angle - 60.0) / 50.0) ** 2))
    path = write_csv(
        tmp_path / "ind.csv",
        {"angle [deg]": angle, "pressure [Pa]": p},
        {"kind": "indicator", "speed": 100.0, "chamber": 2},
    )
    model = record_model(cfg, read_record(path))
    compared = rotcyl.pv_compare(cfg, path, speed=100.0, chamber=2)
    # pv-compare converges its cycle to 1e-4 between revolutions, identify to 1e-6: as
    # above, within ~1e-5 (measured: 1.4e-6)
    assert predict(model, {}) == pytest.approx(compared.p_simulated_at_measured, rel=1e-5)
