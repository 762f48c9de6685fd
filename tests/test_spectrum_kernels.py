"""The refinement's compiled loops against their numpy references and a closed form.

Oracles:
- the moments sum_j y_j exp(-2 pi i k j / N) v_j^m summed in extended precision
  (``np.longdouble``, the phases from the exactly reduced integers k j mod N): the compiled
  sums and the numpy matrix products both agree with it to 1e-15 of sum_j |y_j|, the
  scale of every term (|v| <= 1, |phase| = 1) and so of a sum's roundings: each term is
  within a few roundings (~3e-16 of |y_j|) and the sums of up to 20 001 terms add their
  own (observed: below 1e-16 of it);
- the compiled and the numpy moments agree with each other to the same bound, and a
  candidate's moments do not depend on the other candidates of the call (each is summed
  alone, in a fixed order);
- the compiled maximisation performs the numpy one's operations row by row: equal bit for
  bit on the coefficients of real signals' candidates;
- closed form: the moments of a constant signal at bin 0 are sum_j v_j^m, which is 0 for
  odd m (v is symmetric about the centre) and n / (m + 1) to O(1/n) for even m.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.spectrum_kernels import maximise, moments
from rotcyl.spectrum_peak import (
    REFINE_GRID,
    REFINE_ITERATIONS,
    REFINE_TOLERANCE,
    _taylor_terms,
    maximise_numpy,
    moments_numpy,
)

#: Agreement of the moments with the extended-precision sums [-] of sum_j |y_j| (module
#: docstring).
MOMENTS_AGREEMENT = 1e-15


def _signals(rng: np.random.Generator, n: int, count: int) -> list[np.ndarray]:
    t = np.arange(n) * 1e-3
    out = []
    for _ in range(count):
        x = np.sin(2 * np.pi * rng.uniform(1.0, 200.0) * t) + 0.3 * rng.normal(size=n)
        out.append((x - x.mean()) * np.hanning(n))
    return out


def _exact(y: np.ndarray, k: int, size: int, terms: int) -> np.ndarray:
    """The moments in extended precision (the module docstring)."""
    n = y.size
    j = np.arange(n)
    c = np.longdouble(0.5 * (n - 1))
    v = (j.astype(np.longdouble) - c) / c
    a = (-2 * np.longdouble(math.pi) / size) * ((int(k) * j) % size).astype(np.longdouble)
    zr, zi = y.astype(np.longdouble) * np.cos(a), y.astype(np.longdouble) * np.sin(a)
    out, p = [], np.ones(n, dtype=np.longdouble)
    for _ in range(terms):
        out.append(complex(float(np.sum(zr * p)), float(np.sum(zi * p))))
        p = p * v
    return np.array(out)


@pytest.mark.parametrize("n", [4, 257, 20_001])
def test_moments_agree_with_extended_precision_and_the_numpy_products(n: int) -> None:
    rng = np.random.default_rng(n)
    windowed = _signals(rng, n, 3)
    size = 8 * n + 8
    rows = np.array([0, 0, 1, 2, 2])
    bins = rng.integers(0, size // 2, rows.size)
    terms = _taylor_terms(2.0 * math.pi * 0.5 * (n - 1) / size)
    got = moments(windowed, rows, bins, size, terms)
    reference = moments_numpy(windowed, rows, bins, size, terms)
    for i, (r, k) in enumerate(zip(rows, bins, strict=True)):
        exact = _exact(windowed[r], int(k), size, terms)
        scale = float(np.sum(np.abs(windowed[r])))
        assert np.max(np.abs(got[i] - exact)) <= MOMENTS_AGREEMENT * scale, i
        assert np.max(np.abs(reference[i] - exact)) <= MOMENTS_AGREEMENT * scale, i
        # alone in its call: the same sums, bit for bit
        alone = moments(windowed, rows[i : i + 1], bins[i : i + 1], size, terms)
        assert np.array_equal(alone[0], got[i]), i


def test_moments_of_a_constant_at_bin_zero() -> None:
    n = 10_001
    terms = 8
    got = moments([np.ones(n)], np.array([0]), np.array([0]), 8 * n, terms)[0]
    for m in range(terms):
        if m % 2:  # v is symmetric about 0: the odd powers cancel to rounding
            assert abs(got[m]) <= 1e-12 * n
        else:  # a midpoint-like sum of v^m over [-1, 1]: n / (m + 1) to O(1 / n)
            assert got[m].real == pytest.approx(n / (m + 1), rel=2.0 * (m + 1) / n)
        assert got[m].imag == 0.0  # the phase of bin 0 is exactly 1


def test_compiled_maximisation_is_the_numpy_one_bit_for_bit() -> None:
    rng = np.random.default_rng(3)
    n = 3_001
    windowed = _signals(rng, n, 6)
    size = 8 * 3_072
    power = [np.abs(np.fft.rfft(y, size)) ** 2 for y in windowed]
    rows = np.repeat(np.arange(6), 3)
    bins = np.concatenate([np.argsort(-p)[:3] for p in power])
    terms = _taylor_terms(2.0 * math.pi * 0.5 * (n - 1) / size)
    scale = 2.0 * math.pi * 0.5 * (n - 1) / size
    m = np.arange(terms)
    factorial = np.cumprod(np.concatenate([[1.0], np.arange(1.0, terms)]))
    coef = moments(windowed, rows, bins, size, terms) * ((-1j * scale) ** m / factorial)
    low = rng.uniform(-1.0, -0.2, rows.size)
    high = rng.uniform(0.2, 1.0, rows.size)
    span = np.linspace(0.0, 1.0, REFINE_GRID)
    d, value = maximise(coef, low, high, span, REFINE_TOLERANCE, REFINE_ITERATIONS)
    d_ref, value_ref = maximise_numpy(coef, low, high)
    assert np.array_equal(d, d_ref)
    assert np.array_equal(value, value_ref)
    assert np.all((d >= low - 1e-12) & (d <= high + 1e-12))  # the grid ends, rounded
