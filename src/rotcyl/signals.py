"""Signal metrics of sampled columns: range, mean and dominant frequency, many at once.

:func:`signal_metrics` gives summary.json's numbers of one column, :func:`metrics_of` those
of many columns of one time grid (a run's summary: one batched spectrum for all of them).

The dominant frequency of a signal x on the step dt is the frequency f in [0, fs/2] at
which the magnitude of the discrete-time Fourier transform of the Hann-windowed,
mean-removed signal, Y(f) = sum_j y_j w_j exp(-2 pi i f j dt), is largest (0 for a
constant signal). It is found in three steps:

1. the coarse spectrum: one real FFT of all the signals together, zero-padded to
   ``N = next_fast_len(SPECTRUM_PADDING n)`` samples, gives |Y| at the bins k / (N dt);
2. the candidates: the local maxima of the coarse magnitude within
   :data:`CANDIDATE_SHARE` of the largest (at most :data:`MAX_CANDIDATES` per signal; the
   Hann window's scalloping loss between bins is at most 15 % at one bin spacing, so the
   bin nearest the true peak is always among them);
3. the refinement (:mod:`rotcyl.spectrum_peak`): about each candidate bin, Y is a
   polynomial in the offset from the bin (a Taylor series of the phase), whose squared
   magnitude a safeguarded Newton iteration maximises to 1e-13 of a bin; the best
   candidate's frequency is the answer (the lower one of equals).

The refinement converges on the derivative, not on values: the frequency is exact to
rounding (about 1e-13 of a bin), where a value search is limited to the square root of
the machine precision. Memory: the signals are windowed in one array of their own size;
the FFT holds about one more column per signal; the refinement holds blocks only.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.spectrum_peak import SPECTRUM_BLOCK, refine

#: Zero-padding of the coarse spectrum: its length is ``next_fast_len`` of this many times
#: the samples [-] (1: none beyond the FFT's fast length; candidates are then one bin
#: apart, the refinement's bracket one bin each side).
SPECTRUM_PADDING = 1
#: A local maximum of the coarse magnitude is refined if it is at least this share of the
#: largest [-]: the Hann window loses at most 15 % of a peak between two bins, so a peak
#: that could be the largest always passes (0.7: room for two peaks' interference).
CANDIDATE_SHARE = 0.7
#: Candidates refined per signal at most (the loudest ones) [-].
MAX_CANDIDATES = 8
#: Values of the zero-padded signals of one FFT call at most [-] (1 MB: 20 001 samples,
#: six signals a call; the FFT's arrays stay in the cache).
FFT_VALUES = 1 << 17
#: The refinement's series is taken about the bin nearest the interpolated peak on a grid
#: this many times finer than the coarse spectrum's, over one fine bin each side [-] ...
REFINE_FINENESS = 8
#: ... and moved on by two fine bins at most this many times while the largest lies at an
#: end of that bracket inside the candidate's (enough to cover its two coarse bins) [-].
REFINE_SHIFTS = 10


def _flat(low: float, high: float, n: int) -> bool:
    """Fewer than 4 samples, or a peak-to-peak of at most 1e-9 of the largest |x|."""
    if n < 4:
        return True
    peak = max(abs(low), abs(high))
    return high - low <= 1e-9 * max(peak, 1e-300)


def _range_metrics(x: FloatArray) -> dict[str, float]:
    """mean, min, max and amplitude (half of peak-to-peak) of one column."""
    low, high = float(np.min(x)), float(np.max(x))
    return {
        "mean": float(np.mean(x)),
        "min": low,
        "max": high,
        "amplitude": float(0.5 * (high - low)),
        "frequency_hz": 0.0,
    }


def _hann_in_place(y: FloatArray) -> None:
    """``y *= np.hanning(y.size)`` (:func:`_hann_in_place_all` of one signal)."""
    _hann_in_place_all([y])


def _hann_in_place_all(signals: Sequence[FloatArray]) -> None:
    """``y *= np.hanning(n)`` for every signal y of one length n, in blocks: numpy's formula
    0.5 + 0.5 cos(pi k / (M - 1)), k = 1 - M, 3 - M, ..., M - 1 (exact integers), sample by
    sample, so equal bit for bit without the window's whole-length temporaries; each block
    of the window computed once for all the signals."""
    if not signals:
        return
    n = signals[0].size
    if n < 2:
        for y in signals:
            y *= 1.0
        return
    big_m = float(n)
    for s in range(0, n, SPECTRUM_BLOCK):
        e = min(s + SPECTRUM_BLOCK, n)
        k = (1.0 - big_m) + 2.0 * np.arange(s, e, dtype=float)
        window = 0.5 + 0.5 * np.cos(np.pi * k / (big_m - 1.0))
        for y in signals:
            y[s:e] *= window


def _fft_length(n: int) -> int:
    from scipy import fft  # lazy: keeps `import rotcyl` light

    return int(fft.next_fast_len(max(SPECTRUM_PADDING * n, 2), real=True))


def _candidates(power: FloatArray) -> np.ndarray:
    """The bins of one coarse spectrum's local maxima worth refining (module docstring,
    step 2), the loudest :data:`MAX_CANDIDATES` of them; ``power`` is |Y|^2 at the bins."""
    m = power
    local = m >= CANDIDATE_SHARE**2 * float(np.max(m))
    local[1:] &= m[1:] >= m[:-1]
    local[:-1] &= m[:-1] >= m[1:]
    bins = np.flatnonzero(local)
    if bins.size > MAX_CANDIDATES:
        loud = np.argsort(-m[bins], kind="stable")[:MAX_CANDIDATES]
        bins = np.sort(bins[loud])
    return bins


def _interpolated(power: FloatArray, bins: np.ndarray) -> FloatArray:
    """The peak's offset from each bin [bins], |offset| <= 1/2: the vertex of the parabola
    through the logarithms of |Y|^2 (``power``) at the bin and its two neighbours (the
    spectrum of a real signal is even about 0 and about the end, so the edges have their
    mirror)."""
    magnitude = power
    last = magnitude.size - 1
    tiny = 1e-300
    left = np.log(np.maximum(magnitude[np.abs(bins - 1)], tiny))
    right = np.log(np.maximum(magnitude[last - np.abs(last - bins - 1)], tiny))
    here = np.log(np.maximum(magnitude[bins], tiny))
    curve = left - 2.0 * here + right
    safe = np.where(curve < 0.0, curve, -1.0)
    offset = np.where(curve < 0.0, 0.5 * (left - right) / safe, 0.0)
    return np.clip(offset, -0.5, 0.5)


def dominant_frequencies(windowed: Sequence[FloatArray], dt: float) -> FloatArray:
    """Dominant frequency of every windowed signal [Hz] (module docstring).

    Parameters
    ----------
    windowed : sequence of ndarray
        Each signal with its mean removed, times the Hann window ``np.hanning(n)``; all of
        one length n >= 4.
    dt : float
        Sampling interval [s].

    Returns
    -------
    ndarray, shape (signals,)
        The frequency of the largest |Y(f)| on [0, 1 / (2 dt)] of each [Hz].
    """
    from scipy import fft  # lazy: keeps `import rotcyl` light

    from rotcyl.spectrum_kernels import squared_magnitude  # lazy: numba

    count = len(windowed)
    if count == 0:
        return np.zeros(0)
    n = windowed[0].size
    size = _fft_length(n)
    found, starts = [], []
    # a few signals' spectra at a time (one FFT call over a zero-padded block of them):
    # about one column of memory per signal
    # (the zero-padded block and its |Y|^2 reused from call to call: fresh arrays of a few
    # MB cost the kernel's page faults, more than the FFT itself; the block is let go
    # before the last |Y|^2 is made, so a long signal's peak is its input and spectrum)
    per_call = min(count, max(1, FFT_VALUES // size))
    padded = np.zeros((per_call, size))
    power: FloatArray | None = None
    for first in range(0, count, per_call):
        part = windowed[first : first + per_call]
        for row, y in enumerate(part):
            padded[row, :n] = y  # the padding stays zero
        spectrum = fft.rfft(padded[: len(part)], axis=-1)
        if first + per_call >= count:  # the last call
            del padded
        if power is None:
            power = np.empty((per_call, size // 2 + 1))
        squared_magnitude(spectrum, power)  # |Y|^2: the same maxima, no roots
        del spectrum
        for row in range(len(part)):
            bins = _candidates(power[row])
            found.append(bins)
            starts.append(_interpolated(power[row], bins))
    del power
    rows = np.concatenate([np.full(b.size, r) for r, b in enumerate(found)])
    bins = np.concatenate(found).astype(np.int64)
    # on the grid REFINE_FINENESS times finer: the bracket of each candidate, and the fine
    # bin nearest its interpolated peak, about which the series needs fewer terms
    fine = REFINE_FINENESS * size
    lowest = REFINE_FINENESS * np.maximum(bins - 1, 0)
    highest = REFINE_FINENESS * (bins + 1)
    centres = np.rint(REFINE_FINENESS * (bins + np.concatenate(starts))).astype(np.int64)
    offset = np.zeros(bins.size)
    value = np.zeros(bins.size)
    todo = np.arange(bins.size)
    for _ in range(REFINE_SHIFTS):
        low = np.maximum(-1.0, (lowest - centres)[todo].astype(float))
        high = np.minimum(1.0, (highest - centres)[todo].astype(float))
        d, v = refine(windowed, rows[todo], centres[todo], fine, low, high)
        offset[todo], value[todo] = d, v
        # the largest at an end of the series' bracket inside the candidate's: move on
        near = 1e-9
        down = (d <= low + near) & (centres[todo] - 1 > lowest[todo])
        up = (d >= high - near) & (centres[todo] + 1 < highest[todo])
        down &= ~up
        centres[todo[down]] -= 2
        centres[todo[up]] += 2
        todo = todo[down | up]
        if todo.size == 0:
            break
    freq = (centres + offset) / (fine * dt)
    out = np.zeros(count)
    best = np.full(count, -1.0)
    for i in np.argsort(freq, kind="stable"):  # the lower frequency of equal peaks
        r = rows[i]
        if value[i] > best[r]:
            best[r], out[r] = value[i], max(float(freq[i]), 0.0)
    return out


def metrics_of(
    t: FloatArray, columns: Sequence[FloatArray], consume: Sequence[bool] | None = None
) -> list[dict[str, float]]:
    """:func:`signal_metrics` of each column of one time grid, their spectra refined together.

    Parameters
    ----------
    t : ndarray
        Uniform sample times [s].
    columns : sequence of ndarray
        Columns of ``len(t)`` samples each.
    consume : sequence of bool, optional
        Per column: True gives the float64 column up (its memory becomes its windowed
        signal, no copy); default False for all (the columns are not changed).

    Returns
    -------
    list of dict
        mean, min, max, amplitude and frequency_hz of each column, in order.
    """
    arrays = [np.asarray(x, dtype=float) for x in columns]
    out = [_range_metrics(x) for x in arrays]
    moving = [i for i, m in enumerate(out) if not _flat(m["min"], m["max"], arrays[i].size)]
    if not moving:
        return out
    given = consume if consume is not None else [False] * len(arrays)
    windowed = []
    for i in moving:
        if given[i] and arrays[i] is columns[i] and arrays[i].flags.writeable:
            y = arrays[i]
            y -= out[i]["mean"]
        else:
            y = arrays[i] - out[i]["mean"]
        windowed.append(y)
    del arrays
    _hann_in_place_all(windowed)
    freqs = dominant_frequencies(windowed, float(t[1] - t[0]))
    for row, i in enumerate(moving):
        out[i]["frequency_hz"] = float(freqs[row])
    return out


def dominant_frequency(t: FloatArray, x: FloatArray) -> float:
    """Dominant frequency of a uniformly sampled signal with its mean removed [Hz].

    The frequency of the largest magnitude of the Hann-windowed signal's discrete-time
    Fourier transform on [0, 1 / (2 dt)], to rounding (module docstring). Returns 0 for a
    constant signal.
    """
    return signal_metrics(t, x)["frequency_hz"]


def signal_metrics(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """mean, min, max, amplitude (half of peak-to-peak) and dominant frequency [Hz]."""
    return metrics_of(t, [np.asarray(x, dtype=float)])[0]


def signal_metrics_consuming(t: FloatArray, x: FloatArray) -> dict[str, float]:
    """:func:`signal_metrics` of a float64 column the caller gives up: its memory becomes
    the windowed signal (no copy; the same numbers)."""
    return metrics_of(t, [x], consume=[True])[0]
