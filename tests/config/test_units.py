"""Quantities with units in a config: parsed with pint, checked against the key, stored in SI.

Oracles: the SI values are written out by hand from the unit definitions (1 bar = 1e5 Pa,
1 rpm = 2 pi / 60 rad/s, 0 degC = 273.15 K, 1 deg = pi / 180 rad, 1 mm = 1e-3 m), and a run
configured with ``"6 bar"`` is compared bit for bit with the run configured with ``6e5``.
"""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

import rotcyl
from helpers import run, write_config
from rotcyl.config.keys import key_docs, unit_for
from rotcyl.config.units import _pint_unit, registry, toml_in_units


@pytest.mark.parametrize(
    ("key", "text", "si"),
    [
        ("pneumatics.supply_pressure", "6 bar", 6.0e5),
        ("pneumatics.supply_pressure", "600 kPa", 6.0e5),
        ("pneumatics.supply_pressure", "0.6 MPa", 6.0e5),
        ("initial.omega_block", "1500 rpm", 1500.0 * 2.0 * math.pi / 60.0),
        ("geometry.bore", "32 mm", 0.032),
        ("geometry.bore", "3.2 cm", 0.032),
        ("pneumatics.supply_temperature", "20 degC", 293.15),
        ("pneumatics.admission_end", "90 deg", math.pi / 2.0),
        ("pneumatics.dead_volume", "3 cm^3", 3.0e-6),
        ("mass.piston_mass", "250 g", 0.25),
        ("transmission.gear_ratio", "50 %", 0.5),
    ],
)
def test_a_quantity_is_stored_in_si(key: str, text: str, si: float) -> None:
    value = rotcyl.preset("shop-air").with_values({key: text})
    section, name = key.split(".")
    # one multiplication by the unit's factor: within a rounding of the exact SI value
    assert getattr(getattr(value, section), name) == pytest.approx(si, rel=4e-16, abs=0)


def test_six_bar_is_six_e5_bit_for_bit(tmp_path) -> None:
    """The issue's check: ``supply_pressure = "6 bar"`` runs exactly as ``6e5``."""
    base = '\n[simulation]\nt_end = 0.05\n[pneumatics]\nsupply_pressure = {}\n'
    with_unit = tmp_path / "unit.toml"
    with_unit.write_text('preset = "shop-air"\n' + base.format('"6 bar"'), encoding="utf-8")
    plain = tmp_path / "plain.toml"
    plain.write_text('preset = "shop-air"\n' + base.format("6e5"), encoding="utf-8")
    a, b = rotcyl.load_config(with_unit), rotcyl.load_config(plain)
    assert a == b and a.pneumatics.supply_pressure == 6e5
    ra, rb = rotcyl.simulate(a), rotcyl.simulate(b)
    for column in ("omega_block", "p1", "p2", "mass_supply"):
        np.testing.assert_array_equal(ra[column], rb[column])


def test_set_takes_a_quantity(capsys, tmp_path) -> None:
    out = tmp_path / "out"
    code, _, err = run(
        capsys, "simulate", "paper", "--out", str(out), "--no-figures",
        "--set", "simulation.t_end=0.05", "--set", "initial.omega_block=300 rpm",
    )
    assert code == 0, err
    saved = tomllib.loads((out / "config.toml").read_text(encoding="utf-8"))
    assert saved["initial"]["omega_block"] == pytest.approx(10.0 * math.pi, rel=4e-16)


@pytest.mark.parametrize(
    ("item", "words"),
    [
        ("pneumatics.supply_pressure=32 mm", ["pneumatics.supply_pressure", "'32 mm'", "a pressure in Pa"]),
        ("geometry.bore=6 bar", ["geometry.bore", "a length in m"]),
        ("initial.omega_block=3 Hz", ["initial.omega_block", "an angular velocity in rad/s"]),
        ("initial.phi_block=0.5 m", ["initial.phi_block", "an angle in rad"]),
        ("transmission.gear_ratio=90 deg", ["transmission.gear_ratio", "expected a number [-]"]),
        ("geometry.bore=32 parsecs per fortnight squared", ["geometry.bore"]),
    ],
)
def test_a_wrong_dimension_is_one_line_exit_2(capsys, tmp_path, item: str, words: list[str]) -> None:
    code, out, err = run(capsys, "simulate", "shop-air", "--out", str(tmp_path / "o"), "--set", item)
    assert code == 2 and out == ""
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    for word in words:
        assert word in err, err
    assert not (tmp_path / "o").exists()


def test_a_wrong_dimension_in_a_file_names_the_key(capsys, tmp_path) -> None:
    path = write_config(tmp_path, 'preset = "shop-air"\n[pneumatics]\nsupply_pressure = "7 mm"\n')
    code, _, err = run(capsys, "simulate", str(path), "--out", str(tmp_path / "o"))
    assert code == 2
    assert "pneumatics.supply_pressure = '7 mm' has the wrong dimension" in err


def test_a_plain_number_stays_si_and_a_unitless_string_is_refused() -> None:
    assert rotcyl.preset("paper").with_values({"geometry.bore": 0.5}).geometry.bore == 0.5
    with pytest.raises(rotcyl.ConfigError, match="geometry.bore has the wrong type"):
        rotcyl.preset("paper").with_values({"geometry.bore": "0.5"})
    with pytest.raises(rotcyl.ConfigError, match="out of range"):
        rotcyl.preset("paper").with_values({"geometry.bore": "20 m"})


def test_every_number_key_has_a_unit_pint_reads() -> None:
    """Each key's unit comes from its section's docstring, and pint knows it (or it is [-])."""
    ureg = registry()
    numbers = [d for d in key_docs().values() if d.kind in ("number", "integer")]
    assert len(numbers) > 100
    docs = key_docs()
    for doc in numbers:
        assert doc.unit, doc.key
        # a unit that follows a choice of its section: every combination of the choices
        words = sorted({w for w in docs if w.startswith(f"{doc.section}.")
                        and f"{w.split('.')[1]} unit" in doc.unit})
        combos: list[dict[str, str]] = [{}]
        for word in words:
            combos = [{**c, word.split(".")[1]: v} for c in combos for v, _ in docs[word].choice_units]
            assert docs[word].choice_units, word
        for values in combos:
            unit = unit_for(doc, values)
            assert unit, (doc.key, values)
            quantity = ureg.Quantity(1.0, _pint_unit(unit))
            # an SI unit: its value in base units is 1 (h, the bearing life, is the exception)
            factor = quantity.to_base_units().magnitude
            assert factor == pytest.approx(3600.0 if unit == "h" else 1.0), (doc.key, values)


#: The pneumobil preset with a [control] whose units follow its actuator and measure.
CONTROL = {
    "control.actuator": "supply_pressure",
    "control.measure": "vehicle_speed",
    "control.proportional_gain": 1.37e6,
    "control.integral_gain": 6.9e5,
    "control.actuator_min": 1.5e5,
    "control.actuator_max": 6.0e5,
}


@pytest.mark.parametrize(
    ("changes", "key", "si"),
    [
        ({"control.speed": "20 km/h"}, "speed", 20.0 / 3.6),
        ({"control.speed": 5.0, "control.actuator_min": "1.5 bar"}, "actuator_min", 1.5e5),
        # K_p in bar per (km/h): 1 bar / (1/3.6 m/s) = 3.6e5 Pa s/m
        ({"control.speed": 5.0, "control.proportional_gain": "1 bar/(km/h)"},
         "proportional_gain", 3.6e5),
        ({"control.speed": 5.0, "control.integral_gain": "2 bar/m"}, "integral_gain", 2.0e5),
    ],
)
def test_a_unit_that_follows_the_controls_choices(changes, key, si) -> None:
    cfg = rotcyl.preset("pneumobil").with_values({**CONTROL, **changes})
    assert getattr(cfg.control, key) == pytest.approx(si, rel=1e-15)


def test_a_unit_that_follows_a_choice_checks_that_choice() -> None:
    block = {**CONTROL, "control.measure": "block_speed"}
    cfg = rotcyl.preset("pneumobil").with_values({**block, "control.speed": "600 rpm"})
    assert cfg.control.speed == pytest.approx(600.0 * 2.0 * math.pi / 60.0, rel=1e-15)
    with pytest.raises(rotcyl.ConfigError, match=r"control.speed = '20 km/h' has the wrong "
                       r"dimension: expected an angular velocity in rad/s"):
        rotcyl.preset("pneumobil").with_values({**block, "control.speed": "20 km/h"})
    torque = {**CONTROL, "control.actuator": "drive_torque", "control.speed": 5.0}
    with pytest.raises(rotcyl.ConfigError, match=r"control.actuator_min = '1.5 bar' has the "
                       r"wrong dimension: expected a torque in N m"):
        rotcyl.preset("pneumobil").with_values({**torque, "control.actuator_min": "1.5 bar"})


@pytest.mark.parametrize("preset", ["shop-air", "pneumobil", "steel", "tribo-steel"])
def test_show_config_units_reads_back_to_the_same_config(preset: str) -> None:
    text = rotcyl.config.parameters.preset_text(preset)
    shown = toml_in_units(text, ["bar", "mm", "rpm", "degC", "deg", "g", "cm^3"])
    assert '"' in shown and shown != text
    again = rotcyl.config.parameters.build_config(tomllib.loads(shown))
    original = rotcyl.preset(preset)
    a, b = again.to_dict(), original.to_dict()
    for section, values in b.items():
        if section == "preset":
            continue  # the text of a preset does not name itself
        if not isinstance(values, dict):
            assert a[section] == values
            continue
        for key, value in values.items():
            if isinstance(value, float):
                # 15 significant digits written: within 1e-14 of the value
                assert a[section][key] == pytest.approx(value, rel=1e-14, abs=1e-300), key
            else:
                assert a[section][key] == value, key


def test_show_config_units_on_the_command_line(capsys) -> None:
    code, out, _ = run(capsys, "show-config", "shop-air", "--units", "bar,mm,rpm")
    assert code == 0
    assert 'bore = "32 mm"' in out and 'omega_block = "0 rpm"' in out
    assert "# [m] paper preset value" in out  # comments are kept
    code, out, err = run(capsys, "show-config", "shop-air", "--units", "furlongs2")
    assert code == 2 and "unit 'furlongs2' is unknown" in err


def test_show_config_units_writes_the_controls_values_in_their_choices_units() -> None:
    """A [control] in bar and km/h (its units follow actuator and measure) reads back."""
    text = rotcyl.config.parameters.preset_text("pneumobil") + (
        '\n[control]\nactuator = "supply_pressure"\nspeed = 5.0\nproportional_gain = 1.37e6\n'
        "integral_gain = 6.9e5\nactuator_min = 1.5e5\nactuator_max = 6.0e5\n"
    )
    shown = toml_in_units(text, ["bar", "km/h"])
    control = tomllib.loads(shown)["control"]
    assert control["actuator_min"] == "1.5 bar" and control["actuator_max"] == "6 bar"
    assert control["speed"] == "18 km / h"  # 5 m/s = 18 km/h
    assert control["proportional_gain"] == 1.37e6  # no unit given fits Pa/(m/s): SI kept
    again = rotcyl.config.parameters.build_config(tomllib.loads(shown))
    assert again.control.speed == pytest.approx(5.0, rel=1e-14)
    assert again.control.actuator_min == pytest.approx(1.5e5, rel=1e-14)
