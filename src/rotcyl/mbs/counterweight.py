"""Counterweights of the multibody model: a point mass pinned to the crank or the block.

A body's unbalance U = ``mass.crank_unbalance`` (the crank's static moment about E, toward
pin 1) or ``mass.block_unbalance`` (the block's about O, along u) [kg m] is a MassPoint2D
pinned to the body at d along its x axis, |d| = min(r, I / (2 |U|)) with the sign of U, of
mass m_w = U / d, while the body keeps I - m_w d^2 >= I / 2 of its inertia I about its
axis, so body and counterweight together have the static moment U and the inertia I.
The counterweight's weight m_w g is gravity on the point mass; a constant force + m_w g on
the body at its axis takes its base part off again (the configuration gives the crank and
the block no mass), leaving the gravity torque of U. With U = 0 nothing is built, and the
system is that of :mod:`rotcyl.mbs.build` alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
from exudyn import itemInterface as eii

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig
    from rotcyl.mbs.build import MbsModel


#: The counterweight of each body that can carry one: (config key, axis point (x, z) [m]).
COUNTERWEIGHTS: dict[str, str] = {"crank": "crank_unbalance", "block": "block_unbalance"}


def counterweight(config: EngineConfig, body: str = "crank") -> tuple[float, float] | None:
    """Mass [kg] and body-frame position along the body's x axis [m] of a counterweight.

    The crank's x axis points to pin 1, the block's along u. None when the body's
    ``mass.<body>_unbalance`` is zero (see the module docstring).

    Raises
    ------
    ConfigError
        An unbalance on a body whose inertia is 0: a body with a static moment about its
        axis has an inertia about it.
    """
    key = COUNTERWEIGHTS[body]
    unbalance = getattr(config.mass, key)
    if unbalance == 0.0:
        return None
    inertia = getattr(config.mass, f"{body}_inertia")
    if inertia <= 0.0:
        from rotcyl.errors import ConfigError

        raise ConfigError(
            f"mass.{body}_inertia = {inertia:g} is invalid with mass.{key} = {unbalance:g} "
            f"in the mbs model: allowed is > 0 (a body with a static moment about its axis "
            "has an inertia about it)"
        )
    reach = min(config.geometry.crank_radius, 0.5 * inertia / abs(unbalance))
    return abs(unbalance) / reach, math.copysign(reach, unbalance)


def add_counterweight(
    model: MbsModel,
    body_marker: Callable[[str, tuple[float, float]], int],
    body: str,
    state: tuple[np.ndarray, np.ndarray],
) -> None:
    """Build the counterweight of ``body`` into ``model`` (nothing when its unbalance is 0).

    Parameters
    ----------
    model : MbsModel
        The system under construction (before ``Assemble``).
    body_marker : callable
        ``body_marker(name, (x, z))``: a rigid-body marker at a local position [m].
    body : str
        ``crank`` or ``block``.
    state : tuple of ndarray
        The body's initial (coordinates, velocities), from
        :func:`rotcyl.mbs.build.initial_placement`.
    """
    config, mbs = model.config, model.mbs
    weight = counterweight(config, body)
    if weight is None:
        return
    mass_w, d = weight
    g = config.environment.gravity
    (cx, cz, angle), (_, _, rate) = (tuple(float(v) for v in a) for a in state)
    x0 = [cx + d * np.cos(angle), cz + d * np.sin(angle)]
    v0 = [-d * rate * np.sin(angle), d * rate * np.cos(angle)]
    name = f"counterweight_{body}"
    node = mbs.AddNode(
        eii.NodePoint2D(
            name=name, referenceCoordinates=[0.0, 0.0], initialCoordinates=x0, initialVelocities=v0
        )
    )
    point = mbs.AddObject(eii.ObjectMassPoint2D(name=name, mass=mass_w, nodeNumber=node))
    model.nodes[name] = int(node)
    model.bodies[name] = int(point)
    m_point = mbs.AddMarker(eii.MarkerBodyPosition(bodyNumber=point, localPosition=[0.0, 0.0, 0.0]))
    model.joints[name] = int(
        mbs.AddObject(
            eii.ObjectJointRevolute2D(markerNumbers=[body_marker(body, (d, 0.0)), m_point])
        )
    )
    m_mass = mbs.AddMarker(eii.MarkerBodyMass(bodyNumber=point))
    mbs.AddLoad(eii.LoadMassProportional(markerNumber=m_mass, loadVector=[0.0, -g, 0.0]))
    m_axis = mbs.AddMarker(
        eii.MarkerBodyPosition(bodyNumber=model.bodies[body], localPosition=[0.0, 0.0, 0.0])
    )
    mbs.AddLoad(eii.LoadForceVector(markerNumber=m_axis, loadVector=[0.0, mass_w * g, 0.0]))
