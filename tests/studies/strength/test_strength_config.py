"""The [parts] section: bad input is one line naming the key; without it nothing changes."""

from __future__ import annotations

import json
import tomllib

import pytest

import rotcyl
from rotcyl.config.parameters import build_config, load_config, preset_config, to_toml

EXAMPLE = "docs/examples/strength-shop-air.toml"


@pytest.mark.parametrize(
    "override, words",
    [
        ("parts.rod_diameter=-0.01", "parts.rod_diameter = -0.01 is out of range"),
        ("parts.pin_diameter='eight'", "parts.pin_diameter has the wrong type"),
        ("parts.pin_diameter='8 kg'", "parts.pin_diameter = '8 kg' has the wrong dimension"),
        ("parts.crank_bearing_dynamic_rating=true", "parts.crank_bearing_dynamic_rating has the wrong type"),
        ("parts.rod_material='unobtainium'", "parts.rod_material = 'unobtainium' is unknown"),
        ("parts.block_bearing_width=0.01", "parts.block_bearing_width is invalid with parts.block_bearing = 'rolling'"),
        ("parts.rod_length=0.02", "parts.rod_length = 0.02 is too short"),
        ("parts.rod_bore=0.02", "parts.rod_bore = 0.02 is invalid"),
        ("parts.rod_fixity='glued'", "parts.rod_fixity = 'glued' is invalid"),
        ("parts.criterion='morrow'", "parts.criterion = 'morrow' is invalid"),
        ("parts.rod_lenght=0.1", "unknown key parts.rod_lenght; did you mean 'parts.rod_length'?"),
    ],
)
def test_bad_parts_are_one_line_naming_the_key(override: str, words: str) -> None:
    with pytest.raises(rotcyl.ConfigError) as err:
        load_config(EXAMPLE, [override])
    text = str(err.value)
    assert words in text, text
    assert "\n" not in text


def test_a_bearing_without_its_rating_is_refused() -> None:
    with pytest.raises(rotcyl.ConfigError, match="missing key parts.block_bearing_dynamic_rating: "
                       "a rolling bearing needs its dynamic load rating C"):
        preset_config("paper", ["parts.block_bearing='rolling'"])
    with pytest.raises(rotcyl.ConfigError, match="missing key parts.crank_bearing_max_pv"):
        preset_config("paper", [
            "parts.crank_bearing='plain'", "parts.crank_bearing_width=0.01",
            "parts.crank_bearing_diameter=0.015", "parts.crank_bearing_max_pressure=1e7",
            "parts.crank_bearing_max_speed=2",
        ])


def test_a_group_needs_its_required_keys_and_from_parts_needs_the_parts() -> None:
    with pytest.raises(rotcyl.ConfigError, match="missing key parts.pin_overhang: the pin is given"):
        preset_config("paper", ["parts.pin_diameter=0.008", "parts.material='steel-C45'"])
    with pytest.raises(rotcyl.ConfigError, match="mass.from_parts = true needs a \\[parts\\] section"):
        preset_config("paper", ["mass.from_parts=true"])
    doc = tomllib.loads(open(EXAMPLE).read())
    doc["parts"] = {"material": "steel-C45", "rod_diameter": 0.01, "rod_length": 0.16,
                    "piston_length": 0.012}  # from_parts = true, but no stones
    with pytest.raises(rotcyl.ConfigError, match="needs the stone in \\[parts\\]: missing key "
                       "parts.stone_length"):
        build_config(doc)


def test_without_parts_the_config_reads_and_writes_as_before() -> None:
    for name in rotcyl.preset_names():
        cfg = preset_config(name)
        data = cfg.to_dict()
        assert "parts" not in data and "from_parts" not in data["mass"]
        text = to_toml(cfg)
        assert "parts" not in text and "from_parts" not in text
        assert build_config(tomllib.loads(text)) == cfg


def test_a_config_with_parts_round_trips_through_its_toml() -> None:
    doc = tomllib.loads(open(EXAMPLE).read())
    doc["parts"]["materials"] = {"lab-alloy": {
        "density": 2800.0, "youngs_modulus": 7.0e10, "poisson_ratio": 0.33,
        "yield_strength": 4.0e8, "ultimate_strength": 4.8e8, "endurance_limit": 1.4e8,
        "endurance_cycles": 5e8, "sources": {"density": 'lab "report" 7'}}}
    doc["parts"]["rod_material"] = "lab-alloy"
    cfg = build_config(doc)
    again = build_config(tomllib.loads(to_toml(cfg)))
    assert again == cfg and hash(again) == hash(cfg)
    assert again.parts.material_of("rod")[1].density == 2800.0
    assert again.mass.piston_mass == cfg.mass.piston_mass  # derived again, the same
    json.dumps(cfg.to_dict())  # summary.json can hold it


def test_user_material_errors_name_the_key() -> None:
    doc = tomllib.loads(open(EXAMPLE).read())
    doc["parts"]["materials"] = {"steel-C45": {
        "density": 1.0, "youngs_modulus": 1.0, "poisson_ratio": 0.3, "yield_strength": 1.0,
        "ultimate_strength": 2.0}}
    with pytest.raises(rotcyl.ConfigError, match="parts.materials.steel-C45 reuses a shipped"):
        build_config(doc)
    doc["parts"]["materials"] = {"soft": {
        "density": 1000.0, "youngs_modulus": 1e9, "poisson_ratio": 0.3, "yield_strength": 3e6,
        "ultimate_strength": 2e6}}
    with pytest.raises(rotcyl.ConfigError, match="yield_strength = 3e\\+06 Pa exceeds"):
        build_config(doc)


def test_a_part_dimension_with_its_unit_is_the_number_in_si() -> None:
    # "8 mm" is read by the one quantity reader of every number key: 0.008 m, bit for bit
    with_unit = load_config(EXAMPLE, ["parts.pin_diameter='8 mm'"])
    plain = load_config(EXAMPLE, ["parts.pin_diameter=0.008"])
    assert with_unit.parts.pin_diameter == plain.parts.pin_diameter == 0.008
