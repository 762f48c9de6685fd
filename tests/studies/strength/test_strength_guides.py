"""The guide load carried by the pistons (piston_guide = "pistons"), and plain bearings."""

from __future__ import annotations

import math
import tomllib

import numpy as np
import pytest

from rotcyl.config.parameters import build_config, load_config
from rotcyl.config.parts import part_masses
from rotcyl.studies.strength import stresses
from rotcyl.studies.strength.revolution import constant_speed_revolution
from rotcyl.studies.strength.study import evaluate, strength

EXAMPLE = "docs/examples/strength-shop-air.toml"


def test_piston_guide_forces_close_the_rod_stones_moment_balance() -> None:
    cfg = load_config(EXAMPLE, ["parts.piston_guide='pistons'", "damping.crank=1e-3"])
    rev = constant_speed_revolution(cfg, 180.0)
    parts = cfg.parts
    m = part_masses(parts, cfg.geometry.bore)
    loads = stresses.rod_loads(rev, parts, m)
    n_p, m_p = rev.columns["guide_piston_normal"], rev.columns["guide_piston_moment"]
    np.testing.assert_allclose(loads.guide[0] + loads.guide[1], n_p, rtol=1e-13)
    np.testing.assert_allclose((loads.guide[0] - loads.guide[1]) * m.arm, m_p, atol=1e-12)
    # each half's lateral balance gives the stone's lateral force on it, V = sum m q_w - F;
    # the stone turns steadily with the block, so its moments balance: M1 + M2 = d0 (V2 - V1)
    r, w, g, phi = cfg.geometry.crank_radius, rev.speed, cfg.environment.gravity, rev.phi
    q0 = 2 * (-2 * r * np.sin(phi) * w) * w + g * np.cos(phi)  # phi'' = 0: q_w is uniform
    half = m.piston + m.rod / 2
    v1, v2 = half * q0 - loads.guide[0], half * q0 - loads.guide[1]
    d0 = parts.stone_length / 2
    np.testing.assert_allclose(
        loads.moment[0] + loads.moment[1], d0 * (v2 - v1), atol=1e-9 * np.max(np.abs(loads.moment))
    )


def test_pistons_on_their_bores_replace_the_rod_stone() -> None:
    cfg = load_config(EXAMPLE, ["parts.piston_guide='pistons'"])
    report = evaluate(constant_speed_revolution(cfg, 150.0))
    parts = {c.part for c in report.checks}
    assert "rod_stone" not in parts and {"piston_1", "piston_2", "aux_stone"} <= parts
    row = report.part("piston_1")
    area = cfg.geometry.bore * cfg.parts.piston_length
    assert row.max_stress == pytest.approx(row.peak_force / area, rel=1e-13)
    # aluminium 6061 piston in an anodised 6061 bore: the weaker yields at 276 MPa
    assert row.bearing_factor == pytest.approx(276e6 / row.max_stress, rel=1e-13)


def test_a_plain_crank_bearing_in_the_study() -> None:
    doc = tomllib.loads(open(EXAMPLE).read())
    for key in [k for k in doc["parts"] if k.startswith("crank_bearing")]:
        del doc["parts"][key]  # the example's 6202 is a rolling bearing
    doc["parts"].update(crank_bearing="plain", crank_bearing_width=0.012,
                        crank_bearing_diameter=0.015, crank_bearing_max_pressure=25e6,
                        crank_bearing_max_speed=6.0, crank_bearing_max_pv=1.8e6)
    cfg = build_config(doc)
    report = strength(cfg, 100.0)
    row = report.part("crank_bearing")
    load = report.histories["crank_bearing_load_n"]
    p = float(np.max(load)) / (0.015 * 0.012)
    v = 2 * 100.0 * 0.015 / 2  # the crank turns at twice the block speed
    assert row.max_stress == pytest.approx(p, rel=1e-13)
    assert row.details["sliding_speed_m_s"] == pytest.approx(v, rel=1e-13)
    assert row.bearing_factor == pytest.approx(min(25e6 / p, 6.0 / v, 1.8e6 / (p * v)), rel=1e-13)
    assert row.life_hours is None


def test_the_criterion_orders_the_fatigue_factors() -> None:
    cfg = load_config(EXAMPLE)
    rev = constant_speed_revolution(cfg, 200.0)
    factors = {}
    for criterion in ("soderberg", "goodman", "gerber"):
        c = cfg.with_values({"parts.criterion": criterion})
        factors[criterion] = evaluate(constant_speed_revolution(c, 200.0)).part("pin_A").fatigue_factor
    assert factors["soderberg"] < factors["goodman"] < factors["gerber"]
    assert math.isfinite(evaluate(rev).part("pin_A").fatigue_factor)
