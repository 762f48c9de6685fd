"""The parameters of an identification: checked config keys, their units, bounds and scales.

Any numeric key of the configuration may be fitted (``mass.block_inertia``,
``damping.block``, ``friction.valve_plate_torque``, ``pneumatics.dead_volume``,
``leakage.piston_gap_height``, ...), with bounds ``(low, high)`` inside the key's valid
range (the schema's, :mod:`rotcyl.config_sections`), or ``None`` for that whole range. A
key may also be scoped to one record, ``NAME:key`` (the record's own initial speed
``coast:initial.omega_block``): it then changes that record's run only.

Refused, in one line naming the key: an unknown key, a key that is not a number
(``simulation.model``), a solver setting (``[simulation]``: not a property of the engine),
a key whose section the config lacks or whose value is unset, bounds outside the valid
range or not ``low < high``, and a start value outside the bounds.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from annotated_types import Ge, Gt, Le, Lt

from rotcyl.config.checks import SECTIONS
from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError

#: Units of the config keys by section and name ending (first match wins).
_UNIT_RULES: tuple[tuple[str, str, str], ...] = (
    ("geometry", "", "m"),
    ("mass", "_inertia", "kg m^2"),
    ("mass", "_mass", "kg"),
    ("mass", "_unbalance", "kg m"),
    ("transmission", "", "-"),
    ("damping", "piston", "N s/m"),
    ("damping", "rod", "N s/m"),
    ("damping", "", "N m s/rad"),
    ("stiffness", "rod", "N/m"),
    ("stiffness", "", "N m/rad"),
    ("bearings", "", "N/m"),
    ("friction", "_radius", "m"),
    ("friction", "_force", "N"),
    ("friction", "_torque", "N m"),
    ("friction", "velocity_scale", "m/s"),
    ("friction", "", "-"),
    ("environment", "", "m/s^2"),
    ("load", "", "N m"),
    ("initial", "phi_block", "rad"),
    ("initial", "omega_block", "rad/s"),
    ("pneumatics", "_pressure", "Pa"),
    ("pneumatics", "_temperature", "K"),
    ("pneumatics", "_volume", "m^3"),
    ("pneumatics", "_conductance", "m^3/(s Pa)"),
    ("pneumatics", "_ratio", "-"),
    ("pneumatics", "_coefficient", "W/(m^2 K)"),
    ("pneumatics", "", "rad"),
    ("tank", "volume", "m^3"),
    ("tank", "_pressure", "Pa"),
    ("tank", "_temperature", "K"),
    ("tank", "_conductance", "W/K"),
    ("leakage", "_coefficient", "-"),
    ("leakage", "_ratio", "-"),
    ("leakage", "", "m"),
    ("lines", "_volume", "m^3"),
    ("lines", "_conductance", "m^3/(s Pa)"),
    ("lines", "_ratio", "-"),
    ("lines", "_droop", "Pa s/kg"),
    ("heat", "_capacity", "J/K"),
    ("heat", "_conductance", "W/K"),
    ("heat", "_temperature", "K"),
    ("heat", "", "-"),
)
#: Sections whose keys are not properties of the engine.
_NOT_FITTED = ("simulation",)


def key_unit(key: str) -> str:
    """The SI unit of a config key (``mass.block_inertia`` -> ``kg m^2``)."""
    section, _, name = key.partition(".")
    for sec, ending, unit in _UNIT_RULES:
        if sec == section and name.endswith(ending):
            return unit
    return "-"


@dataclass(frozen=True)
class FitParameter:
    """One fitted parameter.

    Attributes
    ----------
    key : str
        As given: ``section.key``, or ``RECORD:section.key`` for one record only.
    config_key : str
        The config key it sets.
    record : str or None
        The record it is scoped to; None: every record.
    unit : str
        SI unit of the key.
    initial : float
        Start value (the config's, or the record's for a scoped key) [unit].
    lower, upper : float
        Bounds of the fit [unit] (may be infinite where the valid range is).
    scale : float
        Typical size [unit]: |initial|, else the bounds' width, else 1; the fit works in
        ``value / scale``.
    """

    key: str
    config_key: str
    record: str | None
    unit: str
    initial: float
    lower: float
    upper: float
    scale: float


def valid_range(key: str) -> tuple[float, float, bool, bool]:
    """``(low, high, low_open, high_open)`` of a numeric config key (schema limits)."""
    section, _, name = key.partition(".")
    lo, hi, lo_open, hi_open = -math.inf, math.inf, False, False
    for item in SECTIONS[section].model_fields[name].metadata:
        if isinstance(item, Ge):
            lo = float(item.ge)
        elif isinstance(item, Gt):
            lo, lo_open = float(item.gt), True
        elif isinstance(item, Le):
            hi = float(item.le)
        elif isinstance(item, Lt):
            hi, hi_open = float(item.lt), True
    return lo, hi, lo_open, hi_open


def _range_text(lo: float, hi: float, lo_open: bool, hi_open: bool) -> str:
    left = "(" if lo_open or math.isinf(lo) else "["
    right = ")" if hi_open or math.isinf(hi) else "]"
    return f"{left}{lo:g}, {hi:g}{right}"


def check_key(config: EngineConfig, key: str, who: str = "fit") -> float:
    """The current value of a numeric config key, or a one-line ConfigError."""
    section, dot, name = key.partition(".")
    where = f"{who} key {quote(key)}"
    if not dot or section not in SECTIONS or name not in SECTIONS[section].model_fields:
        from difflib import get_close_matches

        names = [f"{s}.{k}" for s, m in SECTIONS.items() for k in m.model_fields]
        close = get_close_matches(key, names, n=1)
        hint = f"; did you mean {quote(close[0])}?" if close else ""
        raise ConfigError(f"{where} is not a config key{hint} (allowed: section.key, as --set)")
    if section in _NOT_FITTED:
        raise ConfigError(
            f"{where} is a solver setting: allowed are keys of the engine's sections "
            f"(geometry, mass, damping, friction, load, pneumatics, ...)"
        )
    annotation = SECTIONS[section].model_fields[name].annotation
    if annotation not in (float, float | None):
        raise ConfigError(f"{where} is not a number: allowed are numeric keys")
    block = getattr(config, section)
    if block is None:
        raise ConfigError(f"{where}: the config has no [{section}] section to fit it in")
    value = getattr(block, name)
    if value is None:
        raise ConfigError(f"{where} has no value in the config: allowed is a key with a value")
    if not math.isfinite(value):
        raise ConfigError(f"{where} is {value} in the config: allowed is a finite start value")
    return float(value)


def fit_parameter(
    key: str, config_key: str, record: str | None, start: float, bounds: Sequence[float] | None
) -> FitParameter:
    """A checked :class:`FitParameter` (``start`` from :func:`check_key`)."""
    lo, hi, lo_open, hi_open = valid_range(config_key)
    where = f"fit[{quote(key)}]"
    valid = _range_text(lo, hi, lo_open, hi_open)
    if bounds is None:
        lower, upper = lo, hi
    else:
        try:
            lower, upper = (float(b) for b in bounds)
        except (TypeError, ValueError):
            raise ConfigError(
                f"{where} = {bounds!r} is invalid: allowed is (low, high) or None"
            ) from None
        if not (lower < upper) or math.isnan(lower) or math.isnan(upper):
            raise ConfigError(f"{where} = ({lower:g}, {upper:g}) is invalid: allowed is low < high")
        below = lower < lo or (lo_open and lower <= lo)
        above = upper > hi or (hi_open and upper >= hi)
        if below or above:
            raise ConfigError(
                f"{where} = ({lower:g}, {upper:g}) is outside the valid range {valid} of "
                f"{config_key}: allowed are bounds inside it"
            )
    if not lower <= start <= upper or (start == lo and lo_open) or (start == hi and hi_open):
        raise ConfigError(
            f"{where}: the start value {start:g} lies outside the bounds ({lower:g}, {upper:g}):"
            " allowed is a start inside them (set the config's value, or widen the bounds)"
        )
    if start != 0.0:
        scale = abs(start)
    elif math.isfinite(upper - lower):
        scale = upper - lower
    else:
        scale = 1.0
    return FitParameter(key, config_key, record, key_unit(config_key), start, lower, upper, scale)


def parse_fit(
    config: EngineConfig,
    fit: Mapping[str, Sequence[float] | None] | Sequence[str],
    record_configs: Mapping[str, EngineConfig],
) -> list[FitParameter]:
    """The checked parameters of ``fit`` (``{key: (low, high) | None}`` or a list of keys).

    ``record_configs`` holds each record's own config (its overrides applied), by record
    name: a scoped key ``NAME:key`` starts from that record's value.
    """
    items: Mapping[str, Any] = (
        fit if isinstance(fit, Mapping) else dict.fromkeys(fit) if fit is not None else {}
    )
    if not items:
        raise ConfigError("fit is empty: allowed is at least one key, {key: (low, high) | None}")
    out: list[FitParameter] = []
    for key, bounds in items.items():
        if not isinstance(key, str):
            raise ConfigError(f"fit key {key!r} is invalid: allowed is a string 'section.key'")
        record, colon, config_key = key.rpartition(":")
        if colon and record not in record_configs:
            names = ", ".join(map(quote, record_configs)) or "none"
            raise ConfigError(
                f"fit key {quote(key)} names the record {quote(record)}: allowed are the "
                f"records {names}"
            )
        source = record_configs[record] if colon else config
        start = check_key(source, config_key)
        out.append(fit_parameter(key, config_key, record or None, start, bounds))
    seen: dict[tuple[str, str | None], str] = {}
    for p in out:
        ident = (p.config_key, p.record)
        if ident in seen:
            raise ConfigError(f"fit key {quote(p.key)} is given twice: allowed is each key once")
        seen[ident] = p.key
    return out
