"""The line reduction of the figures: exact per pixel column, short lines untouched."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.output.decimate import (
    OVERSAMPLE,
    POINTS_PER_COLUMN,
    column_starts,
    envelope_indices,
    plot_line,
    reduce_line,
)


def _columns(x: np.ndarray, y: np.ndarray, starts: np.ndarray) -> list[tuple[float, float]]:
    """(min, max) of ``y`` over each column beginning at ``starts`` (x sorted)."""
    ends = np.append(starts[1:], y.size)
    return [(float(y[a:b].min()), float(y[a:b].max())) for a, b in zip(starts, ends, strict=True)]


def _column_of(x_all: np.ndarray, starts: np.ndarray, x_kept: np.ndarray) -> np.ndarray:
    return np.searchsorted(x_all[starts], x_kept, side="right") - 1


@pytest.mark.parametrize("n, bins", [(600_001, 840), (10_007, 97), (5_000, 1_249)])
def test_every_column_keeps_its_min_and_max(n, bins):
    rng = np.random.default_rng(n)
    t = np.linspace(0.0, 3.0, n)
    y = np.sin(40.0 * t) + 0.3 * rng.standard_normal(n) + np.where(t > 2.0, 5.0, 0.0)
    xr, yr = reduce_line(t, y, bins)
    assert xr.size <= POINTS_PER_COLUMN * bins < n
    assert xr[0] == t[0] and yr[0] == y[0] and xr[-1] == t[-1] and yr[-1] == y[-1]
    assert np.all(np.diff(xr) > 0.0)  # kept samples in their order, none twice
    starts = column_starts(t, bins)
    assert starts.size == bins  # a uniform grid denser than the columns fills each one
    original = _columns(t, y, starts)
    col = _column_of(t, starts, xr)
    reduced = [(float(yr[col == k].min()), float(yr[col == k].max())) for k in range(bins)]
    assert reduced == original  # exactly: the very samples are kept
    # each column's first and last sample are kept (the joins to its neighbours)
    kept = set(envelope_indices(t, y, bins).tolist())
    assert set(starts.tolist()) <= kept
    assert set((np.append(starts[1:], n) - 1).tolist()) <= kept


def test_columns_are_equal_spans_of_a_non_uniform_time_axis():
    t = np.concatenate([np.linspace(0.0, 1.0, 9000, endpoint=False), np.linspace(1.0, 2.0, 1000)])
    y = np.cos(7.0 * t)
    starts = column_starts(t, 100)
    widths = np.diff(t[starts])
    # each column spans 0.02 of the axis, to within the sample spacing of the coarse part
    assert starts.size == 100 and np.all(np.abs(widths - 0.02) <= 1.0 / 999 + 1e-12)
    assert np.diff(starts)[0] == 180 and np.diff(starts)[-1] == 20
    xr, yr = reduce_line(t, y, 100)
    col = _column_of(t, starts, xr)
    assert [(yr[col == k].min(), yr[col == k].max()) for k in range(100)] == [
        (y[a:b].min(), y[a:b].max()) for a, b in zip(starts, np.append(starts[1:], t.size), strict=True)
    ]


def test_short_lines_are_unchanged():
    t = np.linspace(0.0, 1.0, 4 * 50)
    y = t**2
    xr, yr = reduce_line(t, y, 50)
    assert xr is t and yr is y
    xr, yr = reduce_line([0.0, 1.0], [2.0, 3.0], 1)
    assert list(xr) == [0.0, 1.0] and list(yr) == [2.0, 3.0]


def test_a_non_monotone_abscissa_is_split_by_sample_count():
    phi = np.tile(np.linspace(0.0, 1.0, 1000), 5)
    y = np.sin(phi * 9.0) + np.repeat(np.arange(5.0), 1000)
    starts = column_starts(phi, 10)
    assert starts.tolist() == list(range(0, 5000, 500))
    xr, yr = reduce_line(phi, y, 10)
    kept = envelope_indices(phi, y, 10)
    col = np.searchsorted(starts, kept, side="right") - 1
    for k, (a, b) in enumerate(zip(starts, np.append(starts[1:], 5000), strict=True)):
        assert yr[col == k].min() == y[a:b].min() and yr[col == k].max() == y[a:b].max()


def test_non_finite_samples_are_kept_and_do_not_hide_the_extremes():
    t = np.linspace(0.0, 1.0, 10_000)
    y = np.sin(30.0 * t)
    y[[17, 5000]] = np.nan
    xr, yr = reduce_line(t, y, 20)
    assert np.isnan(yr).sum() == 2
    starts = column_starts(t, 20)
    col = _column_of(t, starts, xr)
    for k, (a, b) in enumerate(zip(starts, np.append(starts[1:], t.size), strict=True)):
        assert np.nanmin(yr[col == k]) == np.nanmin(y[a:b])
        assert np.nanmax(yr[col == k]) == np.nanmax(y[a:b])


def test_plot_line_hands_matplotlib_the_reduced_line():
    from matplotlib.figure import Figure

    fig = Figure(figsize=(7.0, 3.0))
    axis = fig.subplots()
    t = np.linspace(0.0, 10.0, 600_001)
    (line,) = plot_line(axis, t, np.sin(t), "-", label="x")
    assert line.get_xdata().size <= POINTS_PER_COLUMN * OVERSAMPLE * 7 * 120 < 600_001 / 10
    assert line.get_label() == "x"


def test_bad_input_is_refused():
    with pytest.raises(ValueError, match="bins"):
        reduce_line([0.0, 1.0], [0.0, 1.0], 0)
    with pytest.raises(ValueError, match="1-D"):
        reduce_line([0.0, 1.0], [0.0], 3)
