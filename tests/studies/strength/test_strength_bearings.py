"""Bearing checks against hand calculations: ISO 281 life, the cubic mean, a1, plain p-v."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad

from rotcyl.config.parameters import preset_config
from rotcyl.studies.strength import bearings
from rotcyl.studies.strength.study import strength


@pytest.mark.parametrize("elements, p", [("ball", 3.0), ("roller", 10.0 / 3.0)])
def test_constant_load_gives_the_basic_rating_life_exactly(elements: str, p: float) -> None:
    c, load, speed = 9950.0, 1234.5, 150.0
    check = bearings.rolling_check(np.full(360, load), speed, c, 5000.0, elements, 0.9)
    # L10 = (C/P)^p million revolutions; a1 = 1 at 90 %
    assert check.equivalent_load == pytest.approx(load, rel=1e-15)
    assert check.life_revolutions == pytest.approx((c / load) ** p * 1e6, rel=1e-13)
    hours = (c / load) ** p * 1e6 / (speed / (2 * math.pi) * 3600.0)
    assert check.life_hours == pytest.approx(hours, rel=1e-13)
    assert check.static_factor == pytest.approx(5000.0 / load, rel=1e-15)


@pytest.mark.parametrize("p", [3.0, 10.0 / 3.0])
def test_varying_load_cubic_mean_against_a_quadrature(p: float) -> None:
    f0, f1 = 800.0, 500.0

    def load(phi: float) -> float:
        return abs(f0 + f1 * math.cos(phi) + 120.0 * math.sin(3.0 * phi))

    mean, _ = quad(lambda x: load(x) ** p, 0.0, 2.0 * math.pi, limit=200, epsabs=0, epsrel=1e-13)
    expected = (mean / (2.0 * math.pi)) ** (1.0 / p)
    phi = np.linspace(0.0, 2.0 * math.pi, 720, endpoint=False)
    got = bearings.equivalent_load(np.vectorize(load)(phi), p)
    # the periodic trapezoid rule converges spectrally; the load stays positive (smooth)
    assert got == pytest.approx(expected, rel=1e-12)
    if p == 3.0:  # and the closed form without the third harmonic: (F0^3 + 1.5 F0 F1^2)^(1/3)
        plain = bearings.equivalent_load(f0 + f1 * np.cos(phi), 3.0)
        assert plain == pytest.approx((f0**3 + 1.5 * f0 * f1**2) ** (1 / 3), rel=1e-14)


def test_reliability_factor_reproduces_iso_281_table_12() -> None:
    table = {0.90: 1.0, 0.95: 0.64, 0.96: 0.55, 0.97: 0.47, 0.98: 0.37, 0.99: 0.25,
             0.992: 0.22, 0.994: 0.19, 0.996: 0.16, 0.998: 0.12, 0.999: 0.093,
             0.9992: 0.087, 0.9994: 0.080, 0.9995: 0.077}
    for r, a1 in table.items():
        # the table is rounded to two significant figures
        assert bearings.reliability_factor(r) == pytest.approx(a1, abs=0.006), r
    with pytest.raises(ValueError, match="reliability"):
        bearings.reliability_factor(0.8)


def test_plain_bearing_p_v_pv_by_hand() -> None:
    load = np.array([100.0, 400.0, 250.0])
    check = bearings.plain_check(load, 50.0, 0.01, 0.02, 5e6, 2.0, 1.5e6)
    p = 400.0 / (0.02 * 0.01)
    v = 50.0 * 0.01
    assert check.peak_pressure == pytest.approx(p)
    assert check.sliding_speed == pytest.approx(v)
    assert check.peak_pv == pytest.approx(p * v)
    assert check.factor == pytest.approx(min(5e6 / p, 2.0 / v, 1.5e6 / (p * v)))


def test_crank_bearing_life_from_the_constant_speed_closed_form() -> None:
    """F_E = 4 r W^2 (m_s - m_p) |sin 2phi| at constant speed with the multibody split (README):
    P = 4 r W^2 |m_s - m_p| (4 / (3 pi))^(1/3), the cubic mean of |sin|."""
    speed, c = 20.0, 8060.0
    cfg = preset_config("paper", [
        "environment.gravity=0", "bearings.crank_radial_stiffness=0", "mass.piston_mass=2.0",
        f"initial.omega_block={speed}", "parts.crank_bearing='rolling'",
        f"parts.crank_bearing_dynamic_rating={c}",
    ])
    r = cfg.geometry.crank_radius
    amplitude = 4.0 * r * speed**2 * abs(cfg.mass.aux_stone_mass - cfg.mass.piston_mass)
    equivalent = amplitude * (4.0 / (3.0 * math.pi)) ** (1.0 / 3.0)
    row = strength(cfg).part("crank_bearing")
    assert row.details["equivalent_load_n"] == pytest.approx(equivalent, rel=1e-9)
    revolutions = (c / equivalent) ** 3 * 1e6
    assert row.life_revolutions == pytest.approx(revolutions, rel=3e-9)
    # the crank turns at twice the block speed
    assert row.life_hours == pytest.approx(revolutions / (2 * speed / (2 * math.pi) * 3600), rel=3e-9)
