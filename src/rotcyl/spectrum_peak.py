"""The refinement of a spectrum's peak: the largest |Y| of a windowed signal's DTFT near a bin.

About a candidate bin k of a spectrum of N points, with f = (k + d) / (N dt) and
|d| <= 1, exp(-2 pi i d (j - c) / N) is a Taylor series in d (c = (n - 1) / 2 the centre,
the terms summed until they fall below 1e-17 of their first): the transform Y is then a
polynomial in d whose coefficients are the moments sum_j z_j ((j - c) / c)^m of the
modulated signal z_j = y_j w_j exp(-2 pi i k j / N), computed for every candidate in one
compiled pass over the samples (:mod:`rotcyl.spectrum_kernels`; :func:`moments_numpy`, one
matrix product per block of samples, is its reference). Its squared magnitude is maximised
on the candidate's bracket by a grid of :data:`REFINE_GRID` points and a safeguarded
Newton iteration on its derivative to :data:`REFINE_TOLERANCE` of a bin.

The refinement converges on the derivative, not on values: the frequency is exact to
rounding, where a value search is limited to the square root of the machine precision.
:mod:`rotcyl.signals` finds the candidates and picks the answer.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from rotcyl.arrays import FloatArray

#: Multiply-adds of one matrix product of the refinement at most [-]: below OpenBLAS's
#: threshold of 65536 x 4 for running a product on one thread.
SINGLE_THREAD_PRODUCT = 1 << 17
#: Samples per block of the refinement's products at most [-] ...
SPECTRUM_BLOCK = 1 << 14
#: ... and values of a block's modulated candidates at most (8 MB of complex values) [-].
BLOCK_VALUES = 1 << 19
#: Points of the grid on which the refinement starts, over its bracket of two bins [-].
REFINE_GRID = 17
#: The refinement stops when its Newton step is below this share of a bin [-].
REFINE_TOLERANCE = 1e-13
#: Newton iterations of the refinement at most [-] (it converges in about 5; bisection
#: steps, if any, halve the bracket of 1/8 bin each time: 1e-13 in 40).
REFINE_ITERATIONS = 60


def _taylor_terms(reach: float) -> int:
    """Terms of the series of exp(a), |a| <= ``reach`` [-], until a term falls below 1e-17."""
    terms, size = 1, 1.0
    while size >= 1e-17 and terms < 80:
        size *= reach / terms
        terms += 1
    return terms


def _unit_phases(bins: np.ndarray, start: int, length: int, size: int) -> np.ndarray:
    """exp(-2 pi i k j / N) for every bin k of ``bins`` and j = start .. start + length - 1:
    shape (bins, length), from two short tables (j = start + a s + b) and their products,
    each exponent reduced modulo N in integers first (exact), so every entry is within two
    roundings of the exponential itself."""
    side = max(1, math.isqrt(length))
    rows = -(-length // side)
    k = bins.astype(np.int64)[:, None]
    scale = -2.0 * math.pi / size
    coarse = np.exp(1j * scale * ((k * (start + side * np.arange(rows))) % size))
    fine = np.exp(1j * scale * ((k * np.arange(side)) % size))
    both = coarse[:, :, None] * fine[:, None, :]
    return both.reshape(bins.size, rows * side)[:, :length]


def moments_numpy(
    windowed: Sequence[FloatArray], rows: np.ndarray, bins: np.ndarray, size: int, terms: int
) -> np.ndarray:
    """sum_j z_j v_j^m, m < ``terms``, of every candidate (the module docstring):
    shape (candidates, terms), complex, z_j the candidate's signal modulated to its bin and
    v_j = (j - c) / c. The reference of the compiled moments that :func:`refine` uses
    (:func:`rotcyl.spectrum_kernels.moments`, equal to rounding).

    The sums are matrix products over pieces of :data:`SINGLE_THREAD_PRODUCT` multiply-adds
    at most (one batched ``matmul`` call per block of samples): OpenBLAS runs a larger
    product on all its threads, which on a busy machine costs tens of times the work.
    """
    n = windowed[0].size
    count = rows.size
    centre = 0.5 * (n - 1)
    inner = max(16, SINGLE_THREAD_PRODUCT // (2 * count * terms))
    block = min(SPECTRUM_BLOCK, max(512, BLOCK_VALUES // max(count, 1)))
    block = max(inner, block - block % inner)
    out = np.zeros((count, terms), dtype=complex)
    parts = np.zeros((2 * count, block))
    powers = np.zeros((terms, block))  # v^m, one contiguous row per power
    for s in range(0, n, block):
        e = min(s + block, n)
        length = e - s
        phases = _unit_phases(bins, s, length, size)
        stacked = np.stack([windowed[r][s:e] for r in rows])
        np.multiply(stacked, phases.real, out=parts[:count, :length])
        np.multiply(stacked, phases.imag, out=parts[count:, :length])
        del phases, stacked
        v = (np.arange(s, e, dtype=float) - centre) / centre
        powers[0, :length] = 1.0
        for m in range(1, terms):
            np.multiply(powers[m - 1, :length], v, out=powers[m, :length])
        if length < block:  # the last block: no products beyond its samples
            parts[:, length:] = 0.0
            powers[:, length:] = 0.0
        pieces = -(-length // inner)
        used = pieces * inner
        left = parts[:, :used].reshape(2 * count, pieces, inner).transpose(1, 0, 2)
        right = powers[:, :used].reshape(terms, pieces, inner).transpose(1, 2, 0)
        both = np.matmul(left, right).sum(axis=0)
        out += both[:count] + 1j * both[count:]
    return out


def _polynomial(coef: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """q(d), q'(d), q''(d) of q(d) = sum_m coef[:, m] d^m, row by row (Horner); ``d`` of
    shape (candidates,) or (candidates, points)."""
    extra = (slice(None),) + (None,) * (d.ndim - 1)
    q = np.zeros(d.shape, dtype=complex)
    dq = np.zeros(d.shape, dtype=complex)
    ddq = np.zeros(d.shape, dtype=complex)
    for m in range(coef.shape[1] - 1, -1, -1):
        ddq = ddq * d + 2.0 * dq
        dq = dq * d + q
        q = q * d + coef[extra + (m,)]
    return q, dq, ddq


def _slope(coef: np.ndarray, d: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """|q|^2, its first and its second derivative in d."""
    q, dq, ddq = _polynomial(coef, d)
    value = q.real**2 + q.imag**2
    first = 2.0 * (dq.real * q.real + dq.imag * q.imag)
    second = 2.0 * (dq.real**2 + dq.imag**2 + ddq.real * q.real + ddq.imag * q.imag)
    return value, first, second


def maximise_numpy(
    coef: np.ndarray, low: np.ndarray, high: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """(d, |q(d)|^2) of the largest |q| on [low, high] for every row (the module docstring):
    the reference of the compiled :func:`rotcyl.spectrum_kernels.maximise` that
    :func:`refine` uses (the same operations row by row, equal bit for bit)."""
    count = coef.shape[0]
    span = np.linspace(0.0, 1.0, REFINE_GRID)[None, :]
    grid = low[:, None] + (high - low)[:, None] * span
    value, first, _ = _slope(coef, grid)
    best = np.argmax(value, axis=1)
    index = np.arange(count)
    x = grid[index, best]
    # the bracket of the root of the slope: the grid neighbours of the best point
    a = grid[index, np.maximum(best - 1, 0)]
    b = grid[index, np.minimum(best + 1, REFINE_GRID - 1)]
    slope_at = first[index, best]
    at_low = (best == 0) & (slope_at <= 0.0)  # the largest at an end: that end
    at_high = (best == REFINE_GRID - 1) & (slope_at >= 0.0)
    a = np.where(best == 0, x, a)
    b = np.where(best == REFINE_GRID - 1, x, b)
    done = at_low | at_high
    for _ in range(REFINE_ITERATIONS):
        if np.all(done):
            break
        _, first, second = _slope(coef, x)
        a = np.where(first > 0.0, np.maximum(a, x), a)
        b = np.where(first < 0.0, np.minimum(b, x), b)
        with np.errstate(divide="ignore", invalid="ignore"):
            newton = x - first / second
        ok = (second < 0.0) & (newton >= a) & (newton <= b)
        step = np.where(ok, newton, 0.5 * (a + b))
        converged = (ok & (np.abs(newton - x) <= REFINE_TOLERANCE)) | (b - a <= REFINE_TOLERANCE)
        x = np.where(done, x, step)
        done |= converged | (first == 0.0)
    value, _, _ = _slope(coef, x)
    return x, value


def refine(
    windowed: Sequence[FloatArray],
    rows: np.ndarray,
    centres: np.ndarray,
    size: int,
    low: np.ndarray,
    high: np.ndarray,
) -> tuple[np.ndarray, np.ndarray]:
    """(d, |Y|^2) of the largest |Y((centre + d) / (size dt))| for d in [low, high] within
    [-1, 1], for every candidate (its signal ``rows``, its bin ``centres`` of a spectrum of
    ``size`` points; the module docstring)."""
    from rotcyl.spectrum_kernels import maximise  # lazy: numba
    from rotcyl.spectrum_kernels import moments as compiled_moments

    n = windowed[0].size
    scale = 2.0 * math.pi * 0.5 * (n - 1) / size  # |2 pi d c / size| for |d| <= 1
    terms = _taylor_terms(scale)
    moments = compiled_moments(windowed, rows, centres, size, terms)
    m = np.arange(terms)
    factorial = np.cumprod(np.concatenate([[1.0], np.arange(1.0, terms)]))
    coef = moments * ((-1j * scale) ** m / factorial)[None, :]
    span = np.linspace(0.0, 1.0, REFINE_GRID)
    return maximise(np.ascontiguousarray(coef), np.asarray(low, dtype=float),
                    np.asarray(high, dtype=float), span, REFINE_TOLERANCE, REFINE_ITERATIONS)
