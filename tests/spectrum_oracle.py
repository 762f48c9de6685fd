"""The dominant frequency as rotcyl computed it before: the oracle of the
summary's spectral refinement (tests only).

A verbatim copy of the former ``rotcyl.signals`` (before the batched spectrum): a Hann-windowed spectrum zero-padded to
8x the samples (computed in interleaved parts), its largest bin refined by a bounded Brent
search (``xatol = 1e-9 max(hi, 1)`` [Hz]) on the continuous windowed DTFT. The new method
(``rotcyl.signals``) must find the same frequency to that search's tolerance.
"""
from __future__ import annotations

import cmath
import math
from collections.abc import Callable

import numpy as np

from rotcyl.arrays import FloatArray


def _taylor_terms(reach: float) -> int:
    """Terms of the series of exp(a), |a| <= ``reach`` [-], until a term falls below 1e-17."""
    terms, size = 1, 1.0
    while size >= 1e-17 and terms < 60:
        size *= reach / terms
        terms += 1
    return terms


def _horner_magnitude(moments: list[complex], fc: float) -> Callable[[float], float]:
    """``f -> -|sum_m moments[m] (-2 pi i (f - fc))^m / m!|``, a Horner sum [-]."""

    def neg_mag(f: float) -> float:
        a = -2j * math.pi * (f - fc)
        total = moments[-1]
        for m in range(len(moments) - 2, -1, -1):
            total = moments[m] + a / (m + 1) * total
        return -abs(total)

    return neg_mag


def _windowed_magnitude(
    yw: FloatArray, tt: FloatArray, lo: float, hi: float
) -> Callable[[float], float]:
    """``f -> -|sum yw exp(-2 pi i f tt)|`` for f in [lo, hi] [Hz], cheap to evaluate.

    About the bracket's centre f_c, exp(-2 pi i f t) = exp(-2 pi i f_c t) exp(-2 pi i d tau)
    exp(-2 pi i d t_c) with d = f - f_c and tau = t - t_c; the last factor has modulus 1,
    and the middle one is a Taylor series in a = -2 pi i d tau, |a| <= pi (hi - lo) max|tau|
    (pi/8 for the bracket of dominant_frequency), summed until its terms fall below 1e-17:
    the moments sum(yw exp(-2 pi i f_c t) tau^m) are computed once, and each evaluation is a
    Horner sum of a few terms instead of n complex exponentials (equal to rounding).
    """
    fc = 0.5 * (lo + hi)
    tc = 0.5 * float(tt[-1])
    tau = tt - tc
    reach = math.pi * (hi - lo) * float(np.max(np.abs(tau)))
    if reach > 1.0:  # not the bracket of one padded bin: evaluate directly
        return lambda f: -float(np.abs(np.dot(yw, np.exp(-2j * np.pi * f * tt))))
    z = yw * np.exp(-2j * np.pi * fc * tt)
    terms = _taylor_terms(reach)
    # one power of tau at a time (a long column: no terms x n array), real products (a
    # complex-by-real BLAS product is slow on a busy machine)
    re, im = np.ascontiguousarray(z.real), np.ascontiguousarray(z.imag)
    del z
    power = np.ones_like(tau)
    moments = []
    for m in range(terms):
        if m:
            power *= tau
        moments.append(complex(float(power @ re), float(power @ im)))

    return _horner_magnitude(moments, fc)


#: Zero-padding of the coarse spectrum of :func:`dominant_frequency`: its FFT length is the
#: power of two at or above this many times the samples [-].
SPECTRUM_PADDING = 8
#: Largest FFT buffer of the coarse spectrum [complex values] (2 MB): a longer padded
#: spectrum is taken as more interleaved parts of this length, each folded (below).
SPECTRUM_BUFFER = 1 << 17
#: Samples per block of the window, the twiddles and the refinement's products [-].
SPECTRUM_BLOCK = 1 << 15


def _hann_in_place(y: FloatArray) -> None:
    """``y *= np.hanning(y.size)`` in blocks: numpy's formula 0.5 + 0.5 cos(pi k / (M - 1)),
    k = 1 - M, 3 - M, ..., M - 1 (exact integers), sample by sample, so equal bit for bit
    without the window's whole-length temporaries."""
    n = y.size
    if n < 2:
        y *= 1.0
        return
    big_m = float(n)
    for s in range(0, n, SPECTRUM_BLOCK):
        e = min(s + SPECTRUM_BLOCK, n)
        k = (1.0 - big_m) + 2.0 * np.arange(s, e, dtype=float)
        y[s:e] *= 0.5 + 0.5 * np.cos(np.pi * k / (big_m - 1.0))


def _padded_spectrum_peak(yw: FloatArray, nfft: int) -> int:
    """The bin k, 1 <= k <= nfft / 2, of the largest |rfft(yw, nfft)| (the first of equals).

    The zero-padded transform is taken as ``P`` interleaved transforms of length
    ``L = nfft / P``: bin ``P m + r`` is bin ``m`` of the length-``L`` FFT of
    ``g_r[j] = yw[j] exp(-2 pi i r j / nfft)`` folded modulo ``L`` (the sum of ``g_r`` over
    ``j = i, i + L, ...``; exact, since ``exp(-2 pi i m j / L)`` has period ``L`` in ``j``),
    each done in place in one buffer of ``L`` complex values, so that no array of ``nfft``
    values is ever held. ``P`` is :data:`SPECTRUM_PADDING` while ``L`` >= ``yw.size`` (no
    fold: the bins are those of the one padded FFT, bit for bit), more for a longer signal
    so that ``L`` stays :data:`SPECTRUM_BUFFER` (a 600 000-sample column: 2 MB, not 16 MB,
    and pocketfft's plan and work copy of the same size each); the folded parts' bins agree
    with the one FFT's to rounding, so the largest is the same bin but for a tie within
    rounding (none in the tests' signals and runs, which compare the whole summary).
    """
    from scipy import fft  # lazy: keeps `import rotcyl` light

    n = yw.size
    pad = max(SPECTRUM_PADDING, nfft // SPECTRUM_BUFFER)
    length = nfft // pad
    half = nfft // 2
    block = min(SPECTRUM_BLOCK, length)  # divides ``length``: no block straddles a fold
    buffer = np.empty(length, dtype=complex)
    twiddle = np.empty(min(block, n), dtype=complex)
    best, best_k = -1.0, 1
    folded = length < n
    for r in range(pad):
        scale = -2j * np.pi * r / nfft
        buffer[min(n, length) :] = 0.0
        # folded parts (many): exp(scale j) = exp(scale (j - s)) exp(scale s), one table of
        # a block's exponentials per part (a rounding or two apart: the bins stay those of
        # the one padded FFT); unfolded parts: each sample's exponential, as the one FFT's
        base = np.exp(np.arange(block, dtype=float) * scale) if folded else None
        for s in range(0, n, block):
            e = min(s + block, n)
            w = twiddle[: e - s]
            if base is None:
                np.multiply(np.arange(s, e, dtype=float), scale, out=w)
                np.exp(w, out=w)
            else:
                np.multiply(base[: e - s], cmath.exp(scale * s), out=w)
            w *= yw[s:e]
            o = s % length
            if s < length:
                buffer[o : o + e - s] = w
            else:
                buffer[o : o + e - s] += w
        spectrum = fft.fft(buffer, overwrite_x=True)  # in place: shares ``buffer``
        low, high = (1 if r == 0 else 0), (half - r) // pad  # bins 1 <= pad m + r <= half
        magnitude = np.abs(spectrum[low : high + 1])
        m = int(np.argmax(magnitude))
        value, bin_k = float(magnitude[m]), pad * (low + m) + r
        del spectrum, magnitude
        if value > best or (value == best and bin_k < best_k):
            best, best_k = value, bin_k
    return best_k


def _windowed_magnitude_in_place(
    yw: FloatArray, dt: float, lo: float, hi: float
) -> Callable[[float], float]:
    """:func:`_windowed_magnitude` on the grid ``tt = arange(n) dt``, bit for bit, holding
    three of the signal's sizes: ``yw`` is overwritten (it becomes the real part of ``z``),
    and ``tt``, ``tau`` and ``z`` are only ever a block long (each sample's value is the
    same expression of the same numbers; the dot products are over the whole arrays).
    """
    n = yw.size
    tc = 0.5 * float((n - 1) * dt)
    tau_ends = np.array([0.0, float(n - 1)]) * dt - tc  # tau is monotonic: max at an end
    reach = math.pi * (hi - lo) * float(np.max(np.abs(tau_ends)))
    if reach > 1.0:
        return _windowed_magnitude(yw, np.arange(n) * dt, lo, hi)
    fc = 0.5 * (lo + hi)
    terms = _taylor_terms(reach)
    re, im = yw, np.empty(n)
    for s in range(0, n, SPECTRUM_BLOCK):
        e = min(s + SPECTRUM_BLOCK, n)
        z = re[s:e] * np.exp(-2j * np.pi * fc * (np.arange(s, e) * dt))
        im[s:e] = z.imag
        re[s:e] = z.real
    power = np.ones(n)
    moments = []
    for m in range(terms):
        if m:
            for s in range(0, n, SPECTRUM_BLOCK):
                e = min(s + SPECTRUM_BLOCK, n)
                power[s:e] *= np.arange(s, e) * dt - tc
        moments.append(complex(float(power @ re), float(power @ im)))
    del power, im

    return _horner_magnitude(moments, fc)


def _flat(x: FloatArray) -> bool:
    """Fewer than 4 samples, or a peak-to-peak of at most 1e-9 of the largest |x|."""
    if x.size < 4:
        return True
    low, high = float(np.min(x)), float(np.max(x))
    peak = max(abs(low), abs(high))
    return float(np.ptp(x)) <= 1e-9 * max(peak, 1e-300)


def _centred_frequency(yw: FloatArray, dt: float) -> float:
    """:func:`dominant_frequency` of ``yw`` = x - mean(x) on the step ``dt`` [s]; ``yw`` is
    used up (windowed and overwritten in place)."""
    n = yw.size
    _hann_in_place(yw)
    nfft = 1 << int(math.ceil(math.log2(SPECTRUM_PADDING * n)))
    k = _padded_spectrum_peak(yw, nfft)
    df = 1.0 / (nfft * dt)
    lo, hi = max(k * df - df, 0.0), k * df + df
    neg_mag = _windowed_magnitude_in_place(yw, dt, lo, hi)

    from scipy.optimize import minimize_scalar  # lazy: keeps `import rotcyl` light

    best = minimize_scalar(
        neg_mag, bounds=(lo, hi), method="bounded", options={"xatol": 1e-9 * max(hi, 1.0)}
    )
    return float(best.x)


def dominant_frequency(t: FloatArray, x: FloatArray) -> float:
    """Dominant frequency of a uniformly sampled signal with its mean removed [Hz].

    A Hann-windowed FFT zero-padded to :data:`SPECTRUM_PADDING` times the samples finds the
    peak (computed in interleaved parts, :func:`_padded_spectrum_peak`, so a long column
    needs a few of its own sizes of memory); the peak of the windowed discrete Fourier
    transform is then refined continuously between the neighbouring bins.
    Returns 0 for a constant signal.
    """
    x = np.asarray(x, dtype=float)
    if _flat(x):
        return 0.0
    return _centred_frequency(x - x.mean(), float(t[1] - t[0]))


def signal_metrics(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """mean, min, max, amplitude (half of peak-to-peak) and dominant frequency [Hz].

    :func:`signal_metrics_consuming` of a copy of ``x`` (the copy is the one column the
    mean-removed signal takes anyway).
    """
    return signal_metrics_consuming(t, np.array(x, dtype=float))


def signal_metrics_consuming(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """mean, min, max, amplitude (half of peak-to-peak) and dominant frequency [Hz] of a
    float64 column the caller gives up: its memory becomes the windowed signal (no copy;
    a summary of a long run holds one column and the spectrum's few buffers at a time)."""
    metrics = {
        "mean": float(np.mean(x)),
        "min": float(np.min(x)),
        "max": float(np.max(x)),
        "amplitude": float(0.5 * np.ptp(x)),
        "frequency_hz": 0.0,
    }
    if not _flat(x):
        x -= x.mean()
        metrics["frequency_hz"] = _centred_frequency(x, float(t[1] - t[0]))
    return metrics
