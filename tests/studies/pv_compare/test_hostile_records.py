"""pv-compare given records at the edge of floating point, and a loop that encloses nothing.

Oracles: a constant-pressure record encloses no area, so its indicated work is zero and
any relative error against it meaningless; the round-off of a trapezoidal loop sum is
bounded by n ε times the sum of its absolute terms (here n = 10 rows).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

import rotcyl
from rotcyl.studies.pv_compare.indicator_file import read_indicator
from rotcyl.studies.pv_compare.study import NO_AREA, loop_work_and_scale

P_A = 101325.0


def record(tmp_path, header: str, rows: list[tuple[object, object]]) -> str:
    path = tmp_path / "m.csv"
    path.write_text(header + "\n" + "".join(f"{a},{b}\n" for a, b in rows))
    return str(path)


@pytest.mark.parametrize(
    ("header", "rows", "says"),
    [
        ("angle [deg],p [bar]", [(36 * i, 1e308) for i in range(10)], "absolute pressure is too large (inf Pa)"),
        ("angle [deg],p [bar]", [(36 * i, 2e4) for i in range(10)], "at most 1e+09 Pa"),
        ("angle [rad],p [bar]", [(1e308 if i == 3 else 0.6 * i, 2.0) for i in range(10)], "an angle is beyond"),
        ("angle [rad],p [bar]", [(-1e308 if i == 3 else 0.6 * i, 2.0) for i in range(10)], "an angle is beyond"),
        ("volume [l],p [bar]", [(1e300, 2.0) for _ in range(10)], "a volume is too large"),
    ],
)
def test_values_beyond_physics_are_one_line_without_warnings(tmp_path, header, rows, says) -> None:
    """Issue 21 item 3: NaN work and numpy warnings (1e308 bar), an OverflowError (1e308 rad)."""
    path = record(tmp_path, header, rows)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(rotcyl.ConfigError) as raised:
            read_indicator(path, P_A)
    assert says in str(raised.value) and "\n" not in str(raised.value)


def test_a_huge_header_cell_is_not_echoed(tmp_path) -> None:
    """Issue 21 item 18: a 300 kB header cell gave a 1,015-character error line."""
    path = tmp_path / "m.csv"
    path.write_text("angle [deg]," + "x" * 300_000 + "\n" + "".join(f"{i},{i}\n" for i in range(10)))
    with pytest.raises(rotcyl.ConfigError) as raised:
        read_indicator(path, P_A)
    assert len(str(raised.value)) < 250
    path.write_text("angle [deg]," + "q" * 200 + "\n" + "".join(f"{i},{i}\n" for i in range(10)))
    with pytest.raises(rotcyl.ConfigError, match="no pressure column") as raised:
        read_indicator(path, P_A)
    assert len(str(raised.value)) < 250


def test_the_scale_of_a_loop_bounds_its_round_off() -> None:
    """A rectangle 1 m^3 x 2 Pa: work 2 J; scale Σ |p̄ ΔV| = (3 + 1) x 1 = 4 J by hand
    (the two constant-pressure sides; the two constant-volume sides add nothing)."""
    v = np.array([0.0, 1.0, 1.0, 0.0])
    p = np.array([3.0, 3.0, 1.0, 1.0])
    work, scale = loop_work_and_scale(v, p)
    assert work == pytest.approx(2.0, rel=1e-15) and scale == pytest.approx(4.0, rel=1e-15)
    flat, flat_scale = loop_work_and_scale(np.linspace(1e-5, 2e-5, 10), np.full(10, 5e5))
    assert abs(flat) <= 10 * np.finfo(float).eps * flat_scale <= NO_AREA * flat_scale


def test_a_constant_pressure_record_encloses_no_area(tmp_path) -> None:
    """Issue 21 item 3: its relative work error was reported as 1.4e17 %."""
    path = record(tmp_path, "angle [deg],p [bar]", [(10 * i, 4.0) for i in range(36)])
    cmp = rotcyl.pv_compare(rotcyl.preset("shop-air"), path, speed=150.0)
    assert cmp.encloses_area is False and cmp.work_measured == 0.0
    assert cmp.metrics["work_error_relative"] is None
    assert "encloses no area" in cmp.message and "\n" not in cmp.message
    assert cmp.summary["measured_loop_encloses_area"] is False
    assert math.isfinite(cmp.work_simulated)
