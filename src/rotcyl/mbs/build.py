"""Build the Exudyn multibody system of the engine from bodies and joints.

The model is planar. Exudyn's planar items live in its x-y plane and turn about its
z axis; they map one to one onto the project's plane of motion::

    project  (x, z, angle from +x toward +z)   <->   Exudyn  (x, y, angle from +x toward +y)

so Exudyn's y coordinate is the project's z, gravity is (0, -g) and every Exudyn angle
is the project's angle. Nothing else is transformed.

Bodies (ODE2 coordinates in brackets)::

    block        RigidBody2D at O,           angle phi        (x, z, angle)   inertia I_b about O
    piston unit  RigidBody2D at A + e u,     angle phi        (x, z, angle)   m_p, I_p about its COM
    aux stone    RigidBody2D at B,           angle phi        (x, z, angle)   m_s, I_s
    crankshaft   RigidBody2D at E,           angle 2 phi      (x, z, angle)   I_c about E
    output 1     RotationalMass1D,           angle i_g phi    (angle)         I_o1
    output 2     RotationalMass1D,           angle phi        (angle)         I_o2

The block and the crank carry no mass (the configuration gives none): their centres of
mass are fixed, so a mass would only add its weight to the bearing at O or E.

A crank or block unbalance (``mass.crank_unbalance``, ``mass.block_unbalance``) is a point
mass pinned to that body (:mod:`rotcyl.mbs.counterweight`); with both zero none is built.

Joints (constraint equations in brackets, 13 in all, on 14 coordinates)::

    bearing O      RevoluteJoint2D ground-block at O                        (2)
    bearing E      CoordinateConstraint ground-crank, z component only      (1)
    pin A          RevoluteJoint2D crank pin 1 - piston unit at A           (2)
    pin B          RevoluteJoint2D crank pin 2 - aux stone at B             (2)
    guide piston   PrismaticJoint2D block-piston unit along u               (2: normal, rotation)
    guide stone    PrismaticJoint2D block-aux stone along w                 (2: normal, rotation)
    gearbox        CoordinateConstraint  theta_1 = i_g phi                  (1)
    output 2       CoordinateConstraint  theta_2 = phi                      (1)

The redundant constraint
------------------------
Counted in the plane, the four mechanism bodies (12 coordinates) carry 12 constraint
equations, yet the Tusi couple moves with one degree of freedom: one equation is
implied by the others, and the full Jacobian has rank 11 at every angle. A solver
needs a full-rank set, so exactly one equation is left out: **the x component (the
component along OE) of the crank bearing at E**. Why this one:

* The kept equations (two pins, two perpendicular grooves through O, rigid crank) give
  A = s u, B = a w and A - B = 2r e(psi), hence |C| = |A + B| / 2 = r for the crank
  centre C. With the kept bearing component C_z = 0 this forces C = (r, 0): the left-out
  equation C_x = r follows. Its gradient, C / r, is along OE, transverse to C_z = 0, so
  the implication is regular at every angle and the remaining 13 equations have full
  rank everywhere (verified with Exudyn's DOF/redundancy analysis, see
  :func:`rotcyl.mbs.analysis.constraint_analysis`).
* The alternatives fail (same analysis, see ``tests/mbs/test_mbs.py``):

  - leaving out the z component of the bearing at E instead: the kept C_x = r and the
    implied |C| = r have parallel gradients (both along OE), so C_z = 0 follows only
    to second order (C_z^2 = 0). The Jacobian is rank-deficient at every angle
    (Exudyn: 2 DOF, 1 redundant constraint, everywhere);
  - leaving out the normal equation of one groove (keeping its rotation lock): the
    other pin then follows from its own groove line through O meeting the crank circle
    through O. Where that line is tangent to the circle, the pin sits on O and the two
    intersections merge (the psi = pi branch of the loop): the Jacobian is singular at
    phi = pi/2, 3 pi/2 without the stone's groove (pin A at O) and at phi = 0, pi
    without the piston's guide (pin B at O).

Consequence: the x component of the bearing force at E is zero by construction. It is
the one internal reaction that rigid-body mechanics leaves undetermined (a pre-load
squeezing the loop along OE, balanced by the pins and the block bearing at O); the
multibody model resolves it by setting it to zero, and every other reaction follows
from that choice.

Dampers and loads: coordinate spring-dampers (zero stiffness) on the block, crank and
output-shaft angles; a coordinate damper on the relative translation of the piston
unit's pin A along the block's u axis (force -b_p ds/dt on the piston unit, reaction on
the block); gravity as a mass-proportional load on the piston unit and the aux stone;
constant coordinate loads for the drive torque (+phi, on the block) and the output
torques (-phi, on each output shaft).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import exudyn
import numpy as np
from exudyn import itemInterface as eii

from rotcyl import kinematics
from rotcyl.mbs.counterweight import COUNTERWEIGHTS, add_counterweight, counterweight

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig

#: Names of the rigid 2D bodies, in the order their nodes are created.
RIGID_BODIES: tuple[str, ...] = ("block", "piston", "stone", "crank")
#: Names of the 1D rotational output shafts.
SHAFTS: tuple[str, ...] = ("out1", "out2")


@dataclass
class MbsModel:
    """An assembled Exudyn system of the engine and the indices of its items.

    Attributes
    ----------
    system_container : exudyn.SystemContainer
        Owner of ``mbs``; keep it alive as long as ``mbs`` is used.
    mbs : exudyn.MainSystem
        The assembled multibody system.
    config : EngineConfig
        The configuration it was built from.
    phi0, omega0 : float
        Block angle [rad] and speed [rad/s] of the initial state.
    nodes : dict of str to int
        Node index of each body (``block``, ``piston``, ``stone``, ``crank``, ``out1``,
        ``out2``).
    bodies : dict of str to int
        Object index of each body.
    joints : dict of str to int
        Object index of each constraint (``bearing_O``, ``bearing_E_z``, ``pin_A``,
        ``pin_B``, ``guide_piston``, ``guide_stone``, ``gearbox``, ``coupling_out2``).
    ode2 : dict of str to ndarray
        Indices of each node's coordinates in the system ODE2 vector.
    ae : dict of str to ndarray
        Indices of each joint's Lagrange multipliers in the system AE vector.
    """

    system_container: exudyn.SystemContainer
    mbs: exudyn.MainSystem
    config: EngineConfig
    phi0: float
    omega0: float
    nodes: dict[str, int] = field(default_factory=dict)
    bodies: dict[str, int] = field(default_factory=dict)
    joints: dict[str, int] = field(default_factory=dict)
    ode2: dict[str, np.ndarray] = field(default_factory=dict)
    ae: dict[str, np.ndarray] = field(default_factory=dict)


def initial_placement(
    config: EngineConfig, phi: float, omega: float
) -> dict[str, tuple[np.ndarray, np.ndarray]]:
    """Consistent coordinates and velocities of every body at one block state.

    Uses the closed-form loop closure (``rotcyl.kinematics``) only to place the bodies;
    the dynamics are the multibody system's own.

    Parameters
    ----------
    config : EngineConfig
        Engine configuration.
    phi : float
        Block angle [rad].
    omega : float
        Block speed [rad/s].

    Returns
    -------
    dict of str to (ndarray, ndarray)
        For each body, its node coordinates and velocities: (x [m], z [m], angle [rad])
        and their rates for the rigid bodies, (angle,) and (rate,) for the shafts.
    """
    r = config.geometry.crank_radius
    e = config.geometry.piston_com_offset
    ig = config.transmission.gear_ratio
    piston = kinematics.piston_com(phi, omega, 0.0, r, e)
    stone = kinematics.aux_stone_com(phi, omega, 0.0, r)
    rot = kinematics.body_rotations(phi, omega, 0.0, ig)

    def rigid(x: float, z: float, vx: float, vz: float, body: str) -> tuple[np.ndarray, np.ndarray]:
        angle = float(rot[body].angle)
        rate = float(rot[body].rate)
        return np.array([x, z, angle], dtype=float), np.array([vx, vz, rate], dtype=float)

    return {
        "block": rigid(0.0, 0.0, 0.0, 0.0, "block"),
        "piston": rigid(
            float(piston.x), float(piston.z), float(piston.vx), float(piston.vz), "piston"
        ),
        "stone": rigid(
            float(stone.x), float(stone.z), float(stone.vx), float(stone.vz), "aux_stone"
        ),
        "crank": rigid(r, 0.0, 0.0, 0.0, "crank"),
        "out1": (np.array([float(rot["output1"].angle)]), np.array([float(rot["output1"].rate)])),
        "out2": (np.array([float(rot["output2"].angle)]), np.array([float(rot["output2"].rate)])),
    }


def build_mbs(
    config: EngineConfig, *, phi0: float | None = None, omega0: float | None = None
) -> MbsModel:
    """Build and assemble the Exudyn system of the engine.

    Parameters
    ----------
    config : EngineConfig
        Engine configuration (geometry, masses, transmission, damping, gravity, loads).
    phi0 : float, optional
        Initial block angle [rad]; default ``config.initial.phi_block``.
    omega0 : float, optional
        Initial block speed [rad/s]; default ``config.initial.omega_block``.

    Returns
    -------
    MbsModel
        The assembled system with the indices of its nodes, bodies and joints.

    Notes
    -----
    All node reference coordinates are zero and the placement goes into the initial
    coordinates, so every coordinate (and every coordinate marker) is an absolute
    position [m] or angle [rad].
    """
    phi = float(config.initial.phi_block if phi0 is None else phi0)
    omega = float(config.initial.omega_block if omega0 is None else omega0)
    geo, mass = config.geometry, config.mass
    r, e = geo.crank_radius, geo.piston_com_offset
    ig = config.transmission.gear_ratio
    damp, load = config.damping, config.load
    g = config.environment.gravity

    sc = exudyn.SystemContainer()
    mbs = sc.AddSystem()
    model = MbsModel(sc, mbs, config, phi, omega)
    place = initial_placement(config, phi, omega)

    ground = mbs.AddObject(eii.ObjectGround())
    ground_node = mbs.AddNode(eii.NodePointGround())
    m_ground_coord = mbs.AddMarker(eii.MarkerNodeCoordinate(nodeNumber=ground_node, coordinate=0))
    m_ground_o = mbs.AddMarker(
        eii.MarkerBodyPosition(bodyNumber=ground, localPosition=[0.0, 0.0, 0.0])
    )

    rigid_data = {
        # name: (mass [kg], inertia about the node [kg m^2])
        "block": (0.0, mass.block_inertia),
        "piston": (mass.piston_mass, mass.piston_inertia),
        "stone": (mass.aux_stone_mass, mass.aux_stone_inertia),
        "crank": (0.0, mass.crank_inertia),
    }
    for body in COUNTERWEIGHTS:
        weight = counterweight(config, body)
        if weight is not None:  # the counterweight carries m_w d^2 of the body's inertia
            rigid_data[body] = (0.0, rigid_data[body][1] - weight[0] * weight[1] ** 2)
    for name in RIGID_BODIES:
        q0, v0 = place[name]
        node = mbs.AddNode(
            eii.NodeRigidBody2D(
                name=name,
                referenceCoordinates=[0.0, 0.0, 0.0],
                initialCoordinates=list(q0),
                initialVelocities=list(v0),
            )
        )
        m, inertia = rigid_data[name]
        model.nodes[name] = int(node)
        model.bodies[name] = int(
            mbs.AddObject(
                eii.ObjectRigidBody2D(name=name, mass=m, inertia=inertia, nodeNumber=node)
            )
        )
    inertia_shaft = {"out1": mass.output1_inertia, "out2": mass.output2_inertia}
    for name in SHAFTS:
        q0, v0 = place[name]
        node = mbs.AddNode(
            eii.Node1D(
                name=name,
                referenceCoordinates=[0.0],
                initialCoordinates=list(q0),
                initialVelocities=list(v0),
            )
        )
        model.nodes[name] = int(node)
        model.bodies[name] = int(
            mbs.AddObject(
                eii.ObjectRotationalMass1D(name=name, inertia=inertia_shaft[name], nodeNumber=node)
            )
        )

    def body_marker(name: str, local: tuple[float, float]) -> int:
        return int(
            mbs.AddMarker(
                eii.MarkerBodyRigid(
                    bodyNumber=model.bodies[name], localPosition=[local[0], local[1], 0.0]
                )
            )
        )

    def coord_marker(name: str, coordinate: int) -> int:
        return int(
            mbs.AddMarker(
                eii.MarkerNodeCoordinate(nodeNumber=model.nodes[name], coordinate=coordinate)
            )
        )

    m_block_o = body_marker("block", (0.0, 0.0))
    m_piston_a = body_marker("piston", (-e, 0.0))  # pin A, on the piston unit's u axis
    m_stone_b = body_marker("stone", (0.0, 0.0))
    m_crank_1 = body_marker("crank", (r, 0.0))  # crank pin 1 (at A)
    m_crank_2 = body_marker("crank", (-r, 0.0))  # crank pin 2 (at B)
    m_block_angle = coord_marker("block", 2)
    m_crank_z = coord_marker("crank", 1)
    m_crank_angle = coord_marker("crank", 2)
    m_out1 = coord_marker("out1", 0)
    m_out2 = coord_marker("out2", 0)

    joints = model.joints
    joints["bearing_O"] = int(
        mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[m_ground_o, m_block_o]))
    )
    # crank bearing: z component only; the x component is the removed redundant constraint
    joints["bearing_E_z"] = int(
        mbs.AddObject(eii.ObjectConnectorCoordinate(markerNumbers=[m_ground_coord, m_crank_z]))
    )
    joints["pin_A"] = int(
        mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[m_crank_1, m_piston_a]))
    )
    joints["pin_B"] = int(
        mbs.AddObject(eii.ObjectJointRevolute2D(markerNumbers=[m_crank_2, m_stone_b]))
    )
    joints["guide_piston"] = int(
        mbs.AddObject(
            eii.ObjectJointPrismatic2D(
                markerNumbers=[m_block_o, m_piston_a],
                axisMarker0=[1.0, 0.0, 0.0],  # u in the block frame
                normalMarker1=[0.0, 1.0, 0.0],  # w in the piston-unit frame
                constrainRotation=True,
            )
        )
    )
    joints["guide_stone"] = int(
        mbs.AddObject(
            eii.ObjectJointPrismatic2D(
                markerNumbers=[m_block_o, m_stone_b],
                axisMarker0=[0.0, 1.0, 0.0],  # w in the block frame
                normalMarker1=[1.0, 0.0, 0.0],  # u in the stone frame
                constrainRotation=True,
            )
        )
    )
    # gearbox: factor1 * phi - theta_1 = 0; output 2 on the block shaft: phi - theta_2 = 0
    joints["gearbox"] = int(
        mbs.AddObject(
            eii.ObjectConnectorCoordinate(markerNumbers=[m_out1, m_block_angle], factor1=ig)
        )
    )
    joints["coupling_out2"] = int(
        mbs.AddObject(eii.ObjectConnectorCoordinate(markerNumbers=[m_out2, m_block_angle]))
    )

    # viscous dampers (zero stiffness)
    for marker, b in (
        (m_block_angle, damp.block),
        (m_crank_angle, damp.crank),
        (m_out1, damp.output),
        (m_out2, damp.output),
    ):
        if b > 0.0:
            mbs.AddObject(
                eii.ObjectConnectorCoordinateSpringDamper(
                    markerNumbers=[m_ground_coord, marker], stiffness=0.0, damping=b
                )
            )
    if damp.piston > 0.0:
        m_slide = mbs.AddMarker(
            eii.MarkerBodiesRelativeTranslationCoordinate(
                bodyNumbers=[model.bodies["block"], model.bodies["piston"]],
                localPosition0=[0.0, 0.0, 0.0],
                localPosition1=[-e, 0.0, 0.0],
                axis0=[1.0, 0.0, 0.0],
            )
        )
        mbs.AddObject(
            eii.ObjectConnectorCoordinateSpringDamper(
                markerNumbers=[m_ground_coord, m_slide], stiffness=0.0, damping=damp.piston
            )
        )

    for body in COUNTERWEIGHTS:
        add_counterweight(model, body_marker, body, place[body])

    # gravity on the bodies with mass
    for name in ("piston", "stone"):
        m_mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=model.bodies[name]))
        mbs.AddLoad(eii.LoadMassProportional(markerNumber=m_mass, loadVector=[0.0, -g, 0.0]))
    # constant torques
    for marker, torque in (
        (m_block_angle, load.block_drive_torque),
        (m_out1, -load.output1_torque),
        (m_out2, -load.output2_torque),
    ):
        if torque != 0.0:
            mbs.AddLoad(eii.LoadCoordinate(markerNumber=marker, load=torque))

    mbs.Assemble()
    for name, node in model.nodes.items():
        model.ode2[name] = np.asarray(mbs.systemData.GetNodeLTGODE2(node), dtype=int)
    for name, obj in joints.items():
        model.ae[name] = np.asarray(mbs.systemData.GetObjectLTGAE(obj), dtype=int)
    return model
