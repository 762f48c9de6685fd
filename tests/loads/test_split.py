"""The indeterminate radial load decided by the force method (``rotcyl.loads.split``).

Hand solution at constant speed (no gravity, no torque, e = 0, unequal masses; the old
split's reactions are those of ``tests/mbs/test_reaction_split.py``): with
k0 = (m_p - m_s) 4 r W^2 cos 2phi, F_O0 = (-k0, 0), N_p0 = k0 sin phi, N_s0 = -k0 cos phi,
F_A0 . F_A1 = sin^2 phi (4 r W^2 m_p + k0), F_B0 . F_B1 = cos^2 phi (4 r W^2 m_s + k0) and
the self-stress state of ``rotcyl.loads.newton_euler``::

    X = -[k0 / k_O + (k0 + 4 r W^2 (m_p sin^2 + m_s cos^2)) / k_pin + k0 / k_g]
        / (1/k_O + 1/k_E + 1/k_pin + 1/k_g)
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.loads import REACTION_COLUMNS, reactions, self_stress
from rotcyl.rigid.simulate import simulate_rigid


def _hand_x(phi, omega, r, m_p, m_s, k_o, k_e, k_pin, k_g):  # type: ignore[no-untyped-def]
    a = 4 * r * omega**2
    k0 = (m_p - m_s) * a * np.cos(2 * phi)
    s2, c2 = np.sin(phi) ** 2, np.cos(phi) ** 2
    num = k0 / k_o + (k0 + a * (m_p * s2 + m_s * c2)) / k_pin + k0 / k_g
    return -num / (1 / k_o + 1 / k_e + 1 / k_pin + 1 / k_g)


@pytest.mark.parametrize(
    "stiffness",
    [
        # bearings alike, pins and guides 10x stiffer
        (2.0e8, 2.0e8, 2.0e9, 2.0e9),
        # a soft crank bearing (1/20 of O) and soft pins
        (4.0e8, 2.0e7, 1.0e8, 5.0e8),
    ],
)
def test_force_method_matches_the_hand_solution(stiffness: tuple[float, ...]) -> None:
    k_o, k_e, k_pin, k_g = stiffness
    m_p, m_s = 2.0, 0.5
    cfg = preset_config(
        "paper",
        [
            "simulation.t_end=0.2",
            "environment.gravity=0",
            f"mass.piston_mass={m_p}",
            f"mass.aux_stone_mass={m_s}",
            f"bearings.block_radial_stiffness={k_o}",
            f"bearings.crank_radial_stiffness={k_e}",
            f"bearings.pin_stiffness={k_pin}",
            f"bearings.guide_stiffness={k_g}",
        ],
    )
    res = simulate_rigid(cfg)
    phi, omega = res["phi_block"], res["omega_block"]
    r = cfg.geometry.crank_radius
    x = _hand_x(phi, omega, r, m_p, m_s, k_o, k_e, k_pin, k_g)
    assert float(np.max(np.abs(x))) > 5.0  # a real share of the 60 N x-load
    np.testing.assert_allclose(res["force_E_x"], x, rtol=1e-9, atol=1e-9)
    # the x-load the loop must take is the same in every split: F_O_x + F_E_x = -k0
    k0 = (m_p - m_s) * 4 * r * omega**2 * np.cos(2 * phi)
    np.testing.assert_allclose(res["force_O_x"] + res["force_E_x"], -k0, atol=1e-9)


def test_bearings_only_split_in_the_ratio_of_their_stiffnesses() -> None:
    # pins and guides (nearly) rigid: X = F_x k_E / (k_O + k_E), here 1/4 of the x-load
    cfg = preset_config(
        "paper",
        [
            "simulation.t_end=0.1",
            "mass.piston_mass=3.0",
            "bearings.block_radial_stiffness=3e8",
            "bearings.crank_radial_stiffness=1e8",
            "bearings.pin_stiffness=1e13",
            "bearings.guide_stiffness=1e13",
        ],
    )
    res = simulate_rigid(cfg)
    total = res["force_O_x"] + res["force_E_x"]
    # the pins' and guides' compliances (1e-13 m/N) shift it by ~1e-13 / 1e-8 of the load
    np.testing.assert_allclose(res["force_E_x"], 0.25 * total, atol=1e-4 * np.max(np.abs(total)))


def test_soft_crank_bearing_is_the_multibody_split() -> None:
    over = ["simulation.t_end=0.1", "mass.piston_mass=3.0"]
    soft = simulate_rigid(preset_config("paper", [*over, "bearings.crank_radial_stiffness=0"]))
    near = simulate_rigid(preset_config("paper", [*over, "bearings.crank_radial_stiffness=1e3"]))
    assert np.all(soft["force_E_x"] == 0.0)
    # X -> 0 linearly in k_E: |X| <= k_E (1/k_O + 1/k_pin + 1/k_g) |F| ~ 1e3 * 2e-8 |F|
    scale = max(float(np.max(np.abs(near[k]))) for k in REACTION_COLUMNS)
    assert 0.0 < float(np.max(np.abs(near["force_E_x"]))) < 1e-4 * scale


def test_self_stress_state_is_the_unit_difference() -> None:
    cfg = preset_config("paper", ["environment.gravity=0", "mass.crank_inertia=0"])
    phi = np.linspace(0.0, 2 * np.pi, 37)
    zero = np.zeros_like(phi)
    base = reactions(cfg, phi, zero, zero)
    one = reactions(cfg, phi, zero, zero, radial_E=1.0)
    unit = self_stress(phi)
    for col in REACTION_COLUMNS:
        np.testing.assert_allclose(one[col] - base[col], unit[col], atol=1e-14, err_msg=col)
