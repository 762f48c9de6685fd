"""The benchmark harness's logic (benchmarks/timing.py, report.py): no timings measured.

A fake clock that advances by a known amount per call makes every wall time exact, so the
interleaving order, the medians and minima, the ratio and the accuracy warning are
checked against hand-computed values; the quadrature oracle is checked against the
constant-speed closed form phi = phi0 + w0 t.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))

import report  # noqa: E402
import timing  # noqa: E402
from sections import oracles  # noqa: E402


class FakeClock:
    """now() returns the time set by the last side called (durations chosen per call)."""

    def __init__(self) -> None:
        self.now = 0.0

    def __call__(self) -> float:
        return self.now


def test_interleave_order_warmup_and_times() -> None:
    clock = FakeClock()
    calls: list[str] = []
    a_durations = iter([9.0, 1.0, 5.0, 3.0, 2.0, 4.0])  # first one is the warm-up
    b_durations = iter([9.0, 10.0, 30.0, 20.0, 50.0, 40.0])

    def side(name: str, durations: object) -> object:
        def run() -> str:
            calls.append(name)
            clock.now += next(durations)  # type: ignore[call-overload]
            return name + str(len(calls))

        return run

    t = timing.interleave(side("a", a_durations), side("b", b_durations), 5, clock=clock)
    assert calls == ["a", "b"] + ["a", "b"] * 5  # warm-up of each, then alternating
    assert t.order == ["a", "b"] * 5
    assert t.a == [1.0, 5.0, 3.0, 2.0, 4.0] and t.b == [10.0, 30.0, 20.0, 50.0, 40.0]
    assert t.a_out == "a11" and t.b_out == "b12"
    row = timing.Row("s", "n", "A", "B", a_times=t.a, b_times=t.b)
    assert (row.a_median, row.a_min, row.b_median, row.b_min) == (3.0, 1.0, 30.0, 10.0)
    assert row.ratio == 10.0
    record = row.record()
    assert record["ratio"] == 10.0 and record["a_median"] == 3.0 and record["b_min"] == 10.0


def test_cold_timing_has_no_warmup_and_a_alone() -> None:
    calls: list[int] = []
    t = timing.interleave(lambda: calls.append(1), None, 3, warmup=False)
    assert calls == [1, 1, 1] and t.order == ["a"] * 3 and t.b == []
    with pytest.raises(ValueError, match="repeats"):
        timing.interleave(lambda: None, None, 0)


def test_accuracy_warning_names_the_faster_looser_side() -> None:
    row = timing.Row("s", "n", "fast", "slow", a_times=[1.0] * 5, b_times=[2.0] * 5,
                     a_error=2e-6, b_error=1e-6)
    assert "A: fast" in timing.finish(row).note
    timing.finish(row)
    assert row.note.count("looser") == 1  # added once
    fair = timing.Row("s", "n", "fast", "slow", a_times=[1.0] * 5, b_times=[2.0] * 5,
                      a_error=1e-6, b_error=2e-6)
    assert timing.accuracy_note(fair) == ""
    slower_b = timing.Row("s", "n", "a", "b", a_times=[3.0] * 5, b_times=[2.0] * 5,
                          a_error=1e-9, b_error=1e-6)
    assert "B: b" in timing.accuracy_note(slower_b)


def test_report_is_strict_json_and_a_table(tmp_path: Path) -> None:
    rows = [timing.finish(timing.Row("s", "only A", "A", a_times=[1.0] * 5, met=True,
                                     target="<= 2 s"))]
    info = {**report.machine(), "load_after": [0.0, 0.0, 0.0], "sections": ["s"],
            "repeats": 5, "wall_s": 1.0}
    md, js = report.write(tmp_path, rows, info)
    again, runs = report.earlier(tmp_path)  # what --merge reads back
    assert again[0].a_times == [1.0] * 5 and again[0].met is True and len(runs) == 1
    doc = json.loads(js.read_text())  # strict: no NaN (the missing B side is null)
    assert doc["rows"][0]["b_median"] is None and doc["rows"][0]["a_median"] == 1.0
    lines = md.read_text().splitlines()
    assert lines[0] == "| figure | this run | against | target | met? |"
    assert lines[2].startswith("| only A | A 1.00 s | - | <= 2 s | yes |")


def test_quadrature_floor_on_constant_speed() -> None:
    import rotcyl

    cfg = rotcyl.preset("paper", ["simulation.t_end=2"])  # symmetric: w = w0 exactly
    t = np.linspace(0.0, 2.0, 401)
    exact = cfg.initial.phi_block + cfg.initial.omega_block * t
    phi, omega = oracles.quadrature_phase(cfg, t, 16)
    assert np.max(np.abs(phi - exact)) < 1e-10
    assert np.max(np.abs(oracles.reference_phase(cfg, t, 32) - exact)) < 1e-10
    assert np.allclose(omega, cfg.initial.omega_block, rtol=1e-13)
