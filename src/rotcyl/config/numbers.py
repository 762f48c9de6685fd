"""The one type guard of a number a user gives: a finite int or float, never a boolean or a
string.

Every number rotcyl reads from a user passes here: a config key
(:func:`rotcyl.config.checks.check_number`), the elements of a number list of a section
(``load.torque_speed``, ``control.steps``, a material's properties), a range's end or a
design's value (:mod:`rotcyl.studies.design.space`), a value of :func:`rotcyl.simulate_many`.
pydantic would turn ``true`` into 1.0 and ``"1e-4"`` into 1e-4 silently; here a boolean and
a quoted number are refused with one line, ``KEY has the wrong type (str '1e-4'): allowed
is ...``. A number given as text with a unit would be read here too, in one place.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rotcyl.config.text import quote
from rotcyl.errors import ConfigError


def not_a_number(where: str, value: Any, allowed: str) -> ConfigError:
    """``{where} has the wrong type (bool True): allowed is {allowed}`` (the error, to raise)."""
    note = " (a number, not a quoted string)" if isinstance(value, str | np.str_) else ""
    return ConfigError(
        f"{where} has the wrong type ({type(value).__name__} {quote(value)}): "
        f"allowed is {allowed}{note}"
    )


def plain_number(where: str, value: Any, allowed: str = "a finite number") -> float:
    """``value`` as a float when it is a finite int or float (numpy's too), never a
    boolean or a string: the type guard of a number outside a config mapping (a range's
    end, a value of :func:`rotcyl.simulate_many`), worded as
    :func:`rotcyl.config.checks.check_number`.

    Raises
    ------
    ConfigError
        ``{where} has the wrong type (bool True): allowed is ...``, or not finite.
    """
    if isinstance(value, np.generic) and value.dtype.kind in "iuf":
        value = value.item()
    if not isinstance(value, int | float) or isinstance(value, bool):
        raise not_a_number(where, value, allowed)
    try:
        number = float(value)
    except OverflowError:  # an integer beyond the largest float
        raise ConfigError(f"{where} = {quote(value)} is out of range: allowed is {allowed}") from None
    if not math.isfinite(number):
        raise ConfigError(f"{where} = {quote(value)} is not finite: allowed is {allowed}")
    return number


def number_array(
    where: str, raw: Any, allowed: str = "an array of finite numbers", finite: bool = True
) -> np.ndarray:
    """``raw`` as a float array when every element passes :func:`plain_number`.

    A numpy array of numbers is taken as it is; booleans, strings (``"1e-4"``) and other
    objects are refused as for a config key, rather than converted by ``np.asarray``.
    With ``finite`` False, a NaN or an infinity is left for the caller to refuse (naming
    the design it belongs to).

    Raises
    ------
    ConfigError
        The first element of the wrong type, or (``finite``) a non-finite one; an array
        that is not one of numbers (ragged, nested).
    """
    try:
        array = np.asarray(raw)
    except (TypeError, ValueError):  # ragged
        raise ConfigError(f"{where} is invalid: allowed is {allowed}") from None
    if array.dtype.kind not in "iuf":
        if array.dtype.kind != "O" and array.size:
            raise not_a_number(where, array.flat[0].item(), allowed)
        numbers = [_one_number(where, v, allowed, finite) for v in array.flat]
        return np.array(numbers, dtype=float).reshape(array.shape)
    array = array.astype(float)
    if finite and not np.all(np.isfinite(array)):
        bad = array[~np.isfinite(array)].flat[0]
        raise ConfigError(f"{where} holds {bad!r}, which is not finite: allowed is {allowed}")
    return array


def _one_number(where: str, value: Any, allowed: str, finite: bool) -> float:
    if not finite and isinstance(value, float) and not math.isfinite(value):
        return value
    return plain_number(where, value, allowed)


def is_finite_number(value: Any) -> bool:
    """Whether ``value`` passes :func:`plain_number` (for a validator that words its own
    message: a list of numbers, a table of rows)."""
    try:
        plain_number("", value)
    except ConfigError:
        return False
    return True
