"""Joint reactions of the slider-crank by Newton-Euler, from its exact kinematics.

Each body's balance, in the ground frame x-z (moments about +y, positive from +x toward
+z; a x b = a_x b_z - a_z b_x), at given crank states theta, theta', theta'' and gas
force F on the piston along +x:

* crank (inertia I_k about O, centre fixed): F_O - K = 0, T_s - C x K = I_k theta'';
* rod (m_r, I_r about G, angle -beta): K - P = m_r (a_G - g), (C - G) x K - (P_pin - G) x P
  = -I_r beta'';
* piston (m_p, on the axis): P + N z_hat + F x_hat = m_p (a_P - g).

Unknowns: F_O (ground on crank at O), K (crank on rod at the crank pin C), P (rod on
piston at the piston pin), N (cylinder wall on piston, along z) and T_s (shaft on crank):
eight equations, eight unknowns, solved per angle. The system is statically determinate:
no split to choose.

With a massless rod it is a two-force member along (cos beta, -sin beta); the piston's
x balance gives its force, and the z balance N = m_p g + (m_p x'' - F) tan(beta): the gas
part is -F tan(beta) (F along +x; the usual |N| = |F| tan(beta)), the rest the piston's
inertia and weight. A rod with mass adds its own terms.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.conventional.kinematics import SliderCrankMotion, motion
from rotcyl.conventional.numeric import SliderCrankParameters


@dataclass(frozen=True)
class SliderCrankLoads:
    """Reactions of the slider-crank at each sample (sign: BY the named part ON the other).

    Attributes
    ----------
    motion : SliderCrankMotion
        The kinematics they were computed at.
    force_O : tuple of ndarray
        Ground ON crank in the main bearing at O, (x, z) [N].
    force_crank_pin : tuple of ndarray
        Crank ON rod at the crank pin, (x, z) [N].
    force_piston_pin : tuple of ndarray
        Rod ON piston at the piston pin, (x, z) [N].
    side_force : ndarray
        Cylinder wall ON piston, along +z [N].
    shaft_torque : ndarray
        Shaft ON crank about +y [N m]; the engine delivers its opposite.
    """

    motion: SliderCrankMotion
    force_O: tuple[FloatArray, FloatArray]
    force_crank_pin: tuple[FloatArray, FloatArray]
    force_piston_pin: tuple[FloatArray, FloatArray]
    side_force: FloatArray
    shaft_torque: FloatArray


def slider_crank_loads(
    params: SliderCrankParameters,
    theta: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    gas_force: ArrayLike,
) -> SliderCrankLoads:
    """Newton-Euler reactions of the slider-crank (see the module docstring).

    Parameters
    ----------
    params : SliderCrankParameters
    theta, omega, alpha : array_like
        Crank angle [rad], speed [rad/s], acceleration [rad/s^2].
    gas_force : array_like
        Gas force on the piston along +x [N].

    Returns
    -------
    SliderCrankLoads
    """
    mo = motion(theta, omega, alpha, params.crank_radius, params.rod_length, params.rod_com)
    shape = mo.theta.shape
    th = mo.theta.ravel()
    n = th.size
    f = np.broadcast_to(np.asarray(gas_force, float), shape).ravel()
    g = params.gravity
    cx, cz = (v.ravel() for v in mo.crank_pin[:2])
    gx, gz, _, _, gax, gaz = (v.ravel() for v in mo.rod_com)
    px = mo.x.ravel()
    pax = mo.x_ddot.ravel()
    mr, mp = params.rod_mass, params.piston_mass
    # unknowns: F_Ox F_Oz K_x K_z P_x P_z N T_s
    a = np.zeros((n, 8, 8))
    b = np.zeros((n, 8))
    a[:, 0, 0], a[:, 0, 2] = 1.0, -1.0
    a[:, 1, 1], a[:, 1, 3] = 1.0, -1.0
    # T_s - (C x K) = I_k alpha
    a[:, 2, 7] = 1.0
    a[:, 2, 2], a[:, 2, 3] = cz, -cx
    b[:, 2] = params.crank_inertia * mo.alpha.ravel()
    # rod: K - P = m_r (a_G - g)
    a[:, 3, 2], a[:, 3, 4] = 1.0, -1.0
    a[:, 4, 3], a[:, 4, 5] = 1.0, -1.0
    b[:, 3] = mr * gax
    b[:, 4] = mr * (gaz + g)
    # rod moment about G: (C - G) x K - (P - G) x P = -I_r beta''
    dcx, dcz = cx - gx, cz - gz
    dpx, dpz = px - gx, -gz
    a[:, 5, 2], a[:, 5, 3] = -dcz, dcx
    a[:, 5, 4], a[:, 5, 5] = dpz, -dpx
    b[:, 5] = -params.rod_inertia * mo.beta_ddot.ravel()
    # piston: P + N z + F x = m_p (a_P - g)
    a[:, 6, 4] = 1.0
    b[:, 6] = mp * pax - f
    a[:, 7, 5], a[:, 7, 6] = 1.0, 1.0
    b[:, 7] = mp * g
    sol = np.linalg.solve(a, b[..., None])[..., 0]
    cols = [sol[:, k].reshape(shape) for k in range(8)]
    return SliderCrankLoads(
        motion=mo,
        force_O=(cols[0], cols[1]),
        force_crank_pin=(cols[2], cols[3]),
        force_piston_pin=(cols[4], cols[5]),
        side_force=cols[6],
        shaft_torque=cols[7],
    )
