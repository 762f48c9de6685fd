"""The statically indeterminate radial load, decided by the force method.

Rigid-body mechanics leaves one reaction of the loop ground - O - block - guides -
sliders - pins - crank - E - ground undetermined (:mod:`rotcyl.loads.newton_euler`); it
is taken as X = ``force_E_x``. Every joint force is affine in it, F_i = F_i0 + X F_i1, with
F_i0 the reactions of the split X = 0 and F_i1 the self-stress state of a unit X. Treating
each joint as a linear spring of stiffness k_i, the complementary energy
U*(X) = sum_i |F_i|^2 / (2 k_i) is least (Menabrea / Castigliano: the loop's gap closes) at::

    X = - sum_i F_i0 . F_i1 / k_i  /  sum_i |F_i1|^2 / k_i

Joints and force components that enter (``[bearings]``):

=====================  ==================================  ==========================
joint                  components                          stiffness
=====================  ==================================  ==========================
bearing O              ``force_O_x``, ``force_O_z``        ``block_radial_stiffness``
bearing E              ``force_E_x``, ``force_E_z``        ``crank_radial_stiffness``
pin A, pin B           ``force_pinA_*``, ``force_pinB_*``  ``pin_stiffness``
piston guide, groove   ``guide_piston_normal``,            ``guide_stiffness``
                       ``guide_stone_normal``
=====================  ==================================  ==========================

The guide couples and the shaft torques carry no part of X (F_i1 = 0), so their
compliances would not change it. The self-stress state is F_O1 = (-1, 0), F_E1 = (1, 0),
|F_A1| = |N_p1| = |sin phi|, |F_B1| = |N_s1| = |cos phi|, hence the denominator is
1/k_O + 1/k_E + 1/k_pin + 1/k_guide at every angle. A ``crank_radial_stiffness`` of 0 (a
bearing at E that gives way radially) makes X = 0: the multibody model's split.
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.losses import Bearings

#: Each joint of the force method: (its force components, the [bearings] key of its stiffness).
JOINTS: tuple[tuple[tuple[str, ...], str], ...] = (
    (("force_O_x", "force_O_z"), "block_radial_stiffness"),
    (("force_E_x", "force_E_z"), "crank_radial_stiffness"),
    (("force_pinA_x", "force_pinA_z"), "pin_stiffness"),
    (("force_pinB_x", "force_pinB_z"), "pin_stiffness"),
    (("guide_piston_normal",), "guide_stiffness"),
    (("guide_stone_normal",), "guide_stiffness"),
)


def stiffnesses(bearings: Bearings) -> dict[str, float]:
    """The stiffness of each key of :data:`JOINTS` [N/m] from ``[bearings]``."""
    return {key: float(getattr(bearings, key)) for _, key in JOINTS}


def redundant_force(
    base: Mapping[str, FloatArray],
    unit: Mapping[str, FloatArray],
    stiffness: Mapping[str, float],
) -> FloatArray:
    """X of least complementary energy over the loop's joint compliances.

    Parameters
    ----------
    base : mapping of str to ndarray
        The reactions F_i0 of the split X = 0 [N].
    unit : mapping of str to ndarray
        The self-stress state F_i1 of a unit X [N/N].
    stiffness : mapping of str to float
        Stiffness of each ``[bearings]`` key of :data:`JOINTS` [N/m]; ``inf`` is a rigid
        joint, 0 one that gives way (it then carries nothing of X: X = -F_E0x when it is E).

    Returns
    -------
    ndarray
        X = ``force_E_x`` [N], one per sample.
    """
    soft = [key for _, key in JOINTS if stiffness[key] == 0.0]
    if soft:
        # an infinite compliance dominates: X makes that joint's share of X vanish
        comps, key = next(j for j in JOINTS if j[1] == soft[0])
        num = sum(np.asarray(base[c]) * np.asarray(unit[c]) for c in comps)
        den = sum(np.asarray(unit[c]) ** 2 for c in comps)
        return np.asarray(-num / den, dtype=float)
    num: FloatArray | float = 0.0
    den: FloatArray | float = 0.0
    for comps, key in JOINTS:
        compliance = 1.0 / stiffness[key]
        for c in comps:
            num = num + np.asarray(base[c]) * np.asarray(unit[c]) * compliance
            den = den + np.asarray(unit[c]) ** 2 * compliance
    return np.asarray(-np.asarray(num) / np.asarray(den), dtype=float)
