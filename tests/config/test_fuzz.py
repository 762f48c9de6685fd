"""A fuzzed corpus of bad configs: load_config returns a valid config or one safe ConfigError.

Hypothesis generates TOML documents from the real sections and keys (and unknown ones),
with values of wrong types, out of range, non-finite, huge strings and integers, control
characters and nesting, starting from each shipped preset so that the cross-checks of the
model validators are reached too; and raw byte soups of TOML tokens, non-UTF-8 bytes and
deep nesting. Every example must end in an :class:`EngineConfig` (which round-trips
through TOML) or in a :class:`ConfigError` whose message is one line of printable text of
at most :data:`MESSAGE_LIMIT` characters. Any other exception fails the test.

The runs are derandomised (a fixed seed from the test's name) and bounded in examples,
so the corpus is the same on every run and takes a few seconds.
"""

from __future__ import annotations

import math
import tomllib
from typing import Any

import pytest
import tomli_w
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rotcyl.config.parameters import (
    SECTIONS,
    EngineConfig,
    build_config,
    load_config,
    preset_names,
    to_toml,
)
from rotcyl.errors import ConfigError

#: Longest message allowed [characters]. User text is cut to 60 characters; the longest
#: fixed text is the unknown-key message of [pneumatics], which lists its 18 keys.
MESSAGE_LIMIT = 500

FUZZ = settings(
    derandomize=True,
    database=None,
    max_examples=250,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

FIELDS = {name: list(model.model_fields) for name, model in SECTIONS.items()}
ALL_FIELDS = sorted({f for fields in FIELDS.values() for f in fields})
NASTY = ["\n", "\r", "\x1b[31m", "\x1b]0;title\x07", "\x00", "\t", "\u202e", "\u2028", "\x9b", "é"]

nasty_text = st.lists(st.one_of(st.sampled_from(NASTY), st.text(max_size=8)), max_size=6).map(
    "".join
)
nasty_key = st.lists(
    st.one_of(st.sampled_from(NASTY), st.text(min_size=1, max_size=8)), min_size=1, max_size=4
).map("".join)
# far beyond any message limit (a 1 MB value is in test_config_input; parsing it is slow)
huge_text = st.builds(
    lambda unit, n: unit * n, st.sampled_from(["x", "\x1b[", "é\n"]), st.just(5000)
)
words = st.sampled_from(
    [
        "inf",
        "-inf",
        "nan",
        "rigid",
        "elastic",
        "mbs",
        "fem",
        "quasi_static",
        "Radau",
        "auto",
        "ideal",
        "coolprop",
        "paper",
        "shop-air",
        "1e5",
        "true",
        "",
    ]
)
# numbers around the bounds of the schema, and beyond every float
edges = st.sampled_from(
    [
        0.0,
        -0.0,
        -1.0,
        1.0,
        1e-300,
        5e-324,
        2.2e-14,
        2.220446049250313e-14,
        0.999999,
        1.0e6,
        1.0e6 + 1.0,
        10.0,
        10.000001,
        1e8,
        1e12,
        1e308,
        -1e308,
        math.pi,
        2 * math.pi,
        4 * math.pi,
        1e-9,
        5e7,
        5e7 + 1,
        2_000_000,
        1e-3,
    ]
)
numbers = st.one_of(
    edges,
    st.floats(allow_nan=True, allow_infinity=True),
    st.floats(min_value=-20.0, max_value=20.0),
    st.integers(min_value=-(10**20), max_value=10**20),
    st.integers(min_value=10**308, max_value=10**320),
)
scalars = st.one_of(
    numbers, st.booleans(), words, nasty_text, huge_text, st.dates(), st.datetimes()
)
values = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(nasty_text, inner, max_size=2),
    max_leaves=6,
)
keys = st.one_of(st.sampled_from(ALL_FIELDS), nasty_key, huge_text, st.sampled_from(list(FIELDS)))


def _often(draw: st.DrawFn, in_five: int = 4) -> bool:
    """True in about ``in_five`` of five draws."""
    return draw(st.integers(0, 4)) < in_five


@st.composite
def documents(draw: st.DrawFn) -> dict[str, Any]:
    """A config: a preset (or a bad one) and a few sections with a few keys each.

    Mostly real sections and keys, so that most examples get past the key check to the
    types, the ranges and the cross-checks of the sections.
    """
    doc: dict[str, Any] = {}
    if _often(draw, 2):  # a shipped preset with a few real keys set to odd numbers
        doc["preset"] = draw(st.sampled_from(preset_names()))
        for _ in range(draw(st.integers(1, 3))):
            section = draw(st.sampled_from(list(FIELDS)))
            key = draw(st.sampled_from(FIELDS[section]))
            doc.setdefault(section, {})[key] = draw(numbers)
        return doc
    if _often(draw):
        good = st.sampled_from(preset_names())
        doc["preset"] = draw(good) if _often(draw) else draw(st.one_of(good, values))
    for _ in range(draw(st.integers(0, 3))):
        section = draw(st.sampled_from(list(FIELDS))) if _often(draw) else draw(keys)
        if not _often(draw):
            doc[section] = draw(values)  # often a section that is not a table
            continue
        table = doc.get(section) if isinstance(doc.get(section), dict) else {}
        own = FIELDS.get(section)
        for _ in range(draw(st.integers(1, 3))):
            key = draw(st.sampled_from(own)) if own and _often(draw) else draw(keys)
            table[key] = draw(numbers) if _often(draw, 3) else draw(values)
        doc[section] = table
    return doc


@st.composite
def overrides(draw: st.DrawFn) -> list[str]:
    """Mostly no ``--set``; else real keys with odd values, or odd text."""
    items = []
    for _ in range(draw(st.sampled_from([0, 0, 0, 1, 1, 2]))):
        if _often(draw):
            section = draw(st.sampled_from(list(FIELDS)))
            key = draw(st.sampled_from(FIELDS[section]))
            raw = draw(st.one_of(numbers.map(repr), words, nasty_text, huge_text))
            items.append(f"{section}.{key}={raw}")
        else:
            items.append(draw(st.one_of(nasty_text, huge_text)))
    return items


TOKENS = [
    'preset = "paper"\n',
    'preset = "shop-air"\n',
    'preset = "pneumobil"\n',
    "[simulation]\n",
    "[geometry]\n",
    "[pneumatics]\n",
    "[tank]\n",
    "[[tank]]\n",
    "[stiffness]\n",
    "model = ",
    "rod = ",
    "t_end = 5000\n",
    "output_dt = 1e-9\n",
    "rtol = 1e-16\n",
    "max_samples = 1\n",
    "stroke = ",
    "supply_pressure = ",
    '"',
    "'",
    '"""',
    "[",
    "]",
    "{",
    "}",
    "=",
    ",",
    ".",
    "\n",
    "#",
    "inf",
    "nan",
    "1e400",
    "-0",
    "0x1F",
    "1979-05-27T07:32:00Z",
    "true",
    "9" * 5000,
    "[" * 3000,
    "{a = " * 2000,
    "\\u001b",
    "\\n",
    '"\\u0000"',
    "\x1b[2J",
    "\r\n",
    "\x00",
    "\t",
]
soups = st.lists(
    st.one_of(
        st.sampled_from(TOKENS).map(str.encode),
        st.text(max_size=4).map(lambda t: t.encode("utf-8", "surrogatepass")),
        st.binary(max_size=3),
    ),
    max_size=30,
).map(b"".join)


def _check(path: Any, sets: list[str]) -> None:
    try:
        config = load_config(path, sets)
    except ConfigError as exc:
        message = str(exc)
        assert message, "empty message"
        assert len(message) <= MESSAGE_LIMIT, (len(message), message[:600])
        assert message.isprintable(), message[:600]
    else:
        assert isinstance(config, EngineConfig)
        assert build_config(tomllib.loads(to_toml(config))) == config


@FUZZ
@given(doc=documents(), sets=overrides())
@pytest.mark.slow
def test_fuzzed_documents_are_a_config_or_one_safe_line(tmp_path, doc, sets):
    path = tmp_path / "fuzz.toml"
    path.write_text(tomli_w.dumps(doc), encoding="utf-8")
    _check(path, sets)


@FUZZ
@given(data=soups, sets=overrides())
@pytest.mark.slow
def test_fuzzed_bytes_are_a_config_or_one_safe_line(tmp_path, data, sets):
    path = tmp_path / "soup.toml"
    path.write_bytes(data)
    _check(path, sets)


@FUZZ
@given(sets=st.lists(st.one_of(nasty_text, huge_text, words), max_size=3))
def test_fuzzed_set_items_alone(sets):
    _check(None, sets)
