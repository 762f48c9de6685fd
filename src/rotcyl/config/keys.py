"""Every configuration key with its unit, range, default and meaning, read from the models.

The section models document their keys in numpydoc ``Attributes`` sections, each with its
SI unit in brackets (``stroke : float`` / ``Piston stroke S [m]. ...``). That text is the
one declaration of a key's unit: :func:`key_docs` reads it (with the bounds and defaults of
the pydantic fields), the configuration page of the documentation is made from it, and a
quantity given with a unit (``"6 bar"``, :mod:`rotcyl.config.units`) is checked against
it. ``[-]`` is a dimensionless number.

A key whose unit follows a choice of its section writes that choice's key in its bracket:
``[actuator unit]`` is the unit of the chosen ``control.actuator``, whose own entry gives
each choice its unit (``"supply_pressure"`` ... ``[Pa]``); :func:`unit_for` resolves it
against the section's values (``[actuator unit/(measure unit)]`` -> ``Pa/(m/s)``).
"""

from __future__ import annotations

import functools
import inspect
import math
import re
import types
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal, Union, get_args, get_origin

from pydantic import BaseModel
from pydantic_core import PydanticUndefined

from rotcyl.config.checks import OPTIONAL_SECTIONS, SECTIONS

#: A unit in brackets at the end of a sentence or clause: ``[m]``, ``[m^3/(s Pa)]``, ``[-]``.
_UNIT = re.compile(r"\[([^\[\]]+)\]")
#: The first bracketed unit after a quoted choice, before any other quoted text.
_CHOICE_UNIT = re.compile(r'^[^"\[]*\[([^\[\]]+)\]')
#: A unit word that stands for the unit a choice key selects: ``actuator unit``.
_CHOICE_WORD = re.compile(r"\b([a-z_]+) unit\b")
_ATTRIBUTES = re.compile(r"^Attributes\n-+\n(.*?)(?=^\S[^\n]*\n-{3,}\n|\Z)", re.S | re.M)


@dataclass(frozen=True)
class KeyDoc:
    """What one configuration key is.

    Attributes
    ----------
    section, name : str
        ``[section]`` and the key in it.
    kind : str
        ``"number"``, ``"integer"``, ``"choice"``, ``"flag"``, ``"text"`` or ``"table"``.
    unit : str or None
        The SI unit a number is stored in (``"-"``: dimensionless); None for a key that is
        not a number.
    allowed : str
        The range of a number (``> 0.0 and <= 10.0``) or the choices of a choice.
    default : str
        The default as TOML text; ``""`` for a key without one (required, unless a preset
        gives it).
    meaning : str
        The docstring's description, on one line.
    choice_units : tuple of (str, str)
        A choice key's ``(choice, unit)`` pairs, when its description gives each choice a
        unit (the unit of the keys that name it, ``[actuator unit]``); else empty.
    """

    section: str
    name: str
    kind: str
    unit: str | None
    allowed: str
    default: str
    meaning: str
    choice_units: tuple[tuple[str, str], ...] = ()

    @property
    def key(self) -> str:
        """``section.name``."""
        return f"{self.section}.{self.name}"


def attribute_entries(model: type[BaseModel]) -> dict[str, tuple[str, tuple[str, ...]]]:
    """``{name: (text, names of its entry)}`` of a model docstring's ``Attributes`` section.

    An entry ``a, b : float`` documents both names with its text.
    """
    doc = inspect.cleandoc(model.__doc__ or "")
    match = _ATTRIBUTES.search(doc)
    texts: dict[str, str] = {}
    groups: dict[str, tuple[str, ...]] = {}
    if match is None:
        return {}
    names: tuple[str, ...] = ()
    for line in match.group(1).splitlines():
        if line and not line[0].isspace():
            names = tuple(n.strip() for n in line.partition(" : ")[0].split(",") if n.strip())
            texts.update(dict.fromkeys(names, ""))
            groups.update(dict.fromkeys(names, names))
        elif line.strip() and names:
            for name in names:
                texts[name] = f"{texts[name]} {line.strip()}".strip()
    return {name: (texts[name], groups[name]) for name in texts}


def attribute_texts(model: type[BaseModel]) -> dict[str, str]:
    """``{name: text}`` of the ``Attributes`` section of a model's numpydoc docstring."""
    return {name: text for name, (text, _) in attribute_entries(model).items()}


def units_in(text: str) -> list[str]:
    """The bracketed units of a description (``"Bore [m]."`` -> ``["m"]``); a bracket that
    starts with a digit is a range (``[0, 1e12]``), not a unit."""
    return [u.strip() for u in _UNIT.findall(text) if u.strip() and not u.strip()[0].isdigit()]


def unit_in(text: str, position: int = 0, count: int = 1) -> str | None:
    """The unit of the ``position``-th of ``count`` names an entry documents: the matching
    bracket when the entry gives one per name (``Coefficient [-] and radius [m]``), else
    the first; None without a bracketed unit."""
    units = units_in(text)
    if not units:
        return None
    return units[position] if len(units) == count else units[0]


def _plain(annotation: Any) -> Any:
    """``float | None`` -> ``float``."""
    if get_origin(annotation) in (Union, types.UnionType):
        kept = [a for a in get_args(annotation) if a is not type(None)]
        return kept[0] if len(kept) == 1 else annotation
    return annotation


def _kind(annotation: Any) -> str:
    plain = _plain(annotation)
    if plain is bool:
        return "flag"
    if plain is float:
        return "number"
    if plain is int:
        return "integer"
    if get_origin(plain) is Literal:
        return "choice"
    if plain is str:
        return "text"
    return "table"


def _bounds(field: Any) -> str:
    bounds = []
    for meta in field.metadata:
        for attr, sym in (("gt", ">"), ("ge", ">="), ("lt", "<"), ("le", "<=")):
            value = getattr(meta, attr, None)
            if value is not None:
                bounds.append(f"{sym} {_number(value)}")
    return " and ".join(bounds)


def _number(value: Any) -> str:
    if isinstance(value, float) and math.isinf(value):
        return "inf"
    if isinstance(value, float):
        return f"{value:.10g}"
    return str(value)


def _default(field: Any) -> str:
    if field.default is PydanticUndefined:
        return "" if field.default_factory is None else "(a table)"
    value = field.default
    if value is None:
        return "none"
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, int | float):
        return _number(value)
    return str(value)


def _choice_units(text: str, choices: tuple[Any, ...]) -> tuple[tuple[str, str], ...]:
    """``(choice, unit)`` of a choice key whose text gives every choice a bracketed unit
    (``"vehicle_speed"`` [m/s] ...) before the next quoted choice; else empty."""
    pairs = []
    for choice in choices:
        head, quoted, tail = text.partition(f'"{choice}"')
        match = _CHOICE_UNIT.match(tail) if quoted else None
        if match is None:
            return ()
        pairs.append((str(choice), match.group(1).strip()))
    return tuple(pairs)


def _describe(
    section: str, name: str, field: Any, text: str, group: tuple[str, ...] = ()
) -> KeyDoc:
    kind = _kind(field.annotation)
    plain = _plain(field.annotation)
    if kind == "choice":
        allowed = ", ".join(
            f'"{v}"' if isinstance(v, str) else str(v) for v in get_args(plain)
        )
    elif section == "stiffness":
        allowed = "> 0, or inf (rigid)"
    else:
        allowed = _bounds(field)
    group = group or (name,)
    unit = unit_in(text, group.index(name), len(group)) if kind in ("number", "integer") else None
    choices = _choice_units(text, get_args(plain)) if kind == "choice" else ()
    meaning = " ".join(text.split())
    return KeyDoc(section, name, kind, unit, allowed, _default(field), meaning, choices)


@functools.cache
def key_docs() -> Mapping[str, KeyDoc]:
    """``{"section.key": KeyDoc}`` of every key of every section, in the sections' order.

    Examples
    --------
    >>> from rotcyl.config.keys import key_docs
    >>> doc = key_docs()["pneumatics.supply_pressure"]
    >>> doc.unit, doc.allowed
    ('Pa', '> 0 and <= 100000000')
    """
    out: dict[str, KeyDoc] = {}
    for section, model in SECTIONS.items():
        entries = attribute_entries(model)
        for name, field in model.model_fields.items():
            if field.exclude:
                continue  # written only by the loader (mass.from_parts)
            text, group = entries.get(name, ("", (name,)))
            out[f"{section}.{name}"] = _describe(section, name, field, text, group)
    return types.MappingProxyType(out)


def unit_of_key(section: str, name: str) -> str | None:
    """The SI unit of a numeric key (``"-"`` dimensionless), None for other keys."""
    doc = key_docs().get(f"{section}.{name}")
    return doc.unit if doc is not None else None


def unit_for(doc: KeyDoc, values: Mapping[str, Any]) -> str | None:
    """The SI unit of a number key in a section holding ``values``.

    A unit that names a choice key of its section (``[actuator unit]``) takes the unit of
    the choice made in ``values`` (else that key's default); None when the choice is not
    made (or not one the choice key knows), for the section's own check to report.

    Examples
    --------
    >>> from rotcyl.config.keys import key_docs, unit_for
    >>> doc = key_docs()["control.proportional_gain"]
    >>> unit_for(doc, {"actuator": "supply_pressure", "measure": "vehicle_speed"})
    'Pa/(m/s)'
    >>> unit_for(key_docs()["control.speed"], {"measure": "block_speed"})
    'rad/s'
    """
    unit = doc.unit
    if unit is None or not _CHOICE_WORD.search(unit):
        return unit
    docs = key_docs()
    resolved: dict[str, str] = {}
    for word in set(_CHOICE_WORD.findall(unit)):
        choice = docs.get(f"{doc.section}.{word}")
        if choice is None or not choice.choice_units:
            return None
        made = values.get(word, choice.default.strip('"'))
        units = dict(choice.choice_units)
        if not isinstance(made, str) or made not in units:
            return None
        resolved[word] = units[made]
    return _CHOICE_WORD.sub(
        lambda m: resolved[m.group(1)] if " " not in resolved[m.group(1)] or unit == m.group(0)
        else f"({resolved[m.group(1)]})",
        unit,
    )


def section_docs() -> dict[str, str]:
    """``{section: first line of its model's docstring}``, optional sections marked."""
    out = {}
    for section, model in SECTIONS.items():
        first = inspect.cleandoc(model.__doc__ or "").split("\n\n", 1)[0]
        note = " (optional section)" if section in OPTIONAL_SECTIONS else ""
        out[section] = " ".join(first.split()) + note
    return out


__all__ = ["KeyDoc", "attribute_entries", "attribute_texts", "key_docs", "section_docs", "unit_for", "unit_in", "unit_of_key", "units_in"]
