"""Memory of a long run, counted (tracemalloc), not timed; results unchanged by it.

A column of ``n`` samples is ``8 n`` bytes. The bounds below are counts of such columns,
derived from what each step must hold at once, far below what the earlier code held (the
8x zero-padded FFT of each column: >= 24 columns; the column formulas over the whole run
at once: ~60 columns of temporaries).
"""

from __future__ import annotations

import math
import tracemalloc

import numpy as np
import pytest

from rotcyl import summary as summaries
from rotcyl.config.parameters import preset_config
from rotcyl.lazy_columns import ColumnGroup, LazyColumns
from rotcyl.rigid import pointwise
from rotcyl.rigid.columns import rigid_columns
from rotcyl.rigid.lazy_run import lazy_rigid_columns, require_finite_blocks
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid
from rotcyl.signals import dominant_frequency, signal_metrics, signal_metrics_consuming
from rotcyl.summary import signals


def _peak_above_start(fn) -> tuple[float, object]:
    """(peak bytes allocated above those held at the start, fn's result)."""
    tracemalloc.start()
    try:
        base = tracemalloc.get_traced_memory()[0]
        tracemalloc.reset_peak()
        out = fn()
        return tracemalloc.get_traced_memory()[1] - base, out
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize("n", [600_000, 524_289])
def test_dominant_frequency_holds_a_few_columns(n):
    t = np.arange(n) * 1e-3
    x = 2.0 + np.sin(2.0 * np.pi * 3.3 * t) + 0.1 * np.cos(2.0 * np.pi * 41.0 * t)
    dominant_frequency(t[:64], x[:64])  # the lazy scipy imports, not counted below
    peak, f = _peak_above_start(lambda: signal_metrics(t, x)["frequency_hz"])
    # at once: the windowed copy of the signal (1 column), the zero-padded FFT input of
    # next_fast_len(n) values (1) and its half spectrum (1), then |Y|^2 (0.5); the
    # refinement holds blocks only (measured: 3.0 columns)
    assert peak < 8 * 8 * n, f"{peak / (8 * n):.1f} columns"
    assert f == pytest.approx(3.3, rel=1e-6)  # the closed form: the louder sinusoid


def test_dominant_frequency_of_a_closed_form_sinusoid():
    """Off-bin frequencies and phases, any length (the padded FFT's interleaved parts)."""
    rng = np.random.default_rng(7)
    for n in (257, 1000, 4097, 100_003):
        dt = 1e-3
        t = np.arange(n) * dt
        f0 = rng.uniform(max(20.0, 40.0 / (n * dt)), 0.4 / dt)
        x = 0.5 + np.cos(2.0 * np.pi * f0 * t + rng.uniform(0.0, 2.0 * np.pi))
        # the Hann window's leakage of the negative-frequency image biases the peak by
        # O(1 / (n f0 dt)^2) of a bin; far above this tolerance only for a few cycles
        assert dominant_frequency(t, x) == pytest.approx(f0, rel=1e-4, abs=1.0 / (n * dt * 50))


def _long_states(n: int) -> tuple[np.ndarray, ...]:
    t = np.linspace(0.0, 60.0, n)
    phi = 20.0 * t + 0.01 * np.sin(7.0 * t)
    omega = 20.0 + 0.07 * np.cos(7.0 * t)
    return t, phi, omega, 1e-3 * t, 2e-3 * t


@pytest.mark.slow
def test_rigid_columns_hold_only_blocks_of_temporaries():
    config = preset_config("paper")
    model = RigidModel(config)
    n = 600_000
    t, phi, omega, e_diss, w_ext = _long_states(n)
    states = (t, phi, omega, e_diss, w_ext)
    rigid_columns(config, model, *(a[:10] for a in states))
    peak, columns = _peak_above_start(lambda: rigid_columns(config, model, *states))
    assert isinstance(columns, dict)
    new = sum(v.nbytes for v in columns.values() if not any(v is a for a in states))
    # above the columns it returns: the blocks (~30 columns of a block and ~80 temporaries
    # of the formulas, < 160 blocks) and the finiteness check of the energy balance over
    # the whole run (its sum and a mask: 1.25 columns); all at once it was ~51 columns
    column, block = 8 * n, 8 * pointwise.CHUNK_SAMPLES
    assert peak - new < 1.5 * column + 160 * block, f"{(peak - new) / column:.1f} columns"
    assert columns["t"] is t and columns["phi_block"] is phi and columns["omega_block"] is omega
    assert columns["energy_dissipated"] is e_diss and columns["work_external"] is w_ext


@pytest.mark.parametrize(
    "preset, overrides",
    [
        ("paper", ["simulation.t_end=1.0", "geometry.piston_com_offset=0.01"]),
        ("tribo-steel", ["simulation.t_end=0.3"]),  # alpha and reactions passed in
    ],
)
@pytest.mark.slow
def test_columns_in_blocks_equal_the_columns_at_once(monkeypatch, preset, overrides):
    config = preset_config(preset, overrides)
    monkeypatch.setattr(pointwise, "CHUNK_SAMPLES", 10**9)
    whole = simulate_rigid(config)
    monkeypatch.setattr(pointwise, "CHUNK_SAMPLES", 97)
    blocks = simulate_rigid(config)
    assert whole.t.size > 97 * 3
    assert list(blocks.columns) == list(whole.columns)
    for name, values in whole.columns.items():
        assert np.array_equal(blocks.columns[name], values), name  # bit for bit


def test_pointwise_in_chunks_keeps_order_shape_and_passthrough():
    x = np.linspace(0.0, 1.0, 1001)

    def fn(x: np.ndarray) -> dict[str, np.ndarray]:
        return {"x": x, "sin": np.sin(x), "one": np.ones_like(x) * math.pi}

    out = pointwise.pointwise_in_chunks(fn, {"x": x}, chunk=10)
    assert list(out) == ["x", "sin", "one"] and out["x"] is x
    assert np.array_equal(out["sin"], np.sin(x)) and np.all(out["one"] == math.pi)
    with pytest.raises(ValueError, match="one length"):
        pointwise.pointwise_in_chunks(fn, {"x": x, "y": x[:5]})


def test_consuming_metrics_hold_two_columns_and_the_spectrum_parts():
    n = 600_001
    t = np.arange(n) * 1e-3
    x = 2.0 + np.sin(2.0 * np.pi * 3.3 * t) + 0.1 * np.cos(2.0 * np.pi * 41.0 * t)
    expect = signal_metrics(t, x)
    dominant_frequency(t[:64], x[:64])  # the lazy scipy imports, not counted below
    peak, metrics = _peak_above_start(lambda: signal_metrics_consuming(t, x))
    # the column itself becomes the windowed signal (the window is applied in blocks);
    # besides it: the zero-padded FFT input and its half spectrum (2 columns), then |Y|^2
    # (0.5, after the input is freed) and the refinement's blocks (measured: 2.0 columns;
    # the eager dominant_frequency held >= 7 besides the column)
    assert peak < 2.5 * 8 * n, f"{peak / (8 * n):.1f} columns"
    assert metrics == expect  # bit for bit


@pytest.mark.slow
def test_a_lazy_rigid_run_keeps_its_states_only():
    config = preset_config("paper", ["geometry.piston_com_offset=0.05"])
    model = RigidModel(config)
    n = 600_000
    states = _long_states(n)
    lazy_rigid_columns(config, model, *(a[:10] for a in states))

    def build():
        columns = lazy_rigid_columns(config, model, *states)
        require_finite_blocks(columns, "rigid")
        return columns

    peak, columns = _peak_above_start(build)
    # the check computes every column a block at a time: the blocks of the formulas only
    # (~110 blocks, 1.5 columns of 600 000 samples; the eager columns were 30 columns and
    # the eager check 1.25 more), and afterwards nothing but the states is held
    column, block = 8 * n, 8 * pointwise.CHUNK_SAMPLES
    assert peak < 160 * block, f"{peak / column:.2f} columns"
    stored = ("t", "phi_block", "omega_block", "energy_dissipated", "work_external")
    assert [k for k in columns if columns.held(k) is not None] == list(stored)
    assert all(columns.held(k) is a for k, a in zip(stored, states, strict=True))


def test_summary_of_lazy_columns_holds_a_pass_and_one_spectrum():
    n = 300_001
    t = np.arange(n) * 1e-3
    phi = 20.0 * t + 0.3 * np.sin(7.0 * t)

    def first(phi):
        return {"a": np.sin(phi) + 0.1 * np.cos(3.0 * phi), "b": np.cos(phi) ** 3}

    def second(phi):
        return {"c": np.sin(2.0 * phi) * phi}

    names = ("t", "phi", "a", "b", "c")
    groups = [ColumnGroup(("a", "b"), first), ColumnGroup(("c",), second)]

    def run_of(k: int) -> _Stub:
        stored = {"t": t[:k], "phi": phi[:k]}
        return _Stub(t[:k], LazyColumns(names, stored, {"phi": phi[:k]}, groups, 8192))

    signals(run_of(64))  # the lazy scipy imports, not counted below
    result = run_of(n)
    peak, out = _peak_above_start(lambda: signals(result))
    # SUMMARY_COLUMNS_PER_PASS = 2 computed columns, used up as their windowed signals,
    # and one signal's spectrum at a time (2 columns: the zero-padded input and its half
    # spectrum); a held column: its windowed copy and the same (measured: 4.0 columns)
    assert summaries.SUMMARY_COLUMNS_PER_PASS == 2
    assert peak < 5.0 * 8 * n, f"{peak / (8 * n):.1f} columns"
    eager = {"phi": phi, **first(phi), **second(phi)}
    assert out == {k: signal_metrics(t, v) for k, v in eager.items()}  # bit for bit
    assert result.columns.held("a") is None and result.columns.held("c") is None


class _Stub:
    """What :func:`rotcyl.summary.signals` reads of a result: t, columns, column_names."""

    def __init__(self, t: np.ndarray, columns: LazyColumns) -> None:
        self.t, self.columns, self.column_names = t, columns, list(columns)
