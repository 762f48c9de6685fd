"""Configuration: presets, overrides, and one-line errors for bad input."""

from __future__ import annotations

import math
import tomllib

import pytest

from rotcyl.config.parameters import (
    SYMBOL_TABLE,
    build_config,
    load_config,
    parameter_vector,
    preset_config,
    preset_names,
    preset_text,
    replace,
    to_toml,
)
from rotcyl.errors import ConfigError


def test_paper_preset_values(paper_config):
    c = paper_config
    assert c.geometry.stroke == 0.075
    assert c.geometry.crank_radius == pytest.approx(0.075 / 4, rel=0, abs=0)
    assert c.transmission.gear_ratio == 0.5
    assert c.environment.gravity == 9.81
    assert c.initial.omega_block == 20.0
    unbalances = ("crank_unbalance", "block_unbalance")
    assert all(v == 1.0 for k, v in c.mass.model_dump().items() if k not in unbalances)
    assert c.mass.crank_unbalance == 0.0  # the paper's crank has its centre of mass on E
    assert all(v == 0.0 for v in c.damping.model_dump().values())
    assert "paper" in preset_names()


def test_config_is_frozen(paper_config):
    from pydantic import ValidationError

    with pytest.raises(ValidationError, match="frozen"):
        paper_config.geometry.stroke = 1.0  # type: ignore[misc]


def test_preset_plus_overrides_and_set():
    c = build_config({"preset": "paper", "geometry": {"stroke": 0.1}}, ["initial.omega_block=30"])
    assert c.geometry.stroke == 0.1 and c.initial.omega_block == 30.0
    assert c.mass.piston_mass == 1.0  # untouched keys come from the preset
    c2 = build_config({"preset": "paper"}, ["simulation.model=rigid", "simulation.method='Radau'"])
    assert c2.simulation.model == "rigid" and c2.simulation.method == "Radau"


def test_toml_round_trip(paper_config):
    text = to_toml(paper_config)
    again = build_config(tomllib.loads(text))
    assert again == paper_config
    shown = build_config(tomllib.loads(preset_text("paper")))
    assert shown.to_dict() | {"preset": None} == paper_config.to_dict() | {"preset": None}


def test_parameter_vector_follows_symbol_table(paper_config):
    vec = parameter_vector(paper_config)
    assert len(vec) == len(SYMBOL_TABLE)
    names = [row[0] for row in SYMBOL_TABLE]
    assert vec[names.index("r")] == paper_config.geometry.crank_radius
    assert vec[names.index("i_g")] == 0.5


@pytest.mark.parametrize(
    ("data", "overrides", "needles"),
    [
        (
            {"preset": "paper", "geometry": {"strok": 0.1}},
            [],
            ["geometry.strok", "did you mean", "geometry.stroke"],
        ),
        ({"preset": "paper", "geometri": {}}, [], ["geometri", "did you mean", "geometry"]),
        (
            {"preset": "paper"},
            ["initial.omega_blok=3"],
            ["initial.omega_blok", "initial.omega_block"],
        ),
        (
            {"preset": "paper", "geometry": {"stroke": -0.1}},
            [],
            ["geometry.stroke", "-0.1", "> 0.0"],
        ),
        ({"preset": "paper", "mass": {"piston_mass": -1.0}}, [], ["mass.piston_mass", ">= 0.0"]),
        (
            {"preset": "paper", "transmission": {"gear_ratio": 0.0}},
            [],
            ["transmission.gear_ratio", "> 0.0"],
        ),
        ({"preset": "paper", "simulation": {"t_end": 0.0}}, [], ["simulation.t_end", "> 0.0"]),
        (
            {"preset": "paper", "damping": {"block": math.inf}},
            [],
            ["damping.block", "inf", "finite"],
        ),
        (
            {"preset": "paper", "initial": {"omega_block": math.nan}},
            [],
            ["initial.omega_block", "nan"],
        ),
        (
            {"preset": "paper", "geometry": {"stroke": "long"}},
            [],
            ["geometry.stroke", "wrong type", "str"],
        ),
        (
            {"preset": "paper", "geometry": {"stroke": True}},
            [],
            ["geometry.stroke", "wrong type", "bool"],
        ),
        (
            {"preset": "paper", "simulation": {"model": "fem"}},
            [],
            ["simulation.model", "fem", "rigid"],
        ),
        (
            {"preset": "paper", "simulation": {"method": "Euler"}},
            [],
            ["simulation.method", "DOP853"],
        ),
        ({"preset": "nope"}, [], ["preset", "nope", "paper"]),
        ({"geometry": {"stroke": 0.1}}, [], ["missing key"]),
        (
            {"preset": "paper", "simulation": {"output_dt": 10.0}},
            [],
            ["simulation.output_dt", "t_end"],
        ),
        ({"preset": "paper"}, ["novalue"], ["override", "key.sub=value"]),
    ],
)
def test_bad_input_is_one_clear_line(data, overrides, needles):
    with pytest.raises(ConfigError) as info:
        build_config(data, overrides)
    message = str(info.value)
    assert "\n" not in message
    for needle in needles:
        assert needle in message, (needle, message)


def test_no_inertia_anywhere_is_rejected():
    zero = {k: 0.0 for k in preset_config("paper").mass.model_dump()}
    with pytest.raises(ConfigError, match="no inertia"):
        build_config({"preset": "paper", "mass": zero})
    # a piston unit whose centre of mass sits at O at some angle (e = 2r) is the
    # only inertia: J = m_p (2r - |e|)^2 = 0 there
    only_piston = zero | {"piston_mass": 1.0}
    with pytest.raises(ConfigError, match="no inertia"):
        build_config(
            {"preset": "paper", "mass": only_piston, "geometry": {"piston_com_offset": 0.0375}}
        )
    assert build_config({"preset": "paper", "mass": only_piston}).mass.piston_mass == 1.0


def test_load_config_file(tmp_path):
    path = tmp_path / "c.toml"
    path.write_text('preset = "paper"\n[initial]\nomega_block = 12.5\n', encoding="utf-8")
    assert load_config(path).initial.omega_block == 12.5
    with pytest.raises(ConfigError, match="cannot be read"):
        load_config(tmp_path / "missing.toml")
    path.write_text("[geometry\n", encoding="utf-8")
    with pytest.raises(ConfigError, match="not valid TOML"):
        load_config(path)


def test_replace_validates(paper_config):
    c = replace(paper_config, {"mass.piston_mass": 2.0})
    assert c.mass.piston_mass == 2.0 and paper_config.mass.piston_mass == 1.0
    with pytest.raises(ConfigError):
        replace(paper_config, {"mass.piston_mass": -2.0})


def test_a_section_dropped_from_a_preset_stays_dropped() -> None:
    # every value of a resolved config is written: resolving it again from its preset
    # must not bring back an optional section taken off in Python
    bare = preset_config("pneumobil").model_copy(update={"vehicle": None, "control": None})
    changed = bare.with_values({"load.output2_torque": 0.5})
    assert changed.vehicle is None and changed.preset == "pneumobil"
    assert changed.load.output2_torque == 0.5
    text = to_toml(bare)
    assert "preset =" not in text and "[vehicle]" not in text
    assert build_config(tomllib.loads(text)).to_dict() == {**bare.to_dict(), "preset": None}
    kept = preset_config("pneumobil")  # nothing dropped: the preset line stays
    assert to_toml(kept).startswith('preset = "pneumobil"')
    assert build_config(tomllib.loads(to_toml(kept))) == kept
