"""[pneumatics] and [tank] sections: ranges and cross-checks, each naming the key."""

from __future__ import annotations

import math
import tomllib

import pytest
from pydantic import ValidationError

from rotcyl.air.shop_air import SHOP_AIR_TOML, shop_air
from rotcyl.config.air import Pneumatics, Tank, arcs_overlap, check_tank


@pytest.fixture(scope="module")
def shop_data() -> dict:
    return dict(tomllib.loads(SHOP_AIR_TOML)["pneumatics"])


def test_shop_air_resolves() -> None:
    config, pn = shop_air()
    assert config.geometry.bore == 0.032 and config.geometry.stroke == 0.075
    assert pn.supply_pressure == 6.0e5
    assert not arcs_overlap(pn.admission_start, pn.admission_end, pn.exhaust_start, pn.exhaust_end)


@pytest.mark.parametrize(
    ("key", "value", "needle"),
    [
        ("supply_pressure", 1.01325e5, "pneumatics.supply_pressure"),
        ("supply_pressure", 5.0e4, "pneumatics.supply_pressure"),
        ("exhaust_start", 1.5, "pneumatics.allow_overlap"),
        ("port_ramp", 1.5, "pneumatics.port_ramp"),
        ("admission_end", 0.25, "pneumatics.admission_end"),
    ],
)
def test_bad_values_name_the_key(shop_data: dict, key: str, value: float, needle: str) -> None:
    data = {**shop_data, key: value}
    if key == "admission_end":
        data["admission_start"] = 0.5  # an end before its start
        data[key] = 0.25
    with pytest.raises(ValidationError) as err:
        Pneumatics.model_validate(data)
    assert needle in str(err.value)
    assert "allowed" in str(err.value)


@pytest.mark.parametrize("key", ["supply_conductance", "exhaust_conductance", "dead_volume"])
@pytest.mark.parametrize("value", [0.0, -1e-8, math.inf, math.nan])
def test_non_positive_or_non_finite_is_refused(shop_data: dict, key: str, value: float) -> None:
    with pytest.raises(ValidationError) as err:
        Pneumatics.model_validate({**shop_data, key: value})
    assert key in str(err.value)


def test_overlap_allowed_explicitly(shop_data: dict) -> None:
    pn = Pneumatics.model_validate({**shop_data, "exhaust_start": 1.5, "allow_overlap": True})
    assert pn.allow_overlap


def test_touching_windows_are_not_overlap() -> None:
    assert not arcs_overlap(0.0, math.pi, math.pi, 2.0 * math.pi)
    assert arcs_overlap(0.0, math.pi + 1e-6, math.pi, 2.0 * math.pi)
    # a window running past TDC overlaps one that starts at TDC
    assert arcs_overlap(math.pi, 2.0 * math.pi + 0.1, 0.0, 1.0)


def test_unknown_key_refused(shop_data: dict) -> None:
    with pytest.raises(ValidationError):
        Pneumatics.model_validate({**shop_data, "supply_presure": 6e5})


def test_tank_checks(shop_data: dict) -> None:
    good = {
        "volume": 0.01,
        "initial_pressure": 2e7,
        "regulator_pressure": 6e5,
        "minimum_pressure": 6e5,
    }
    Tank.model_validate(good)
    with pytest.raises(ValidationError, match="tank.initial_pressure"):
        Tank.model_validate({**good, "initial_pressure": 6e5})
    with pytest.raises(ValidationError, match="tank.minimum_pressure"):
        Tank.model_validate({**good, "minimum_pressure": 3e7, "initial_pressure": 2e7})
    with pytest.raises(ValidationError, match="volume"):
        Tank.model_validate({**good, "volume": 0.0})
    pn = Pneumatics.model_validate(shop_data)
    with pytest.raises(ValueError, match="tank.regulator_pressure"):
        check_tank(
            pn, Tank.model_validate({**good, "regulator_pressure": 9e4, "minimum_pressure": 1e6})
        )
