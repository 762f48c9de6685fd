"""Exact closed-form kinematics of a conventional slider-crank, vectorised over the crank angle.

Frame and signs (the plane x-z of ``docs/conventions.md``): crank centre O = (0, 0), the
cylinder axis along +x through O, the crank angle theta from +x toward +z, theta = 0 the
top dead centre (piston farthest from O). With the crank radius R, the rod length l and
lambda = R / l < 1::

    C = R (cos theta, sin theta)                          crank pin
    sin beta = lambda sin theta                           rod angle below the axis
    x = R cos theta + l cos beta,  P = (x, 0)             piston pin
    G = C + a (cos beta, -sin beta)                       rod centre of mass, a from C

The rod's body angle (from +x toward +z) is -beta. Every rate follows from these by
differentiation, written out below (no series in lambda).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray


@dataclass(frozen=True)
class SliderCrankMotion:
    """The motion of every point and angle of the slider-crank at given crank states.

    Attributes
    ----------
    theta, omega, alpha : ndarray
        Crank angle [rad], speed [rad/s], acceleration [rad/s^2].
    beta, beta_dot, beta_ddot : ndarray
        Rod angle below the axis [rad] and its rates [rad/s], [rad/s^2].
    x, x_dot, x_ddot : ndarray
        Piston-pin position on the axis [m] and its rates [m/s], [m/s^2].
    crank_pin : tuple of ndarray
        C and its velocity and acceleration: (x, z, vx, vz, ax, az) [m, m/s, m/s^2].
    rod_com : tuple of ndarray
        G, the same six components.
    """

    theta: FloatArray
    omega: FloatArray
    alpha: FloatArray
    beta: FloatArray
    beta_dot: FloatArray
    beta_ddot: FloatArray
    x: FloatArray
    x_dot: FloatArray
    x_ddot: FloatArray
    crank_pin: tuple[FloatArray, ...]
    rod_com: tuple[FloatArray, ...]


def check_geometry(crank_radius: float, rod_length: float) -> None:
    """Refuse a slider-crank that cannot turn a full revolution.

    Raises
    ------
    ValueError
        Unless 0 < crank_radius < rod_length.
    """
    if not (crank_radius > 0.0 and rod_length > crank_radius):
        raise ValueError(
            f"crank_radius = {crank_radius!r}, rod_length = {rod_length!r} are invalid: "
            "allowed is 0 < crank_radius < rod_length (lambda = R/l < 1)"
        )


def motion(
    theta: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    crank_radius: float,
    rod_length: float,
    rod_com: float = 0.0,
) -> SliderCrankMotion:
    """Exact positions, velocities and accelerations at the crank states.

    Parameters
    ----------
    theta, omega, alpha : array_like
        Crank angle [rad], speed [rad/s], acceleration [rad/s^2], one shape.
    crank_radius : float
        R [m].
    rod_length : float
        l [m], > R.
    rod_com : float
        a, distance of the rod's centre of mass from the crank pin along the rod [m].

    Returns
    -------
    SliderCrankMotion
    """
    check_geometry(crank_radius, rod_length)
    th, w, al = (
        np.array(v)
        for v in np.broadcast_arrays(
            np.asarray(theta, float), np.asarray(omega, float), np.asarray(alpha, float)
        )
    )
    r, ll, a = crank_radius, rod_length, rod_com
    lam = r / ll
    c, s = np.cos(th), np.sin(th)
    sb = lam * s
    cb = np.sqrt(1.0 - sb**2)
    beta = np.arcsin(sb)
    # cos(beta) beta' = lam cos(theta) theta'
    bd = lam * c * w / cb
    # differentiate once more: -sin(beta) beta'^2 + cos(beta) beta'' = lam (cos th al - sin th w^2)
    bdd = (lam * (c * al - s * w**2) + sb * bd**2) / cb
    x = r * c + ll * cb
    xd = -r * s * w - ll * sb * bd
    xdd = -r * (c * w**2 + s * al) - ll * (cb * bd**2 + sb * bdd)
    pin = (r * c, r * s, -r * s * w, r * c * w, -r * (c * w**2 + s * al), r * (c * al - s * w**2))
    # G = C + a (cos beta, -sin beta)
    com = (
        pin[0] + a * cb,
        pin[1] - a * sb,
        pin[2] - a * sb * bd,
        pin[3] - a * cb * bd,
        pin[4] - a * (cb * bd**2 + sb * bdd),
        pin[5] + a * (sb * bd**2 - cb * bdd),
    )
    return SliderCrankMotion(th, w, al, beta, bd, bdd, x, xd, xdd, pin, com)


def tusi_equivalent_angle(theta: ArrayLike, crank_radius: float, rod_length: float) -> FloatArray:
    """The Tusi block angle with the same piston position in the same stroke [rad].

    The Tusi piston unit sits at s = R cos(phi) (R = 2 r, half its stroke); the
    slider-crank's piston at x - l from its mid-stroke. phi = arccos((x - l) / R) on the
    stroke from top to bottom dead centre (theta in [0, pi]), 2 pi minus that on the way
    back, so a gas force given as a function of phi acts at the same piston position and
    stroke direction in both engines (the same indicator diagram).

    Parameters
    ----------
    theta : array_like
        Crank angle [rad].
    crank_radius, rod_length : float
        R and l [m].

    Returns
    -------
    ndarray
        phi in [0, 2 pi) [rad].
    """
    check_geometry(crank_radius, rod_length)
    th = np.mod(np.asarray(theta, float), 2.0 * np.pi)
    lam = crank_radius / rod_length
    x = crank_radius * np.cos(th) + rod_length * np.sqrt(1.0 - (lam * np.sin(th)) ** 2)
    xi = np.clip((x - rod_length) / crank_radius, -1.0, 1.0)
    down = np.arccos(xi)
    return np.where(th <= np.pi, down, 2.0 * np.pi - down) % (2.0 * np.pi)
