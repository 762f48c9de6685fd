"""Rod buckling against Euler's formula and the Johnson parabola."""

from __future__ import annotations

import math

import pytest

from rotcyl.config.parameters import load_config
from rotcyl.studies.strength import buckling
from rotcyl.studies.strength.study import strength

E, SY = 210e9, 900e6


def test_pinned_pinned_slender_rod_has_eulers_critical_load() -> None:
    d, length = 0.006, 0.4
    area, inertia = math.pi * d**2 / 4, math.pi * d**4 / 64
    col = buckling.column(area, inertia, length, "pinned", E, SY)
    assert col.regime == "euler"
    assert col.critical_load == pytest.approx(math.pi**2 * E * inertia / length**2, rel=1e-14)
    assert col.slenderness == pytest.approx(length / (d / 4), rel=1e-14)  # k = d/4


@pytest.mark.parametrize("fixity, k", [("fixed", 0.5), ("fixed-pinned", 0.699), ("fixed-free", 2.0)])
def test_end_fixity_scales_the_length(fixity: str, k: float) -> None:
    d, length = 0.004, 0.5
    area, inertia = math.pi * d**2 / 4, math.pi * d**4 / 64
    col = buckling.column(area, inertia, length, fixity, E, SY)
    assert col.critical_load == pytest.approx(math.pi**2 * E * inertia / (k * length) ** 2, rel=1e-14)


def test_johnson_meets_euler_tangentially_at_the_transition() -> None:
    lam = math.sqrt(2 * math.pi**2 * E / SY)
    assert buckling.transition_slenderness(E, SY) == pytest.approx(lam, rel=1e-15)

    def euler(x: float) -> float:
        return math.pi**2 * E / x**2

    def johnson(x: float) -> float:
        return SY - (SY * x / (2 * math.pi)) ** 2 / E

    assert euler(lam) == pytest.approx(SY / 2, rel=1e-14)
    assert johnson(lam) == pytest.approx(SY / 2, rel=1e-14)
    h = 1e-4 * lam  # central differences: the slopes agree to O(h^2)
    slope_e = (euler(lam + h) - euler(lam - h)) / (2 * h)
    slope_j = (johnson(lam + h) - johnson(lam - h)) / (2 * h)
    assert slope_j == pytest.approx(slope_e, rel=1e-6)
    # the study's critical stress follows Johnson below and Euler above
    assert buckling.critical_stress(0.5 * lam, E, SY) == pytest.approx(johnson(0.5 * lam))
    assert buckling.critical_stress(2.0 * lam, E, SY) == pytest.approx(euler(2.0 * lam))
    assert buckling.critical_stress(0.0, E, SY) == SY


def test_study_buckling_factor_is_critical_load_over_peak_compression() -> None:
    cfg = load_config("docs/examples/strength-shop-air.toml", ["parts.rod_free_length=0.3"])
    row = strength(cfg, 150.0).part("rod")
    d, length = 0.010, 0.3
    slender = length / (d / 4)
    assert slender > buckling.transition_slenderness(E, SY)  # Euler's range
    p_cr = math.pi**2 * E * (math.pi * d**4 / 64) / length**2
    assert row.details["critical_load_n"] == pytest.approx(p_cr, rel=1e-13)
    assert row.buckling_factor == pytest.approx(p_cr / row.details["peak_compression_n"], rel=1e-13)
