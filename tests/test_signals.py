"""summary.json's dominant frequency: the batched spectrum against the former method.

Oracles:
- the former implementation (``tests/spectrum_oracle.py``, kept verbatim): an 8x
  zero-padded FFT whose largest bin is refined by a bounded Brent search on the
  continuous windowed DTFT. Its tolerance is Brent's, sqrt(eps) |f| + xatol / 3 with
  xatol = 1e-9 max(f, 1 Hz), and near 0 Hz (a signal whose windowed spectrum is largest
  at 0) the search stops within sqrt(eps) of its bracket, a bin or two: the two methods
  must agree within 2e-8 max(f, 1 Hz, 1 / T) (twice sqrt(eps) = 1.5e-8, rounded up; T the
  record's length), or else the former frequency's |Y| must equal the new one's to 1e-12
  (a maximum so flat that a search on values cannot tell the two apart), on random
  signals and on every column of
  several runs (rigid, compressed-air, elastic), where range, mean and amplitude must be
  equal to the bit;
- the stationarity of |Y(f)|^2 at the new frequency, with Y and its derivatives summed
  directly (n complex exponentials): the Newton correction from there is below 1e-9 of a
  bin, where the former method's is up to 1e-6 of one;
- closed forms: the frequency of a pure sine (the leakage of its negative frequency
  through the Hann window below 1e-7), 0 for a constant, fs / 2 for the alternating
  sequence.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
import spectrum_oracle as former
from rotcyl.signals import dominant_frequency, metrics_of, signal_metrics
from rotcyl.summary import signals

#: Agreement of the new and the former frequency [-] of max(f, 1 Hz, 1 / T) (module
#: docstring).
AGREEMENT = 2e-8


def bound(f: float, t: np.ndarray) -> float:
    """The agreement of the two methods at frequency f [Hz] over the record t [s]."""
    return AGREEMENT * max(f, 1.0, 1.0 / (t[-1] - t[0]))


def grid(t: np.ndarray) -> np.ndarray:
    """The sample times the spectrum assumes: j (t[1] - t[0]) [s]."""
    return (t[1] - t[0]) * np.arange(t.size)


def newton_correction(t: np.ndarray, x: np.ndarray, f: float) -> float:
    """The Newton step toward the stationary point of |Y|^2 from f [Hz], summed directly."""
    yw = (x - x.mean()) * np.hanning(x.size)
    tt = grid(t)
    tau = tt - 0.5 * tt[-1]
    e = np.exp(-2j * np.pi * f * tau)
    y0 = np.sum(yw * e)
    y1 = np.sum(yw * (-2j * np.pi * tau) * e)
    y2 = np.sum(yw * (-2j * np.pi * tau) ** 2 * e)
    first = 2.0 * (y1 * np.conj(y0)).real
    second = 2.0 * (abs(y1) ** 2 + (y2 * np.conj(y0)).real)
    return float(-first / second)


def magnitude(t: np.ndarray, x: np.ndarray, f: float) -> float:
    """|Y(f)| of the Hann-windowed, mean-removed signal, summed directly."""
    yw = (x - x.mean()) * np.hanning(x.size)
    return float(abs(np.sum(yw * np.exp(-2j * np.pi * f * grid(t)))))


def assert_agree(t: np.ndarray, x: np.ndarray, new: float, old: float, what: str = "") -> None:
    """The new and the former frequency agree (module docstring)."""
    if abs(new - old) <= bound(new, t):
        return
    peak, theirs = magnitude(t, x, new), magnitude(t, x, old)
    assert theirs <= peak * (1.0 + 1e-12), (what, new, old)  # never a higher peak
    assert theirs == pytest.approx(peak, rel=1e-12), (what, new, old)


def random_signal(rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    n = int(rng.integers(50, 6000))
    t = 1e-3 * np.arange(n)
    x = (
        rng.normal() * np.sin(2 * np.pi * rng.uniform(0.5, 400) * t + 1.0)
        + rng.normal() * np.cos(2 * np.pi * rng.uniform(0.5, 400) * t)
        + 0.1 * rng.normal(size=n) * rng.integers(0, 2)
        + rng.normal() * t**2
    )
    return t, x


def test_random_signals_agree_with_the_former_method_and_are_stationary() -> None:
    rng = np.random.default_rng(1)
    worst_former = 0.0
    for _ in range(40):
        t, x = random_signal(rng)
        new, old = dominant_frequency(t, x), former.dominant_frequency(t, x)
        assert_agree(t, x, new, old)
        bin_hz = 1.0 / (t.size * (t[1] - t[0]))
        assert abs(newton_correction(t, x, new)) <= 1e-9 * bin_hz
        worst_former = max(worst_former, abs(newton_correction(t, x, old)) / bin_hz)
    assert worst_former > 1e-9  # the check can fail: the former method is that far off


@pytest.mark.parametrize(
    "preset, overrides",
    [
        ("paper", ["simulation.t_end=1.5", "geometry.piston_com_offset=0.05",
                   "mass.piston_mass=30"]),
        ("shop-air", ["simulation.t_end=0.3"]),
        ("steel", ["simulation.t_end=0.4", "simulation.output_dt=0.0002"]),
    ],
)
def test_every_column_of_a_run_agrees_with_the_former_method(preset, overrides) -> None:
    run = rotcyl.simulate(rotcyl.preset(preset, overrides))
    ours = signals(run.result)
    assert list(ours) == run.column_names[1:]
    for name, metrics in ours.items():
        old = former.signal_metrics(run.t, run[name])
        for key in ("mean", "min", "max", "amplitude"):
            assert metrics[key] == old[key], (name, key)  # bit for bit
        assert_agree(run.t, run[name], metrics["frequency_hz"], old["frequency_hz"], name)


def test_a_batch_equals_each_column_alone() -> None:
    rng = np.random.default_rng(5)
    t = 1e-3 * np.arange(3000)
    columns = [np.sin(rng.uniform(1.0, 300.0) * t) + 0.2 * t for _ in range(7)]
    columns.append(np.full_like(t, 3.0))
    together = metrics_of(t, columns)
    for x, got in zip(columns, together, strict=True):
        alone = signal_metrics(t, x)
        assert got.keys() == alone.keys()
        for key, value in alone.items():
            # one matrix product over the batch's candidates: equal to rounding
            assert got[key] == pytest.approx(value, rel=1e-12, abs=1e-12), key


@pytest.mark.parametrize("f0", [3.3, 12.5, 41.0])
def test_dominant_frequency_of_a_sine(f0: float) -> None:
    """A sine over 66 periods or more: its frequency to 1e-7 (the leakage of its negative
    frequency through the Hann window is below that; no noise)."""
    t = 1e-3 * np.arange(20000)
    x = 2.0 + np.sin(2 * np.pi * f0 * t + 0.3)
    assert dominant_frequency(t, x) == pytest.approx(f0, rel=1e-7)


def test_edges_of_the_spectrum() -> None:
    t = 1e-3 * np.arange(1001)
    assert dominant_frequency(t, np.full_like(t, 7.0)) == 0.0
    alternating = np.where(np.arange(t.size) % 2 == 0, 1.0, -1.0)
    assert dominant_frequency(t, alternating) == pytest.approx(500.0, rel=1e-12)
    # a decay: the windowed spectrum is largest at 0 Hz, the former method returns a
    # point within its tolerance of 0
    decay = np.exp(-t / 0.05)
    assert_agree(t, decay, dominant_frequency(t, decay), former.dominant_frequency(t, decay))
    assert math.isfinite(dominant_frequency(t[:4], np.array([0.0, 1.0, 0.0, -1.0])))
