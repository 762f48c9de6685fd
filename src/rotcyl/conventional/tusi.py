"""Newton-Euler loads of the Tusi engine from its closed-form kinematics and a gas force.

The comparison's view of the rotating-cylinder engine (``rotcyl.kinematics``; u, w the
cylinder and groove axes, A = s u the rod stone, B = a w the auxiliary stone, E the
crank axis). Each body's balance in the ground frame (a x b = a_x b_z - a_z b_x), with
the gas force F on the piston unit along +u (its reaction on the cylinder heads acts on
the block along the cylinder axis, through O, so it has no moment about O)::

    piston unit (m_p, I_p, G_p = A + e u):  P_A + N_p w + F u = m_p (a_Gp - g)
                                            M_p - e u x (P_A + N_p w) = I_p phi''
    auxiliary stone (m_s, I_s, at B):       P_B + N_s u = m_s (a_B - g),   M_s = I_s phi''
    crank (I_c about E, angle 2 phi):       F_E - P_A - P_B = 0
                                            (A - E) x (-P_A) + (B - E) x (-P_B) = 2 I_c phi''
    block (+ both outputs, about O):        F_O - N_p w - N_s u - F u = 0
                                            T_s - A x (N_p w) - M_p - B x (N_s u) - M_s = I phi''

with I = I_b + I_o2 + i_g^2 I_o1. Thirteen unknowns (F_O, F_E, P_A, P_B, N_p, M_p, N_s,
M_s, T_s) and twelve equations: the radial load along OE is statically indeterminate
(``docs/conventions.md``), and one more equation fixes ``force_E_x`` (the *split*):

* ``"mbs"``: force_E_x = 0, the multibody model's choice (its reaction columns);
* ``"axial"``: force_E_x = -2 F cos(phi), the split in which pin A passes the gas force
  along the cylinder axis. Hand solution with massless parts: under ``"mbs"``
  N_p = F sin(2 phi), N_s = -F cos(2 phi); a force_E_x = X adds X sin(phi) to N_p and
  -X cos(phi) to N_s, so X = -2 F cos(phi) gives N_p = 0 and N_s = F: the stone's groove
  then carries the whole gas force. The inertia and weight loads keep the multibody split
  (force_E_x holds the gas term only).

In every split the block's torque must reach it through the guides: -s N_p + a N_s
carries the gas torque Q = -2 r F sin(phi). What no split changes is the lateral load
on the piston unit, (P_A + N_p w) . w = m_p (a_Gp - g) . w: it holds no gas force at all.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.kinematics import body_motions, stroke_coordinate

Split = Literal["mbs", "axial"]

#: The choices of the indeterminate radial load (see the module docstring).
SPLITS: tuple[str, ...] = ("mbs", "axial")

#: Names of the unknowns, in the order of the linear system.
UNKNOWNS: tuple[str, ...] = (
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
    "shaft_torque",
)


@dataclass(frozen=True)
class TusiLoads:
    """Reactions of the Tusi engine at each sample.

    Attributes
    ----------
    reactions : dict of ndarray
        :data:`UNKNOWNS`, named and signed as the multibody model's reaction columns
        (:mod:`rotcyl.mbs.outputs`); ``shaft_torque`` is the torque of the output shafts
        ON the block [N m] (the engine delivers its opposite).
    lateral_piston : ndarray
        Force across the cylinder axis on the piston unit from guide and pin together,
        m_p (a_Gp - g) . w [N]: the same in every split.
    slide_speed_piston, slide_speed_stone : ndarray
        Sliding speeds of the piston unit along u and the stone along w in the block
        [m/s].
    split : str
        The split used.
    """

    reactions: dict[str, FloatArray]
    lateral_piston: FloatArray
    slide_speed_piston: FloatArray
    slide_speed_stone: FloatArray
    split: str


def _cross_coeffs(px: FloatArray, pz: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Coefficients of (Fx, Fz) in p x F = px Fz - pz Fx."""
    return -pz, px


def tusi_loads(
    config: EngineConfig,
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    gas_force: ArrayLike,
    split: Split = "mbs",
) -> TusiLoads:
    """Newton-Euler reactions of the Tusi engine (see the module docstring).

    Parameters
    ----------
    config : EngineConfig
        Geometry, masses, gear ratio and gravity.
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s], acceleration [rad/s^2].
    gas_force : array_like
        Net gas force on the piston unit along +u [N], (p2 - p1) A.
    split : {"mbs", "axial"}
        The choice of the indeterminate radial load.

    Returns
    -------
    TusiLoads

    Raises
    ------
    ValueError
        An unknown ``split``.
    """
    if split not in SPLITS:
        raise ValueError(f"split = {split!r} is invalid: allowed are 'mbs', 'axial'")
    geo, mass = config.geometry, config.mass
    r, e, g = geo.crank_radius, geo.piston_com_offset, config.environment.gravity
    ph, om, al = (
        np.array(v, dtype=float)
        for v in np.broadcast_arrays(
            np.asarray(phi, float), np.asarray(omega, float), np.asarray(alpha, float)
        )
    )
    shape = ph.shape
    ph, om, al = ph.ravel(), om.ravel(), al.ravel()
    f = np.broadcast_to(np.asarray(gas_force, float), shape).ravel().copy()
    mo = body_motions(ph, om, al, r, e)
    c, s = np.cos(ph), np.sin(ph)
    ux, uz, wx, wz = c, s, -s, c
    ax_, az_ = mo["pin_a"].x, mo["pin_a"].z
    bx_, bz_ = mo["pin_b"].x, mo["pin_b"].z
    n = ph.size
    m = np.zeros((n, 13, 13))
    rhs = np.zeros((n, 13))
    # unknown indices
    fox, foz, fex, fez, pax, paz, pbx, pbz, np_, mp_, ns_, ms_, ts_ = range(13)
    mp, ms = mass.piston_mass, mass.aux_stone_mass
    gp = mo["piston"]
    # piston unit, force (x, z)
    m[:, 0, pax], m[:, 0, np_] = 1.0, wx
    m[:, 1, paz], m[:, 1, np_] = 1.0, wz
    rhs[:, 0] = mp * gp.ax - f * ux
    rhs[:, 1] = mp * (gp.az + g) - f * uz
    # piston unit, moment about G_p: M_p + (-e u) x (P_A + N_p w) = I_p alpha
    kx, kz = _cross_coeffs(-e * ux, -e * uz)
    m[:, 2, mp_] = 1.0
    m[:, 2, pax], m[:, 2, paz] = kx, kz
    m[:, 2, np_] = kx * wx + kz * wz
    rhs[:, 2] = mass.piston_inertia * al
    # stone, force and moment
    sb = mo["aux_stone"]
    m[:, 3, pbx], m[:, 3, ns_] = 1.0, ux
    m[:, 4, pbz], m[:, 4, ns_] = 1.0, uz
    rhs[:, 3] = ms * sb.ax
    rhs[:, 4] = ms * (sb.az + g)
    m[:, 5, ms_] = 1.0
    rhs[:, 5] = mass.aux_stone_inertia * al
    # crank: F_E - P_A - P_B = 0; (A - E) x (-P_A) + (B - E) x (-P_B) = 2 I_c alpha
    m[:, 6, fex], m[:, 6, pax], m[:, 6, pbx] = 1.0, -1.0, -1.0
    m[:, 7, fez], m[:, 7, paz], m[:, 7, pbz] = 1.0, -1.0, -1.0
    kx, kz = _cross_coeffs(ax_ - r, az_)
    m[:, 8, pax], m[:, 8, paz] = -kx, -kz
    kx, kz = _cross_coeffs(bx_ - r, bz_)
    m[:, 8, pbx], m[:, 8, pbz] = -kx, -kz
    rhs[:, 8] = 2.0 * mass.crank_inertia * al
    # block: F_O - N_p w - N_s u - F u = 0
    m[:, 9, fox], m[:, 9, np_], m[:, 9, ns_] = 1.0, -wx, -ux
    m[:, 10, foz], m[:, 10, np_], m[:, 10, ns_] = 1.0, -wz, -uz
    rhs[:, 9] = f * ux
    rhs[:, 10] = f * uz
    # block moment: T_s - A x (N_p w) - M_p - B x (N_s u) - M_s = I alpha
    inertia = mass.block_inertia + mass.output2_inertia
    inertia += config.transmission.gear_ratio**2 * mass.output1_inertia
    m[:, 11, ts_] = 1.0
    m[:, 11, np_] = -(ax_ * wz - az_ * wx)
    m[:, 11, ns_] = -(bx_ * uz - bz_ * ux)
    m[:, 11, mp_], m[:, 11, ms_] = -1.0, -1.0
    rhs[:, 11] = inertia * al
    # the split: force_E_x
    m[:, 12, fex] = 1.0
    rhs[:, 12] = 0.0 if split == "mbs" else -2.0 * f * c
    sol = np.linalg.solve(m, rhs[..., None])[..., 0]
    reactions = {name: sol[:, k].reshape(shape) for k, name in enumerate(UNKNOWNS)}
    lateral = mp * ((gp.ax) * wx + (gp.az + g) * wz)
    _, sd, _ = stroke_coordinate(ph, om, al, r)
    ad = -2.0 * r * c * om
    return TusiLoads(
        reactions=reactions,
        lateral_piston=lateral.reshape(shape),
        slide_speed_piston=sd.reshape(shape),
        slide_speed_stone=ad.reshape(shape),
        split=split,
    )
