"""``a:b:n`` ranges of the command line (speeds, pressures), checked with one-line errors."""

from __future__ import annotations

import math

import numpy as np

from rotcyl.numeric import FloatArray
from rotcyl.parameters import ConfigError


def parse_range(
    text: str,
    option: str,
    what: str,
    example: str,
    *,
    minimum_count: int = 2,
    maximum_count: int = 2000,
    above: float | None = None,
) -> FloatArray:
    """Parse ``a:b:n`` into n evenly spaced values from a to b.

    Parameters
    ----------
    text : str
        The argument, e.g. ``"20:150:10"``.
    option : str
        The option's name for the error message, e.g. ``"--speeds"``.
    what : str
        What the values are, with their unit, e.g. ``"block speeds in rad/s"``.
    example : str
        A valid example for the error message.
    minimum_count, maximum_count : int
        Allowed n.
    above : float, optional
        Every value must exceed this.

    Returns
    -------
    ndarray
        The n values; n = 1 (when allowed) needs a == b.

    Raises
    ------
    ConfigError
        Naming the option and what is allowed.
    """
    order = "a <= b" if minimum_count == 1 else "a < b"
    bound = f", every value > {above:g}" if above is not None else ""
    bad = ConfigError(
        f"{option} {text!r} is invalid: expected a:b:n {what} with {order}{bound} and an "
        f"integer {minimum_count} <= n <= {maximum_count}, e.g. {example}"
    )
    parts = text.split(":")
    if len(parts) != 3:
        raise bad
    try:
        a, b = float(parts[0]), float(parts[1])
        n = int(parts[2])
    except ValueError:
        raise bad from None
    if not (math.isfinite(a) and math.isfinite(b) and minimum_count <= n <= maximum_count):
        raise bad
    if not (a < b or (a == b and n == 1)):
        raise bad
    if above is not None and not a > above:
        raise bad
    return np.linspace(a, b, n)
