"""Closed-form kinematics of the Tusi-couple crank, vectorised over the block angle.

Conventions (``docs/conventions.md``): plane x-z, O = (0, 0), crank axis E = (r, 0),
block angle phi from +x toward +z, cylinder axis u = (cos phi, sin phi), groove axis
w = (-sin phi, cos phi). Loop closure gives, exactly,

    s(phi) = 2 r cos phi      A = s u = E + r (cos 2phi, sin 2phi)     (rod stone, pin 1)
    a(phi) = -2 r sin phi     B = a w = E - r (cos 2phi, sin 2phi)     (aux stone, pin 2)

so both pins run on the crank circle of radius r about E at twice the block speed.

Every function takes the block angle, speed and acceleration (phi [rad], omega [rad/s],
alpha [rad/s^2]) as scalars or arrays of one shape and returns arrays of that shape.
This module is the test oracle for the dynamic models and the initialiser of the
multibody model.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray


@dataclass(frozen=True)
class PointMotion:
    """Position, velocity and acceleration of one point, in one frame.

    Attributes
    ----------
    x, z : ndarray
        Position components [m].
    vx, vz : ndarray
        Velocity components [m/s].
    ax, az : ndarray
        Acceleration components [m/s^2].

    In the block frame the components are along (u, w) and the rates are those seen
    by an observer turning with the block (relative velocity and acceleration).
    """

    x: FloatArray
    z: FloatArray
    vx: FloatArray
    vz: FloatArray
    ax: FloatArray
    az: FloatArray


@dataclass(frozen=True)
class BodyRotation:
    """Angle [rad], angular velocity [rad/s] and angular acceleration [rad/s^2] of a body."""

    angle: FloatArray
    rate: FloatArray
    acceleration: FloatArray


def _broadcast(phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike) -> tuple[FloatArray, ...]:
    arrays = np.broadcast_arrays(
        np.asarray(phi, dtype=float), np.asarray(omega, dtype=float), np.asarray(alpha, dtype=float)
    )
    return tuple(np.array(a) for a in arrays)


def stroke_coordinate(
    phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Stroke coordinate s of the rod stone (pin A) along u, and its rates.

    Parameters
    ----------
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s], acceleration [rad/s^2].
    crank_radius : float
        r [m].

    Returns
    -------
    s, s_dot, s_ddot : ndarray
        [m], [m/s], [m/s^2]; s = 2 r cos(phi).
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    c, s = np.cos(phi), np.sin(phi)
    two_r = 2.0 * crank_radius
    return two_r * c, -two_r * s * omega, -two_r * (s * alpha + c * omega**2)


def groove_coordinate(
    phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Coordinate a of the auxiliary stone (pin B) along w, and its rates.

    Returns
    -------
    a, a_dot, a_ddot : ndarray
        [m], [m/s], [m/s^2]; a = -2 r sin(phi).
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    c, s = np.cos(phi), np.sin(phi)
    two_r = 2.0 * crank_radius
    return -two_r * s, -two_r * c * omega, -two_r * (c * alpha - s * omega**2)


def _slider_in_block(
    phi: FloatArray,
    omega: FloatArray,
    alpha: FloatArray,
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
    axis: str,
) -> PointMotion:
    """Ground-frame motion of a point at distance q along the block axis u or w."""
    c, s = np.cos(phi), np.sin(phi)
    if axis == "u":
        e1 = (c, s)  # u
        e2 = (-s, c)  # w = du/dphi
    else:
        e1 = (-s, c)  # w
        e2 = (-c, -s)  # dw/dphi = -u
    # r = q e1; v = qd e1 + q omega e2; a = (qdd - q omega^2) e1 + (2 qd omega + q alpha) e2
    a1 = qdd - q * omega**2
    a2 = 2.0 * qd * omega + q * alpha
    return PointMotion(
        x=q * e1[0],
        z=q * e1[1],
        vx=qd * e1[0] + q * omega * e2[0],
        vz=qd * e1[1] + q * omega * e2[1],
        ax=a1 * e1[0] + a2 * e2[0],
        az=a1 * e1[1] + a2 * e2[1],
    )


def pin_a(phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float) -> PointMotion:
    """Crank pin 1 / rod stone A in the ground frame [m, m/s, m/s^2]."""
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    return _slider_in_block(
        phi, omega, alpha, *stroke_coordinate(phi, omega, alpha, crank_radius), "u"
    )


def pin_b(phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float) -> PointMotion:
    """Crank pin 2 / auxiliary stone B in the ground frame [m, m/s, m/s^2]."""
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    return _slider_in_block(
        phi, omega, alpha, *groove_coordinate(phi, omega, alpha, crank_radius), "w"
    )


def piston_com(
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    crank_radius: float,
    com_offset: float = 0.0,
) -> PointMotion:
    """Centre of mass of the piston unit, A + e u, in the ground frame.

    Parameters
    ----------
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s], acceleration [rad/s^2].
    crank_radius : float
        r [m].
    com_offset : float
        e, centre of mass from the rod stone along +u [m].
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    s, sd, sdd = stroke_coordinate(phi, omega, alpha, crank_radius)
    return _slider_in_block(phi, omega, alpha, s + com_offset, sd, sdd, "u")


def aux_stone_com(
    phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float
) -> PointMotion:
    """Centre of mass of the auxiliary stone (at pin B) in the ground frame."""
    return pin_b(phi, omega, alpha, crank_radius)


def crank_pins_from_crank(
    phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, crank_radius: float
) -> tuple[PointMotion, PointMotion]:
    """Both crank pins computed from the crank's own rotation about E (psi = 2 phi).

    This is the second, independent description of the same points (the trammel view):
    A = E + r e(psi), B = E - r e(psi), e(psi) = (cos psi, sin psi).
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    psi, psid, psidd = 2.0 * phi, 2.0 * omega, 2.0 * alpha
    c, s = np.cos(psi), np.sin(psi)
    r = crank_radius
    ex, ez = r * c, r * s
    vx, vz = -r * s * psid, r * c * psid
    ax = -r * (s * psidd + c * psid**2)
    az = r * (c * psidd - s * psid**2)
    a = PointMotion(r + ex, ez, vx, vz, ax, az)
    b = PointMotion(r - ex, -ez, -vx, -vz, -ax, -az)
    return a, b


def to_block_frame(
    point: PointMotion, phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike
) -> PointMotion:
    """Express a ground-frame point motion in the turning block frame (u, w components).

    Velocity and acceleration are the relative ones, seen from the block:
    v_rel = v - omega x r, a_rel = a - alpha x r - omega x (omega x r) - 2 omega x v_rel.
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    c, s = np.cos(phi), np.sin(phi)
    x, z = point.x, point.z
    # rotation about +y taking +x toward +z: omega x r = omega (-z, x)
    vrx = point.vx + omega * z
    vrz = point.vz - omega * x
    arx = point.ax + alpha * z + omega**2 * x + 2.0 * omega * vrz
    arz = point.az - alpha * x + omega**2 * z - 2.0 * omega * vrx

    def proj(px: FloatArray, pz: FloatArray) -> tuple[FloatArray, FloatArray]:
        return c * px + s * pz, -s * px + c * pz

    qx, qz = proj(x, z)
    qvx, qvz = proj(vrx, vrz)
    qax, qaz = proj(arx, arz)
    return PointMotion(qx, qz, qvx, qvz, qax, qaz)


def body_rotations(
    phi: ArrayLike, omega: ArrayLike, alpha: ArrayLike, gear_ratio: float
) -> dict[str, BodyRotation]:
    """Angles and rates of every body of the rigid mechanism.

    Returns
    -------
    dict
        ``block``, ``piston`` and ``aux_stone`` turn with the block (phi); ``crank`` at
        2 phi; ``output1`` behind the gearbox at gear_ratio * phi; ``output2`` on the
        block shaft at phi.
    """
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    same = BodyRotation(phi, omega, alpha)
    return {
        "block": same,
        "piston": same,
        "aux_stone": same,
        "crank": BodyRotation(2.0 * phi, 2.0 * omega, 2.0 * alpha),
        "output1": BodyRotation(gear_ratio * phi, gear_ratio * omega, gear_ratio * alpha),
        "output2": same,
    }


def body_motions(
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    crank_radius: float,
    com_offset: float = 0.0,
    frame: str = "ground",
) -> dict[str, PointMotion]:
    """Centre-of-mass motion of every body, and of both pins, in one frame.

    Parameters
    ----------
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s], acceleration [rad/s^2].
    crank_radius : float
        r [m].
    com_offset : float
        Piston-unit centre of mass from the rod stone along +u [m].
    frame : {"ground", "block"}
        ``ground``: x-z components, absolute rates. ``block``: (u, w) components and the
        rates seen from the turning block.

    Returns
    -------
    dict
        ``block`` (centre O), ``piston``, ``aux_stone``, ``crank`` (centre E),
        ``pin_a`` and ``pin_b``.
    """
    if frame not in ("ground", "block"):
        raise ValueError(f"frame = {frame!r} is invalid: allowed are 'ground', 'block'")
    phi, omega, alpha = _broadcast(phi, omega, alpha)
    zero = np.zeros_like(phi)
    motions = {
        "block": PointMotion(zero, zero, zero, zero, zero, zero),
        "piston": piston_com(phi, omega, alpha, crank_radius, com_offset),
        "aux_stone": aux_stone_com(phi, omega, alpha, crank_radius),
        "crank": PointMotion(zero + crank_radius, zero, zero, zero, zero, zero),
        "pin_a": pin_a(phi, omega, alpha, crank_radius),
        "pin_b": pin_b(phi, omega, alpha, crank_radius),
    }
    if frame == "block":
        motions = {k: to_block_frame(m, phi, omega, alpha) for k, m in motions.items()}
    return motions
