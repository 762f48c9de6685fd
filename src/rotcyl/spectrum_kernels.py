"""The refinement's loops, compiled: the moments of every candidate bin, the search on
them, and |Y|^2 of the coarse spectrum.

:func:`rotcyl.spectrum_peak.refine` needs, for each candidate bin k of a spectrum of N
points, the moments

    M_m = sum_j y_j exp(-2 pi i k j / N) v_j^m,   v_j = (j - c) / c,  c = (n - 1) / 2,

m < terms (at most about 16), of a windowed signal y of n samples. :func:`moments` computes
them with two compiled loops per candidate over :data:`CHUNK` samples at a time:

* the modulation z_j = y_j exp(-2 pi i k j / N), the unit phase the product of two short
  tables (j = side r + b, side about sqrt(n)), each exponent's integer k j reduced modulo
  N first (exact), so every phase is within a few roundings of the exponential;
* the sums of z_j v_j^m over the chunk, four powers at a time in eight running sums that
  the compiler lays out in vector registers (numba's ``fastmath`` reassociation and fused
  multiply-adds: the order of the additions is the compiler's, fixed for one machine),
  the chunks' sums then added in order.

The powers v_j^m are a table of :data:`POWER_BLOCK` samples at a time, shared by every
signal and candidate of the call. Each candidate is summed alone, so its moments do not
depend on the others. About 6 ns per sample and candidate for 16 terms, against ~20 ns
for the numpy reference (:func:`rotcyl.spectrum_peak.moments_numpy`: one matrix product
per block of samples); both agree with extended-precision sums to rounding
(tests/test_spectrum_kernels.py). :func:`maximise` is
:func:`rotcyl.spectrum_peak.maximise_numpy` row by row (equal bit for bit), and
:func:`squared_magnitude` numpy's ``re**2 + im**2`` without its temporaries.

This module imports numba: :mod:`rotcyl.spectrum_peak` and :mod:`rotcyl.signals` import
it when a spectrum is computed, so that ``import rotcyl`` stays light.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numba
import numpy as np

from rotcyl.arrays import FloatArray

#: Samples whose powers of v one table holds [-] (16 powers: 2 MB), shared by every
#: signal and candidate of a call ...
POWER_BLOCK = 1 << 14
#: ... and samples per chunk of the compiled sums [-]: the chunk's modulated signal and its
#: 16 powers (288 kB) stay in the core's cache.
CHUNK = 2048
#: Powers of v summed per pass over a chunk [-] (eight running sums with the real and the
#: imaginary part: eight vector registers).
POWERS_PER_PASS = 4


@numba.njit(cache=True, error_model="numpy")
def _modulate(y: FloatArray, start: int, k: int, size: int, fine_r: FloatArray,
              fine_i: FloatArray, zr: FloatArray, zi: FloatArray) -> None:
    """zr + i zi = y exp(-2 pi i k (start + q) / size), q < y.size: the phase of sample
    start + side r + b the product of exp(-2 pi i k (start + side r) / size) and the table
    ``fine_r + i fine_i`` = exp(-2 pi i k b / size), b < side (the module docstring);
    ``start`` a multiple of side."""
    length = y.size
    side = fine_r.size
    scale = -2.0 * math.pi / size
    for q0 in range(0, length, side):
        a = scale * float((k * (start + q0)) % size)
        cr = math.cos(a)
        ci = math.sin(a)
        for b in range(min(side, length - q0)):
            yq = y[q0 + b]
            zr[q0 + b] = yq * (cr * fine_r[b] - ci * fine_i[b])
            zi[q0 + b] = yq * (cr * fine_i[b] + ci * fine_r[b])


@numba.njit(cache=True, error_model="numpy", fastmath={"reassoc", "contract"})
def _accumulate(zr: FloatArray, zi: FloatArray, powers: np.ndarray, offset: int, length: int,
                out_r: FloatArray, out_i: FloatArray) -> None:
    """out_r[m] + i out_i[m] += sum_q (zr + i zi)[q] powers[m, offset + q], q < ``length``,
    for every row m of ``powers`` (a multiple of :data:`POWERS_PER_PASS` rows)."""
    for m in range(0, powers.shape[0], POWERS_PER_PASS):
        p0 = powers[m, offset : offset + length]
        p1 = powers[m + 1, offset : offset + length]
        p2 = powers[m + 2, offset : offset + length]
        p3 = powers[m + 3, offset : offset + length]
        a0 = a1 = a2 = a3 = 0.0
        b0 = b1 = b2 = b3 = 0.0
        for q in range(length):
            x = zr[q]
            w = zi[q]
            a0 += x * p0[q]
            a1 += x * p1[q]
            a2 += x * p2[q]
            a3 += x * p3[q]
            b0 += w * p0[q]
            b1 += w * p1[q]
            b2 += w * p2[q]
            b3 += w * p3[q]
        out_r[m] += a0
        out_r[m + 1] += a1
        out_r[m + 2] += a2
        out_r[m + 3] += a3
        out_i[m] += b0
        out_i[m + 1] += b1
        out_i[m + 2] += b2
        out_i[m + 3] += b3


@numba.njit(cache=True, error_model="numpy")
def _block_moments(y: FloatArray, start: int, chosen: np.ndarray, bins: np.ndarray, size: int,
                   fine_r: np.ndarray, fine_i: np.ndarray, powers: np.ndarray,
                   out_r: np.ndarray, out_i: np.ndarray) -> None:
    """Add the sums over the block ``y`` of one signal (its samples ``start`` ..., a multiple
    of the tables' side) to the moments of its candidates ``chosen`` (rows of ``bins``,
    ``fine_r``, ``fine_i``, ``out_r`` and ``out_i``); ``powers[m, q]`` is v^m of the block's
    sample q."""
    side = fine_r.shape[1]
    chunk = side * max(1, CHUNK // side)  # whole rows of the phase tables
    zr = np.empty(chunk)
    zi = np.empty(chunk)
    for q0 in range(0, y.size, chunk):
        q1 = min(q0 + chunk, y.size)
        for c in chosen:
            _modulate(y[q0:q1], start + q0, int(bins[c]), size, fine_r[c], fine_i[c], zr, zi)
            _accumulate(zr, zi, powers, q0, q1 - q0, out_r[c], out_i[c])


def moments(
    windowed: Sequence[FloatArray], rows: np.ndarray, bins: np.ndarray, size: int, terms: int
) -> np.ndarray:
    """sum_j z_j v_j^m, m < ``terms``, of every candidate (the module docstring): shape
    (candidates, terms), complex; candidate i is bin ``bins[i]`` of the spectrum of ``size``
    points of the signal ``windowed[rows[i]]``, all of one length n."""
    n = windowed[0].size
    centre = 0.5 * (n - 1)
    count = rows.size
    padded = max(2, -(-terms // POWERS_PER_PASS)) * POWERS_PER_PASS
    bins = np.asarray(bins, dtype=np.int64)
    side = max(1, math.isqrt(n))
    angle = (-2.0 * math.pi / size) * ((bins[:, None] * np.arange(side)) % size)
    fine_r, fine_i = np.cos(angle), np.sin(angle)
    del angle
    block = side * max(1, POWER_BLOCK // side)
    powers = np.empty((padded, min(block, n)))
    out_r = np.zeros((count, padded))
    out_i = np.zeros((count, padded))
    signals = [(windowed[int(r)], np.flatnonzero(rows == r)) for r in np.unique(rows)]
    for s in range(0, n, block):
        e = min(s + block, n)
        length = e - s
        powers[0, :length] = 1.0
        powers[1, :length] = (np.arange(s, e, dtype=float) - centre) / centre
        for m in range(2, padded):
            np.multiply(powers[m - 1, :length], powers[1, :length], out=powers[m, :length])
        for y, chosen in signals:
            part = np.ascontiguousarray(y[s:e], dtype=float)
            _block_moments(part, s, chosen, bins, int(size), fine_r, fine_i, powers, out_r,
                           out_i)
    return (out_r + 1j * out_i)[:, :terms]


@numba.njit(cache=True, error_model="numpy")
def _slope_at(coef: np.ndarray, d: float) -> tuple[float, float, float]:
    """|q(d)|^2 and its first two derivatives in d, q(d) = sum_m coef[m] d^m (Horner): the
    operations of :func:`rotcyl.spectrum_peak.maximise_numpy`'s, one point."""
    q = 0j
    dq = 0j
    ddq = 0j
    for m in range(coef.size - 1, -1, -1):
        ddq = complex(ddq.real * d, ddq.imag * d) + 2.0 * dq
        dq = complex(dq.real * d, dq.imag * d) + q
        q = complex(q.real * d, q.imag * d) + coef[m]
    value = q.real**2 + q.imag**2
    first = 2.0 * (dq.real * q.real + dq.imag * q.imag)
    second = 2.0 * (dq.real**2 + dq.imag**2 + ddq.real * q.real + ddq.imag * q.imag)
    return value, first, second


@numba.njit(cache=True, error_model="numpy")
def maximise(coef: np.ndarray, low: FloatArray, high: FloatArray, span: FloatArray,
             tolerance: float, iterations: int) -> tuple[FloatArray, FloatArray]:
    """(d, |q(d)|^2) of the largest |q| on [low, high] for every row of ``coef``: the
    largest of the grid ``low + (high - low) span``, then a safeguarded Newton iteration
    on the slope inside the bracket of the grid's neighbours (bisection where a Newton
    step leaves it), to a step or a bracket of ``tolerance``; the arithmetic of
    :func:`rotcyl.spectrum_peak.maximise_numpy` row by row (equal bit for bit)."""
    count = coef.shape[0]
    points = span.size
    best_d = np.empty(count)
    best_value = np.empty(count)
    for i in range(count):
        row = coef[i]
        width = high[i] - low[i]
        best = 0
        top = -1.0
        slope_best = 0.0
        for g in range(points):
            d = low[i] + width * span[g]
            value, first, _ = _slope_at(row, d)
            if value > top or g == 0:
                top, best, slope_best = value, g, first
        x = low[i] + width * span[best]
        a = low[i] + width * span[max(best - 1, 0)]
        b = low[i] + width * span[min(best + 1, points - 1)]
        done = (best == 0 and slope_best <= 0.0) or (best == points - 1 and slope_best >= 0.0)
        if best == 0:
            a = x
        if best == points - 1:
            b = x
        for _ in range(iterations):
            if done:
                break
            _, first, second = _slope_at(row, x)
            if first > 0.0:
                a = max(a, x)
            if first < 0.0:
                b = min(b, x)
            newton = x - first / second
            ok = second < 0.0 and newton >= a and newton <= b
            step = newton if ok else 0.5 * (a + b)
            converged = (ok and abs(newton - x) <= tolerance) or (b - a <= tolerance)
            x = step
            done = converged or first == 0.0
        best_d[i] = x
        best_value[i] = _slope_at(row, x)[0]
    return best_d, best_value


@numba.njit(cache=True, error_model="numpy")
def squared_magnitude(spectrum: np.ndarray, out: np.ndarray) -> None:
    """out[i, j] = re^2 + im^2 of ``spectrum[i, j]`` for the rows of ``spectrum`` (``out``
    may have more rows): numpy's ``spectrum.real**2 + spectrum.imag**2``, no temporaries."""
    for i in range(spectrum.shape[0]):
        for j in range(spectrum.shape[1]):
            value = spectrum[i, j]
            out[i, j] = value.real**2 + value.imag**2
