"""Static starting torque: closed form inside the windows, agreement with a held start, CLI."""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from helpers import run
from rotcyl.air.shop_air import shop_air
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.studies.starting.study import start_bands, static_torque

SHOP_AIR = "src/rotcyl/presets/shop-air.toml"


def test_torque_inside_the_windows_is_the_closed_form() -> None:
    """Chamber 1 fully on supply, chamber 2 fully on exhaust: (p_s - p_a) 2 r A sin(phi)."""
    config, pn = shop_air()
    # shop-air: admission 0-120 deg, exhaust 170-350 deg, 10 deg ramps; at 30-90 deg
    # chamber 1 is at 30-90 deg of its admission and chamber 2 at 210-270 deg of its exhaust
    phi = np.radians([30.0, 45.0, 60.0, 90.0])
    area = math.pi * config.geometry.bore**2 / 4.0
    lever = 2.0 * config.geometry.crank_radius * area * np.sin(phi)
    for p_s in (3.0e5, 6.0e5, 1.0e6):
        st = static_torque(config, phi, supply_pressure=p_s)
        np.testing.assert_allclose(st["torque"], (p_s - pn.ambient_pressure) * lever, rtol=1e-14)
        # half a turn later the roles swap and the torque repeats (sin and p1 - p2 flip)
        st2 = static_torque(config, phi + math.pi, supply_pressure=p_s)
        np.testing.assert_allclose(st2["torque"], st["torque"], rtol=1e-12)


def test_start_bands_by_hand() -> None:
    phi = np.linspace(0.0, 2.0 * math.pi, 8, endpoint=False)
    step = phi[1]
    starts = np.array([0, 1, 1, 0, 0, 1, 1, 0], dtype=bool)  # a band wraps through 2 pi
    bands = start_bands(phi, starts)
    np.testing.assert_allclose(np.ravel(bands), np.array([3, 5, 7, 9]) * step, rtol=1e-15)
    assert start_bands(phi, np.ones(8, dtype=bool)) == []
    assert start_bands(phi, np.zeros(8, dtype=bool)) == [(0.0, 2.0 * math.pi)]


@pytest.mark.parametrize(("angle_deg", "starts"), [(50.0, True), (150.0, False)])
def test_static_prediction_matches_a_held_start(angle_deg: float, starts: bool) -> None:
    """The dynamic start (shaft held while the chambers fill) releases exactly where the
    static torque beats the load: at 150 deg chamber 1 is past cut-off and shut, chamber
    2 exhausting, so the air has nothing to push with."""
    config, _ = shop_air([f"initial.phi_block={math.radians(angle_deg)}"])
    res = simulate_pneumatic(config, t_end=0.03)
    assert res.solver["stalled"] is (not starts)
    if starts:
        assert res["omega_block"][-1] > 0.0


def test_cli_writes_the_starting_torque(capsys, tmp_path) -> None:
    out = tmp_path / "st"
    code, stdout, _ = run(capsys, "starting-torque", SHOP_AIR, "--out", str(out), "--points", "360")
    assert code == 0 and "static starting torque" in stdout
    doc = json.loads((out / "summary.json").read_text())
    with open(out / "starting_torque.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 360
    assert (out / "figures" / "starting_torque.png").stat().st_size > 0
    # the dead centres give no torque; the peak is the closed form near 90 deg
    torque = np.array([float(r["torque_nm"]) for r in rows])
    assert torque[0] == 0.0 and torque[180] == pytest.approx(0.0, abs=1e-12)
    config, pn = shop_air()
    area = math.pi * config.geometry.bore**2 / 4.0
    peak = (pn.supply_pressure - pn.ambient_pressure) * 2.0 * config.geometry.crank_radius * area
    assert doc["max_torque"] == pytest.approx(peak, rel=1e-12)
    assert 0.0 < doc["start_fraction"] < 1.0 and doc["no_start_bands_deg"]


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--pressure", "9e4"], "--pressure 90000"),
        (["--points", "3"], "--points"),
        (["--closed", "vacuum"], "--closed"),
    ],
)
def test_cli_refuses_bad_arguments(capsys, tmp_path, args: list[str], needle: str) -> None:
    out = tmp_path / "st"
    try:
        code, _, err = run(capsys, "starting-torque", SHOP_AIR, "--out", str(out), *args)
    except SystemExit as exc:  # argparse refuses it before the command runs
        code, err = exc.code, capsys.readouterr().err
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_needs_pneumatics(capsys, tmp_path) -> None:
    out = tmp_path / "st"
    code, _, err = run(
        capsys, "starting-torque", "src/rotcyl/presets/paper.toml", "--out", str(out)
    )
    assert code == 2 and "[pneumatics]" in err and not out.exists()


def test_cycle_commands_refuse_a_non_rigid_model(capsys, tmp_path) -> None:
    """map, flywheel and tank analyse the cycle on the rigid model: an elastic config is
    refused naming simulation.model, not silently run rigid."""
    cfg = tmp_path / "c.toml"
    cfg.write_text(
        'preset = "shop-air"\n[simulation]\nmodel = "elastic"\n[stiffness]\nrod = 4.75e8\n',
        encoding="utf-8",
    )
    for argv in (
        ["map", "--speeds", "50:60:2", "--pressures", "6e5:6e5:1"],
        ["flywheel", "--cs", "0.01"],
    ):
        out = tmp_path / argv[0]
        code, _, err = run(capsys, argv[0], str(cfg), "--out", str(out), *argv[1:])
        assert code == 2 and "simulation.model" in err and err.count("\n") == 1
        assert not out.exists()
    # the static torque has no dynamics: any model
    code, _, _ = run(capsys, "starting-torque", str(cfg), "--out", str(tmp_path / "st"))
    assert code == 0
