"""[leakage], [lines] and [heat]: every key refused out of range with one line naming it."""

from __future__ import annotations

import pytest

import rotcyl
from rotcyl.errors import ConfigError

GAP = {
    "leakage.piston_gap_height": "1e-5",
    "leakage.piston_gap_width": "0.1",
    "leakage.piston_gap_length": "0.005",
}


def refused(overrides: dict[str, str], needle: str, preset: str = "shop-air") -> str:
    items = [f"{k}={v}" for k, v in overrides.items()]
    with pytest.raises(ConfigError) as err:
        rotcyl.preset(preset, items)
    message = str(err.value)
    assert "\n" not in message  # one line
    assert needle in message, message
    return message


@pytest.mark.parametrize("path", ["piston", "chambers", "plate_supply", "plate_chamber"])
@pytest.mark.parametrize("part", ["height", "width", "length"])
@pytest.mark.parametrize("value", ["0.0", "-1e-6", "nan", "inf", "11.0"])
def test_gap_dimensions_refused(path: str, part: str, value: str) -> None:
    full = {f"leakage.{path}_gap_{p}": "1e-3" for p in ("height", "width", "length")}
    full[f"leakage.{path}_gap_{part}"] = value
    refused(full, f"leakage.{path}_gap_{part}")


@pytest.mark.parametrize("part", ["height", "length"])
def test_gap_height_and_length_at_most_a_decimetre(part: str) -> None:
    refused({**GAP, f"leakage.piston_gap_{part}": "0.2"}, f"leakage.piston_gap_{part}")


@pytest.mark.parametrize("missing", ["width", "length"])
def test_incomplete_gap_refused(missing: str) -> None:
    data = dict(GAP)
    del data[f"leakage.piston_gap_{missing}"]
    refused(data, f"leakage.piston_gap_{missing} is missing")


def test_gap_without_height_refused() -> None:
    refused({"leakage.chambers_gap_width": "0.01"}, "leakage.chambers_gap_height")


@pytest.mark.parametrize(
    ("key", "value"),
    [
        ("leakage.discharge_coefficient", "0.0"),
        ("leakage.discharge_coefficient", "1.5"),
        ("leakage.critical_ratio", "-0.1"),
        ("leakage.critical_ratio", "0.995"),
        ("lines.exhaust_volume", "0.0"),
        ("lines.exhaust_volume", "-1e-4"),
        ("lines.exhaust_volume", "2.0"),
        ("lines.muffler_conductance", "0.0"),
        ("lines.muffler_critical_ratio", "1.0"),
        ("lines.supply_volume", "0.0"),
        ("lines.supply_line_conductance", "-1e-8"),
        ("lines.supply_line_critical_ratio", "-0.5"),
        ("lines.regulator_droop", "-1.0"),
        ("heat.model", "'woschni'"),
        ("heat.annand_a", "0.0"),
        ("heat.annand_a", "20.0"),
        ("heat.annand_b", "0.0"),
        ("heat.annand_b", "1.5"),
        ("heat.wall", "'hot'"),
        ("heat.wall_heat_capacity", "0.0"),
        ("heat.wall_conductance", "-1.0"),
        ("heat.wall_initial_temperature", "50.0"),
        ("heat.wall_initial_temperature", "2000.0"),
    ],
)
def test_out_of_range_refused(key: str, value: str) -> None:
    refused({key: value}, key)


def test_exhaust_volume_needs_muffler() -> None:
    refused({"lines.exhaust_volume": "1e-4"}, "lines.muffler_conductance")
    refused({"lines.muffler_conductance": "1e-8"}, "lines.exhaust_volume")


def test_supply_volume_needs_conductance() -> None:
    refused({"lines.supply_volume": "1e-4"}, "lines.supply_line_conductance")


def test_droop_needs_supply_line() -> None:
    refused({"lines.regulator_droop": "1e6"}, "lines.regulator_droop")


def test_lumped_wall_needs_heat_capacity() -> None:
    refused({"heat.wall": "'lumped'"}, "heat.wall_heat_capacity")


@pytest.mark.parametrize("section", ["leakage", "lines", "heat"])
def test_needs_pneumatics(section: str) -> None:
    key = {
        "leakage": "leakage.critical_ratio",
        "lines": "lines.muffler_critical_ratio",
        "heat": "heat.annand_a",
    }
    refused({key[section]: "0.5"}, f"[{section}]", preset="paper")


def test_defaults_leave_the_drive_as_it_was() -> None:
    cfg = rotcyl.preset("shop-air")
    assert cfg.leakage is None and cfg.lines is None and cfg.heat is None
    ok = rotcyl.preset("shop-air", [f"{k}={v}" for k, v in GAP.items()])
    assert ok.leakage is not None and ok.leakage.gaps() == {"piston": (1e-5, 0.1, 0.005)}
