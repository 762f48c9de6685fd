"""Validated, frozen engine configuration: TOML in, SI floats inside.

The schema is public (``docs/conventions.md``, section 7). Every section is a frozen
pydantic model that forbids unknown keys and non-finite numbers; the loader in front
of pydantic turns every problem into one :class:`ConfigError` line that names the key,
the offending value and what is allowed. User text in a message is shown by
:func:`rotcyl.config_text.quote` (control characters escaped, cut at 60 characters), and
a config file is read by :func:`rotcyl.config_text.read_config_text` (a regular UTF-8
file of at most 1 MiB).

Data flow::

    preset TOML ─┐
    user TOML ───┼─ deep merge ─> --set overrides ─> unknown-key check ─> EngineConfig
    --set k=v ───┘
"""

from __future__ import annotations

import difflib
import math
import sys
import tomllib
from collections.abc import Iterable, Mapping
from importlib import resources
from pathlib import Path
from typing import Any, Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from rotcyl.air.config import Pneumatics, Tank, check_tank
from rotcyl.config_text import (
    ConfigError,
    config_label,
    escape_controls,
    key_text,
    parse_toml,
    quote,
    read_config_text,
)

#: Springs of the elastic model, in the order of its generalised coordinates.
SPRINGS = ("output1_shaft", "output2_shaft", "rod")

#: Smallest ``simulation.rtol`` [-]: scipy's solve_ivp raises any smaller rtol to 100
#: machine epsilons (with a warning), so a smaller value would not be applied.
RTOL_MIN = 100.0 * sys.float_info.epsilon
#: Default and largest ``simulation.max_samples``: output samples t_end / output_dt + 1 that
#: a run may keep. Measured peak memory of a rigid run (18 columns): 0.56 kB per sample
#: (2e5 samples: +110 MB), so the default bounds it near 1.1 GB; the air drive and the
#: elastic model keep more columns per sample.
MAX_SAMPLES_DEFAULT = 2_000_000
MAX_SAMPLES_LIMIT = 50_000_000


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


class Geometry(_Section):
    """Mechanism geometry.

    Attributes
    ----------
    stroke : float
        Piston stroke S [m]. Crank radius and crank-axis offset |OE| are S/4.
    bore : float
        Cylinder bore [m].
    piston_com_offset : float
        Piston-unit centre of mass from the rod stone (pin A), along +u [m].
    """

    stroke: float = Field(gt=0.0, le=10.0)
    bore: float = Field(gt=0.0, le=10.0)
    piston_com_offset: float = Field(ge=-10.0, le=10.0)

    @property
    def crank_radius(self) -> float:
        """Crank radius r = |OE| = S/4 [m]."""
        return self.stroke / 4.0


class Mass(_Section):
    """Masses [kg] and moments of inertia [kg m^2] of the bodies."""

    block_inertia: float = Field(ge=0.0)
    piston_mass: float = Field(ge=0.0)
    piston_inertia: float = Field(ge=0.0)
    aux_stone_mass: float = Field(ge=0.0)
    aux_stone_inertia: float = Field(ge=0.0)
    crank_inertia: float = Field(ge=0.0)
    output1_inertia: float = Field(ge=0.0)
    output2_inertia: float = Field(ge=0.0)


class Transmission(_Section):
    """Gearbox: output-1 speed / block speed [-]."""

    gear_ratio: float = Field(gt=0.0, le=1000.0)


class Damping(_Section):
    """Viscous damping (the paper's b1..b4), and the dampers of the elastic model's springs.

    The spring dampers act on the rate of their spring's deflection and default to 0; they
    matter only where the matching ``[stiffness]`` value is finite.
    """

    piston: float = Field(ge=0.0)  # [N s/m] sliding of the piston unit in the block
    block: float = Field(ge=0.0)  # [N m s/rad] on block speed
    crank: float = Field(ge=0.0)  # [N m s/rad] on crank speed
    output: float = Field(ge=0.0)  # [N m s/rad] each output shaft, on its own speed
    rod: float = Field(default=0.0, ge=0.0)  # [N s/m] rod spring, on d/dt (x - s)
    output1_shaft: float = Field(default=0.0, ge=0.0)  # [N m s/rad] on d/dt (theta1 - i_g phi)
    output2_shaft: float = Field(default=0.0, ge=0.0)  # [N m s/rad] on d/dt (theta2 - phi)


class Stiffness(_Section):
    """Compliance of the elastic model (the paper's k1, k2, k3); ``inf`` means rigid.

    Every key defaults to ``inf``: a config without ``[stiffness]`` is the rigid engine,
    and the elastic model keeps a coordinate only for each finite spring.

    Attributes
    ----------
    rod : float
        k1, connecting rod between the rod stone (pin A) and the piston unit [N/m].
    output1_shaft : float
        k2, torsion of the output-1 shaft between the gearbox output and output 1 [N m/rad].
    output2_shaft : float
        k3, torsion of the output-2 shaft between the block and output 2 [N m/rad].
    """

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=True, strict=False)

    rod: float = Field(default=math.inf, gt=0.0)
    output1_shaft: float = Field(default=math.inf, gt=0.0)
    output2_shaft: float = Field(default=math.inf, gt=0.0)

    def finite(self) -> tuple[str, ...]:
        """Names of the finite springs, in :data:`SPRINGS` order."""
        return tuple(name for name in SPRINGS if math.isfinite(getattr(self, name)))


class Environment(_Section):
    """Gravity along -z [m/s^2]; 0 for a horizontal plane of motion."""

    gravity: float = Field(ge=0.0, le=1000.0)


class Load(_Section):
    """Constant external torques [N m]; output torques resist forward (+phi) rotation."""

    output1_torque: float
    output2_torque: float
    block_drive_torque: float


class Initial(_Section):
    """Initial state: block angle [rad] (0 = TDC of cylinder 1) and speed [rad/s].

    ``springs`` sets the elastic model's initial deflections: ``"quasi_static"`` (the
    deflections that carry the initial loads, with their rates, so the springs start on the
    slow motion) or ``"unstretched"`` (zero deflection and deflection rate).
    """

    phi_block: float
    omega_block: float
    springs: Literal["quasi_static", "unstretched"] = "quasi_static"


class Simulation(_Section):
    """Integration settings."""

    t_end: float = Field(gt=0.0, le=1.0e6)  # [s]
    output_dt: float = Field(gt=0.0)  # [s]
    rtol: float = Field(ge=RTOL_MIN, lt=1.0)
    atol: float = Field(gt=0.0)
    model: Literal["rigid", "mbs", "elastic"]
    method: Literal["DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"] = "DOP853"
    elastic_method: Literal["auto", "DOP853", "RK45", "RK23", "Radau", "BDF", "LSODA"] = "auto"
    max_samples: int = Field(default=MAX_SAMPLES_DEFAULT, ge=2, le=MAX_SAMPLES_LIMIT)

    def samples(self) -> float:
        """Output samples of a run, t = 0, output_dt, ... and t_end [-] (inf if uncountable)."""
        ratio = self.t_end / self.output_dt
        if not math.isfinite(ratio):
            return math.inf
        return float(math.ceil(ratio - 1e-9) + 1)  # as rotcyl.results.sample_times

    @model_validator(mode="after")
    def _sampling(self) -> Simulation:
        if self.output_dt > self.t_end:
            raise ValueError(
                f"simulation.output_dt = {self.output_dt} is invalid: "
                f"allowed is 0 < output_dt <= t_end = {self.t_end}"
            )
        samples = self.samples()
        if samples > self.max_samples:
            raise ValueError(
                f"simulation.output_dt = {self.output_dt} with simulation.t_end = {self.t_end} "
                f"gives {samples:.0f} output samples: allowed are at most simulation.max_samples"
                f" = {self.max_samples} (raise it up to {MAX_SAMPLES_LIMIT}; ~0.6 kB of memory "
                "each), or a larger output_dt"
            )
        return self


class EngineConfig(_Section):
    """The full, resolved engine configuration (SI units, radians)."""

    def with_values(self, values: Mapping[str, Any]) -> EngineConfig:
        """A validated copy with ``{"section.key": value}`` changed, checked like ``--set``.

        Raises
        ------
        ConfigError
            An unknown key (the closest one suggested) or a value out of range.

        Examples
        --------
        >>> from rotcyl import preset
        >>> preset("paper").with_values({"geometry.bore": 0.029}).geometry.bore
        0.029
        """
        return replace(self, values)

    preset: str | None = None
    geometry: Geometry
    mass: Mass
    transmission: Transmission
    damping: Damping
    stiffness: Stiffness = Field(default_factory=Stiffness)
    environment: Environment
    load: Load
    initial: Initial
    simulation: Simulation
    pneumatics: Pneumatics | None = None
    tank: Tank | None = None

    @model_validator(mode="after")
    def _drive(self) -> EngineConfig:
        """The compressed-air drive: rigid or elastic model, and a tank needs its drive."""
        if self.pneumatics is None:
            if self.tank is not None:
                raise ValueError(
                    "tank: a [tank] needs a [pneumatics] section to feed; "
                    "allowed are [pneumatics] with [tank], or neither"
                )
            return self
        if self.simulation.model not in ("rigid", "elastic"):
            raise ValueError(
                f"simulation.model = {self.simulation.model!r} is invalid with [pneumatics]: "
                "allowed are 'rigid' and 'elastic' (the drive is not coupled to the mbs model)"
            )
        if self.tank is not None:
            check_tank(self.pneumatics, self.tank)
        return self

    @model_validator(mode="after")
    def _has_inertia(self) -> EngineConfig:
        m, g = self.mass, self.geometry
        r, e = g.crank_radius, g.piston_com_offset
        # smallest reduced inertia over a revolution: the piston term is m_p (2r - |e|)^2 at worst
        j_min = (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + self.transmission.gear_ratio**2 * m.output1_inertia
            + m.output2_inertia
            + 4.0 * r**2 * m.aux_stone_mass
            + m.piston_mass * (2.0 * r - abs(e)) ** 2
        )
        if not j_min > 0.0:
            raise ValueError(
                "mass: the mechanism has no inertia at some angle; "
                "allowed are masses and inertias >= 0 with at least one body carrying inertia"
            )
        self._elastic_inertia()
        return self

    def _elastic_inertia(self) -> None:
        """Each coordinate the elastic model keeps must carry inertia of its own."""
        m, k = self.mass, self.stiffness
        own = {
            "rod": ("mass.piston_mass", m.piston_mass),
            "output1_shaft": ("mass.output1_inertia", m.output1_inertia),
            "output2_shaft": ("mass.output2_inertia", m.output2_inertia),
        }
        for spring in k.finite():
            key, value = own[spring]
            if not value > 0.0:
                raise ValueError(
                    f"{key} = {value} is invalid with stiffness.{spring} = {getattr(k, spring)}: "
                    f"a finite spring needs a mass behind it; allowed are {key} > 0, "
                    f"or stiffness.{spring} = inf (rigid)"
                )
        r, e = self.geometry.crank_radius, self.geometry.piston_com_offset
        ig = self.transmission.gear_ratio
        # the block coordinate's own inertia, without what the finite springs split off
        j_block = (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + 4.0 * r**2 * m.aux_stone_mass
            + (0.0 if "output1_shaft" in k.finite() else ig**2 * m.output1_inertia)
            + (0.0 if "output2_shaft" in k.finite() else m.output2_inertia)
            + (0.0 if "rod" in k.finite() else m.piston_mass * (2.0 * r - abs(e)) ** 2)
        )
        if k.finite() and not j_block > 0.0:
            raise ValueError(
                "mass: with finite springs ("
                + ", ".join(f"stiffness.{s}" for s in k.finite())
                + ") the block coordinate has no inertia of its own; allowed are "
                "block, piston, stone or crank inertias > 0, or those springs = inf"
            )

    def to_dict(self) -> dict[str, Any]:
        """Plain nested dict of the resolved configuration (JSON/TOML ready).

        A rigid spring (``inf`` stiffness) is written as the string ``"inf"``: JSON has no
        infinity, and :func:`build_config` reads ``"inf"`` back as ``inf``.
        """
        data = self.model_dump(mode="python")
        data["stiffness"] = {k: "inf" if v == math.inf else v for k, v in data["stiffness"].items()}
        return data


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

#: Sections a config may leave out entirely (the compressed-air drive).
OPTIONAL_SECTIONS: tuple[str, ...] = ("pneumatics", "tank")


# --------------------------------------------------------------------------- presets


def preset_names() -> list[str]:
    """Names of the presets shipped with the package."""
    folder = resources.files("rotcyl") / "presets"
    return sorted(
        p.name.removesuffix(".toml") for p in folder.iterdir() if p.name.endswith(".toml")
    )


def preset_text(name: str) -> str:
    """The TOML text of a shipped preset (with its comments)."""
    names = preset_names()
    if name not in names:
        raise ConfigError(f"preset = {quote(name)} is unknown: allowed are {', '.join(names)}")
    return (resources.files("rotcyl") / "presets" / f"{name}.toml").read_text(encoding="utf-8")


def _deep_merge(base: Mapping[str, Any], top: Mapping[str, Any]) -> dict[str, Any]:
    out = dict(base)
    for key, value in top.items():
        if isinstance(value, Mapping) and isinstance(out.get(key), Mapping):
            out[key] = _deep_merge(out[key], value)
        else:
            out[key] = value
    return out


# --------------------------------------------------------------------------- validation


def _suggest(key: str, allowed: Iterable[str]) -> str:
    if len(key) > 200:  # no valid name is that long; spare difflib a long string
        return ""
    close = difflib.get_close_matches(key, list(allowed), n=1, cutoff=0.5)
    return f"; did you mean {close[0]!r}?" if close else ""


def _check_keys(data: Mapping[str, Any]) -> None:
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
                    f"unknown key {key_text(key, sub)}{hint} "
                    f"(allowed in [{key}]: {_names(fields)})"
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


def _explain(exc: ValidationError) -> str:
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


def _read_infinite_stiffness(data: Mapping[str, Any]) -> dict[str, Any]:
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


def _reject_non_numbers(data: Mapping[str, Any]) -> None:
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
    data = {
        k: v for k, v in data.items() if not (k in OPTIONAL_SECTIONS and v is None)
    }  # an absent drive, as to_dict() writes it
    parsed = [parse_override(item) for item in overrides]
    for path, value in parsed:
        if path == ["preset"]:
            data["preset"] = value
    _check_keys(data)
    preset = data.get("preset")
    if preset is not None:
        if not isinstance(preset, str):
            raise ConfigError(f"preset must be a string: allowed are {', '.join(preset_names())}")
        base = parse_toml(preset_text(preset), f"preset {quote(preset)}")
        data = _deep_merge(base, data)
    for path, value in parsed:
        if path == ["preset"]:
            continue
        if len(path) != 2:
            raise ConfigError(f"override {key_text(*path)}: expected section.key=value")
        _check_keys({path[0]: {path[1]: value}})
        data = _deep_merge(data, {path[0]: {path[1]: value}})
    _check_keys(data)
    data = _read_infinite_stiffness(data)
    _reject_non_numbers(data)
    try:
        return EngineConfig.model_validate(data)
    except ValidationError as exc:
        raise ConfigError(_explain(exc)) from None


def load_config(path: str | Path | None = None, overrides: Iterable[str] = ()) -> EngineConfig:
    """Read a TOML config file (or none: the ``paper`` preset) and resolve it.

    Parameters
    ----------
    path : str or Path, optional
        The config file: a regular, UTF-8 encoded TOML file of at most 1 MiB
        (:data:`rotcyl.config_text.MAX_CONFIG_BYTES`). None starts from the ``paper`` preset.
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
    return build_config(parse_toml(text, config_label(path)), overrides)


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
    if with_preset and data.get("preset") is not None:
        lines.append(f'preset = "{data["preset"]}"')
    for section in SECTIONS:
        if data[section] is None:
            continue  # an absent optional section ([pneumatics], [tank])
        lines.append("")
        lines.append(f"[{section}]")
        for key, value in data[section].items():
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines).lstrip("\n") + "\n"


def _toml_value(value: Any) -> str:
    if value == "inf":
        return "inf"  # a rigid spring: TOML's own infinity
    if isinstance(value, str):
        return f'"{value}"'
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
        _check_keys({section: {key: value}})
        if isinstance(value, np.generic):
            value = value.item()
        field = SECTIONS[section].model_fields.get(key)
        as_float = (
            isinstance(value, int)
            and not isinstance(value, bool)
            and field is not None
            and field.annotation is float
        )
        data[section] = {**(data[section] or {}), key: float(value) if as_float else value}
    return build_config(data)
