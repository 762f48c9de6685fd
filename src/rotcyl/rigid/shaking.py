"""Shaking force and moment of the engine from the bodies' centre-of-mass motion.

The shaking force is the sum of the forces the frame exerts ON the engine's moving parts
(the bearing reactions at O and E), and the shaking moment the sum of their moments about
O plus every torque the frame exerts on them. Newton's and Euler's laws for the whole
engine give both from the motion alone, without any joint reaction, so they do not depend
on how the indeterminate internal load along OE is split between the bearings::

    F_shaking = dP/dt - sum m_i g            P   total momentum,  g = (0, -g)
    M_shaking = dH_O/dt - sum x_i x m_i g    H_O angular momentum about O

Sign rule: x-z ground components [N]; the moment [N m] about +y in the +phi sense (from
+x toward +z), M = x F_z - z F_x. The frame feels the opposite of both. The moment
includes whatever the frame supplies besides the bearing forces: the bearing dampers
(``damping.block``, ``damping.crank``, ``damping.output``), the output loads (their brakes
sit on the frame), the gearbox housing ((1 - gear_ratio) times the output-1 shaft torque)
and ``load.block_drive_torque`` (a drive mounted on the frame). A compressed-air drive acts
between the cylinders and the pistons, inside the engine, and is not in it.

Bodies and their share (``docs/conventions.md``): the piston unit (m_p at A + e u, I_p),
the auxiliary stone (m_s at B, I_s), the block (I_b about O) and the crank (I_c about E,
turning at 2 phi, with the static moment U = ``mass.crank_unbalance`` about E toward pin A,
so its first moment about E is U e(psi), e(psi) = (A - E)/r), the block's static moment
U_b = ``mass.block_unbalance`` about O along +u, and the output shafts (pure rotation:
torque only). The block and the crank carry no mass of their own in the configuration;
a mass centred on its fixed axis would only add its constant weight.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rotcyl import kinematics
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig

#: The columns :func:`shaking_columns` returns, in order.
SHAKING_COLUMNS: tuple[str, ...] = ("shaking_force_x", "shaking_force_z", "shaking_moment")


def shaking_columns(
    config: EngineConfig,
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    *,
    piston_stroke: tuple[ArrayLike, ArrayLike, ArrayLike] | None = None,
    output_accelerations: tuple[ArrayLike, ArrayLike] | None = None,
    motions: tuple[kinematics.PointMotion, kinematics.PointMotion] | None = None,
) -> dict[str, FloatArray]:
    """Shaking force [N] and moment about O [N m] from the motion (module docstring).

    Parameters
    ----------
    config : EngineConfig
        Masses, inertias, geometry, gear ratio, gravity, ``mass.crank_unbalance`` and
        ``mass.block_unbalance``.
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s] and acceleration [rad/s^2] (one shape).
    piston_stroke : tuple of array_like, optional
        Stroke coordinate of the rod stone along u and its rates seen from the block
        (x [m], x' [m/s], x'' [m/s^2]) when the piston unit is not rigidly on the Tusi
        loop (a finite rod spring); default the rigid s = 2 r cos(phi).
    output_accelerations : tuple of array_like, optional
        Angular accelerations of output shafts 1 and 2 [rad/s^2] when their shafts are
        elastic; default gear_ratio * alpha and alpha.
    motions : tuple of PointMotion, optional
        The ground-frame motion of the piston unit's centre of mass and of the auxiliary
        stone at these samples (:func:`rotcyl.kinematics.piston_com`,
        :func:`~rotcyl.kinematics.aux_stone_com`) when the caller has them already (the
        same numbers; not with ``piston_stroke``); computed here by default.

    Returns
    -------
    dict of str to ndarray
        ``shaking_force_x``, ``shaking_force_z`` [N] and ``shaking_moment`` [N m].
    """
    phi, omega, alpha = (np.asarray(v, dtype=float) for v in np.broadcast_arrays(phi, omega, alpha))
    mass, geo = config.mass, config.geometry
    r, e, g = geo.crank_radius, geo.piston_com_offset, config.environment.gravity
    m_p, m_s, u_c = mass.piston_mass, mass.aux_stone_mass, mass.crank_unbalance
    if motions is not None:
        piston = motions[0]
    elif piston_stroke is None:
        piston = kinematics.piston_com(phi, omega, alpha, r, e)
    else:
        x, xd, xdd = (np.asarray(v, dtype=float) for v in piston_stroke)
        u = np.stack([np.cos(phi), np.sin(phi)])
        w = np.stack([-np.sin(phi), np.cos(phi)])
        q = x + e  # centre of mass along u; a = (q'' - q w^2) u + (2 q' w + q alpha) w
        a1, a2 = xdd - q * omega**2, 2.0 * xd * omega + q * alpha
        piston = kinematics.PointMotion(
            q * u[0], q * u[1], xd * u[0] + q * omega * w[0], xd * u[1] + q * omega * w[1],
            a1 * u[0] + a2 * w[0], a1 * u[1] + a2 * w[1],
        )  # fmt: skip
    stone = kinematics.aux_stone_com(phi, omega, alpha, r) if motions is None else motions[1]
    if output_accelerations is None:
        acc1, acc2 = config.transmission.gear_ratio * alpha, alpha
    else:
        acc1, acc2 = (np.asarray(v, dtype=float) for v in output_accelerations)
    # crank: first moment about E is U e(psi); its second rate U (psi'' e_perp - psi'^2 e)
    psi, psid, psidd = 2.0 * phi, 2.0 * omega, 2.0 * alpha
    ex, ez = np.cos(psi), np.sin(psi)
    crank_ax = u_c * (-psidd * ez - psid**2 * ex)
    crank_az = u_c * (psidd * ex - psid**2 * ez)
    # block: first moment about O is U_b u(phi); its second rate U_b (phi'' w - phi'^2 u)
    u_b = mass.block_unbalance
    ux, uz = np.cos(phi), np.sin(phi)
    block_ax = u_b * (-alpha * uz - omega**2 * ux)
    block_az = u_b * (alpha * ux - omega**2 * uz)

    weight = (m_p + m_s) * g
    force_x = m_p * piston.ax + m_s * stone.ax + crank_ax + block_ax
    force_z = m_p * piston.az + m_s * stone.az + crank_az + block_az + weight

    def moment(m: float, p: kinematics.PointMotion) -> FloatArray:
        # d/dt (x m v_z - z m v_x) = m (x a_z - z a_x), plus the weight's moment g m x
        return m * (p.x * p.az - p.z * p.ax) + g * m * p.x

    moment_total = (
        (mass.block_inertia + mass.piston_inertia + mass.aux_stone_inertia) * alpha
        + mass.crank_inertia * psidd
        + mass.output1_inertia * acc1
        + mass.output2_inertia * acc2
        + moment(m_p, piston)
        + moment(m_s, stone)
        # crank: H_O = I_c psi' + E x (momentum); E = (r, 0); weight of U at E + U e / m_c
        + r * crank_az
        + g * u_c * ex
        # block: H_O = I_b phi' (I_b about O); the weight of U_b at O + U_b u / m_b
        + g * u_b * ux
    )
    return {
        "shaking_force_x": np.asarray(force_x, dtype=float),
        "shaking_force_z": np.asarray(force_z, dtype=float),
        "shaking_moment": np.asarray(moment_total, dtype=float),
    }


def shaking_from_coordinates(
    config: EngineConfig,
    names: tuple[str, ...] | list[str],
    q: FloatArray,
    qd: FloatArray,
    qdd: FloatArray,
) -> dict[str, FloatArray]:
    """:func:`shaking_columns` of the elastic model, from its absolute coordinates.

    Parameters
    ----------
    config : EngineConfig
        The run's configuration.
    names : sequence of str
        Coordinate names, ``phi`` first, then any of ``theta1``, ``theta2`` (output shaft
        angles [rad]) and ``x`` (stroke coordinate of the piston unit along u [m]).
    q, qd, qdd : ndarray
        Coordinates, rates and accelerations, shape (len(names), samples).
    """
    index = {name: k for k, name in enumerate(names)}
    phi, omega, alpha = q[0], qd[0], qdd[0]
    stroke = None
    if "x" in index:
        k = index["x"]
        # x' and x'' of the coordinate are the rates seen from the block (x is along u)
        stroke = (q[k], qd[k], qdd[k])
    outputs = None
    if "theta1" in index or "theta2" in index:
        outputs = (
            qdd[index["theta1"]] if "theta1" in index else config.transmission.gear_ratio * alpha,
            qdd[index["theta2"]] if "theta2" in index else alpha,
        )
    return shaking_columns(
        config, phi, omega, alpha, piston_stroke=stroke, output_accelerations=outputs
    )
