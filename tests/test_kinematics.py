"""Closed-form kinematics against loop-closure identities, a second (trammel)
description of the same points, and finite differences along a non-uniform motion."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl import kinematics as K

R = 0.01875
E_OFF = 0.007


def motion(t):
    """A non-uniform test motion phi(t) and its exact rates."""
    phi = 0.3 + 17.0 * t + 40.0 * t**2 + 0.4 * np.sin(9.0 * t)
    omega = 17.0 + 80.0 * t + 3.6 * np.cos(9.0 * t)
    alpha = 80.0 - 32.4 * np.sin(9.0 * t)
    return phi, omega, alpha


PHI = np.linspace(-np.pi, 3 * np.pi, 997)


def test_loop_closure_identities():
    w = np.zeros_like(PHI)
    a, b = K.pin_a(PHI, w, w, R), K.pin_b(PHI, w, w, R)
    # midpoint of the pins is the crank axis E = (r, 0); the pins are 2r apart
    np.testing.assert_allclose((a.x + b.x) / 2, R, atol=1e-15)
    np.testing.assert_allclose((a.z + b.z) / 2, 0.0, atol=1e-15)
    np.testing.assert_allclose(np.hypot(a.x - b.x, a.z - b.z), 2 * R, rtol=1e-13)
    # A lies on the cylinder axis u, B on the groove axis w
    u = np.stack([np.cos(PHI), np.sin(PHI)])
    wv = np.stack([-np.sin(PHI), np.cos(PHI)])
    np.testing.assert_allclose(wv[0] * a.x + wv[1] * a.z, 0.0, atol=1e-15)
    np.testing.assert_allclose(u[0] * b.x + u[1] * b.z, 0.0, atol=1e-15)
    # TDC of cylinder 1 at phi = 0: the piston unit is furthest toward +u (s = 2r)
    s, _, _ = K.stroke_coordinate(0.0, 0.0, 0.0, R)
    assert float(s) == pytest.approx(2 * R)
    assert np.max(K.stroke_coordinate(PHI, w, w, R)[0]) <= 2 * R * (1 + 1e-15)


def test_trammel_view_matches_slider_view():
    t = np.linspace(0.0, 0.7, 301)
    phi, omega, alpha = motion(t)
    ca, cb = K.crank_pins_from_crank(phi, omega, alpha, R)
    for slider, crank in ((K.pin_a(phi, omega, alpha, R), ca), (K.pin_b(phi, omega, alpha, R), cb)):
        for field in ("x", "z", "vx", "vz", "ax", "az"):
            scale = np.max(np.abs(getattr(crank, field))) + 1e-300
            np.testing.assert_allclose(
                getattr(slider, field), getattr(crank, field), atol=1e-12 * scale
            )


@pytest.mark.parametrize("point", ["pin_a", "pin_b", "piston", "stone"])
def test_finite_differences(point):
    h = 1e-5
    t = np.linspace(0.0, 0.5, 51)

    def get(tt):
        phi, omega, alpha = motion(tt)
        if point == "piston":
            return K.piston_com(phi, omega, alpha, R, E_OFF)
        if point == "stone":
            return K.aux_stone_com(phi, omega, alpha, R)
        return getattr(K, point)(phi, omega, alpha, R)

    p0, pp, pm = get(t), get(t + h), get(t - h)
    # central differences: truncation ~ h^2 |x'''| / 6, rounding ~ eps |x| / h
    for pos, vel, acc in (("x", "vx", "ax"), ("z", "vz", "az")):
        vel_fd = (getattr(pp, pos) - getattr(pm, pos)) / (2 * h)
        acc_fd = (getattr(pp, vel) - getattr(pm, vel)) / (2 * h)
        np.testing.assert_allclose(
            vel_fd, getattr(p0, vel), atol=1e-6 * np.max(np.abs(getattr(p0, vel)))
        )
        np.testing.assert_allclose(
            acc_fd, getattr(p0, acc), atol=1e-6 * np.max(np.abs(getattr(p0, acc)))
        )


def test_stroke_and_groove_rates_by_finite_differences():
    h = 1e-5
    t = np.linspace(0.0, 0.5, 51)
    for fn in (K.stroke_coordinate, K.groove_coordinate):
        q0, qd0, qdd0 = fn(*motion(t), R)
        qp, qdp, _ = fn(*motion(t + h), R)
        qm, qdm, _ = fn(*motion(t - h), R)
        np.testing.assert_allclose((qp - qm) / (2 * h), qd0, atol=1e-6 * np.max(np.abs(qd0)))
        np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd0, atol=1e-6 * np.max(np.abs(qdd0)))


def test_block_frame_motion_is_pure_sliding():
    """Seen from the block, the piston centre slides along u and the stone along w."""
    t = np.linspace(0.0, 0.7, 301)
    phi, omega, alpha = motion(t)
    s, sd, sdd = K.stroke_coordinate(phi, omega, alpha, R)
    a, ad, add = K.groove_coordinate(phi, omega, alpha, R)
    rel_p = K.to_block_frame(K.piston_com(phi, omega, alpha, R, E_OFF), phi, omega, alpha)
    rel_s = K.to_block_frame(K.aux_stone_com(phi, omega, alpha, R), phi, omega, alpha)
    tol = 1e-11
    np.testing.assert_allclose(rel_p.x, s + E_OFF, atol=tol)
    np.testing.assert_allclose(rel_p.vx, sd, atol=tol * np.max(np.abs(sd)))
    np.testing.assert_allclose(rel_p.ax, sdd, atol=tol * np.max(np.abs(sdd)))
    for comp in (rel_p.z, rel_p.vz, rel_p.az, rel_s.x, rel_s.vx, rel_s.ax):
        np.testing.assert_allclose(comp, 0.0, atol=1e-9)
    np.testing.assert_allclose(rel_s.z, a, atol=tol)
    np.testing.assert_allclose(rel_s.vz, ad, atol=tol * np.max(np.abs(ad)))
    np.testing.assert_allclose(rel_s.az, add, atol=tol * np.max(np.abs(add)))


def test_piston_speed_is_constant_at_constant_block_speed():
    """Both pins run on the crank circle at 2 r omega; the centre of mass with e = 0 too."""
    w = np.full_like(PHI, 20.0)
    z = np.zeros_like(PHI)
    p = K.piston_com(PHI, w, z, R)
    np.testing.assert_allclose(np.hypot(p.vx, p.vz), 2 * R * 20.0, rtol=1e-14)
    # with an offset the speed^2 is omega^2 (4 r^2 + 4 r e cos phi + e^2)
    p = K.piston_com(PHI, w, z, R, E_OFF)
    np.testing.assert_allclose(
        p.vx**2 + p.vz**2, 400.0 * (4 * R**2 + 4 * R * E_OFF * np.cos(PHI) + E_OFF**2), rtol=1e-13
    )


def test_scalar_list_and_array_inputs():
    scalar = K.pin_a(0.4, 2.0, 0.5, R)
    listed = K.pin_a([0.4, 0.4], [2.0, 2.0], [0.5, 0.5], R)
    arr = K.pin_a(np.full((2, 3), 0.4), 2.0, 0.5, R)
    assert np.shape(scalar.x) == () and np.shape(listed.x) == (2,) and arr.x.shape == (2, 3)
    assert float(scalar.vz) == pytest.approx(listed.vz[1]) == pytest.approx(arr.vz[1, 2])


def test_body_rotations():
    rot = K.body_rotations(PHI, 3.0, 0.5, 0.5)
    np.testing.assert_array_equal(rot["crank"].angle, 2 * PHI)
    np.testing.assert_array_equal(rot["crank"].rate, 6.0)
    np.testing.assert_array_equal(rot["output1"].rate, 1.5)
    for name in ("block", "piston", "aux_stone", "output2"):
        np.testing.assert_array_equal(rot[name].angle, PHI)


def test_body_motions_in_both_frames():
    t = np.linspace(0.0, 0.4, 41)
    phi, omega, alpha = motion(t)
    ground = K.body_motions(phi, omega, alpha, R, E_OFF)
    block = K.body_motions(phi, omega, alpha, R, E_OFF, frame="block")
    assert set(ground) == set(block) == {"block", "piston", "aux_stone", "crank", "pin_a", "pin_b"}
    # fixed centres: O stays at rest in both frames; E is fixed in the ground and, seen from
    # the block, circles at radius r
    assert np.all(ground["block"].vx == 0) and np.all(block["block"].x == 0)
    np.testing.assert_allclose(np.hypot(block["crank"].x, block["crank"].z), R, rtol=1e-14)
    np.testing.assert_allclose(ground["crank"].x, R)
    # the crank centre seen from the block turns backwards at -omega: |v_rel| = r omega
    np.testing.assert_allclose(
        np.hypot(block["crank"].vx, block["crank"].vz), R * np.abs(omega), rtol=1e-12
    )
    with pytest.raises(ValueError, match="frame"):
        K.body_motions(0.0, 0.0, 0.0, R, frame="crank")
