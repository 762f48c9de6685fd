"""Result columns of the multibody model, computed from its recorded states.

Every column comes from the multibody state (node coordinates, velocities,
accelerations and Lagrange multipliers), recorded after each step; nothing is taken from
the closed-form kinematics.

Reaction columns (all in the ground frame x-z, SI units; moments about +y in the +phi
sense, i.e. from +x toward +z)
--------------------------------------------------------------------------------------
``force_O_x``, ``force_O_z`` [N]
    Force exerted BY the ground ON the block, in the bearing at O.
``force_E_x``, ``force_E_z`` [N]
    Force exerted BY the ground ON the crankshaft, in the bearing at E. ``force_E_x`` is
    zero by construction: it is the removed redundant constraint (see
    :mod:`rotcyl.mbs.build`), the one internal reaction rigid-body mechanics leaves
    undetermined.
``force_pinA_x``, ``force_pinA_z`` [N]
    Force exerted BY the crankshaft (pin 1) ON the piston unit at A. The crank feels
    the opposite.
``force_pinB_x``, ``force_pinB_z`` [N]
    Force exerted BY the crankshaft (pin 2) ON the auxiliary stone at B.
``guide_piston_normal`` [N], ``guide_piston_moment`` [N m]
    Resultant of the guide (cylinder) contact forces exerted BY the block ON the piston
    unit, reduced to pin A: a force ``guide_piston_normal`` along w, applied at A, plus
    a couple ``guide_piston_moment``. The block feels the opposite.
``guide_stone_normal`` [N], ``guide_stone_moment`` [N m]
    Resultant of the groove contact forces exerted BY the block ON the auxiliary stone,
    reduced to pin B: a force ``guide_stone_normal`` along u, applied at B, plus a couple
    ``guide_stone_moment``.
``torque_out1_shaft`` [N m]
    Torque exerted BY the gearbox ON output shaft 1 (the torque in that shaft); the
    block shaft carries ``gear_ratio`` times its opposite.
``torque_out2_shaft`` [N m]
    Torque exerted BY the block shaft ON output shaft 2 (the torque in that shaft).

Extra column ``piston_sdot`` [m/s] is the sliding speed of pin A in the block, the rate
of ``piston_s`` seen from the block (the velocity the piston damper acts on).
"""

from __future__ import annotations

import numpy as np

from rotcyl.mbs.build import MbsModel
from rotcyl.mbs.counterweight import counterweight


def slide_rate(model: MbsModel, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Stroke coordinate of pin A in the block and its rate seen from the block.

    Parameters
    ----------
    model : MbsModel
        The system the states belong to.
    q, v : ndarray
        ODE2 coordinates and velocities, shape (n, n_ode2).

    Returns
    -------
    s : ndarray
        (A - O) . u [m].
    sdot : ndarray
        d/dt[(A - O) . u] [m/s], the sliding speed the piston damper acts on.
    """
    e = model.config.geometry.piston_com_offset
    ib, ip = model.ode2["block"], model.ode2["piston"]
    phi, omega = q[:, ib[2]], v[:, ib[2]]
    u = np.stack([np.cos(phi), np.sin(phi)], axis=1)
    w = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    th_p, om_p = q[:, ip[2]], v[:, ip[2]]
    up = np.stack([np.cos(th_p), np.sin(th_p)], axis=1)
    wp = np.stack([-np.sin(th_p), np.cos(th_p)], axis=1)
    rel = q[:, ip[:2]] - e * up - q[:, ib[:2]]  # A - O
    v_rel = v[:, ip[:2]] + e * om_p[:, None] * wp - v[:, ib[:2]]  # velocity of A minus that of O
    # d/dt[(A - O) . u] = (v_A - v_O) . u + (A - O) . (omega w)
    s = np.sum(rel * u, axis=1)
    sdot = np.sum(v_rel * u, axis=1) + omega * np.sum(rel * w, axis=1)
    return s, sdot


def state_columns(
    model: MbsModel,
    t: np.ndarray,
    q: np.ndarray,
    v: np.ndarray,
    a: np.ndarray,
    lam: np.ndarray,
    e_diss: np.ndarray,
) -> dict[str, np.ndarray]:
    """All result columns from recorded multibody states.

    Parameters
    ----------
    model : MbsModel
        The system the states belong to.
    t : ndarray
        Sample times [s], shape (n,).
    q, v, a : ndarray
        ODE2 coordinates, velocities and accelerations, shape (n, n_ode2) (SI, rad).
    lam : ndarray
        Lagrange multipliers, shape (n, n_ae).
    e_diss : ndarray
        Cumulative dissipated energy [J], shape (n,).

    Returns
    -------
    dict of str to ndarray
        The base columns (docs/conventions.md) in order, then ``piston_sdot`` and the reactions.
    """
    cfg = model.config
    mass, load, g = cfg.mass, cfg.load, cfg.environment.gravity
    n = model.ode2
    ib, ip, ist, ic, io1, io2 = (
        n[k] for k in ("block", "piston", "stone", "crank", "out1", "out2")
    )
    phi = q[:, ib[2]]
    s, sdot = slide_rate(model, q, v)
    kinetic = 0.5 * (
        mass.piston_mass * np.sum(v[:, ip[:2]] ** 2, axis=1)
        + mass.piston_inertia * v[:, ip[2]] ** 2
        + mass.aux_stone_mass * np.sum(v[:, ist[:2]] ** 2, axis=1)
        + mass.aux_stone_inertia * v[:, ist[2]] ** 2
        + mass.block_inertia * v[:, ib[2]] ** 2
        + mass.crank_inertia * v[:, ic[2]] ** 2
        + mass.output1_inertia * v[:, io1[0]] ** 2
        + mass.output2_inertia * v[:, io2[0]] ** 2
    )
    potential = g * (mass.piston_mass * q[:, ip[1]] + mass.aux_stone_mass * q[:, ist[1]])
    for body, ibody in (("crank", ic), ("block", ib)):
        weight = counterweight(cfg, body)
        if weight is None:
            continue
        # a counterweight (mass.<body>_unbalance), from its own states: the body holds
        # I - m_w d^2 of the inertia, the point mass the rest; its base weight is taken off
        # at the body's axis, so only its height above the axis counts
        icw = n[f"counterweight_{body}"]
        kinetic = kinetic + 0.5 * weight[0] * (
            np.sum(v[:, icw] ** 2, axis=1) - weight[1] ** 2 * v[:, ibody[2]] ** 2
        )
        potential = potential + g * weight[0] * (q[:, icw[1]] - q[:, ibody[1]])
    work = (
        load.block_drive_torque * (phi - phi[0])
        - load.output1_torque * (q[:, io1[0]] - q[0, io1[0]])
        - load.output2_torque * (q[:, io2[0]] - q[0, io2[0]])
    )
    columns = {
        "t": t,
        "phi_block": phi,
        "omega_block": v[:, ib[2]],
        "alpha_block": a[:, ib[2]],
        "phi_crank": q[:, ic[2]],
        "omega_crank": v[:, ic[2]],
        "omega_out1": v[:, io1[0]],
        "omega_out2": v[:, io2[0]],
        "piston_s": s,
        "piston_x": q[:, ip[0]],
        "piston_z": q[:, ip[1]],
        "piston_vx": v[:, ip[0]],
        "piston_vz": v[:, ip[1]],
        "energy_kinetic": kinetic,
        "energy_potential": potential,
        "energy_dissipated": e_diss,
        "work_external": work,
        "piston_sdot": sdot,
    }
    columns.update(reactions(model, q, lam))
    columns.update(shaking(model, q, v, columns))
    return columns


def shaking(
    model: MbsModel, q: np.ndarray, v: np.ndarray, rx: dict[str, np.ndarray]
) -> dict[str, np.ndarray]:
    """Shaking force and moment about O from the multibody model's frame loads.

    The sum of everything the frame exerts ON the engine (:mod:`rotcyl.rigid.shaking`
    gives the same from the motion alone): the bearing forces ``force_O``, ``force_E``
    and their moments about O, the torques of the coordinate dampers on the block, crank
    and output angles (they act from the ground), the drive and output load torques, and
    the gearbox housing: the gearbox constraint puts ``torque_out1_shaft`` on output 1 and
    ``-gear_ratio`` times it on the block, so the housing supplies (1 - gear_ratio) times
    it. The piston damper acts between block and piston unit, inside the engine. The
    frame feels the opposite of these columns.

    Parameters
    ----------
    model : MbsModel
        The system the states belong to.
    q, v : ndarray
        ODE2 coordinates and velocities, shape (n, n_ode2).
    rx : dict of str to ndarray
        The :data:`rotcyl.loads.REACTION_COLUMNS` of the same states.

    Returns
    -------
    dict of str to ndarray
        ``shaking_force_x``, ``shaking_force_z`` [N] and ``shaking_moment`` [N m].
    """
    cfg, n = model.config, model.ode2
    damp, load = cfg.damping, cfg.load
    ib, ic = n["block"], n["crank"]
    frame_torque = (
        load.block_drive_torque
        - load.output1_torque
        - load.output2_torque
        - damp.block * v[:, ib[2]]
        - damp.crank * v[:, ic[2]]
        - damp.output * (v[:, n["out1"][0]] + v[:, n["out2"][0]])
        + (1.0 - cfg.transmission.gear_ratio) * rx["torque_out1_shaft"]
    )
    moment = (
        q[:, ib[0]] * rx["force_O_z"]
        - q[:, ib[1]] * rx["force_O_x"]
        + q[:, ic[0]] * rx["force_E_z"]
        - q[:, ic[1]] * rx["force_E_x"]
        + frame_torque
    )
    return {
        "shaking_force_x": rx["force_O_x"] + rx["force_E_x"],
        "shaking_force_z": rx["force_O_z"] + rx["force_E_z"],
        "shaking_moment": moment,
    }


def reactions(model: MbsModel, q: np.ndarray, lam: np.ndarray) -> dict[str, np.ndarray]:
    """Joint reactions from the Lagrange multipliers (conventions: module docstring).

    The signs follow Exudyn's constraint equations: ``RevoluteJoint2D`` with markers
    [m0, m1] applies -lambda to the body of m1; ``PrismaticJoint2D`` with normal n1 on
    body 1 applies -lambda_0 n1 to body 1 at the origin of m0 (here O) plus the couple
    lambda_1 (times d/dtheta_1 of its angle equation); ``CoordinateConstraint`` applies
    -lambda dC/dq to each coordinate.

    Parameters
    ----------
    model : MbsModel
        The system the states belong to.
    q : ndarray
        ODE2 coordinates, shape (n, n_ode2).
    lam : ndarray
        Lagrange multipliers, shape (n, n_ae).

    Returns
    -------
    dict of str to ndarray
        The :data:`rotcyl.loads.REACTION_COLUMNS` [N, N m].
    """
    ae, n = model.ae, model.ode2
    phi = q[:, n["block"][2]]
    w = np.stack([-np.sin(phi), np.cos(phi)], axis=1)
    origin = q[:, n["block"][:2]]
    s, _ = slide_rate(model, q, np.zeros_like(q))
    a_coord = np.sum((q[:, n["stone"][:2]] - origin) * w, axis=1)  # B = a w
    l_o, l_ez = lam[:, ae["bearing_O"]], lam[:, ae["bearing_E_z"][0]]
    l_a, l_b = lam[:, ae["pin_A"]], lam[:, ae["pin_B"]]
    l_gp, l_gs = lam[:, ae["guide_piston"]], lam[:, ae["guide_stone"]]
    return {
        "force_O_x": -l_o[:, 0],
        "force_O_z": -l_o[:, 1],
        "force_E_x": np.zeros_like(l_ez),
        "force_E_z": -l_ez,
        "force_pinA_x": -l_a[:, 0],
        "force_pinA_z": -l_a[:, 1],
        "force_pinB_x": -l_b[:, 0],
        "force_pinB_z": -l_b[:, 1],
        # Exudyn's piston-guide force -l0 w acts on the line through O; moved to A it
        # leaves the couple l1 + s l0
        "guide_piston_normal": -l_gp[:, 0],
        "guide_piston_moment": l_gp[:, 1] + s * l_gp[:, 0],
        "guide_stone_normal": -l_gs[:, 0],
        "guide_stone_moment": -l_gs[:, 1] - a_coord * l_gs[:, 0],
        "torque_out1_shaft": lam[:, ae["gearbox"][0]],
        "torque_out2_shaft": lam[:, ae["coupling_out2"][0]],
    }


def constraint_violation(model: MbsModel, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Position-level constraint violations of recorded states.

    Evaluates every joint equation from the coordinates, independently of Exudyn,
    including the removed x equation of the bearing at E (which must hold implicitly).

    Parameters
    ----------
    model : MbsModel
        The system the states belong to.
    q : ndarray
        ODE2 coordinates, shape (n, n_ode2).

    Returns
    -------
    length : ndarray
        Euclidean norm of the length-type violations per sample [m].
    angle : ndarray
        Largest angle-type violation per sample (guide locks, gearbox, output 2) [rad].
    """
    cfg = model.config
    r, e, ig = (
        cfg.geometry.crank_radius,
        cfg.geometry.piston_com_offset,
        cfg.transmission.gear_ratio,
    )
    n = model.ode2

    def frame(angle: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        return (
            np.stack([np.cos(angle), np.sin(angle)], axis=1),
            np.stack([-np.sin(angle), np.cos(angle)], axis=1),
        )

    origin = q[:, n["block"][:2]]
    th_b, th_p, th_s, th_c = (q[:, n[k][2]] for k in ("block", "piston", "stone", "crank"))
    u, w = frame(th_b)
    up, wp = frame(th_p)
    us, _ = frame(th_s)
    uc, _ = frame(th_c)
    centre = q[:, n["crank"][:2]]
    pin_a_piston = q[:, n["piston"][:2]] - e * up
    pin_b_stone = q[:, n["stone"][:2]]
    length = np.column_stack(
        [
            origin,  # bearing O
            centre - np.array([r, 0.0]),  # bearing E, both components
            pin_a_piston - (centre + r * uc),  # pin A
            pin_b_stone - (centre - r * uc),  # pin B
            np.sum((pin_a_piston - origin) * wp, axis=1),  # piston guide
            np.sum((pin_b_stone - origin) * us, axis=1),  # stone groove
        ]
    )
    angle = np.column_stack(
        [
            np.sum(u * wp, axis=1),  # piston turns with the block
            np.sum(w * us, axis=1),  # stone turns with the block
            q[:, n["out1"][0]] - ig * th_b,
            q[:, n["out2"][0]] - th_b,
        ]
    )
    return np.linalg.norm(length, axis=1), np.max(np.abs(angle), axis=1)
