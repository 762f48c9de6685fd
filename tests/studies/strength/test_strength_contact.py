"""Hertz line contact against the textbook formulas and the subsurface stress field."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.config.parameters import load_config
from rotcyl.studies.strength import contact
from rotcyl.studies.strength.study import strength


def _shigley(force: float, length: float, d1: float, d2: float, e1: float, nu1: float,
             e2: float, nu2: float) -> tuple[float, float]:
    """Half-width and peak pressure of two cylinders (Shigley, 10th ed., Sec. 3-19)."""
    b = math.sqrt(2 * force / (math.pi * length)
                  * ((1 - nu1**2) / e1 + (1 - nu2**2) / e2) / (1 / d1 + 1 / d2))
    return b, 2 * force / (math.pi * b * length)


def test_two_cylinders_half_width_and_peak_pressure() -> None:
    force, length, r1, r2 = 800.0, 0.01, 0.004, 0.012
    e1, nu1, e2, nu2 = 210e9, 0.3, 100e9, 0.34
    got = contact.line_contact(
        force, length, contact.relative_radius(r1, r2), contact.contact_modulus(e1, nu1, e2, nu2)
    )
    b, p0 = _shigley(force, length, 2 * r1, 2 * r2, e1, nu1, e2, nu2)
    assert float(got.half_width) == pytest.approx(b, rel=1e-13)
    assert float(got.peak_pressure) == pytest.approx(p0, rel=1e-13)


def test_pin_in_a_flat_groove_is_the_limit_of_a_large_second_cylinder() -> None:
    force, length, r1 = 500.0, 0.012, 0.004
    modulus = contact.contact_modulus(210e9, 0.3, 210e9, 0.3)
    flat = contact.line_contact(force, length, contact.relative_radius(r1), modulus)
    for big in (1.0, 100.0, 1e4):
        b, p0 = _shigley(force, length, 2 * r1, 2 * big, 210e9, 0.3, 210e9, 0.3)
        # converges as r1 / R2
        assert float(flat.peak_pressure) == pytest.approx(p0, rel=2 * r1 / big)
        assert float(flat.half_width) == pytest.approx(b, rel=2 * r1 / big)


def test_largest_subsurface_shear_is_0300_p0_at_0786_b() -> None:
    """McEwen's stresses on the axis of a line contact (Johnson, Eq. 4.49), nu-free."""
    z = np.linspace(0.01, 3.0, 300001)  # depth / b
    sx = -(((1 + 2 * z**2) / np.sqrt(1 + z**2)) - 2 * z)
    sz = -1 / np.sqrt(1 + z**2)
    tau = 0.5 * (sx - sz)
    k = int(np.argmax(np.abs(tau)))
    got = contact.line_contact(300.0, 0.01, 0.005, 1e11)
    assert abs(tau[k]) == pytest.approx(float(got.max_shear / got.peak_pressure), abs=0.001)
    assert z[k] == pytest.approx(float(got.shear_depth / got.half_width), abs=0.001)


def test_stone_contact_in_the_study_by_hand() -> None:
    cfg = load_config("docs/examples/strength-shop-air.toml")
    row = strength(cfg, 120.0).part("aux_stone")
    # bronze C93200 stone on a C45 plate, crown radius 50 mm on a flat, 10 mm contact line
    modulus = 1 / ((1 - 0.34**2) / 100e9 + (1 - 0.3**2) / 210e9)
    p0 = math.sqrt(row.peak_force * modulus / (math.pi * 0.010 * 0.050))
    assert row.max_stress == pytest.approx(p0, rel=1e-12)
    assert row.details["half_width_m"] == pytest.approx(
        math.sqrt(4 * row.peak_force * 0.050 / (math.pi * 0.010 * modulus)), rel=1e-12
    )
    assert row.contact_factor == pytest.approx(1.79 * 125e6 / p0, rel=1e-12)  # bronze yields first
