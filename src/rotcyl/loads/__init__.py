"""Loads of the rigid mechanism: joint reactions, their indeterminate split, friction.

Modules: ``newton_euler`` (every joint reaction from the motion, affine in phi'' and in the
indeterminate radial load X), ``split`` (X by the force method over ``[bearings]``),
``friction`` (the friction laws of ``[friction]`` and the implicit equation they make).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.kinematics import PointMotion
from rotcyl.loads.newton_euler import REACTION_COLUMNS, AppliedLoads, reactions, self_stress
from rotcyl.loads.split import JOINTS, redundant_force, stiffnesses

__all__ = [
    "JOINTS",
    "REACTION_COLUMNS",
    "AppliedLoads",
    "reaction_columns",
    "reactions",
    "self_stress",
    "redundant_force",
    "stiffnesses",
]


def reaction_columns(
    config: EngineConfig,
    phi: ArrayLike,
    omega: ArrayLike,
    alpha: ArrayLike,
    applied: AppliedLoads | None = None,
    motions: tuple[PointMotion, PointMotion] | None = None,
) -> dict[str, FloatArray]:
    """The reaction columns of a rigid-mechanism run, split by ``config.bearings``.

    Parameters
    ----------
    config : EngineConfig
        The run's configuration (its ``[bearings]`` decide the split).
    phi, omega, alpha : array_like
        Block angle [rad], speed [rad/s] and acceleration [rad/s^2] of the samples.
    applied : AppliedLoads, optional
        Gas forces and friction couples acting besides the config's own loads.
    motions : tuple of PointMotion, optional
        The ground-frame motion of the piston unit's centre of mass and of the auxiliary
        stone at these samples (:func:`rotcyl.kinematics.piston_com`,
        :func:`~rotcyl.kinematics.aux_stone_com`) when the caller has them already (the
        same numbers); computed here by default.

    Returns
    -------
    dict of str to ndarray
        :data:`REACTION_COLUMNS` [N, N m], with ``force_E_x`` the force method's X.
    """
    base = reactions(config, phi, omega, alpha, applied=applied, motions=motions)
    unit = self_stress(base["force_E_x"] * 0.0 + np.asarray(phi, dtype=float))
    x = redundant_force(base, unit, stiffnesses(config.bearings))
    return {k: base[k] + x * unit[k] for k in REACTION_COLUMNS}
