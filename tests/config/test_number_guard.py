"""One type guard for every number key of every section, optional or not.

The keys are enumerated from the config models (``rotcyl.config.checks.number_keys``), so
a key added later is swept too. Each bad value must be refused with one line naming the
key, in a TOML file, a ``--set`` item and ``EngineConfig.with_values`` alike: a boolean
and a quoted number without a unit have the wrong type (pydantic would turn ``true`` into
1.0 and ``"0.5"`` into 0.5; a quantity with its unit, ``"6 bar"``, is read by
:mod:`rotcyl.config.units`), a table or an array is no number, a NaN, an infinity (but for a
stiffness, whose ``inf`` is the rigid limit) and an integer beyond the largest float are
out of range.
"""

from __future__ import annotations

import pytest

import rotcyl
from helpers import run
from rotcyl.config.checks import (
    OPTIONAL_SECTIONS,
    SECTIONS,
    number_choices,
    number_keys,
    number_type,
)
from rotcyl.config.materials import Material
from rotcyl.config.parameters import build_config

#: The preset whose sections hold each optional section (so the key is read at all).
BASE = {section: "shop-air" for section in OPTIONAL_SECTIONS} | {"tank": "pneumobil"}
#: (TOML text, Python value, what the message says).
BAD = (
    ("true", True, "wrong type (bool True)"),
    ("false", False, "wrong type (bool False)"),
    ('"0.5"', "0.5", "wrong type (str '0.5')"),
    ('"abc"', "abc", "wrong type (str 'abc')"),
    ("[1.0]", [1.0], "wrong type (list [1.0])"),
    ("{ a = 1 }", {"a": 1}, "wrong type (dict"),
    ("nan", float("nan"), "nan"),
    ("1" + "0" * 400, 10**400, "out of range"),
)
KEYS = [(s, k) for s, keys in number_keys().items() for k in keys]


def test_the_sweep_covers_the_optional_numbers() -> None:
    """The keys the issue names are among those swept (optional ones included)."""
    for key in (
        ("leakage", "piston_gap_width"),
        ("lines", "supply_volume"),
        ("heat", "wall_heat_capacity"),
        ("pneumatics", "exhaust_pressure"),
        ("geometry", "guide_length"),
    ):
        assert key in KEYS
        assert number_type(SECTIONS[key[0]].model_fields[key[1]].annotation) is float


def _data(section: str, key: str, value: object) -> dict[str, object]:
    return {"preset": BASE.get(section, "paper"), section: {key: value}}


def _one_line(exc: rotcyl.ConfigError, section: str, key: str, says: str) -> None:
    text = str(exc)
    assert "\n" not in text and len(text) < 400
    assert f"{section}.{key}" in text and says in text, text


@pytest.mark.parametrize(("section", "key"), KEYS, ids=[f"{s}.{k}" for s, k in KEYS])
@pytest.mark.slow
def test_every_bad_value_of_every_number_key_is_one_line(section: str, key: str, tmp_path) -> None:
    base = rotcyl.preset(BASE.get(section, "paper"))
    path = tmp_path / "c.toml"
    for text, value, says in BAD:
        path.write_text(f'preset = "{BASE.get(section, "paper")}"\n[{section}]\n{key} = {text}\n')
        with pytest.raises(rotcyl.ConfigError) as raised:
            rotcyl.load_config(path)
        _one_line(raised.value, section, key, says)
        with pytest.raises(rotcyl.ConfigError) as raised:
            build_config(_data(section, key, value))
        _one_line(raised.value, section, key, says)
        with pytest.raises(rotcyl.ConfigError) as raised:
            base.with_values({f"{section}.{key}": value})
        _one_line(raised.value, section, key, says)
    if section != "stiffness" and number_type(SECTIONS[section].model_fields[key].annotation) is float:
        with pytest.raises(rotcyl.ConfigError, match="not finite"):
            build_config(_data(section, key, float("inf")))


@pytest.mark.parametrize("value", ["true", '"0.5"'])
@pytest.mark.parametrize(
    "item",
    ["leakage.piston_gap_width", "lines.supply_volume", "heat.wall_heat_capacity",
     "pneumatics.exhaust_pressure", "geometry.stroke"],
)
def test_a_set_item_is_refused_the_same_way(capsys: pytest.CaptureFixture[str], tmp_path, item: str, value: str) -> None:
    """The issue's cases through the command line: exit 2, one line, nothing written."""
    out = tmp_path / "out"
    code, _, err = run(
        capsys, "simulate", "shop-air", "--set", f"{item}={value}", "--out", str(out), "--no-figures"
    )
    assert code == 2 and "wrong type" in err and item in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_a_true_gap_width_is_not_a_one_metre_gap() -> None:
    """Issue 21 item 2: ``true`` was read as 1.0 (a 1 m gap) for an optional number."""
    with pytest.raises(rotcyl.ConfigError, match=r"has the wrong type \(bool True\)"):
        rotcyl.preset(
            "shop-air",
            ["leakage.piston_gap_height=1e-5", "leakage.piston_gap_length=0.01",
             "leakage.piston_gap_width=true"],
        )


def test_an_unset_optional_number_and_numpy_numbers_are_accepted() -> None:
    import numpy as np

    cfg = rotcyl.preset("shop-air")
    assert cfg.with_values({"geometry.guide_length": None}).geometry.guide_length is None
    assert cfg.with_values({"geometry.stroke": np.float64(0.05)}).geometry.stroke == 0.05
    assert cfg.with_values({"geometry.guide_length": 1}).geometry.guide_length == 1.0
    assert cfg.with_values({"stiffness.rod": float("inf")}).stiffness.rod == float("inf")


def test_ranges_and_tables_refuse_what_a_key_refuses() -> None:
    """The same guard for the numbers of a range (sweep, sensitivity, optimize), a designs
    table and simulate_many: a boolean or a quoted number is no number."""
    from rotcyl.studies.design.space import check_range, from_table, grid

    cfg = rotcyl.preset("paper", ["simulation.t_end=0.05"])
    for bad in ((True, 2.0), ("0.5", 2.0), (0.5, float("nan")), (2.0, 1.0), (1.0,)):
        with pytest.raises(rotcyl.ConfigError, match="range of mass.piston_mass"):
            check_range("mass.piston_mass", bad, strict=True)
    with pytest.raises(rotcyl.ConfigError, match="wrong type"):
        grid({"mass.piston_mass": ("1", 2, 3)})
    for column in (["1.0", "2.0"], [True, False], [1.0, None]):
        with pytest.raises(rotcyl.ConfigError, match="designs column 'mass.piston_mass'"):
            from_table({"mass.piston_mass": column})
    for values in (["1.5"], [True]):
        with pytest.raises(rotcyl.ConfigError, match="values\\['mass.piston_mass'\\] has the wrong type"):
            rotcyl.simulate_many(cfg, {"mass.piston_mass": values})
    with pytest.raises(rotcyl.ConfigError, match="design 0: mass.piston_mass = inf"):
        rotcyl.simulate_many(cfg, {"mass.piston_mass": [float("inf")]})


#: Every choice-of-numbers key (``Literal[1, 2]``), from the models.
CHOICES = [
    (s, k) for s, model in SECTIONS.items() for k, f in model.model_fields.items() if number_choices(f.annotation)
]


def test_the_choice_keys_are_found() -> None:
    assert ("pneumatics", "active_chambers") in CHOICES and ("load", "law_output") in CHOICES


@pytest.mark.parametrize(("section", "key"), CHOICES, ids=[f"{s}.{k}" for s, k in CHOICES])
def test_a_choice_of_numbers_refuses_a_boolean(section: str, key: str) -> None:
    """``load.law_output = true`` was taken as output 1 (True == 1 for a ``Literal[1, 2]``)."""
    base = rotcyl.preset(BASE.get(section, "shop-air"))
    for value in (True, False):
        with pytest.raises(rotcyl.ConfigError) as raised:
            base.with_values({f"{section}.{key}": value})
        _one_line(raised.value, section, key, f"wrong type (bool {value})")


#: The number fields of a user material (``[parts.materials.NAME]``).
MATERIAL = {
    "density": 7800.0,
    "youngs_modulus": 2.0e11,
    "poisson_ratio": 0.3,
    "yield_strength": 3.0e8,
    "ultimate_strength": 5.0e8,
}
MATERIAL_KEYS = [
    k for k, f in Material.model_fields.items() if number_type(f.annotation) is not None
]


@pytest.mark.parametrize("field", MATERIAL_KEYS)
def test_every_number_of_a_user_material_takes_the_same_guard(field: str, tmp_path) -> None:
    """A nested table's numbers (a material's properties) are refused as a section's key:
    a boolean, a quoted number, a list, NaN and an integer beyond a float (which was an
    OverflowError traceback)."""
    base = rotcyl.preset("shop-air")
    where = f"parts.materials.steel_x.{field}"
    path = tmp_path / "c.toml"
    for text, value, says in BAD:
        with pytest.raises(rotcyl.ConfigError) as raised:
            base.with_values({"parts.materials": {"steel_x": {**MATERIAL, field: value}}})
        message = str(raised.value)
        assert where in message and says in message and "\n" not in message, message
        table = "".join(f"{k} = {v!r}\n" for k, v in MATERIAL.items() if k != field)
        path.write_text(f'preset = "shop-air"\n[parts.materials.steel_x]\n{table}{field} = {text}\n')
        with pytest.raises(rotcyl.ConfigError) as raised:
            rotcyl.load_config(path)
        assert where in str(raised.value) and says in str(raised.value), str(raised.value)
    with pytest.raises(rotcyl.ConfigError, match=f"{where} = -1.0 is out of range"):
        base.with_values({"parts.materials": {"steel_x": {**MATERIAL, field: -1.0}}})


CONTROL = {
    "control.actuator": "drive_torque",
    "control.measure": "block_speed",
    "control.actuator_min": -1000.0,
    "control.actuator_max": 1000.0,
    "control.proportional_gain": 5.0,
    "control.integral_gain": 2.0,
}
#: Keys that hold a list (or table) of numbers, with a valid value and where a bad element goes.
NUMBER_LISTS = (
    ("load.torque_speed", [1.0, 0.1], (0,), {}),
    ("load.torque_speed_table", [[0.0, 1.0], [10.0, 2.0]], (1, 1), {}),
    ("control.steps", [[0.0, 20.0], [0.5, 25.0]], (1, 1), CONTROL),
)


@pytest.mark.parametrize(("key", "good", "at", "extra"), NUMBER_LISTS, ids=[k for k, *_ in NUMBER_LISTS])
def test_the_numbers_of_a_list_key_take_the_same_guard(key: str, good: list, at: tuple, extra: dict) -> None:
    """An element of a number list is refused in one line naming the key (an integer beyond
    a float was an OverflowError traceback for ``control.steps``)."""
    import copy

    base = rotcyl.preset("shop-air")
    assert base.with_values({**extra, key: good}) is not None
    for _, value, _ in BAD:
        bad = copy.deepcopy(good)
        target = bad
        for i in at[:-1]:
            target = target[i]
        target[at[-1]] = value
        with pytest.raises(rotcyl.ConfigError) as raised:
            base.with_values({**extra, key: bad})
        message = str(raised.value)
        assert key in message and "\n" not in message and len(message) < 400, message
