"""The numeric keys of a config with their units: what an FMU exposes as parameters.

The unit and meaning of each key are read from its section's numpydoc docstring (the
``name : type`` entry under ``Attributes``, its first ``[unit]``), the one place the
configuration documents them.
"""

from __future__ import annotations

import inspect
import math
import re
from dataclasses import dataclass
from functools import cache

from rotcyl.config.sections import EngineConfig


@dataclass(frozen=True)
class ConfigKey:
    """One numeric key of a config.

    Attributes
    ----------
    name : str
        Dotted key, ``"section.key"``.
    value : float
        Its value in the config [SI].
    unit : str
        SI unit from the section's docstring (``""`` when it states none, ``"-"`` for a
        ratio).
    description : str
        The docstring's first sentence of the key.
    integer : bool
        The key holds an integer (a count).
    """

    name: str
    value: float
    unit: str
    description: str
    integer: bool = False


#: Units of keys their section documents in words only (by key, then by name ending).
_UNITS_BY_KEY = {
    "transmission.gear_ratio": "-",
    "environment.gravity": "m/s^2",
    "initial.phi_block": "rad",
    "initial.omega_block": "rad/s",
    "simulation.t_end": "s",
    "simulation.output_dt": "s",
    "simulation.rtol": "-",
    "simulation.atol": "-",
    "simulation.max_samples": "-",
    "pneumatics.active_chambers": "-",
}
_UNITS_BY_ENDING = (
    ("_inertia", "kg m^2"),
    ("_mass", "kg"),
    ("_unbalance", "kg m"),
    ("_torque", "N m"),
    ("_radius", "m"),
    ("_pressure", "Pa"),
    ("_temperature", "K"),
    ("_volume", "m^3"),
)
_COMMENT = re.compile(r"^\s+(\w+)\s*:[^#\n]*#:?\s*\[([^\]]+)\]\s*(.*)$", re.MULTILINE)
_ENTRY = re.compile(r"^(\s*)(\w+(?:\s*,\s*\w+)*)\s*:\s*[^\n]*\n((?:\1\s+[^\n]*\n?)*)", re.MULTILINE)
_UNIT = re.compile(r"\[([^\]]+)\]")


@cache
def _documented(section_class: type) -> dict[str, tuple[str, str]]:
    """``{field: (unit, first sentence)}`` from a section class's ``Attributes`` docstring."""
    doc = inspect.getdoc(section_class) or ""
    _, _, attributes = doc.partition("Attributes\n----------\n")
    out: dict[str, tuple[str, str]] = {}
    for match in _ENTRY.finditer(attributes + "\n"):
        text = " ".join(match.group(3).split())
        units = _UNIT.findall(text)
        sentence = text.split(". ")[0].rstrip(".")
        names = re.split(r"\s*,\s*", match.group(2))
        if len(names) > 1:  # "a, b : float" with one [unit] each, in order, or none known
            units = units if len(units) >= len(names) else [""] * len(names)
        for name, unit in zip(names, units or [""], strict=False):
            out.setdefault(name, (unit, sentence))
        for name in names[len(units or [""]) :]:
            out.setdefault(name, ("", sentence))
    try:
        source = inspect.getsource(section_class)
    except (OSError, TypeError):  # pragma: no cover - installed without sources
        source = ""
    for match in _COMMENT.finditer(source):
        name, unit, text = match.groups()
        if not out.get(name, ("", ""))[0]:
            out[name] = (unit, text.strip().rstrip("."))
    return out


def _unit_by_name(section: str, key: str) -> str:
    """The unit of a key its section leaves undocumented, from the key's name."""
    dotted = f"{section}.{key}"
    if dotted in _UNITS_BY_KEY:
        return _UNITS_BY_KEY[dotted]
    if section == "friction" and not key.endswith("_radius"):
        return "-" if key != "velocity_scale" else "m/s"
    for ending, unit in _UNITS_BY_ENDING:
        if key.endswith(ending):
            return unit
    return ""


def numeric_keys(config: EngineConfig) -> list[ConfigKey]:
    """Every finite numeric key of ``config``, in section order.

    Booleans, strings, lists, absent (None) and infinite values (a rigid spring) are left
    out: they choose a model, not a value in it.
    """
    out: list[ConfigKey] = []
    for section_name in type(config).model_fields:
        section = getattr(config, section_name)
        if section is None or not hasattr(type(section), "model_fields"):
            continue
        docs = _documented(type(section))
        for key in type(section).model_fields:
            value = getattr(section, key)
            if isinstance(value, bool) or not isinstance(value, int | float):
                continue
            if not math.isfinite(value):
                continue
            unit, text = docs.get(key, ("", ""))
            unit = unit or _unit_by_name(section_name, key)
            out.append(
                ConfigKey(
                    name=f"{section_name}.{key}",
                    value=float(value),
                    unit=unit,
                    description=text,
                    integer=isinstance(value, int),
                )
            )
    return out
