"""Quantities with units in a configuration: ``"6 bar"`` in, 6e5 (SI) stored.

A number key may be given as a string holding a number and a unit, in a TOML file or a
``--set`` item: ``supply_pressure = "6 bar"``, ``omega_block = "1500 rpm"``,
``bore = "32 mm"``, ``supply_temperature = "20 degC"``, ``admission_end = "90 deg"``. The
string is parsed with pint, checked against the key's unit (from the section models'
docstrings, :mod:`rotcyl.config.keys`) and replaced by the value in that SI unit before the
models see it, so ``"6 bar"`` runs bit for bit as ``6e5``. A plain number is SI, as always.
An angle is a quantity of its own here: a key in ``rad`` or ``rad/s`` takes only an angle
unit (``"90 deg"``, ``"1500 rpm"``), and a dimensionless key none, though pint counts the
radian as dimensionless.

:func:`read_quantities` is the one place a config's strings become numbers; pint is
imported only when a string needs it. :func:`display_text` writes a value back in a unit
of the user's choice (``rotcyl show-config --units bar,mm,rpm``).
"""

from __future__ import annotations

import functools
import math
import re
import tomllib
from collections.abc import Iterable, Mapping
from typing import Any

from rotcyl.config.keys import key_docs, unit_for
from rotcyl.config.text import key_text, quote
from rotcyl.errors import ConfigError

#: Pint's names of the angle units (the radian is dimensionless in pint).
_ANGLE_UNITS = frozenset(
    {
        "radian", "degree", "arcminute", "arcsecond", "revolution", "turn", "gradian",
        "revolutions_per_minute", "revolutions_per_second", "degree_per_second",
    }
)
#: Key units that take only an angle unit (pint would take "0.5" or "3 Hz" for them).
_ANGLE_KEYS = ("rad", "rad/s")
#: The quantity a key's SI unit stands for, for the messages.
_QUANTITY = {
    "m": "a length", "Pa": "a pressure", "K": "a temperature", "rad": "an angle",
    "rad/s": "an angular velocity", "s": "a time", "kg": "a mass", "kg m^2": "a moment of inertia",
    "m^3": "a volume", "N": "a force", "N m": "a torque", "W": "a power", "J": "an energy",
    "m/s^2": "an acceleration", "N/m": "a stiffness", "N m/rad": "a torsional stiffness",
    "kg m": "a static moment", "m/s": "a velocity", "kg/m^3": "a density", "h": "a time",
}
#: A quantity string: a number, then a unit that starts with a letter, ``%``, ``°`` or ``µ``.
_QUANTITY_TEXT = re.compile(r"^\s*[-+]?(\d[\d_]*\.?\d*|\.\d+)([eE][-+]?\d+)?\s*[A-Za-z%°µ].*$")


@functools.cache
def registry() -> Any:
    """The pint unit registry (one per process, built on first use: pint takes ~0.3 s)."""
    import pint

    return pint.UnitRegistry(autoconvert_offset_to_baseunit=True)


def _pint_unit(unit: str) -> str:
    """A docstring unit in pint's syntax: ``"kg m^2"`` -> ``"kg * m ** 2"``, ``"-"`` -> ``""``."""
    if unit.strip() == "-":
        return "dimensionless"
    text = unit.replace("^", "**")
    return re.sub(r"(?<=[\w)])\s+(?=[\w(])", " * ", text)


def _is_angle(units: Any) -> bool:
    return any(name in _ANGLE_UNITS for name in units._units)


def _expected(unit: str) -> str:
    return f"{_QUANTITY.get(unit, 'a quantity')} in {unit}" if unit != "-" else "a number [-]"


def to_si(section: str, name: str, text: str, unit: str) -> float:
    """The value of ``text`` (``"6 bar"``) in the key's SI ``unit`` (``"Pa"``).

    Raises
    ------
    ConfigError
        Text that is not a quantity, or a quantity of another dimension than the key's:
        ``pneumatics.supply_pressure = '32 mm' has the wrong dimension: expected a
        pressure in Pa (e.g. '6 bar')``.
    """
    import pint

    ureg = registry()
    key = key_text(section, name)
    try:
        quantity = ureg.Quantity(text.strip())
        target = ureg.Quantity(1.0, _pint_unit(unit))
    except (pint.errors.PintError, AttributeError, TypeError, ValueError, SyntaxError) as exc:
        reason = str(exc).splitlines()[0][:80] if str(exc) else type(exc).__name__
        raise ConfigError(
            f"{key} = {quote(text)} is not a quantity ({reason}): allowed is a number in "
            f"{unit}, or a number with a unit of {_expected(unit)} (e.g. {_example(unit)})"
        ) from None
    if not isinstance(quantity, ureg.Quantity) or not isinstance(quantity.magnitude, int | float):
        raise ConfigError(
            f"{key} = {quote(text)} is not a quantity: allowed is a number with a unit, "
            f"e.g. {_example(unit)}"
        )
    same = quantity.dimensionality == target.dimensionality
    if not same or (unit in _ANGLE_KEYS and not _is_angle(quantity.units)):
        raise ConfigError(
            f"{key} = {quote(text)} has the wrong dimension: expected {_expected(unit)} "
            f"(e.g. {_example(unit)})"
        )
    if unit == "-" and _is_angle(quantity.units):
        raise ConfigError(f"{key} = {quote(text)} is an angle: expected a number [-]")
    try:
        value = float(quantity.to(target.units).magnitude)
    except (pint.errors.PintError, OverflowError) as exc:  # pragma: no cover - same dimension
        raise ConfigError(f"{key} = {quote(text)} cannot be converted to {unit} ({exc})") from None
    return value


def _example(unit: str) -> str:
    examples = {
        "Pa": "'6 bar'", "m": "'32 mm'", "K": "'20 degC'", "rad": "'90 deg'",
        "rad/s": "'1500 rpm'", "s": "'2 s'", "kg": "'300 g'", "m^3": "'3 cm^3'",
        "-": "'30 %'",
    }
    return examples.get(unit, f"'1 {unit}'")


def looks_like_quantity(value: Any) -> bool:
    """A string that starts with a number and goes on with a unit (``"6 bar"``, ``"90deg"``)."""
    return isinstance(value, str) and bool(_QUANTITY_TEXT.match(value))


def read_quantities(data: Mapping[str, Any]) -> dict[str, Any]:
    """``data`` with every quantity string of a number key replaced by its SI value.

    Other values are left as they are (the loader's checks judge them): a plain number is
    SI already, a string without a unit is a wrong type, ``"inf"`` a rigid spring.

    Raises
    ------
    ConfigError
        A quantity of the wrong dimension, or text that pint cannot read.
    """
    docs = key_docs()
    out: dict[str, Any] = dict(data)
    for section, values in data.items():
        if not isinstance(values, Mapping):
            continue
        fixed = dict(values)
        for name, value in values.items():
            doc = docs.get(f"{section}.{name}")
            if doc is None or doc.unit is None or not looks_like_quantity(value):
                continue
            unit = unit_for(doc, values)
            if unit is None:  # a unit that follows a choice not made: the section reports it
                continue
            number = to_si(section, name, value, unit)
            fixed[name] = int(number) if doc.kind == "integer" and number.is_integer() else number
        out[section] = fixed
    return out


def display_units(texts: Iterable[str]) -> list[Any]:
    """The pint units of ``--units bar,mm,rpm``.

    Raises
    ------
    ConfigError
        A unit pint does not know.
    """
    import pint

    ureg = registry()
    found = []
    for text in texts:
        try:
            found.append(ureg.Unit(text.strip()))
        except (pint.errors.PintError, AttributeError, TypeError, ValueError, SyntaxError):
            raise ConfigError(
                f"unit {quote(text)} is unknown: allowed are units such as bar, kPa, mm, rpm, "
                "deg, degC, g, cm^3"
            ) from None
    return found


def display_text(value: float, unit: str, shown: Iterable[Any]) -> str | None:
    """``value`` [``unit``] as ``"6 bar"`` in the first of ``shown`` of its dimension.

    Returns None when none of ``shown`` fits the key (the value is then shown in SI). The
    number keeps 15 significant digits, so the text reads back to the same float to
    within a rounding of the conversion.
    """
    if not math.isfinite(value):
        return None
    ureg = registry()
    target = ureg.Quantity(value, _pint_unit(unit))
    for choice in shown:
        if unit == "-" or (target.dimensionality != ureg.Quantity(1.0, choice).dimensionality):
            continue
        if (unit in _ANGLE_KEYS) != _is_angle(ureg.Quantity(1.0, choice).units):
            continue  # degrees for angles only, rpm for speeds only
        magnitude = float(target.to(choice).magnitude)
        return f"{magnitude:.15g} {choice:~}".replace("°C", "degC")
    return None


_TOML_LINE = re.compile(
    r"^(?P<lead>\s*(?P<key>[A-Za-z0-9_]+)\s*=\s*)(?P<value>[-+]?[0-9][0-9_.eE+-]*)(?P<rest>\s*(#.*)?)$"
)
_TOML_TABLE = re.compile(r"^\s*\[(?P<name>[A-Za-z0-9_.]+)\]\s*(#.*)?$")


def toml_in_units(text: str, units: Iterable[str]) -> str:
    """A config's TOML text with each number written in the first of ``units`` that fits.

    ``supply_pressure = 6.0e5  # [Pa] ...`` becomes ``supply_pressure = "6 bar"  # [Pa]
    ...``; comments, order and every other line stay as they are, and the text reads back
    to the same config (to the rounding of 15 significant digits).

    Raises
    ------
    ConfigError
        A unit pint does not know.
    """
    shown = display_units(units)
    docs = key_docs()
    try:
        data: Mapping[str, Any] = tomllib.loads(text)
    except tomllib.TOMLDecodeError:
        data = {}
    section = ""
    lines = []
    for line in text.splitlines(keepends=True):
        body = line.rstrip("\r\n")
        end = line[len(body) :]
        table = _TOML_TABLE.match(body)
        if table:
            section = table["name"]
        match = _TOML_LINE.match(body)
        doc = docs.get(f"{section}.{match['key']}") if match else None
        values = data.get(section, {})
        unit = unit_for(doc, values if isinstance(values, Mapping) else {}) if doc else None
        if match and unit is not None:
            try:
                value = float(match["value"].replace("_", ""))
            except ValueError:
                value = math.nan
            written = display_text(value, unit, shown)
            if written is not None:
                head = f'{match["lead"]}"{written}"'
                rest = match["rest"]
                comment = rest.lstrip()
                if comment:  # keep the comment's column where the new value leaves room
                    column = len(body) - len(comment)
                    rest = " " * max(1, column - len(head)) + comment
                body = head + rest
        lines.append(body + end)
    return "".join(lines)


__all__ = ["display_text", "display_units", "looks_like_quantity", "read_quantities", "registry", "to_si", "toml_in_units"]
