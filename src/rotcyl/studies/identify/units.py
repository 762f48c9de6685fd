"""Units of a measured record's columns: the text a file states, to the SI unit and factor.

A record states the unit of every column (``omega [rpm]``, ``torque [N m]``, ``p [barg]``);
the identification compares in SI, in the units of :mod:`rotcyl.columns`. Angles,
volumes and pressures are the indicator reader's (:func:`rotcyl.studies.pv_compare.indicator_file.unit_factor`,
gauge pressures included); this table adds time, speed, torque, force, power, energy,
mass flow, length, temperature and mass. A unit is matched lower case with its spaces
collapsed, so ``N m``, ``Nm``, ``N.m`` and ``N·m`` are one unit.
"""

from __future__ import annotations

import math

from rotcyl.studies.pv_compare.indicator_file import unit_factor

_RAD_S = math.pi / 30.0  # 1 rpm in rad/s

#: unit text -> (SI unit as :mod:`rotcyl.columns` writes it, factor to SI).
UNITS: dict[str, tuple[str, float]] = {
    **dict.fromkeys(("s", "sec", "second", "seconds"), ("s", 1.0)),
    "ms": ("s", 1e-3),
    "min": ("s", 60.0),
    **dict.fromkeys(("rad/s", "rad s^-1", "rad/sec"), ("rad/s", 1.0)),
    **dict.fromkeys(("rpm", "1/min", "r/min", "rev/min", "min^-1"), ("rad/s", _RAD_S)),
    **dict.fromkeys(("deg/s", "°/s"), ("rad/s", math.pi / 180.0)),
    **dict.fromkeys(("rev/s", "rps"), ("rad/s", 2.0 * math.pi)),
    **dict.fromkeys(("rad/s^2", "rad/s2"), ("rad/s^2", 1.0)),
    **dict.fromkeys(("n m", "nm", "n.m", "n*m", "n·m", "n-m"), ("N m", 1.0)),
    **dict.fromkeys(("mn m", "mnm", "n mm", "nmm"), ("N m", 1e-3)),
    "n": ("N", 1.0),
    "kn": ("N", 1e3),
    "w": ("W", 1.0),
    "kw": ("W", 1e3),
    "j": ("J", 1.0),
    "kj": ("J", 1e3),
    "kg/s": ("kg/s", 1.0),
    "g/s": ("kg/s", 1e-3),
    "g/min": ("kg/s", 1e-3 / 60.0),
    "kg/min": ("kg/s", 1.0 / 60.0),
    "kg/h": ("kg/s", 1.0 / 3600.0),
    **dict.fromkeys(("nl/min", "ln/min", "sl/min", "slpm"), ("NL/min", 1.0)),
    "m": ("m", 1.0),
    "mm": ("m", 1e-3),
    "cm": ("m", 1e-2),
    "m/s": ("m/s", 1.0),
    "mm/s": ("m/s", 1e-3),
    "m/s^2": ("m/s^2", 1.0),
    "k": ("K", 1.0),
    "kg": ("kg", 1.0),
    "g": ("kg", 1e-3),
    **dict.fromkeys(("-", "1", "%"), ("-", 1.0)),
}
UNITS["%"] = ("-", 0.01)

#: The SI unit of each kind of column the indicator reader knows.
_READER_SI = {"angle": "rad", "volume": "m^3", "pressure": "Pa"}


def si_unit(unit: str) -> tuple[str, float, bool] | None:
    """``(SI unit, factor, gauge)`` of a column's unit text; None for an unknown unit.

    ``"rpm"`` -> ("rad/s", pi/30, False); ``"bar(g)"`` -> ("Pa", 1e5, True): a gauge
    pressure, to which the ambient pressure is added after the factor.
    """
    text = " ".join(unit.strip().lower().split())
    known = unit_factor(text)
    if known is not None:
        kind, factor, gauge = known
        return _READER_SI[kind], factor, gauge
    if text in UNITS:
        si, factor = UNITS[text]
        return si, factor, False
    return None


def unit_kind(unit: str) -> str:
    """The SI unit of ``unit`` (``""`` when unknown): how the reader splits ``omega_rpm``."""
    found = si_unit(unit)
    return found[0] if found is not None else ""


def allowed_units(si: str) -> str:
    """The unit texts that convert to ``si``, for a message (``"rad/s, rpm, ..."``)."""
    texts = [text for text, (unit, _) in UNITS.items() if unit == si]
    extra = {
        "rad": ["rad", "deg"],
        "Pa": ["Pa", "kPa", "MPa", "bar", "psi", "barg"],
        "m^3": ["m^3", "cm^3", "l", "mm^3"],
    }.get(si, [])
    return ", ".join(dict.fromkeys([*extra, *texts])) or si
