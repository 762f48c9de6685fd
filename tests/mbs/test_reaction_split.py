"""The guide loads of the multibody model, and how they follow from its choice of split.

The radial (along-OE) load is statically indeterminate in the rigid mechanism: a force
along OE can circulate through ground - O - block - guides - sliders - pins - crank - E -
ground. The multibody model removes E's x-equation, so ``force_E_x`` is 0 and O takes the
whole x-load. Hand derivation at constant speed (no torque, symmetric piston unit e = 0,
alpha = 0; unit vectors u = (cos phi, sin phi), w = (-sin phi, cos phi),
e2 = (cos 2phi, sin 2phi); pins A = 2 r cos(phi) u, B = -2 r sin(phi) w):

* the block is massless with its centre fixed, so its moment about O,
  -2 r cos(phi) n_p - 2 r sin(phi) n_s = 0, gives n_p = k sin(phi), n_s = -k cos(phi), and
  its force balance f_O = n_p w + n_s u = (-k, 0): the guide loads are set by O's x-force
  alone (n_p = -force_O_x sin phi, n_s = force_O_x cos phi) and O carries no z-force;
* the whole mechanism: f_O + f_E + weights = m_p a_A + m_s a_B with a_B = -a_A =
  4 r omega^2 e2, so with force_E_x = 0: k = (m_p - m_s) 4 r omega^2 cos 2phi.

Hence in the model's split the guide loads vanish for equal piston and stone masses (with
or without gravity) and are (m_p - m_s) 4 r omega^2 cos(2phi) (sin phi, -cos phi) otherwise;
in the other valid split (O carries no x-force, E all of it) k = 0 and they vanish for any
masses. The reactions are therefore not determined by rigid-body mechanics alone.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.mbs import REACTION_COLUMNS, simulate_mbs
from rotcyl.results import SimulationResult

#: Reaction accuracy at the default step, relative to the largest reaction: the index-3
#: multipliers carry a noise floor of 4e-6 to 7e-6 of it here (measured at steps
#: 6.25e-5 and 3.125e-5 s alike: Newton/conditioning, not truncation); 3x margin.
FLOOR = 2e-5


def _run(overrides: list[str]) -> tuple[SimulationResult, float]:
    cfg = preset_config("paper", ['simulation.model="mbs"', "simulation.t_end=0.4", *overrides])
    res = simulate_mbs(cfg)
    scale = max(float(np.max(np.abs(res[k]))) for k in REACTION_COLUMNS)
    return res, scale


@pytest.mark.parametrize("gravity", [0.0, 9.81])
def test_equal_masses_give_no_guide_load(gravity: float) -> None:
    res, scale = _run([f"environment.gravity={gravity}"])
    # the speed is constant (the hand derivation's premise) and the reactions are not trivial:
    # each pin alone carries its slider, m (a - g): largest component m (4 r omega^2 + g)
    assert np.ptp(res["omega_block"]) < 1e-7
    # (read off 1 ms samples of a harmonic at 2 omega: short of the peak by up to
    # 30 N (1 - cos 0.02) = 6e-3 N)
    assert scale == pytest.approx(4 * 0.01875 * 20.0**2 + gravity, abs=6e-3)
    for col in ("guide_piston_normal", "guide_stone_normal"):
        assert float(np.max(np.abs(res[col]))) < FLOOR * scale, col
    assert np.all(res["force_E_x"] == 0.0)
    assert float(np.max(np.abs(res["force_O_x"]))) < FLOOR * scale


@pytest.mark.parametrize("piston_mass", [2.0, 0.5])
def test_unequal_masses_load_the_guides(piston_mass: float) -> None:
    res, scale = _run(["environment.gravity=0", f"mass.piston_mass={piston_mass}"])
    phi, omega = res["phi_block"], res["omega_block"]
    assert np.ptp(omega) < 1e-7  # constant speed: J is constant and V = 0 without gravity
    r = res.config.geometry.crank_radius
    k = (piston_mass - res.config.mass.aux_stone_mass) * 4 * r * omega**2 * np.cos(2 * phi)
    n_p, n_s = res["guide_piston_normal"], res["guide_stone_normal"]
    # peak at phi = pi/2, where |cos 2phi sin phi| = 1 - 2.5 d^2: 1 ms samples (d <= 0.01) read
    # it short by up to 2.5e-4
    assert float(np.max(np.abs(n_p))) == pytest.approx(abs(piston_mass - 1.0) * 30.0, rel=3e-4)
    np.testing.assert_allclose(n_p, k * np.sin(phi), atol=FLOOR * scale)
    np.testing.assert_allclose(n_s, -k * np.cos(phi), atol=FLOOR * scale)
    # the guide loads are fixed by O's x-force: zero if O carried no x-force (other split)
    np.testing.assert_allclose(res["force_O_x"], -k, atol=FLOOR * scale)
    np.testing.assert_allclose(n_p, -res["force_O_x"] * np.sin(phi), atol=FLOOR * scale)
    np.testing.assert_allclose(n_s, res["force_O_x"] * np.cos(phi), atol=FLOOR * scale)
    assert float(np.max(np.abs(res["force_O_z"]))) < FLOOR * scale
