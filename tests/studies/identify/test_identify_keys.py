"""The keys to fit: any numeric config key inside its valid range; the rest refused in one line."""

from __future__ import annotations

import math

import pytest

import rotcyl
from identify_helpers import coastdown_csv
from rotcyl.errors import ConfigError
from rotcyl.studies.identify.keys import key_unit, valid_range


@pytest.fixture(scope="module")
def record(tmp_path_factory, truth):
    return coastdown_csv(tmp_path_factory.mktemp("keys") / "coast.csv", truth)


@pytest.mark.parametrize(
    ("fit", "needle"),
    [
        ({"mass.block_inertai": None}, "is not a config key; did you mean 'mass.block_inertia'?"),
        ({"simulation.rtol": None}, "is a solver setting"),
        ({"simulation.model": None}, "is a solver setting"),
        ({"initial.springs": None}, "is not a number"),
        ({"pneumatics.dead_volume": None}, "the config has no [pneumatics] section"),
        ({"geometry.guide_length": None}, "has no value in the config"),
        (
            {"mass.block_inertia": (-1.0, 2.0)},
            "outside the valid range [0, inf) of mass.block_inertia",
        ),
        ({"transmission.gear_ratio": (0.0, 1.0)}, "outside the valid range (0, 1000]"),
        ({"mass.block_inertia": (2.0, 1.0)}, "allowed is low < high"),
        ({"mass.block_inertia": (2.0, 3.0)}, "the start value 1 lies outside the bounds (2, 3)"),
        ({"mass.block_inertia": "wide"}, "allowed is (low, high) or None"),
        (
            {"nowhere:damping.block": None},
            "names the record 'nowhere': allowed are the records 'coast'",
        ),
        ({}, "fit is empty"),
    ],
)
def test_bad_keys_are_refused_in_one_line(record, truth, fit, needle) -> None:
    with pytest.raises(ConfigError) as err:
        rotcyl.identify(truth, [record], fit)
    assert "\n" not in str(err.value) and needle in str(err.value), str(err.value)


def test_valid_ranges_and_units_come_from_the_schema() -> None:
    assert valid_range("mass.block_inertia") == (0.0, math.inf, False, False)
    assert valid_range("pneumatics.dead_volume") == (0.0, 1.0, True, False)
    assert valid_range("load.output2_torque") == (-math.inf, math.inf, False, False)
    assert key_unit("mass.block_inertia") == "kg m^2"
    assert key_unit("damping.piston") == "N s/m"
    assert key_unit("damping.block") == "N m s/rad"
    assert key_unit("friction.valve_plate_torque") == "N m"
    assert key_unit("pneumatics.supply_conductance") == "m^3/(s Pa)"
    assert key_unit("leakage.piston_gap_height") == "m"


def test_a_record_scoped_key_changes_that_record_only(tmp_path, truth) -> None:
    """Two coast-downs of different dampings (a bearing changed between them): the damping
    is fitted per record, the inertia is known."""
    a = coastdown_csv(tmp_path / "a.csv", truth)
    b = coastdown_csv(tmp_path / "b.csv", truth, {"damping.block": 3.0})
    ident = rotcyl.identify(
        truth.with_values({"damping.block": 1.0}),
        [
            (a, {"initial.omega_block": 20.0}),
            (b, {"initial.omega_block": 20.0, "damping.block": 2.5}),
        ],
        {"a:damping.block": None, "b:damping.block": None},
    )
    assert ident.values["a:damping.block"] == pytest.approx(2.0, rel=1e-6)
    assert ident.values["b:damping.block"] == pytest.approx(3.0, rel=1e-6)
    assert ident.params[1].initial == 2.5  # a scoped key starts from its record's value
    assert ident.identified.damping.block == 1.0  # identified.toml keeps the config's
