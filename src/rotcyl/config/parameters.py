"""Validated, frozen engine configuration: TOML in, SI floats inside.

The schema is public (``docs/conventions.md``, section 7). Every section is a frozen
pydantic model that forbids unknown keys and non-finite numbers; the loader in front
of pydantic turns every problem into one :class:`ConfigError` line that names the key,
the offending value and what is allowed. User text in a message is shown by
:func:`rotcyl.config.text.quote` (control characters escaped, cut at 60 characters), and
a config file is read by :func:`rotcyl.config.text.read_config_text` (a regular UTF-8
file of at most 1 MiB). The section models are in :mod:`rotcyl.config.sections`, the checks
of a raw mapping and their messages in :mod:`rotcyl.config.checks`; this module re-exports
their public names (``__all__``), so ``from rotcyl.config.parameters import ...`` keeps working.

Data flow::

    preset TOML ─┐
    user TOML ───┼─ deep merge ─> --set overrides ─> unknown-key check ─> quantities
    --set k=v ───┘    ("6 bar" -> 6e5, rotcyl.config.units) ─> number checks ─> EngineConfig
"""

from __future__ import annotations

import json
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import ValidationError

from rotcyl.config.checks import (
    OPTIONAL_SECTIONS,
    SECTIONS,
    check_keys,
    explain,
    parse_override,
    read_infinite_stiffness,
    reject_non_numbers,
)
from rotcyl.config.sections import (
    MAX_SAMPLES_DEFAULT,
    MAX_SAMPLES_LIMIT,
    RTOL_MIN,
    SPRINGS,
    Damping,
    EngineConfig,
    Environment,
    Geometry,
    Initial,
    Mass,
    Simulation,
    Stiffness,
    Transmission,
)
from rotcyl.config.system import Load, resolve_files
from rotcyl.config.text import (
    config_label,
    key_text,
    parse_toml,
    preset_names,
    preset_text,
    quote,
    read_config_text,
)
from rotcyl.config.units import read_quantities
from rotcyl.errors import ConfigError

__all__ = [
    "ELASTIC_SYMBOL_TABLE",
    "MAX_SAMPLES_DEFAULT",
    "MAX_SAMPLES_LIMIT",
    "OPTIONAL_SECTIONS",
    "RTOL_MIN",
    "SECTIONS",
    "SPRINGS",
    "SYMBOL_TABLE",
    "ConfigError",
    "Damping",
    "EngineConfig",
    "Environment",
    "Geometry",
    "Initial",
    "Load",
    "Mass",
    "Simulation",
    "Stiffness",
    "Transmission",
    "build_config",
    "elastic_parameter_vector",
    "load_config",
    "parameter_vector",
    "parse_override",
    "preset_config",
    "preset_names",
    "preset_text",
    "replace",
    "to_toml",
]


# --------------------------------------------------------------------------- presets


def _deep_merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


def build_config(data: Mapping[str, Any], overrides: Iterable[str] = ()) -> EngineConfig:
    """Resolve a config mapping (plus ``--set`` overrides) into a validated EngineConfig.

    Parameters
    ----------
    data : mapping
        Parsed TOML. ``preset = NAME`` starts from a shipped preset; other keys override it.
    overrides : iterable of str
        ``section.key=value`` items, applied last.

    Raises
    ------
    ConfigError
        One line naming the offending key, its value and what is allowed.
    """
    # an optional section given as None (as to_dict() writes an absent one) is absent, even
    # where the preset has it: a config with its vehicle taken off reads back without it
    dropped = [k for k, v in data.items() if k in OPTIONAL_SECTIONS and v is None]
    data = {k: v for k, v in data.items() if k not in dropped}
    parsed = [parse_override(item) for item in overrides]
    for path, value in parsed:
        if path == ["preset"]:
            data["preset"] = value
    check_keys(data)
    preset = data.get("preset")
    if preset is not None:
        if not isinstance(preset, str):
            raise ConfigError(f"preset must be a string: allowed are {', '.join(preset_names())}")
        base = parse_toml(preset_text(preset), f"preset {quote(preset)}")
        data = _deep_merge({k: v for k, v in base.items() if k not in dropped}, data)
    for path, value in parsed:
        if path == ["preset"]:
            continue
        if len(path) != 2:
            raise ConfigError(f"override {key_text(*path)}: expected section.key=value")
        check_keys({path[0]: {path[1]: value}})
        data = _deep_merge(data, {path[0]: {path[1]: value}})
    check_keys(data)
    data = read_infinite_stiffness(data)
    data = read_quantities(data)  # "6 bar" -> 6e5: the one place a unit is read
    reject_non_numbers(data)
    try:
        return EngineConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(explain(exc)) from None


def load_config(path: str | Path | None = None, overrides: Iterable[str] = ()) -> EngineConfig:
    """Read a TOML config file (or none: the ``paper`` preset) and resolve it.

    Parameters
    ----------
    path : str or Path, optional
        The config file: a regular, UTF-8 encoded TOML file of at most 1 MiB
        (:data:`rotcyl.config.text.MAX_CONFIG_BYTES`). None starts from the ``paper`` preset.
    overrides : iterable of str
        ``section.key=value`` items (``--set``), applied last.

    Raises
    ------
    ConfigError
        One line naming the file or key and what is allowed, for every problem of the
        input: unreadable, too large or not a regular file, not UTF-8, not TOML, unknown
        keys, wrong types, values out of range.
    """
    if path is None:
        return build_config({"preset": "paper"}, overrides)
    text = read_config_text(path)
    data = resolve_files(parse_toml(text, config_label(path)), Path(path).resolve().parent)
    return build_config(data, overrides)


def preset_config(name: str, overrides: Iterable[str] = ()) -> EngineConfig:
    """A shipped preset, optionally with ``--set`` style overrides."""
    return build_config({"preset": name}, overrides)


def to_toml(config: EngineConfig, with_preset: bool = True) -> str:
    """Serialise a resolved configuration to TOML (round-trips through :func:`build_config`).

    Every value is written. ``with_preset`` False leaves out the ``preset`` line, so the
    text stands alone whatever the shipped presets become.
    """
    lines: list[str] = []
    data = config.to_dict()
    if with_preset and data.get("preset") is not None and not _drops_a_section(data):
        lines.append(f'preset = "{data["preset"]}"')
    for section in SECTIONS:
        if data.get(section) is None:
            continue  # an absent optional section ([pneumatics], [tank], [parts])
        _toml_table(lines, section, data[section])
    return "\n".join(lines).lstrip("\n") + "\n"


def _drops_a_section(data: Mapping[str, Any]) -> bool:
    """Whether the config leaves out an optional section its preset has: a ``preset`` line
    would bring it back on reading, so the text then stands alone."""
    base = parse_toml(preset_text(data["preset"]), f"preset {quote(data['preset'])}")
    return any(data.get(name) is None and name in base for name in OPTIONAL_SECTIONS)


def _toml_table(lines: list[str], name: str, table: Mapping[str, Any]) -> None:
    """``[name]`` with its values, then each nested table (``[parts.materials.x]``)."""
    if "." not in name or any(not isinstance(v, Mapping) for v in table.values()):
        lines.append("")
        lines.append(f"[{name}]")
    for key, value in table.items():
        if value is None or isinstance(value, Mapping):
            continue  # an optional key left unset (TOML has no null): its default
        lines.append(f"{key} = {_toml_value(value)}")
    for key, value in table.items():
        if isinstance(value, Mapping) and value:
            _toml_table(lines, f"{name}.{key}", value)


def _toml_value(value: Any) -> str:
    if isinstance(value, list | tuple):  # a table of a load law or a control profile
        return "[" + ", ".join(_toml_value(v) for v in value) + "]"
    if value == "inf":
        return "inf"  # a rigid spring: TOML's own infinity
    if isinstance(value, str):
        return json.dumps(value, ensure_ascii=False)  # a TOML basic string, quotes escaped
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    return repr(float(value))


# --------------------------------------------------------------------------- model symbols

#: The model parameters in the order the derived functions take them:
#: (symbol, config section, config key, unit, meaning). Paper symbols: docs/conventions.md.
SYMBOL_TABLE: tuple[tuple[str, str, str, str, str], ...] = (
    ("r", "geometry", "crank_radius", "m", "crank radius = |OE| = stroke/4"),
    (
        "e",
        "geometry",
        "piston_com_offset",
        "m",
        "piston-unit centre of mass from rod stone along u",
    ),
    ("m_p", "mass", "piston_mass", "kg", "piston unit (pistons, rod, rod stone)"),
    ("I_p", "mass", "piston_inertia", "kg m^2", "piston unit about its centre of mass"),
    ("m_s", "mass", "aux_stone_mass", "kg", "auxiliary stone"),
    ("I_s", "mass", "aux_stone_inertia", "kg m^2", "auxiliary stone about its centre of mass"),
    ("I_b", "mass", "block_inertia", "kg m^2", "functional block about O"),
    ("I_c", "mass", "crank_inertia", "kg m^2", "crankshaft about E"),
    ("I_o1", "mass", "output1_inertia", "kg m^2", "gearbox-side output shaft"),
    ("I_o2", "mass", "output2_inertia", "kg m^2", "plain output shaft"),
    ("i_g", "transmission", "gear_ratio", "-", "output-1 speed / block speed"),
    ("g", "environment", "gravity", "m/s^2", "gravity along -z"),
    ("b_p", "damping", "piston", "N s/m", "piston sliding in the block"),
    ("b_b", "damping", "block", "N m s/rad", "block bearings"),
    ("b_c", "damping", "crank", "N m s/rad", "crank bearings"),
    ("b_o", "damping", "output", "N m s/rad", "each output shaft"),
    ("T_1", "load", "output1_torque", "N m", "torque resisting output 1"),
    ("T_2", "load", "output2_torque", "N m", "torque resisting output 2"),
    ("T_d", "load", "block_drive_torque", "N m", "torque driving the block"),
)


#: The extra parameters of the elastic model, in the order its derived functions take them
#: after :data:`SYMBOL_TABLE`. A stiffness of ``inf`` removes its spring (and coordinate).
ELASTIC_SYMBOL_TABLE: tuple[tuple[str, str, str, str, str], ...] = (
    ("k_1", "stiffness", "rod", "N/m", "connecting rod, stone to piston unit (paper k1)"),
    ("k_2", "stiffness", "output1_shaft", "N m/rad", "output-1 shaft torsion (paper k2)"),
    ("k_3", "stiffness", "output2_shaft", "N m/rad", "output-2 shaft torsion (paper k3)"),
    ("b_r", "damping", "rod", "N s/m", "rod spring damper, on the deflection rate"),
    ("b_s1", "damping", "output1_shaft", "N m s/rad", "output-1 shaft damper, on the twist rate"),
    ("b_s2", "damping", "output2_shaft", "N m s/rad", "output-2 shaft damper, on the twist rate"),
)


def elastic_parameter_vector(config: EngineConfig) -> tuple[float, ...]:
    """The elastic model's parameters: :data:`SYMBOL_TABLE`, then :data:`ELASTIC_SYMBOL_TABLE`."""
    extra = tuple(
        float(getattr(getattr(config, section), key))
        for _, section, key, _, _ in ELASTIC_SYMBOL_TABLE
    )
    return parameter_vector(config) + extra


def parameter_vector(config: EngineConfig) -> tuple[float, ...]:
    """The model parameters of ``config`` in :data:`SYMBOL_TABLE` order (SI units)."""
    return tuple(
        float(getattr(getattr(config, section), key)) for _, section, key, _, _ in SYMBOL_TABLE
    )


def replace(config: EngineConfig, values: Mapping[str, Any]) -> EngineConfig:
    """A validated copy of ``config`` with ``{"section.key": value}`` changed."""
    data = config.to_dict()
    for dotted, value in values.items():
        section, _, key = dotted.partition(".")
        check_keys({section: {key: value}})
        if isinstance(value, np.generic):
            value = value.item()
        field = SECTIONS[section].model_fields.get(key)
        as_float = (
            isinstance(value, int)
            and not isinstance(value, bool)
            and field is not None
            and field.annotation is float
        )
        data[section] = {**(data.get(section) or {}), key: float(value) if as_float else value}
    return build_config(data)
