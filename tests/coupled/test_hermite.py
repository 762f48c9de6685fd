"""The one-interval cubic Hermite interpolant against scipy's ``CubicHermiteSpline`` and
against cubics it must reproduce exactly."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.interpolate import CubicHermiteSpline

from rotcyl.coupled.hermite import hermite_crossings, hermite_value


def _random_intervals(count: int) -> list[tuple[float, ...]]:
    """(t0, t1, y0, y1, d0, d1) of increasing pieces like a block angle's between samples:
    steps of 1e-5 to 1e-2 s at 5 to 500 rad/s, starting anywhere in a long run."""
    rng = np.random.default_rng(7)
    cases = []
    for _ in range(count):
        t0 = rng.uniform(0.0, 100.0)
        h = 10.0 ** rng.uniform(-5, -2)
        d0, d1 = 10.0 ** rng.uniform(0.7, 2.7, size=2)
        y0 = rng.uniform(0.0, 1e3)
        y1 = y0 + h * 0.5 * (d0 + d1) * rng.uniform(0.8, 1.2)
        cases.append((t0, t0 + h, y0, y1, d0, d1))
    return cases


@pytest.mark.parametrize("case", _random_intervals(200))
def test_value_and_crossing_equal_scipy(case: tuple[float, ...]) -> None:
    t0, t1, y0, y1, d0, d1 = case
    spline = CubicHermiteSpline([t0, t1], [y0, y1], [d0, d1])
    h = t1 - t0
    for s in (0.0, 0.13, 0.5, 0.87, 1.0):
        t = t0 + s * h
        # both evaluate the same cubic: they differ by the rounding of |y| (a few ulp)
        assert hermite_value(t0, t1, y0, y1, d0, d1, t) == pytest.approx(
            float(spline(t)), rel=0.0, abs=8 * np.spacing(max(abs(y0), abs(y1))))
    level = y0 + 0.37 * (y1 - y0)
    want = [r for r in spline.solve(level, extrapolate=False) if t0 <= r <= t1]
    got = hermite_crossings(t0, t1, y0, y1, d0, d1, level)
    assert len(got) == len(want) == 1
    # a root is as well placed as the level's rounding lets it be: ulp(y) / slope
    slope = min(d0, d1)
    assert got[0] == pytest.approx(want[0], rel=0.0,
                                   abs=8 * np.spacing(max(abs(y0), abs(y1))) / slope + 4 * np.spacing(t1))


def test_a_cubic_is_reproduced_and_its_three_crossings_found() -> None:
    """p(t) = (t - 0.2)(t - 0.5)(t - 0.9) on [0, 1]: exact values and all three roots."""

    def p(t: float) -> float:
        return (t - 0.2) * (t - 0.5) * (t - 0.9)

    def dp(t: float) -> float:
        return (t - 0.5) * (t - 0.9) + (t - 0.2) * (t - 0.9) + (t - 0.2) * (t - 0.5)

    args = (0.0, 1.0, p(0.0), p(1.0), dp(0.0), dp(1.0))
    for t in np.linspace(0.0, 1.0, 11):
        assert hermite_value(*args, float(t)) == pytest.approx(p(float(t)), abs=1e-15)
    assert hermite_crossings(*args, 0.0) == pytest.approx([0.2, 0.5, 0.9], abs=1e-14)
    assert hermite_crossings(*args, 10.0) == []  # never reached within the interval


def test_a_straight_piece_has_one_crossing() -> None:
    """Slopes equal to the chord: the cubic and quadratic terms vanish."""
    assert hermite_crossings(1.0, 3.0, 0.0, 4.0, 2.0, 2.0, 1.0) == pytest.approx([1.5], abs=1e-15)
    assert hermite_value(1.0, 3.0, 0.0, 4.0, 2.0, 2.0, 2.5) == pytest.approx(3.0, abs=1e-15)
