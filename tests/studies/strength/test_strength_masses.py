"""mass.from_parts: the masses and inertias of the parts against their formulas."""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl.config.parameters import load_config
from rotcyl.config.parts import drilled_block, part_masses, solid_cylinder

EXAMPLE = "docs/examples/strength-shop-air.toml"


def test_solid_rod_and_disc_against_their_formulas() -> None:
    rho, d, length = 7850.0, 0.01, 0.2
    m, i = solid_cylinder(rho, d, length)
    assert m == pytest.approx(rho * math.pi * d**2 / 4 * length, rel=1e-15)
    # a slender rod: m L^2 / 12, plus the section's own m R^2 / 4
    assert i == pytest.approx(m * length**2 / 12 + m * (d / 2) ** 2 / 4, rel=1e-14)
    disc_m, disc_i = solid_cylinder(2700.0, 0.032, 0.012)  # a piston: a disc on its side
    assert disc_m == pytest.approx(2700 * math.pi * 0.016**2 * 0.012, rel=1e-15)
    assert disc_i == pytest.approx(disc_m * (3 * 0.016**2 + 0.012**2) / 12, rel=1e-14)
    tube_m, tube_i = solid_cylinder(rho, d, length, bore=0.006)
    assert tube_m == pytest.approx(m - solid_cylinder(rho, 0.006, length)[0], rel=1e-14)
    assert tube_i == pytest.approx(i - solid_cylinder(rho, 0.006, length)[1], rel=1e-14)


def test_drilled_block_against_its_formula() -> None:
    m, i = drilled_block(8930.0, 0.02, 0.014, 0.01, 0.008)
    solid = 8930.0 * 0.02 * 0.014 * 0.01
    hole = 8930.0 * math.pi * 0.004**2 * 0.01
    assert m == pytest.approx(solid - hole, rel=1e-15)
    assert i == pytest.approx(solid * (0.02**2 + 0.014**2) / 12 - hole * 0.004**2 / 2, rel=1e-14)


def test_piston_unit_by_hand() -> None:
    cfg = load_config(EXAMPLE)
    masses = part_masses(cfg.parts, cfg.geometry.bore)
    piston = 2700 * math.pi * 0.016**2 * 0.012
    segment = 0.5 * (0.160 - 0.012 - 0.020)  # each free rod half
    rod = 7850 * math.pi * 0.005**2 * segment
    stone = 8930 * (0.020 * 0.014 - math.pi * 0.004**2) * 0.010
    assert masses.unit_mass == pytest.approx(2 * piston + 2 * rod + stone, rel=1e-14)
    centre = 0.010 + segment / 2  # each half's centre from the rod stone
    inertia = (
        2 * (piston * (3 * 0.016**2 + 0.012**2) / 12 + piston * 0.08**2)
        + 2 * (rod * (segment**2 / 12 + 0.005**2 / 4) + rod * centre**2)
        + 8930 * 0.010 * (0.020 * 0.014 * (0.020**2 + 0.014**2) / 12 - math.pi * 0.004**4 / 2)
    )
    assert masses.unit_inertia == pytest.approx(inertia, rel=1e-13)
    assert cfg.mass.piston_mass == masses.unit_mass
    assert cfg.mass.piston_inertia == masses.unit_inertia
    assert cfg.mass.aux_stone_mass == masses.stone
    assert cfg.mass.aux_stone_inertia == masses.stone_inertia


def test_a_material_change_moves_the_dynamics() -> None:
    steel = load_config(EXAMPLE)
    light = load_config(EXAMPLE, ["parts.rod_material='aluminium-7075'"])
    assert light.mass.piston_mass < steel.mass.piston_mass
    ratio = (steel.mass.piston_mass - light.mass.piston_mass) / (7850 - 2810)
    assert ratio == pytest.approx(math.pi * 0.005**2 * 0.128, rel=1e-12)  # the rod's volume


def test_a_run_with_derived_masses_equals_one_with_them_typed_in() -> None:
    derived = load_config(EXAMPLE, ["simulation.t_end=0.05"])
    typed = load_config(EXAMPLE, ["simulation.t_end=0.05", "mass.from_parts=false"]).with_values(
        {f"mass.{k}": getattr(derived.mass, k)
         for k in ("piston_mass", "piston_inertia", "aux_stone_mass", "aux_stone_inertia")}
    )
    assert typed.parts == derived.parts and not typed.mass.from_parts
    a, b = rotcyl.simulate(derived), rotcyl.simulate(typed)
    for column in ("phi_block", "omega_block", "force_pinA_x", "p1", "guide_piston_normal"):
        np.testing.assert_array_equal(a[column], b[column])  # the same floats: bit-identical
