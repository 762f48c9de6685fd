"""``a:b:n`` ranges of the command line (speeds, pressures), checked with one-line errors."""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from rotcyl.cli.library import ConfigError, quote

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.cli.library import FloatArray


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
        The n values; n = 1 (when allowed) needs a == b, the one value.

    Raises
    ------
    ConfigError
        Naming the option and what is allowed; ``a:b:1`` with a != b is refused (one value
        cannot span a to b) rather than silently dropping b.
    """
    order = "a <= b" if minimum_count == 1 else "a < b"
    bound = f", every value > {above:g}" if above is not None else ""
    bad = ConfigError(
        f"{option} {quote(text)} is invalid: expected a:b:n {what} with {order}{bound} and an "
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
    if n == 1 and a != b:
        raise ConfigError(
            f"{option} {quote(text)} is invalid: a:b:1 needs a = b (one value); "
            f"use {a:g}:{a:g}:1 for that one value, or n >= 2"
        )
    if not (a < b or (a == b and n == 1)):
        raise bad
    if above is not None and not a > above:
        raise bad
    return np.linspace(a, b, n)


def parse_speeds(text: str) -> FloatArray:
    """Parse ``--speeds a:b:n`` of ``rotcyl modes`` into n block speeds from a to b [rad/s].

    Raises
    ------
    ConfigError
        Unless a and b are finite numbers with a < b and n is an integer 2..2000.
    """
    return parse_range(text, "--speeds", "block speeds in rad/s", "0:150:61")
