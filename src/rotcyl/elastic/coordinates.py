"""The elastic model's generalised coordinates and how the paper's symbols map onto them.

Kept free of sympy, so that ``rotcyl derive --model elastic`` on a warm cache, the
simulation and the README all quote one table.
"""

from __future__ import annotations

from collections.abc import Sequence

from rotcyl.config.parameters import SPRINGS

#: (coordinate, column, unit, meaning, paper symbol), in the order of q.
COORDINATES: tuple[tuple[str, str, str, str, str], ...] = (
    ("phi", "phi_block", "rad", "block angle (plate, cylinders, distributor) about O", "phi1"),
    (
        "theta1",
        "theta_out1",
        "rad",
        "output-1 shaft angle, behind the gearbox (output at i_g phi) and spring k2; "
        "present when stiffness.output1_shaft is finite",
        "phi2",
    ),
    (
        "theta2",
        "theta_out2",
        "rad",
        "output-2 shaft angle, behind spring k3 on the block shaft; "
        "present when stiffness.output2_shaft is finite",
        "phi3",
    ),
    (
        "x",
        "piston_s",
        "m",
        "stroke coordinate of the piston unit along u, tied to the rod stone at "
        "s = 2 r cos(phi) by spring k1; present when stiffness.rod is finite",
        "x1",
    ),
)

#: Paper symbol -> what it is in rotcyl's elastic model. The paper's Fig. 7, which numbers
#: the bodies, is not in the text we have; where it does not pin a symbol, the
#: assignment is ours.
PAPER_MAPPING: tuple[tuple[str, str], ...] = (
    ("phi1", "phi, block angle (the paper's shaft 1, the 'mutual shaft')"),
    ("phi2", "theta1, output-1 shaft angle behind the gearbox (ratio i_g) and k2"),
    ("phi3", "theta2, output-2 shaft angle behind k3"),
    ("phi4", "crank angle = 2 phi: rigid through the Tusi kinematics (phi_crank column)"),
    ("x1", "x, stroke coordinate of the piston unit (piston_s column)"),
    ("m1", "mass.piston_mass (m_p), on x"),
    ("I1", "mass.block_inertia (I_b), on phi"),
    ("I2", "mass.output1_inertia (I_o1), on theta1"),
    ("I3", "mass.output2_inertia (I_o2), on theta2"),
    ("I4", "mass.crank_inertia (I_c), on 2 phi"),
    ("I5", "mass.piston_inertia (I_p), piston unit turning with phi"),
    ("I6", "mass.aux_stone_inertia (I_s), auxiliary stone turning with phi"),
    ("k1", "stiffness.rod (k_1): V = 1/2 k1 (x - 2 r cos phi)^2"),
    ("k2", "stiffness.output1_shaft (k_2): V = 1/2 k2 (theta1 - i_g phi)^2"),
    ("k3", "stiffness.output2_shaft (k_3): V = 1/2 k3 (theta2 - phi)^2"),
    ("b1", "damping.piston (b_p), on x'"),
    ("b2..b4", "damping.block, damping.crank, damping.output (on phi', 2 phi', theta')"),
    ("(none)", "damping.rod, damping.output1_shaft, damping.output2_shaft: spring dampers"),
)


def variant_name(variant: Sequence[str]) -> str:
    """Short, file-name-safe name of a variant: e.g. ``o1-o2-rod``, or ``rigid``."""
    short = {"output1_shaft": "o1", "output2_shaft": "o2", "rod": "rod"}
    return "-".join(short[s] for s in SPRINGS if s in variant) or "rigid"
