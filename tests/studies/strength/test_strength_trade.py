"""The material trade study: options, masses, friction from the materials, Pareto front."""

from __future__ import annotations

import math

import pytest

import rotcyl
from rotcyl.config.parameters import load_config
from rotcyl.studies.strength.trade import TradeOption, _pareto

SETS = "docs/examples/strength-paper-sets.toml"


@pytest.fixture(scope="module")
def study():
    return rotcyl.trade(
        load_config(SETS),
        {"rod": ["steel-42CrMo4", "aluminium-7075"], "pins": ["steel-42CrMo4", "titanium-Ti6Al4V"]},
        sets=["steel"],
    )


def test_every_combination_is_an_option(study) -> None:
    labels = [o.label for o in study.options]
    assert labels == [
        "steel",
        "rod=steel-42CrMo4,pins=steel-42CrMo4",
        "rod=steel-42CrMo4,pins=titanium-Ti6Al4V",
        "rod=aluminium-7075,pins=steel-42CrMo4",
        "rod=aluminium-7075,pins=titanium-Ti6Al4V",
    ]


def test_the_moving_mass_follows_the_rod_material(study) -> None:
    by = {o.label: o for o in study.options}
    steel = by["rod=steel-42CrMo4,pins=steel-42CrMo4"]
    alu = by["rod=aluminium-7075,pins=steel-42CrMo4"]
    rod_volume = math.pi * 0.005**2 * 0.128  # the free rod of the example
    assert steel.moving_mass - alu.moving_mass == pytest.approx((7850 - 2810) * rod_volume, rel=1e-12)
    assert alu.reduced_inertia < steel.reduced_inertia
    # the pins do not move with the piston unit; only the friction pairs would change
    ti = by["rod=steel-42CrMo4,pins=titanium-Ti6Al4V"]
    assert ti.moving_mass == steel.moving_mass


def test_the_set_steel_matches_its_combination(study) -> None:
    by = {o.label: o for o in study.options}
    cfg = load_config(SETS)  # C45 stones in a C45 plate, C45 pistons: the steel set's surfaces
    plain = by["rod=steel-42CrMo4,pins=steel-42CrMo4"]
    assert by["steel"].friction_guide == plain.friction_guide == cfg.friction.guide == 0.04
    assert by["steel"].friction_pin == plain.friction_pin == cfg.friction.pin == 0.08
    assert by["steel"].min_safety_factor == pytest.approx(plain.min_safety_factor, rel=1e-12)


def test_pareto_front_by_hand() -> None:
    def option(label: str, mass: float, factor: float, eff: float | None, life: float) -> TradeOption:
        return TradeOption(label, {}, mass, 0.0, eff, 0.0, 0.0, 1.0, factor, "", "", life, "")

    options = [
        option("a", 1.0, 2.0, 0.9, 100.0),
        option("b", 1.0, 1.5, 0.9, 100.0),  # dominated by a
        option("c", 0.8, 1.0, 0.8, 50.0),  # lighter: on the front
        option("d", 1.2, 2.0, 0.95, 100.0),  # more efficient: on the front
        option("e", 1.0, 2.0, None, 100.0),  # no efficiency: dominated by a
    ]
    assert _pareto(options) == [True, False, True, True, False]


def test_unknown_names_are_refused() -> None:
    cfg = load_config(SETS)
    with pytest.raises(rotcyl.ConfigError, match="materials part 'shaft' is unknown"):
        rotcyl.trade(cfg, {"shaft": ["steel-C45"]})
    with pytest.raises(rotcyl.ConfigError, match="materials rod = 'steel-4140' is unknown"):
        rotcyl.trade(cfg, {"rod": ["steel-4140"]})
    with pytest.raises(rotcyl.ConfigError, match="sets = 'brass' is unknown"):
        rotcyl.trade(cfg, sets=["brass"])
    with pytest.raises(rotcyl.ConfigError, match="no guide friction pair for pistons 'steel-C45'"):
        rotcyl.trade(cfg, {"cylinders": ["pmma"]})
    with pytest.raises(rotcyl.ConfigError, match="needs materials or sets"):
        rotcyl.trade(cfg)


def test_a_set_sets_only_the_parts_the_config_dimensions() -> None:
    # no crank in [parts]: the set's crank material is left out, not a crank without a size
    from rotcyl.config.parameters import build_config

    doc = load_config(SETS).to_dict()
    for key in [k for k in doc["parts"] if k.startswith("crank_") and "bearing" not in k]:
        del doc["parts"][key]
    bare = build_config(doc)
    assert not bare.parts.has("crank")
    study = rotcyl.trade(bare, sets=["bronze"])
    assert "crank" not in study.options[0].materials and study.options[0].materials["stones"] == "bronze-C93200"
    assert "crank_shaft" not in {o.limiting_part for o in study.options}
