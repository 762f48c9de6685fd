"""The checks of a raw configuration mapping, and the one-line messages they raise.

Before pydantic sees a mapping, :func:`check_keys` rejects unknown sections and keys (the
closest valid name suggested) and :func:`reject_non_numbers` refuses booleans for numbers and
numbers for booleans, which pydantic would coerce silently; :func:`explain` turns pydantic's
first error into one :class:`ConfigError` line naming the key, the value and what is allowed.
:func:`parse_override` reads one ``section.key=value`` override. User text in a message is
shown by :func:`rotcyl.config.text.quote` (control characters escaped, cut at 60 characters).
"""

from __future__ import annotations

import difflib
import math
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any, get_args

from pydantic import BaseModel, ValidationError

from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import key_text, quote
from rotcyl.errors import ConfigError, escape_controls


def _section_type(annotation: Any) -> type[BaseModel]:
    """The section model of a field annotation (``Pneumatics | None`` -> ``Pneumatics``)."""
    if isinstance(annotation, type):
        return annotation
    return next(a for a in get_args(annotation) if a is not type(None))


SECTIONS: dict[str, type[BaseModel]] = {
    name: _section_type(field.annotation)
    for name, field in EngineConfig.model_fields.items()
    if name != "preset"
}

#: Sections a config may leave out entirely (the compressed-air drive, the parts, the vehicle,
#: its control).
OPTIONAL_SECTIONS: tuple[str, ...] = (
    "pneumatics",
    "tank",
    "leakage",
    "lines",
    "heat",
    "parts",
    "vehicle",
    "control",
)


def _suggest(key: str, allowed: Iterable[str]) -> str:
    if len(key) > 200:  # no valid name is that long; spare difflib a long string
        return ""
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else ""


def check_keys(data: Mapping[str, Any]) -> None:
    """Reject unknown sections and keys, with the closest valid name suggested."""
    top_allowed = ["preset", *SECTIONS]
    for key, value in data.items():
        if key not in top_allowed:
            raise ConfigError(
                f"unknown key {quote(key)}{_suggest(key, top_allowed)} "
                f"(allowed: {', '.join(top_allowed)})"
            )
        if key == "preset":
            continue
        if not isinstance(value, Mapping):
            raise ConfigError(f"[{key}] must be a table of keys, got {type(value).__name__}")
        fields = list(SECTIONS[key].model_fields)
        for sub in value:
            if sub not in fields:
                dotted = [f"{key}.{f}" for f in fields]
                hint = _suggest(f"{key}.{sub}", dotted)
                if not hint:
                    everywhere = [f"{s}.{f}" for s, m in SECTIONS.items() for f in m.model_fields]
                    hint = _suggest(sub, everywhere) or _suggest(f"{key}.{sub}", everywhere)
                raise ConfigError(
                    f"unknown key {key_text(key, sub)}{hint} (allowed in [{key}]: {_names(fields)})"
                )


def _names(names: list[str], budget: int = 200) -> str:
    """``a, b, c`` cut after about ``budget`` characters, saying how many are left out."""
    shown: list[str] = []
    for i, name in enumerate(names):
        if shown and len(", ".join([*shown, name])) > budget:
            return f"{', '.join(shown)}, ... {len(names) - i} more (see 'rotcyl show-config')"
        shown.append(name)
    return ", ".join(shown)


#: Why a bound is where it is, added to the range of a key in a message.
_RANGE_NOTES: dict[tuple[str, str], str] = {
    ("simulation", "rtol"): " (scipy's solve_ivp raises a smaller rtol to 100 machine epsilons)",
}


def _range_text(section: str, name: str) -> str:
    if section == "stiffness":
        return "a number > 0.0, or inf (rigid)"
    field = SECTIONS[section].model_fields[name]
    bounds = []
    for meta in field.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            value = getattr(meta, attr, None)
            if value is not None:
                bounds.append(f"{sym} {value}")
    kind = "an integer" if field.annotation is int else "a finite number"
    text = f"{kind} " + " and ".join(bounds) if bounds else kind
    return text + _RANGE_NOTES.get((section, name), "")


_WRONG_TYPE = (
    "float_type",
    "float_parsing",
    "string_type",
    "int_type",
    "int_parsing",
    "int_from_float",
    "bool_type",
    "bool_parsing",
)


def explain(exc: ValidationError) -> str:
    """The first error of a pydantic validation as one line naming the key and what is
    allowed (the loader's and the sections' wording of a bad value)."""
    err = exc.errors(include_url=False)[0]
    loc = [str(p) for p in err["loc"]]
    key = key_text(*loc)
    value = err.get("input")
    kind = err["type"]
    if kind == "missing":
        return f"missing key {key} (give it in the config or start from a preset)"
    if kind in ("literal_error",):
        allowed = err.get("ctx", {}).get("expected", "")
        return f"{key} = {quote(value)} is invalid: allowed are {allowed}"
    if kind in ("value_error", "assertion_error"):
        msg = str(err.get("msg", "")).removeprefix("Value error, ")
        return msg
    if len(loc) == 2 and loc[0] in SECTIONS and loc[1] in SECTIONS[loc[0]].model_fields:
        allowed = _range_text(loc[0], loc[1])
        if kind in _WRONG_TYPE:
            return (
                f"{key} has the wrong type ({type(value).__name__} {quote(value)}): "
                f"expected {allowed}"
            )
        return f"{key} = {quote(value)} is out of range: allowed is {allowed}"
    return f"{key}: {escape_controls(str(err['msg']))[:200]}"


_INF_WORDS = ("inf", "+inf", "infinity", "+infinity")


def read_infinite_stiffness(data: Mapping[str, Any]) -> dict[str, Any]:
    """``"inf"`` (a string, as :meth:`EngineConfig.to_dict` writes it) -> ``inf`` in [stiffness]."""
    section = data.get("stiffness")
    if not isinstance(section, Mapping):
        return dict(data)
    fixed = {
        k: math.inf if isinstance(v, str) and v.strip().lower() in _INF_WORDS else v
        for k, v in section.items()
    }
    return {**data, "stiffness": fixed}


def _wrong_type(section: str, name: str, value: Any) -> str:
    return f"{section}.{name} has the wrong type ({type(value).__name__} {quote(value)})"


def reject_non_numbers(data: Mapping[str, Any]) -> None:
    """Booleans are not numbers, nor numbers booleans; pydantic would coerce them silently."""
    for section, values in data.items():
        if section == "preset" or not isinstance(values, Mapping):
            continue
        for name, value in values.items():
            field = SECTIONS[section].model_fields[name]
            if field.annotation is bool and not isinstance(value, bool):
                raise ConfigError(f"{_wrong_type(section, name, value)}: expected true or false")
            is_number = isinstance(value, int | float) and not isinstance(value, bool)
            if field.annotation in (int, float) and not is_number:
                raise ConfigError(
                    f"{_wrong_type(section, name, value)}: expected {_range_text(section, name)}"
                )
            if field.annotation is float:
                try:
                    number = float(value)
                except OverflowError:  # an integer beyond the largest float
                    raise ConfigError(
                        f"{section}.{name} = {quote(value)} is out of range: "
                        f"allowed is {_range_text(section, name)}"
                    ) from None
                if section == "stiffness" and number == math.inf:
                    continue  # inf is the rigid limit, the default
                if not math.isfinite(number):
                    raise ConfigError(
                        f"{section}.{name} = {quote(value)} is not finite: "
                        f"allowed is {_range_text(section, name)}"
                    )


def parse_override(item: str) -> tuple[list[str], Any]:
    """Parse one ``--set key.sub=value`` item; the value is read as TOML, else as a string.

    Raises
    ------
    ConfigError
        When the item has no ``=``, its key is not ``section.key``, it holds a newline or
        another control character (the TOML reader would take what follows a newline as a
        second, silently dropped statement), or its value is nested too deeply to read.
    """
    if not isinstance(item, str):
        raise ConfigError(f"override {quote(item)} is invalid: expected a string key.sub=value")
    bad = next((i for i, ch in enumerate(item) if not ch.isprintable() and ch != " "), None)
    if bad is not None:
        raise ConfigError(
            f"override {quote(item)} is invalid: control character {quote(item[bad])} at "
            f"position {bad}; allowed is one line of printable text, key.sub=value "
            "(give one override per value)"
        )
    if "=" not in item:
        raise ConfigError(f"override {quote(item)} is invalid: expected key.sub=value")
    key, raw = item.split("=", 1)
    path = [p.strip() for p in key.strip().split(".")]
    if len(path) not in (1, 2) or not all(path):
        raise ConfigError(
            f"override {quote(item)} is invalid: expected section.key=value, "
            "e.g. initial.omega_block=30"
        )
    raw = raw.strip()
    try:
        document = tomllib.loads(f"v = {raw}")
    except tomllib.TOMLDecodeError:
        return path, raw
    except RecursionError:
        raise ConfigError(
            f"override {quote(item)} is invalid: the value is nested too deeply to read"
        ) from None
    except ValueError:  # int() refuses an integer of more than 4300 digits
        raise ConfigError(
            f"override {quote(item)} is invalid: an integer of more than 4300 digits"
        ) from None
    if set(document) != {"v"}:  # pragma: no cover - one line of TOML is one statement
        raise ConfigError(f"override {quote(item)} is invalid: expected one key.sub=value")
    return path, document["v"]
