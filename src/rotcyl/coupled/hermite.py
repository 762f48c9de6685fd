"""The cubic Hermite interpolant of one interval: its value and where it reaches a level.

Between two samples (t0, y0, y0') and (t1, y1, y1') of a run, with s = (t - t0) / h and
h = t1 - t0, the cubic

    p(s) = y0 + h y0' s + (3 d - h (2 y0' + y1')) s^2 + (h (y0' + y1') - 2 d) s^3,
    d = y1 - y0,

matches both values and both slopes (O(h^4) between the samples). The block angle with
its speed (phi' = omega) is interpolated this way where a revolution starts or ends
(:mod:`rotcyl.coupled.cycle`, :mod:`rotcyl.coupled.run`): the same interpolant as
``scipy.interpolate.CubicHermiteSpline`` on those two samples, without importing
``scipy.interpolate`` (a quarter of a second of every air command's start, beyond what
the rest of scipy imports; tested against it in tests/coupled/test_hermite.py).
"""

from __future__ import annotations

import numpy as np


def _coefficients(t0: float, t1: float, y0: float, y1: float, d0: float, d1: float
                  ) -> tuple[float, float, float, float, float]:
    """(h, c0, c1, c2, c3) of p(s) = c0 + c1 s + c2 s^2 + c3 s^3 (the module docstring)."""
    h = t1 - t0
    d = y1 - y0
    return h, y0, h * d0, 3.0 * d - h * (2.0 * d0 + d1), h * (d0 + d1) - 2.0 * d


def hermite_value(t0: float, t1: float, y0: float, y1: float, d0: float, d1: float,
                  t: float) -> float:
    """The interpolant of values ``y0``, ``y1`` and slopes ``d0``, ``d1`` [per s] at
    ``t0`` < ``t1`` [s], at time ``t`` [s]."""
    h, c0, c1, c2, c3 = _coefficients(t0, t1, y0, y1, d0, d1)
    s = (t - t0) / h
    return float(c0 + s * (c1 + s * (c2 + s * c3)))


def hermite_crossings(t0: float, t1: float, y0: float, y1: float, d0: float, d1: float,
                      level: float) -> list[float]:
    """The times [s] within [t0, t1], increasing, at which the interpolant (as
    :func:`hermite_value`) equals ``level``: the real roots of the cubic, polished by a
    Newton step each."""
    h, c0, c1, c2, c3 = _coefficients(t0, t1, y0, y1, d0, d1)
    coef = [c3, c2, c1, c0 - level]
    while coef and coef[0] == 0.0:  # a lower degree (a straight or parabolic piece)
        coef.pop(0)
    if len(coef) < 2:
        return []
    found = []
    for root in np.roots(coef):
        if abs(root.imag) > 1e-9 * max(1.0, abs(root.real)):
            continue
        s = float(root.real)
        value = ((c3 * s + c2) * s + c1) * s + c0 - level
        slope = (3.0 * c3 * s + 2.0 * c2) * s + c1
        if slope != 0.0:
            s -= value / slope
        if -1e-12 <= s <= 1.0 + 1e-12:
            found.append(t0 + h * min(max(s, 0.0), 1.0))
    return sorted(found)
