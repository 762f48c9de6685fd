"""summary.json's dominant frequency: the refinement's cheap magnitude against the direct sum.

Oracles: |sum yw exp(-2 pi i f t)| evaluated directly (n complex exponentials) at random
frequencies of the bracket, and the frequency of a pure sine (known exactly).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.signals import _windowed_magnitude, dominant_frequency


def test_windowed_magnitude_equals_the_direct_sum() -> None:
    """Taylor series truncated below 1e-17 of its size: equal to rounding (1e-12 of the peak)."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        n = int(rng.integers(16, 8000))
        dt = rng.uniform(1e-4, 1e-1)
        tt = dt * np.arange(n)
        yw = rng.normal(size=n) * np.hanning(n)
        nfft = 1 << math.ceil(math.log2(8 * n))
        df = 1.0 / (nfft * dt)
        centre = rng.uniform(df, 0.5 / dt)
        lo, hi = max(centre - df, 0.0), centre + df
        fast = _windowed_magnitude(yw, tt, lo, hi)
        size = float(np.sum(np.abs(yw)))
        for f in rng.uniform(lo, hi, 10):
            direct = -abs(np.dot(yw, np.exp(-2j * np.pi * f * tt)))
            assert fast(f) == pytest.approx(direct, rel=0.0, abs=1e-12 * size)


@pytest.mark.parametrize("f0", [3.3, 12.5, 41.0])
def test_dominant_frequency_of_a_sine(f0: float) -> None:
    """A sine over 66 periods or more: its frequency to 1e-7 (the leakage of its negative
    frequency through the Hann window is below that; no noise)."""
    t = 1e-3 * np.arange(20000)
    x = 2.0 + np.sin(2 * np.pi * f0 * t + 0.3)
    assert dominant_frequency(t, x) == pytest.approx(f0, rel=1e-7)
