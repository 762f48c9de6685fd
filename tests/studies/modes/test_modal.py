"""Modes about steady rotation against closed forms (two- and three-inertia torsion with the
gear ratio reflected, shaft damping, the rod with centrifugal softening), against the
nonlinear simulation, and the Campbell diagram's critical speeds against their closed form."""

from __future__ import annotations

import math

import numpy as np
import pytest

from rotcyl.cli.ranges import parse_speeds
from rotcyl.config.parameters import preset_config
from rotcyl.elastic.simulate import simulate_elastic
from rotcyl.errors import ConfigError
from rotcyl.signals import dominant_frequency
from rotcyl.studies.modes.modal import campbell, modal_analysis

R = 0.075 / 4
#: Rigid reduced inertia of the paper's unit-mass engine, by hand (README).
J_RIGID = 1 + 1 + 1 + 4 * 1 + 1 + 4 * R**2 * (1 + 1)  # without output 1 (added per gear ratio)


def hz(omega):
    return omega / (2 * math.pi)


@pytest.mark.parametrize("gear_ratio", [0.5, 3.0])
def test_two_inertia_output1_shaft_with_the_gear_ratio_reflected(gear_ratio):
    """Block side J_b (everything rigid but output 1), reflected to output 1's shaft as
    J1 = J_b / i_g^2; output J2 = I_o1: omega^2 = k (J1 + J2) / (J1 J2). Node: the block
    and output move against each other, theta1 / phi = -J_b / (i_g I_o1)."""
    k = 1.549e4
    c = preset_config(
        "paper", [f"stiffness.output1_shaft={k}", f"transmission.gear_ratio={gear_ratio}"]
    )
    (mode,) = modal_analysis(c).modes
    j1, j2 = J_RIGID / gear_ratio**2, 1.0
    assert mode.frequency_hz == pytest.approx(hz(math.sqrt(k * (j1 + j2) / (j1 * j2))), rel=1e-9)
    ratio = mode.shape["theta_out1"] / mode.shape["phi_block"]
    assert ratio == pytest.approx(-J_RIGID / (gear_ratio * 1.0), rel=1e-9)
    assert mode.spring == "output1_shaft" and mode.damping_ratio == pytest.approx(0, abs=1e-12)
    assert mode.band_hz[0] == pytest.approx(mode.frequency_hz, rel=1e-12)


def test_two_inertia_output2_shaft():
    k = 8.458e3
    c = preset_config("paper", [f"stiffness.output2_shaft={k}"])
    (mode,) = modal_analysis(c).modes
    j1, j2 = J_RIGID - 1.0 + 0.25, 1.0  # block side: everything but output 2
    assert mode.frequency_hz == pytest.approx(hz(math.sqrt(k * (j1 + j2) / (j1 * j2))), rel=1e-9)


def test_three_inertia_chain_both_shafts():
    """Output 1 - k2 - block - k3 - output 2, free-free. Reflected to the block: J_a = i_g^2 I_o1,
    k_a = i_g^2 k2. omega^2 solves J_a J_b J_c w^4 - [k_a J_c (J_a + J_b) + k_b J_a (J_b + J_c)] w^2
    + k_a k_b (J_a + J_b + J_c) = 0 (rigid mode removed)."""
    ig, k2, k3 = 0.5, 1.549e4, 8.458e3
    c = preset_config("paper", [f"stiffness.output1_shaft={k2}", f"stiffness.output2_shaft={k3}"])
    modes = modal_analysis(c).modes
    ja, jc, jb = ig**2 * 1.0, 1.0, J_RIGID - 1.0
    ka, kb = ig**2 * k2, k3
    a = ja * jb * jc
    b = -(ka * jc * (ja + jb) + kb * ja * (jb + jc))
    cc = ka * kb * (ja + jb + jc)
    roots = sorted(np.sqrt(np.roots([a, b, cc]).real))
    got = [m.frequency_hz for m in modes]
    np.testing.assert_allclose(got, [hz(w) for w in roots], rtol=1e-9)
    assert [m.spring for m in modes] == ["output2_shaft", "output1_shaft"]


def test_shaft_damping_ratio_closed_form():
    """A damper on the twist of a two-inertia shaft: the relative coordinate decouples,
    J_eq t'' + b t' + k t = 0 (reflected), zeta = b / (2 sqrt(k J_eq)), J_eq = J1 J2 / (J1 + J2)."""
    k, b, ig = 1.549e4, 4.0, 0.5
    c = preset_config("paper", [f"stiffness.output1_shaft={k}", f"damping.output1_shaft={b}"])
    (mode,) = modal_analysis(c).modes
    j1, j2 = J_RIGID / ig**2, 1.0
    j_eq = j1 * j2 / (j1 + j2)
    zeta = b / (2 * math.sqrt(k * j_eq))
    assert mode.damping_ratio == pytest.approx(zeta, rel=1e-9)
    assert mode.frequency_hz == pytest.approx(hz(math.sqrt(k / j_eq)), rel=1e-9)
    assert mode.damped_frequency_hz == pytest.approx(
        mode.frequency_hz * math.sqrt(1 - zeta**2), rel=1e-9
    )


def test_rod_mode_centrifugal_softening_and_divergence():
    """Rod only, symmetric unit: averaged over a revolution the rod coordinate decouples,
    m_p d'' + (k1 - m_p Omega^2) d = 0, so f = sqrt(k1/m_p - Omega^2) / 2 pi; above
    Omega^2 = k1/m_p the unit runs away (centrifugal divergence)."""
    k1 = 1e6
    c = preset_config("paper", [f"stiffness.rod={k1}"])
    for speed in (0.0, 20.0, 600.0):
        (mode,) = modal_analysis(c, speed=speed).modes
        f_avg = hz(math.sqrt(k1 - speed**2))
        assert mode.averaged_frequency_hz == pytest.approx(f_avg, rel=1e-9)
        assert mode.spring == "rod" and mode.stable and mode.averaged_stable
        if speed == 20.0:  # a rod 50x faster than the rotation: Floquet inside the band
            lo, hi = mode.band_hz
            assert lo <= mode.frequency_hz <= hi
    (mode,) = modal_analysis(c, speed=1.01 * math.sqrt(k1), bands=False).modes
    assert not mode.stable and not mode.averaged_stable


def test_rod_frequency_against_the_nonlinear_simulation():
    """Second formulation: ring the rod in the full nonlinear model (unstretched start minus
    quasi-static start isolates the free vibration) at a speed where the centrifugal
    softening is 2 %, and read its frequency off the deflection. The rod (156 Hz) is much
    faster than the rotation (32 Hz), so it runs near the revolution average of its
    frozen-angle frequency (3e-5); the Floquet frequency matches to the spectral estimate's
    resolution (40 cycles give ~1e-5; measured 1.6e-6); the averaged-matrix frequency is
    within the O(modulation^2) = 1e-4 the averaging leaves out (7e-5, so outside 1e-5);
    and the non-rotating value is missed by the softening."""
    k1, speed = 1e6, 200.0
    common = [
        f"stiffness.rod={k1}",
        f"initial.omega_block={speed}",
        "simulation.t_end=0.25",
        "simulation.output_dt=0.0001",
        "simulation.rtol=1e-11",
        "simulation.atol=1e-14",
        'simulation.elastic_method="DOP853"',
    ]
    loud = simulate_elastic(preset_config("paper", [*common, 'initial.springs="unstretched"']))
    quiet = simulate_elastic(preset_config("paper", common))
    ring = loud["rod_deflection"] - quiet["rod_deflection"]
    measured = dominant_frequency(loud.t, ring)
    (mode,) = modal_analysis(preset_config("paper", common), speed=speed).modes
    lo, hi = mode.band_hz
    assert lo <= measured <= hi
    assert measured == pytest.approx(mode.frozen_mean_hz, rel=3e-5)
    assert measured == pytest.approx(mode.frequency_hz, rel=1e-5)
    assert measured == pytest.approx(mode.averaged_frequency_hz, rel=1e-4)
    assert abs(measured / hz(math.sqrt(k1)) - 1) > 0.01  # the softening is really seen
    print("rod", measured, mode.frozen_mean_hz, mode.frequency_hz, mode.averaged_frequency_hz)


def test_campbell_critical_speeds_closed_form():
    """Shaft modes do not depend on speed: order k crosses mode f at Omega = 2 pi f / k.
    The rod mode softens: order k crosses it where k Omega = sqrt(k1/m_p - Omega^2), i.e.
    Omega = sqrt(k1 / (m_p (k^2 + 1)))."""
    k1, k3 = 2e4, 3e3
    c = preset_config("paper", [f"stiffness.rod={k1}", f"stiffness.output2_shaft={k3}"])
    shaft_hz = modal_analysis(c, bands=False, floquet=False).modes[0].averaged_frequency_hz
    diagram = campbell(c, np.linspace(0.0, 160.0, 41), orders=(1, 2))
    found = {(cs.spring, cs.order): cs for cs in diagram.critical}
    for order in (1, 2):
        shaft = found[("output2_shaft", order)]
        assert shaft.speed == pytest.approx(2 * math.pi * shaft_hz / order, rel=1e-9)
        rod = found[("rod", order)]
        assert rod.speed == pytest.approx(math.sqrt(k1 / (order**2 + 1)), rel=1e-9)
        assert rod.frequency_hz == pytest.approx(order * rod.speed / (2 * math.pi), rel=1e-12)
    assert diagram.frequencies_hz.shape == (41, 2)


def test_excitation_orders():
    """The symmetric paper case excites the rod at 1x only (the reciprocating inertia
    4 m_p r Omega^2 cos phi and m_p g sin phi, in the block); unequal masses on a rigid rod
    put the gravity torque (m_p - m_s) g r sin 2 phi on the block: 2x."""
    paper = modal_analysis(preset_config("paper", ["stiffness.rod=1e7"]), bands=False)
    assert paper.excitation_orders == (1, 2) and set(paper.harmonics) == {1}
    heavy = modal_analysis(
        preset_config("paper", ["stiffness.output1_shaft=1e4", "mass.piston_mass=5"]), bands=False
    )
    assert set(heavy.harmonics) == {2}


def test_no_finite_spring_and_bad_speeds_are_user_errors():
    with pytest.raises(ConfigError, match="no elastic mode"):
        modal_analysis(preset_config("paper"))
    for bad in ("0:10", "10:0:5", "a:b:c", "0:10:1", "0:inf:3"):
        with pytest.raises(ConfigError, match="--speeds"):
            parse_speeds(bad)
    np.testing.assert_allclose(parse_speeds("0:100:5"), [0, 25, 50, 75, 100])
