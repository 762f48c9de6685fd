"""The load paths of the strength study against the reactions and hand calculations."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.config.parameters import load_config
from rotcyl.config.parts import part_masses
from rotcyl.studies.strength import stresses
from rotcyl.studies.strength.revolution import constant_speed_revolution, operating_revolution
from rotcyl.studies.strength.study import evaluate

EXAMPLE = "docs/examples/strength-shop-air.toml"


@pytest.fixture(scope="module")
def steady():
    """A steady cycle of the example at 150 rad/s: gas, inertia and gravity in the reactions."""
    return operating_revolution(load_config(EXAMPLE), 150.0)


def test_rod_forces_close_the_rod_stone_balance(steady) -> None:
    cfg, rev = steady.config, steady
    parts = cfg.parts
    masses = part_masses(parts, cfg.geometry.bore)
    loads = stresses.rod_loads(rev, parts, masses)
    area = math.pi * cfg.geometry.bore**2 / 4
    gas = (rev.columns["p1"] - rev.columns["p2"]) * area
    # no seals, no damper: the pin's reaction leaves nothing but the gas (the model's
    # F_A against this module's accelerations of the unit)
    assert np.max(np.abs(loads.other_axial)) <= 1e-9 * np.max(np.abs(gas))
    phi, w, r, g = rev.phi, rev.speed, cfg.geometry.crank_radius, cfg.environment.gravity
    a_u = -4 * r * w**2 * np.cos(phi) + g * np.sin(phi)  # the stone at s = 2 r cos(phi)
    f_a_u = rev.columns["force_pinA_x"] * np.cos(phi) + rev.columns["force_pinA_z"] * np.sin(phi)
    residual = masses.stone * a_u - (f_a_u + loads.tension[0] - loads.tension[1])
    assert np.max(np.abs(residual)) <= 1e-9 * np.max(np.abs(loads.tension))


def test_seal_friction_is_the_rod_forces_other_share() -> None:
    cfg = load_config(EXAMPLE, ["friction.piston_seal_force=5.0", "friction.velocity_scale=0.01"])
    rev = constant_speed_revolution(cfg, 100.0)
    loads = stresses.rod_loads(rev, cfg.parts, part_masses(cfg.parts, cfg.geometry.bore))
    s_dot = -2 * cfg.geometry.crank_radius * np.sin(rev.phi) * 100.0
    expected = -2 * 5.0 * np.tanh(s_dot / 0.01)  # both seals against the sliding (conventions)
    np.testing.assert_allclose(loads.other_axial, expected, atol=1e-9)


def test_rod_root_moment_of_the_coriolis_load_by_hand() -> None:
    cfg = load_config(EXAMPLE, ["environment.gravity=0"])
    w = 200.0
    rev = constant_speed_revolution(cfg, w)
    masses = part_masses(cfg.parts, cfg.geometry.bore)
    loads = stresses.rod_loads(rev, cfg.parts, masses)
    k = int(np.argmin(np.abs(rev.phi - math.pi / 2)))
    phi = rev.phi[k]
    r = cfg.geometry.crank_radius
    q = 2 * (-2 * r * math.sin(phi) * w) * w  # Coriolis 2 s' phi' across the rod
    seg = cfg.parts.rod_segment()
    per_length = masses.rod / (2 * seg)
    # half 1 is a cantilever from the stone's face: the piston at 80 - 10 mm, the rod's
    # uniform load over its 64 mm
    hand = q * (masses.piston * (0.080 - 0.010) + per_length * seg**2 / 2)
    assert loads.moment[0][k] == pytest.approx(hand, rel=1e-12)
    assert loads.moment[1][k] == pytest.approx(-hand, rel=1e-12)


def test_crank_shaft_torque_is_the_crank_damper_at_constant_speed() -> None:
    cfg = load_config(EXAMPLE, ["damping.crank=2e-3"])
    report = evaluate(constant_speed_revolution(cfg, 120.0))
    row = report.part("crank_shaft")
    # the crank's moment balance at constant speed: r e2 x (F_B - F_A) = 2 b_c phi'
    assert row.details["peak_torque_nm"] == pytest.approx(2 * 2e-3 * 120.0, rel=1e-9)


def test_pin_root_bending_by_hand(steady) -> None:
    report = evaluate(steady)
    row = report.part("pin_A")
    force = np.hypot(steady.columns["force_pinA_x"], steady.columns["force_pinA_z"])
    moment = float(np.max(force)) * 0.012 / 2  # the load at the middle of the overhang
    assert row.peak_moment == pytest.approx(moment, rel=1e-12)
    # the worst of 72 points around the section is within cos(2.5 deg) of M / Z
    peak = moment / (math.pi * 0.008**3 / 32)
    assert peak * math.cos(math.radians(2.5)) <= row.max_stress <= peak * (1 + 1e-12)
    tau = 4 / 3 * float(np.max(force)) / (math.pi * 0.008**2 / 4)
    assert row.details["max_shear_pa"] == pytest.approx(tau, rel=1e-12)


def test_bearing_loads_are_the_joint_reactions(steady) -> None:
    report = evaluate(steady)
    np.testing.assert_array_equal(
        report.histories["block_bearing_load_n"],
        np.hypot(steady.columns["force_O_x"], steady.columns["force_O_z"]),
    )
    assert report.part("block_bearing").details["speed_rad_s"] == steady.speed
    assert report.part("crank_bearing").details["speed_rad_s"] == 2 * steady.speed
