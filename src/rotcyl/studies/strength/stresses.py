"""Loads and stresses of each part over the revolution, from the reaction columns.

Load paths (frames and signs of ``docs/conventions.md``: u = (cos phi, sin phi) along the
cylinders, w = (-sin phi, cos phi), e2 = (cos 2phi, sin 2phi) along the crank toward pin
A, moments about +y positive from +x toward +z):

**Rod.** The piston unit is the rod stone at pin A with a rod half on each side, each
ending in its piston at +-rod_length/2 (half 1 toward cylinder 1, +u). A point at d along
u from A moves with the block: its inertial load per unit mass (acceleration minus
gravity) is q_u = s'' - (s + d) phi'^2 + g sin(phi) along u and
q_w = 2 s' phi' + (s + d) phi'' + g cos(phi) across it (s = 2 r cos phi). The tension of
each half at its root (the stone's face, d = +-stone_length/2) follows from the free body
of the half beyond it::

    T1 = F_g1 + f/2 - sum_half1 m q_u        F_g1 = -(p1 - p_a) A
    T2 = sum_half2 m q_u - F_g2 - f/2         F_g2 = +(p2 - p_a) A

with f the other axial forces on the pistons (seals, damper, guide friction), shared
alike: f = M q_u(0) - F_A.u - F_g1 - F_g2 from the pin-A reaction. The stone's own
balance, m_stone q_u(0) = F_A.u + T1 - T2, closes the load path (tested). The bending
moment at the root is that of the half's lateral inertia (a cantilever from the stone)
when the rod stone carries the unit's guide load in its groove (``piston_guide =
"stone"``); with ``"pistons"`` the cylinders carry it as two forces at the pistons,
F_1,2 = N_p/2 +- M_p/rod_length (``guide_piston_normal``, ``guide_piston_moment``), and
their moment about the root is subtracted. The pistons' and rod's masses are those of
:func:`rotcyl.config_parts.part_masses`, scaled to ``mass.piston_mass`` (the mass the
reactions were computed with).

**Pins.** Each pin is a cantilever from the crank web loaded by its stone, -F_A (-F_B), at
the middle of its overhang: the bending moment at the root is |F| overhang/2, turning
relative to the pin (the crank frame), so every surface point is cycled; the points are
72 around the section (5 degrees: the worst amplitude to 0.1 %). Transverse shear 4F/(3A)
at the neutral axis is checked statically.

**Crank.** Each web arm, from the shaft's surface to its pin (lever r - shaft/2), of
rectangular section width x thickness, carries its pin's load at the height a =
thickness/2 + overhang/2 above its mid-plane: the in-plane component f_perp bends it in
plane (lever f_perp) and twists it (a f_perp); the component along the arm f_par pulls
it (f_par / A) and bends it out of plane (a f_par). The corners see both bendings and the
pull; the twist's shear (Roark) is added at them (conservative). The shaft at the centre
of bearing E carries F_A + F_B at the lever crank_shaft_overhang + a (bending, turning
with the crank) and the moment of the pin forces about E, r e2 x (F_B - F_A) (torsion).

**Stones.** Each stone's groove load (normal N and couple M: ``guide_piston_*`` for the
rod stone, ``guide_stone_*`` for the auxiliary one) is two end contacts of the stone's
crowned flank, F = N/2 +- M/stone_length, each a Hertz line contact over the stone's
thickness (:mod:`.contact`).

**Bearings.** |F_O| (block bearing, turning at phi') and |F_E| (crank bearing, at 2 phi').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rotcyl import kinematics
from rotcyl.arrays import FloatArray
from rotcyl.config.parts import PartMasses, Parts
from rotcyl.studies.strength.revolution import Revolution

#: Points around a round section (every 5 degrees).
ROUND_POINTS = 72


@dataclass(frozen=True)
class RodLoads:
    """Each rod half's root loads over the revolution, shape (2, samples): half 1 then 2.

    Attributes
    ----------
    tension : ndarray
        Axial force at the root, tension > 0 [N].
    moment : ndarray
        Bending moment at the root (BY the stone ON the half) [N m].
    other_axial : ndarray
        f, the axial forces on the pistons other than the gas, both together [N].
    guide : ndarray or None
        The cylinders' forces on the pistons along w (``piston_guide = "pistons"``) [N].
    """

    tension: FloatArray
    moment: FloatArray
    other_axial: FloatArray
    guide: FloatArray | None


def _uw(phi: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    c, s = np.cos(phi), np.sin(phi)
    return c, s, -s, c


def rod_loads(rev: Revolution, parts: Parts, masses: PartMasses) -> RodLoads:
    """The root loads of both rod halves (module docstring)."""
    config = rev.config
    phi = rev.phi
    omega = np.full_like(phi, rev.speed)
    alpha = np.zeros_like(phi)
    r, g = config.geometry.crank_radius, config.environment.gravity
    s, sd, sdd = kinematics.stroke_coordinate(phi, omega, alpha, r)
    ux, uz, _, _ = _uw(phi)
    scale = config.mass.piston_mass / masses.unit_mass
    m_p, m_stone = scale * masses.piston, scale * masses.stone
    length = parts.rod_segment()
    mu = scale * masses.rod / (2.0 * length)
    root = 0.5 * (parts.stone_length or 0.0)
    arm = masses.arm

    def q_u(d: float) -> FloatArray:
        return sdd - (s + d) * omega**2 + g * np.sin(phi)

    q0 = 2.0 * sd * omega + s * alpha + g * np.cos(phi)  # q_w = q0 + alpha d
    area = np.pi * config.geometry.bore**2 / 4.0
    if rev.supply_pressure is not None and "p1" in rev.columns:
        p_a = config.require_pneumatics("strength()").ambient_pressure
        gas1 = -(rev.columns["p1"] - p_a) * area
        gas2 = (rev.columns["p2"] - p_a) * area
    else:
        gas1 = gas2 = np.zeros_like(phi)
    total = m_p * 2.0 + mu * 2.0 * length + m_stone
    f_a_u = rev.columns["force_pinA_x"] * ux + rev.columns["force_pinA_z"] * uz
    other = total * q_u(0.0) - f_a_u - gas1 - gas2
    guide = None
    if parts.piston_guide == "pistons":
        n_p, m_g = rev.columns["guide_piston_normal"], rev.columns["guide_piston_moment"]
        guide = np.stack([0.5 * n_p + m_g / (2.0 * arm), 0.5 * n_p - m_g / (2.0 * arm)])
    tension, moment = [], []
    for k, h in enumerate((1.0, -1.0)):
        centre = h * (root + 0.5 * length)
        inertia_u = m_p * q_u(h * arm) + mu * length * q_u(centre)
        if h > 0:
            tension.append(gas1 + 0.5 * other - inertia_u)
        else:
            tension.append(inertia_u - gas2 - 0.5 * other)
        d_r = h * root
        lo, hi = sorted((d_r, h * (root + length)))

        def prim(d: float, d_r: float = d_r) -> FloatArray:
            return mu * (q0 * (d - d_r) ** 2 / 2.0 + alpha * (d**3 / 3.0 - d_r * d**2 / 2.0))

        m = m_p * (h * arm - d_r) * (q0 + alpha * h * arm) + (prim(hi) - prim(lo))
        m = m + scale * masses.piston_own_inertia * alpha
        if guide is not None:
            m = m - (h * arm - d_r) * guide[k]
        moment.append(m)
    return RodLoads(np.stack(tension), np.stack(moment), other, guide)


def crank_frame(fx: FloatArray, fz: FloatArray, phi: FloatArray) -> tuple[FloatArray, FloatArray]:
    """A force's components along e2 and e2_perp = (-sin 2phi, cos 2phi) [N]."""
    c2, s2 = np.cos(2.0 * phi), np.sin(2.0 * phi)
    return fx * c2 + fz * s2, -fx * s2 + fz * c2


def pin_load(rev: Revolution, pin: str) -> tuple[FloatArray, FloatArray]:
    """The stone's load ON the crank pin ``pin`` ("A" or "B") in the crank frame [N]."""
    fx, fz = rev.columns[f"force_pin{pin}_x"], rev.columns[f"force_pin{pin}_z"]
    return crank_frame(-fx, -fz, rev.phi)


def round_bending(
    moment_par: FloatArray, moment_perp: FloatArray, section_modulus: float
) -> FloatArray:
    """Bending stress at :data:`ROUND_POINTS` surface points of a round section [Pa],
    shape (points, samples), for a bending moment given by the force components it comes
    from (times their lever): sigma(theta) = -(M_par cos theta + M_perp sin theta) / Z."""
    theta = np.linspace(0.0, 2.0 * np.pi, ROUND_POINTS, endpoint=False)[:, None]
    return -(moment_par * np.cos(theta) + moment_perp * np.sin(theta)) / section_modulus


def load_height(parts: Parts) -> float:
    """The pins' load line above the web's mid-plane [m]: thickness/2 + overhang/2."""
    return 0.5 * (parts.crank_web_thickness or 0.0) + 0.5 * (parts.pin_overhang or 0.0)


@dataclass(frozen=True)
class ArmLoads:
    """A crank web arm's loads at its root over the revolution.

    Attributes
    ----------
    pull : ndarray
        Force along the arm, outward > 0 [N].
    in_plane, out_of_plane : ndarray
        Bending moments in and out of the crank's plane [N m].
    torque : ndarray
        Twist of the arm [N m].
    """

    pull: FloatArray
    in_plane: FloatArray
    out_of_plane: FloatArray
    torque: FloatArray


def arm_loads(rev: Revolution, parts: Parts, pin: str) -> ArmLoads:
    """The root loads of the web arm to pin ``pin`` (module docstring)."""
    f_par, f_perp = pin_load(rev, pin)
    sign = 1.0 if pin == "A" else -1.0  # arm B points along -e2 (its perp -e2_perp)
    f_par, f_perp = sign * f_par, sign * f_perp
    r = rev.config.geometry.crank_radius
    lever = max(r - 0.5 * (parts.crank_shaft_diameter or 0.0), 0.0)
    height = load_height(parts)
    return ArmLoads(f_par, lever * f_perp, height * f_par, height * f_perp)


def shaft_loads(rev: Revolution, parts: Parts) -> tuple[FloatArray, FloatArray, FloatArray]:
    """The crank shaft at bearing E: the bending moment's force components in the crank
    frame times their lever (par, perp) [N m] and the torque [N m]."""
    a_par, a_perp = pin_load(rev, "A")
    b_par, b_perp = pin_load(rev, "B")
    lever = (parts.crank_shaft_overhang or 0.0) + load_height(parts)
    r = rev.config.geometry.crank_radius
    # moment about E of the pin loads on the crank: r e2 x (-F_A) + (-r e2) x (-F_B)
    torque = r * (a_perp - b_perp)
    return lever * (a_par + b_par), lever * (a_perp + b_perp), torque


def stone_end_loads(rev: Revolution, stone: str, length: float) -> FloatArray:
    """The two end contacts' forces N/2 +- M/length of ``stone`` ("rod" or "aux") [N],
    shape (2, samples) (signed: the sign says which flank)."""
    key = "piston" if stone == "rod" else "stone"
    n, m = rev.columns[f"guide_{key}_normal"], rev.columns[f"guide_{key}_moment"]
    return np.stack([0.5 * n + m / length, 0.5 * n - m / length])


def bearing_load(rev: Revolution, joint: str) -> FloatArray:
    """|F_O| or |F_E| over the revolution [N]."""
    return np.hypot(rev.columns[f"force_{joint}_x"], rev.columns[f"force_{joint}_z"])


def bearing_speed(joint: str, speed: float) -> float:
    """The relative speed of the bearing at ``joint`` [rad/s]: phi' at O, 2 phi' at E."""
    return speed if joint == "O" else 2.0 * speed
