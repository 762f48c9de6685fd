"""Fatigue of the rod against hand calculations (Shigley's Marin factors and criteria)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.config.parameters import load_config
from rotcyl.config.parts import part_masses
from rotcyl.studies.strength import checks, fatigue
from rotcyl.studies.strength.revolution import Revolution

EXAMPLE = "docs/examples/strength-shop-air.toml"
SUT, SY, SE_PRIME = 1100e6, 900e6, 550e6  # 42CrMo4 +QT of the table, Se' = 0.5 Sut
KA = 4.51 * 1100.0**-0.265  # machined, Shigley Table 6-2
KE = 0.814  # 99 %, Shigley Table 6-5 (three figures)


def _gas_revolution(mean_gauge: float, amplitude: float, rod_diameter: float) -> Revolution:
    """A revolution whose rod half 1 carries only the gas force of chamber 1:
    p1 - p_a = mean + amplitude sin(phi), p2 = p_a, a weightless piston unit."""
    cfg = load_config(EXAMPLE, [
        "mass.from_parts=false", "mass.piston_mass=1e-12", f"parts.rod_diameter={rod_diameter}",
    ])
    phi = np.linspace(0.0, 2.0 * math.pi, 360, endpoint=False)
    p_a = cfg.pneumatics.ambient_pressure
    area = math.pi * cfg.geometry.bore**2 / 4.0
    p1 = p_a + mean_gauge + amplitude * np.sin(phi)
    gas = -(p1 - p_a) * area  # on the unit along +u; the pin balances it
    zero = np.zeros_like(phi)
    columns = {"force_pinA_x": -gas * np.cos(phi), "force_pinA_z": -gas * np.sin(phi),
               "p1": p1, "p2": np.full_like(phi, p_a)}
    for k in ("force_pinB_x", "force_pinB_z", "guide_piston_normal", "guide_piston_moment"):
        columns[k] = zero
    return Revolution(cfg, 1e-9, "steady_cycle", phi, columns, p_a + 5e5)


def _rod(mean_gauge: float, amplitude: float, rod_diameter: float) -> checks.PartCheck:
    rev = _gas_revolution(mean_gauge, amplitude, rod_diameter)
    parts = rev.config.parts
    rows, _ = checks.check_rod(rev, parts, part_masses(parts, rev.config.geometry.bore))
    return rows[0]


def _kb(rod_diameter: float) -> float:
    """Shigley's size factor of a round bar bent in one plane (d_e = 0.370 d), at most 1."""
    return min(1.0, 1.24 * (0.370 * rod_diameter * 1e3) ** -0.107)


@pytest.mark.parametrize("rod_diameter", [0.010, 0.030])
def test_purely_alternating_rod_force_goodman_by_hand(rod_diameter: float) -> None:
    amplitude = 4e5  # [Pa] gauge pressure amplitude, no mean
    row = _rod(0.0, amplitude, rod_diameter)
    sigma_a = amplitude * math.pi * 0.032**2 / 4 / (math.pi * rod_diameter**2 / 4)
    se = KA * _kb(rod_diameter) * 0.85 * KE * SE_PRIME  # axial: kc = 0.85
    # the weightless unit leaves inertia terms of 1e-12 of the gas force
    assert row.fatigue_factor == pytest.approx(se / sigma_a, rel=2e-4)
    assert row.alternating_stress == pytest.approx(sigma_a / 0.85, rel=1e-9)
    assert row.static_factor == pytest.approx(SY / sigma_a, rel=1e-9)


def test_compressive_mean_takes_no_penalty() -> None:
    amplitude, mean = 2e5, 3e5  # the gas pushes: the rod's mean is compressive
    row = _rod(mean, amplitude, 0.010)
    area_ratio = 0.032**2 / 0.010**2
    se = KA * 0.85 * KE * SE_PRIME
    assert row.fatigue_factor == pytest.approx(se / (amplitude * area_ratio), rel=2e-4)
    assert row.static_factor == pytest.approx(SY / ((mean + amplitude) * area_ratio), rel=1e-9)


def test_tensile_mean_plus_alternating_goodman_by_hand() -> None:
    amplitude, mean = 2e5, -4e5  # chamber below ambient: the rod is pulled on average
    row = _rod(mean, amplitude, 0.010)
    area_ratio = 0.032**2 / 0.010**2
    sigma_a, sigma_m = amplitude * area_ratio, -mean * area_ratio
    se = KA * 0.85 * KE * SE_PRIME
    assert row.fatigue_factor == pytest.approx(1.0 / (sigma_a / se + sigma_m / SUT), rel=2e-4)


def test_criteria_by_hand() -> None:
    a, m, se, sut, sy = 120e6, 200e6, 250e6, 800e6, 600e6
    goodman = fatigue.safety_factor(a, m, se, sut, sy, "goodman")
    soderberg = fatigue.safety_factor(a, m, se, sut, sy, "soderberg")
    gerber = fatigue.safety_factor(a, m, se, sut, sy, "gerber")
    assert goodman == pytest.approx(1.0 / (a / se + m / sut), rel=1e-14)
    assert soderberg == pytest.approx(1.0 / (a / se + m / sy), rel=1e-14)
    # Gerber: the load line n (a, m) meets n a / se + (n m / sut)^2 = 1
    assert gerber * a / se + (gerber * m / sut) ** 2 == pytest.approx(1.0, rel=1e-12)
    assert soderberg < goodman < gerber
    assert fatigue.safety_factor(a, 0.0, se, sut, sy, "gerber") == pytest.approx(se / a)


def test_marin_factors_by_hand() -> None:
    assert fatigue.surface_factor("ground", 600e6) == pytest.approx(1.58 * 600**-0.085)
    assert fatigue.surface_factor("as-forged", 600e6) == pytest.approx(272 * 600**-0.995)
    assert fatigue.size_factor(0.020) == pytest.approx(1.24 * 20**-0.107)
    assert fatigue.size_factor(0.100) == pytest.approx(1.51 * 100**-0.157)
    assert fatigue.size_factor(0.005) == 1.0 and fatigue.size_factor(None) == 1.0
    for r, ke in ((0.5, 1.0), (0.9, 0.897), (0.95, 0.868), (0.99, 0.814), (0.999, 0.753)):
        assert fatigue.reliability_factor(r) == pytest.approx(ke, abs=6e-4)  # Table 6-5


def test_a_material_without_fatigue_strength_is_refused_naming_its_key() -> None:
    from rotcyl.errors import ConfigError
    from rotcyl.studies.strength.study import strength

    cfg = load_config(EXAMPLE, ["parts.rod_material='pmma'"])
    with pytest.raises(ConfigError) as err:
        strength(cfg, 100.0)
    text = str(err.value)
    assert "parts.rod_material = 'pmma' has no fatigue strength" in text and "\n" not in text
