"""The compressed-air drive from the command line: [pneumatics], [tank], the shop-air preset."""

from __future__ import annotations

import json
import math
import tomllib

import pytest

from helpers import run, write_config
from rotcyl.cli import main
from rotcyl.config.parameters import build_config, preset_config, to_toml
from rotcyl.errors import ConfigError
from rotcyl.output.writers import read_timeseries
from rotcyl.results import BASE_COLUMNS

PNEUMATIC_COLUMNS = (
    "p1",
    "p2",
    "T1",
    "T2",
    "V1",
    "V2",
    "mdot_supply1",
    "mdot_supply2",
    "mdot_exhaust1",
    "mdot_exhaust2",
    "torque_pneumatic",
)

TANK = (
    "[tank]\nvolume = 0.01\ninitial_pressure = 2.0e7\n"
    "regulator_pressure = 6.0e5\nminimum_pressure = 6.0e5\n"
)


@pytest.fixture(scope="module")
def shop_run(tmp_path_factory):
    """One short shop-air start-up from rest, past its first full revolution."""
    folder = tmp_path_factory.mktemp("shop")
    cfg = write_config(folder, 'preset = "shop-air"\n[simulation]\nt_end = 0.4\n')
    code = main(["simulate", str(cfg), "--out", str(folder / "run")])
    assert code == 0
    return folder / "run"


@pytest.mark.slow
def test_simulate_writes_contract_and_pneumatic_columns(shop_run):
    cols = read_timeseries(shop_run / "timeseries.csv")
    names = list(cols)
    assert names[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    for name in PNEUMATIC_COLUMNS:
        assert name in names[len(BASE_COLUMNS) :], name
    assert cols["t"][-1] == pytest.approx(0.4)
    assert cols["p1"].max() <= 6.0e5 * (1 + 1e-6) and cols["p1"].min() > 0.9e5
    for name in ("block_speed.png", "pv_diagram.png", "torque_angle.png", "energy.png"):
        assert (shop_run / "figures" / name).stat().st_size > 0, name


@pytest.mark.slow
def test_summary_has_cycle_metrics_and_small_residual(shop_run):
    doc = json.loads((shop_run / "summary.json").read_text())
    assert doc["model"] == "rigid-pneumatic"
    assert doc["energy_balance_residual"] < 1e-5
    assert doc["stalled"] is False and doc["solver"]["stalled"] is False
    cycle = doc["cycle"]
    assert cycle["complete"] is True
    for key in (
        "indicated_work",
        "mean_torque",
        "shaft_power",
        "air_mass",
        "free_air_consumption",
        "speed_fluctuation",
        "supply_exergy",
    ):
        assert math.isfinite(cycle[key]), key
    assert cycle["indicated_work"] > 0
    # 0.4 s after a start from rest the engine still runs up: no efficiency (issue 9)
    assert cycle["steady"] is False
    assert cycle["exergy_efficiency"] is None and cycle["isothermal_efficiency"] is None
    assert cycle["efficiency_reason"].startswith("not steady")
    assert doc["parameters"]["pneumatics"]["supply_pressure"] == 6.0e5
    assert doc["parameters"]["tank"] is None


@pytest.mark.slow
def test_stall_at_a_dead_centre_is_not_an_error(tmp_path, capsys):
    cfg = write_config(tmp_path, 'preset = "shop-air"\n[simulation]\nt_end = 0.05\n')
    code, out, _ = run(
        capsys, "simulate", str(cfg), "--out", str(tmp_path / "s"), "--set", "initial.phi_block=0"
    )
    assert code == 0 and "stalled" in out
    doc = json.loads((tmp_path / "s" / "summary.json").read_text())
    assert doc["stalled"] is True and doc["cycle"]["complete"] is False
    assert "no complete revolution" in doc["cycle"]["reason"]


@pytest.mark.parametrize(
    ("extra", "overrides", "needle"),
    [
        ("", ["pneumatics.supply_pressure=101325.0"], "pneumatics.supply_pressure"),
        ("", ["pneumatics.supply_pressure=5e4"], "pneumatics.supply_pressure"),
        ("", ["pneumatics.exhaust_start=1.5"], "pneumatics.allow_overlap"),
        ("", ["pneumatics.supply_conductance=0"], "pneumatics.supply_conductance"),
        ("", ["pneumatics.exhaust_conductance=-1e-8"], "pneumatics.exhaust_conductance"),
        ("", ["pneumatics.dead_volume=0"], "pneumatics.dead_volume"),
        ("", ["pneumatics.suply_pressure=6e5"], "pneumatics.supply_pressure"),
        ("", ["pneumatics.allow_overlap=1"], "pneumatics.allow_overlap"),
        ("", ["simulation.model='mbs'"], "simulation.model"),
        (TANK, ["tank.initial_pressure=5e5"], "tank.initial_pressure"),
        (TANK, ["tank.regulator_pressure=9e4"], "tank.regulator_pressure"),
    ],
)
def test_bad_pneumatic_input_exits_2_writing_nothing(tmp_path, capsys, extra, overrides, needle):
    cfg = write_config(tmp_path, f'preset = "shop-air"\n{extra}')
    sets = [a for item in overrides for a in ("--set", item)]
    code, out, err = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "bad"), *sets)
    assert code == 2, out
    assert err.count("\n") == 1 and needle in err and "Traceback" not in err
    assert not (tmp_path / "bad").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_tank_needs_pneumatics():
    with pytest.raises(ConfigError, match=r"\[pneumatics\]"):
        build_config(
            {"preset": "paper", "tank": tomllib.loads(TANK)["tank"]},
        )


def test_other_commands_refuse_pneumatics(tmp_path, capsys):
    cfg = write_config(tmp_path, 'preset = "shop-air"\n')
    code, _, err = run(capsys, "compare", str(cfg), "--out", str(tmp_path / "c"))
    assert code == 2 and "[pneumatics]" in err and not (tmp_path / "c").exists()


def test_presets_list_and_show_config_round_trip(capsys):
    code, out, _ = run(capsys, "presets")
    assert code == 0 and "shop-air" in out.split()
    code, out, _ = run(capsys, "show-config", "shop-air")
    assert code == 0
    shown = build_config(tomllib.loads(out))
    preset = preset_config("shop-air")
    assert shown.model_dump() | {"preset": None} == preset.model_dump() | {"preset": None}
    assert shown.pneumatics is not None and shown.pneumatics.supply_pressure == 6.0e5
    assert shown.tank is None


def test_to_toml_round_trips_present_sections_and_skips_absent():
    paper = preset_config("paper")
    text = to_toml(paper)
    assert "[pneumatics]" not in text and "[tank]" not in text
    assert build_config(tomllib.loads(text)) == paper
    with_tank = build_config({**tomllib.loads(TANK), "preset": "shop-air"})
    text = to_toml(with_tank)
    assert 'gas = "ideal"' in text and "allow_overlap = false" in text and "rod = inf" in text
    assert build_config(tomllib.loads(text)) == with_tank
    assert build_config(with_tank.to_dict()) == with_tank
    assert build_config(paper.to_dict()) == paper
