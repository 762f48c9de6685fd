"""The elastic model on the command line and in the configuration: simulate, modes, derive,
the [stiffness] section with inf, one-line errors."""

from __future__ import annotations

import json
import math
import tomllib

import pytest

from helpers import run
from helpers import write_config as write
from rotcyl.config.parameters import build_config, preset_config, preset_text, to_toml
from rotcyl.errors import ConfigError
from rotcyl.output.writers import read_timeseries
from rotcyl.results import BASE_COLUMNS


def test_stiffness_defaults_inf_and_round_trips():
    c = preset_config("paper")
    assert c.stiffness.finite() == () and math.isinf(c.stiffness.rod)
    assert c.damping.rod == 0.0 and c.initial.springs == "quasi_static"
    assert c.to_dict()["stiffness"] == {k: "inf" for k in ("rod", "output1_shaft", "output2_shaft")}
    e = preset_config("paper", ["stiffness.rod=2e8", "stiffness.output2_shaft=inf"])
    text = to_toml(e)
    assert "output2_shaft = inf" in text and "rod = 200000000.0" in text
    assert build_config(tomllib.loads(text)) == e
    steel = build_config(tomllib.loads(preset_text("steel")))
    assert steel.stiffness.finite() == ("output1_shaft", "output2_shaft", "rod")
    assert steel.simulation.model == "elastic"


@pytest.mark.parametrize(
    ("overrides", "needles"),
    [
        (["stiffness.rod=nan"], ["stiffness.rod", "inf (rigid)"]),
        (["stiffness.rod=-inf"], ["stiffness.rod", "> 0.0"]),
        (["stiffness.output1_shaft=0"], ["stiffness.output1_shaft", "out of range"]),
        (["stiffness.rod=1e6", "mass.piston_mass=0"], ["mass.piston_mass", "stiffness.rod"]),
        (["damping.rod=-1"], ["damping.rod", ">= 0.0"]),
        (["stiffness.rood=1"], ["did you mean", "stiffness.rod"]),
        (["simulation.elastic_method=Euler"], ["simulation.elastic_method", "auto"]),
        (['initial.springs="loose"'], ["initial.springs", "quasi_static"]),
    ],
)
def test_bad_elastic_config_is_one_line(overrides, needles):
    with pytest.raises(ConfigError) as info:
        preset_config("paper", overrides)
    message = str(info.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, (needle, message)


@pytest.mark.slow
def test_simulate_elastic_writes_the_contract(tmp_path, capsys):
    cfg = write(tmp_path, 'preset = "steel"\n[simulation]\nt_end = 0.25\n')
    code, out, _ = run(capsys, "simulate", str(cfg), "--out", str(tmp_path / "run"))
    assert code == 0, out
    ts = read_timeseries(tmp_path / "run" / "timeseries.csv")
    assert list(ts)[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
    for extra in ("rod_force", "torque_out1_shaft", "twist_out2_shaft", "energy_elastic"):
        assert extra in ts
    summary = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert summary["model"] == "elastic"
    assert summary["solver"]["method"] == "Radau" and "stiff" in summary["solver"]["reason"]
    assert summary["energy_balance_residual"] < 1e-10
    assert summary["parameters"]["stiffness"]["rod"] == 4.75e8
    assert (tmp_path / "run" / "figures" / "energy.png").is_file()


@pytest.mark.slow
def test_modes_command(tmp_path, capsys):
    cfg = write(tmp_path, 'preset = "steel"\n')
    out_dir = tmp_path / "modes"
    code, out, _ = run(capsys, "modes", str(cfg), "--out", str(out_dir), "--speeds", "0:150:31")
    assert code == 0, out
    for name in ("modes.csv", "modes.json", "campbell.csv", "critical_speeds.csv"):
        assert (out_dir / name).is_file(), name
    for fig in ("mode_shapes.png", "campbell.png"):
        assert (out_dir / "figures" / fig).is_file()
    doc = json.loads((out_dir / "modes.json").read_text())
    assert [m["spring"] for m in doc["modes"]] == ["output2_shaft", "output1_shaft", "rod"]
    assert doc["modes"][2]["frequency_hz"] == pytest.approx(3468.7, rel=1e-3)
    assert {(c["spring"], c["order"]) for c in doc["critical_speeds"]} >= {
        ("output1_shaft", 1),
        ("output1_shaft", 2),
        ("output2_shaft", 1),
        ("output2_shaft", 2),
    }
    assert len(doc["campbell"]["speeds_rad_s"]) == 31
    header = (out_dir / "campbell.csv").read_text().splitlines()[0]
    assert header.startswith("speed_rad_s,speed_rpm,output1_shaft_hz")


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--speeds", "0:10"], "--speeds"),
        (["--speeds", "5:1:10"], "--speeds"),
        (
            [
                "--set",
                "stiffness.rod=inf",
                "--set",
                "stiffness.output1_shaft=inf",
                "--set",
                "stiffness.output2_shaft=inf",
            ],
            "no elastic mode",
        ),
    ],
)
def test_modes_user_errors_exit_2_nothing_written(tmp_path, capsys, args, needle):
    cfg = write(tmp_path, 'preset = "steel"\n')
    code, _, err = run(capsys, "modes", str(cfg), "--out", str(tmp_path / "m"), *args)
    assert code == 2 and needle in err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert not (tmp_path / "m").exists()


def test_derive_elastic_prints_matrices_and_mapping(capsys):
    code, out, _ = run(capsys, "derive", "--model", "elastic")
    assert code == 0
    for needle in ("M =", "B =", "K =", "F =", "C =", "dq =", "phi1", "k1", "x1", "theta1"):
        assert needle in out, needle
    code, out, _ = run(capsys, "derive", "--model", "elastic", "--latex")
    assert code == 0 and "\\ddot{q}" in out
    code, out, _ = run(capsys, "derive")
    assert code == 0 and "J = " in out  # the rigid default is unchanged
