"""Joint reactions of the rigid mechanism by Newton-Euler on each body.

The motion (phi, phi', phi'') comes from a run; the closed-form kinematics
(:mod:`rotcyl.kinematics`) give every body's acceleration, and the balance of each body
gives the joint forces. Frames and signs are those of the multibody model's columns
(:mod:`rotcyl.mbs.outputs`, ``docs/conventions.md``): ground frame x-z, moments about +y
positive from +x toward +z (the 2D cross product a x b = a_x b_z - a_z b_x), every force
"BY the named neighbour ON the named body".

Bodies and their balances (u = (cos phi, sin phi), w = (-sin phi, cos phi), e2 = (cos 2phi,
sin 2phi), pins A = s u = E + r e2 and B = a w = E - r e2, g = (0, -g))::

    piston unit  m_p a_P = F_A + N_p w + F_u u + m_p g          (centre P = A + e u)
                 I_p phi'' = M_p + tau_A + (A - P) x (F_A + N_p w)
    aux stone    m_s a_B = F_B + N_s u + F_w w + m_s g
                 I_s phi'' = M_s + tau_B
    crank        0 = F_E - F_A - F_B                            (massless, centre E)
                 2 I_c phi'' = (A - E) x (-F_A) + (B - E) x (-F_B) - 2 b_c phi' + tau_E
                               - tau_A - tau_B
    output 1     i_g I_o1 phi'' = T_1 - T_load1 - b_o i_g phi'
    output 2     I_o2 phi'' = T_2 - T_load2 - b_o phi'
    block        0 = F_O - N_p w - N_s u - F_u u - F_w w         (massless, centre O)
                 I_b phi'' = T_d - b_b phi' + tau_O - M_p - M_s - A x (N_p w) - B x (N_s u)
                             - T_2 - i_g T_1

with F_u the axial force of the block on the piston unit along the cylinder axis (the
piston damper -b_p s', the gas force -(p1 - p2) A, seals, guide friction), F_w that on the
stone along its groove, and tau_* friction couples (:class:`AppliedLoads`). Both axial
forces act on lines through O, so they put no moment on the block. The 14 unknowns
(F_O, F_E, F_A, F_B, N_p, M_p, N_s, M_s, T_1, T_2) meet 13 independent equations (the
block's moment balance is the equation of motion): one reaction is statically
indeterminate. It is taken as the x-force at E, ``radial_E`` = X, and every other reaction
follows in closed form. With X = 0 this is the multibody model's split; the force method
(:mod:`rotcyl.loads.split`) chooses X from the joint compliances.

Every reaction is affine in phi'' and in X: R = R0(phi, phi') + R1(phi) phi'' + X S(phi),
with the self-stress state S: F_O = (-1, 0), F_E = (1, 0), F_A = -sin(phi) w,
F_B = cos(phi) u, N_p = sin(phi), N_s = -cos(phi), no moment and no shaft torque.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl import kinematics
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig

#: The reaction columns, in the multibody model's order (``rotcyl.mbs.outputs`` writes
#: the same names from its constraint multipliers).
REACTION_COLUMNS: tuple[str, ...] = (
    "force_O_x",
    "force_O_z",
    "force_E_x",
    "force_E_z",
    "force_pinA_x",
    "force_pinA_z",
    "force_pinB_x",
    "force_pinB_z",
    "guide_piston_normal",
    "guide_piston_moment",
    "guide_stone_normal",
    "guide_stone_moment",
    "torque_out1_shaft",
    "torque_out2_shaft",
)


@dataclass(frozen=True)
class AppliedLoads:
    """Loads beyond the config's own (drive, output torques, dampers, gravity).

    Every field is a scalar or an array broadcastable to the motion's shape; all default 0.

    Attributes
    ----------
    axial_piston : array_like
        Force BY the block ON the piston unit along +u, on the cylinder axis [N] (gas,
        seals, guide friction; the piston damper is added from the config).
    axial_stone : array_like
        Force BY the block ON the aux stone along +w, on its groove axis [N].
    torque_O : array_like
        Couple BY the ground ON the block in bearing O [N m] (friction, drags).
    torque_E : array_like
        Couple BY the ground ON the crank in bearing E [N m].
    torque_pinA, torque_pinB : array_like
        Couple BY the crank ON the piston unit (pin A) / the stone (pin B) [N m]; the
        crank feels the opposite.
    """

    axial_piston: ArrayLike = 0.0
    axial_stone: ArrayLike = 0.0
    torque_O: ArrayLike = 0.0
    torque_E: ArrayLike = 0.0
    torque_pinA: ArrayLike = 0.0
    torque_pinB: ArrayLike = 0.0


def _cross(ax: FloatArray, az: FloatArray, bx: FloatArray, bz: FloatArray) -> FloatArray:
    return ax * bz - az * bx


def reactions(
    config: EngineConfig,
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    *,
    radial_E: ArrayLike = 0.0,
    applied: AppliedLoads | None = None,
    include_residual: bool = False,
    motions: tuple[kinematics.PointMotion, kinematics.PointMotion] | None = None,
) -> dict[str, FloatArray]:
    """Every joint reaction of the rigid mechanism at the given motion.

    Parameters
    ----------
    config : EngineConfig
        Geometry, masses, gear ratio, damping, gravity and the constant torques.
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s] and acceleration [rad/s^2].
    radial_E : array_like
        The statically indeterminate reaction X = ``force_E_x`` [N]; 0 is the multibody
        model's split (module docstring).
    applied : AppliedLoads, optional
        Axial forces and friction couples (default none).
    include_residual : bool
        Also return ``block_moment_residual`` [N m]: the block's moment balance, the
        equation of motion (zero when ``alpha`` solves it).
    motions : tuple of PointMotion, optional
        The ground-frame motion of the piston unit's centre of mass and of the auxiliary
        stone at these samples (:func:`rotcyl.kinematics.piston_com`,
        :func:`~rotcyl.kinematics.aux_stone_com`) when the caller has them already (the
        same numbers); computed here by default.

    Returns
    -------
    dict of str to ndarray
        :data:`REACTION_COLUMNS` [N, N m] (and the residual when asked).
    """
    loads = applied if applied is not None else AppliedLoads()
    phi_a, omega_a, alpha_a = np.broadcast_arrays(
        np.asarray(phi, dtype=float), np.asarray(omega, dtype=float), np.asarray(alpha, dtype=float)
    )
    geo, mass, dmp, ld = config.geometry, config.mass, config.damping, config.load
    r, e, ig, g = (
        geo.crank_radius,
        geo.piston_com_offset,
        config.transmission.gear_ratio,
        config.environment.gravity,
    )
    c, s_ = np.cos(phi_a), np.sin(phi_a)
    ux, uz, wx, wz = c, s_, -s_, c
    s_rod, s_dot, _ = kinematics.stroke_coordinate(phi_a, omega_a, alpha_a, r)
    a_coord = -2.0 * r * s_
    if motions is None:
        piston = kinematics.piston_com(phi_a, omega_a, alpha_a, r, e)
        stone = kinematics.aux_stone_com(phi_a, omega_a, alpha_a, r)
    else:
        piston, stone = motions

    f_u = np.asarray(loads.axial_piston, dtype=float) - dmp.piston * s_dot
    f_w = np.asarray(loads.axial_stone, dtype=float)
    tau_o, tau_e = np.asarray(loads.torque_O, dtype=float), np.asarray(loads.torque_E, dtype=float)
    tau_a, tau_b = (
        np.asarray(loads.torque_pinA, dtype=float),
        np.asarray(loads.torque_pinB, dtype=float),
    )
    x_e = np.asarray(radial_E, dtype=float)

    # what the pin and the guide must supply together: m (a - g) minus the axial force
    px, pz = mass.piston_mass * piston.ax, mass.piston_mass * (piston.az + g)
    p_u = px * ux + pz * uz - f_u  # = F_A . u
    p_w = px * wx + pz * wz  # = F_A . w + N_p
    qx, qz = mass.aux_stone_mass * stone.ax, mass.aux_stone_mass * (stone.az + g)
    s_u = qx * ux + qz * uz  # = F_B . u + N_s
    s_w = qx * wx + qz * wz - f_w  # = F_B . w
    # crank moment about E: r e2 x (F_B - F_A) = m_c
    m_c = 2.0 * mass.crank_inertia * alpha_a + 2.0 * dmp.crank * omega_a - tau_e + tau_a + tau_b
    # with F_A = p_u u + (p_w - n_p) w, F_B = (s_u - n_s) u + s_w w and e2 x u = -sin phi,
    # e2 x w = cos phi, the crank's x-balance and moment are (determinant r):
    #   sin(phi) n_p - cos(phi) n_s = X - G_x,   G = (p_u + s_u) u + (p_w + s_w) w
    #   cos(phi) n_p + sin(phi) n_s = m_c / r + (s_u - p_u) sin(phi) - (s_w - p_w) cos(phi)
    g_x = (p_u + s_u) * ux + (p_w + s_w) * wx
    rhs1 = x_e - g_x
    rhs2 = m_c / r + (s_u - p_u) * s_ - (s_w - p_w) * c
    n_p = s_ * rhs1 + c * rhs2
    n_s = -c * rhs1 + s_ * rhs2
    fa_u, fa_w = p_u, p_w - n_p
    fb_u, fb_w = s_u - n_s, s_w
    fax, faz = fa_u * ux + fa_w * wx, fa_u * uz + fa_w * wz
    fbx, fbz = fb_u * ux + fb_w * wx, fb_u * uz + fb_w * wz
    fex, fez = x_e, faz + fbz  # F_E = F_A + F_B, whose x-component is X by construction
    fox = n_p * wx + n_s * ux + f_u * ux + f_w * wx
    foz = n_p * wz + n_s * uz + f_u * uz + f_w * wz
    # couples: (A - P) = -e u, so (A - P) x (F_A + N_p w) = -e p_w
    m_p = mass.piston_inertia * alpha_a - tau_a + e * p_w
    m_s = mass.aux_stone_inertia * alpha_a - tau_b
    t1 = ig * mass.output1_inertia * alpha_a + ld.output1_torque + dmp.output * ig * omega_a
    t2 = mass.output2_inertia * alpha_a + ld.output2_torque + dmp.output * omega_a
    shape = phi_a.shape
    out = {
        "force_O_x": fox,
        "force_O_z": foz,
        "force_E_x": fex,
        "force_E_z": fez,
        "force_pinA_x": fax,
        "force_pinA_z": faz,
        "force_pinB_x": fbx,
        "force_pinB_z": fbz,
        "guide_piston_normal": n_p,
        "guide_piston_moment": m_p,
        "guide_stone_normal": n_s,
        "guide_stone_moment": m_s,
        "torque_out1_shaft": t1,
        "torque_out2_shaft": t2,
    }
    if include_residual:
        # A x (N_p w) = s n_p (u x w = 1), B x (N_s u) = -a n_s (w x u = -1)
        out["block_moment_residual"] = (
            ld.block_drive_torque
            - dmp.block * omega_a
            + tau_o
            - m_p
            - m_s
            - s_rod * n_p
            + a_coord * n_s
            - t2
            - ig * t1
            - mass.block_inertia * alpha_a
        )
    return {k: np.broadcast_to(np.asarray(v, dtype=float), shape).copy() for k, v in out.items()}


def self_stress(phi: ArrayLike) -> dict[str, FloatArray]:
    """The reactions of a unit X and no load: the loop's self-stress state [N/N].

    F_O = (-1, 0), F_E = (1, 0), F_A = -sin(phi) w, F_B = cos(phi) u, N_p = sin(phi),
    N_s = -cos(phi); no couple and no shaft torque (``reactions`` with X = 1 and every
    load zero, minus that with X = 0, to round-off: ``tests/loads/test_split.py``).

    Parameters
    ----------
    phi : array_like
        Block angle [rad].

    Returns
    -------
    dict of str to ndarray
        :data:`REACTION_COLUMNS` of the unit state.
    """
    phi_a = np.asarray(phi, dtype=float)
    c, s = np.cos(phi_a), np.sin(phi_a)
    zero, one = np.zeros_like(phi_a), np.ones_like(phi_a)
    return {
        "force_O_x": -one,
        "force_O_z": zero,
        "force_E_x": one,
        "force_E_z": zero.copy(),
        "force_pinA_x": s * s,
        "force_pinA_z": -s * c,
        "force_pinB_x": c * c,
        "force_pinB_z": c * s,
        "guide_piston_normal": s.copy(),
        "guide_piston_moment": zero.copy(),
        "guide_stone_normal": -c,
        "guide_stone_moment": zero.copy(),
        "torque_out1_shaft": zero.copy(),
        "torque_out2_shaft": zero.copy(),
    }
