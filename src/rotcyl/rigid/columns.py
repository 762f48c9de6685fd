"""The columns of a rigid run from its states: the mechanism's kinematics, reactions and
shaking forces, computed in blocks of samples.

:func:`mechanism_columns` gives the bodies' motion from ``phi, omega, alpha`` (the coupled
engines use it too); :func:`rigid_columns` all the columns of a run (the batched runs'
columns, and the eager reference of the lazy columns a single run returns,
:mod:`rotcyl.rigid.lazy_run`).
"""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from rotcyl import kinematics
from rotcyl.config.parameters import EngineConfig
from rotcyl.loads import reaction_columns
from rotcyl.rigid.lazy_run import eom_alpha
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.rigid.pointwise import Columns, pointwise_in_chunks
from rotcyl.rigid.shaking import shaking_columns
from rotcyl.rigid.solve import require_finite


def mechanism_columns(
    config: EngineConfig,
    t: FloatArray,
    phi: FloatArray,
    omega: FloatArray,
    alpha: FloatArray,
    piston: kinematics.PointMotion | None = None,
) -> dict[str, FloatArray]:
    """Kinematic columns of timeseries.csv from the block motion (rigid mechanism);
    ``piston`` is :func:`rotcyl.kinematics.piston_com` at these samples if the caller has
    it already (the same numbers)."""
    geo = config.geometry
    rot = kinematics.body_rotations(phi, omega, alpha, config.transmission.gear_ratio)
    s, _, _ = kinematics.stroke_coordinate(phi, omega, alpha, geo.crank_radius)
    com = piston if piston is not None else kinematics.piston_com(
        phi, omega, alpha, geo.crank_radius, geo.piston_com_offset
    )
    return {
        "t": t,
        "phi_block": phi,
        "omega_block": omega,
        "alpha_block": alpha,
        "phi_crank": rot["crank"].angle,
        "omega_crank": rot["crank"].rate,
        "omega_out1": rot["output1"].rate,
        "omega_out2": rot["output2"].rate,
        "piston_s": s,
        "piston_x": com.x,
        "piston_z": com.z,
        "piston_vx": com.vx,
        "piston_vz": com.vz,
    }


def rigid_columns(
    config: EngineConfig,
    rigid: RigidModel,
    t: FloatArray,
    phi: FloatArray,
    omega: FloatArray,
    e_diss: FloatArray,
    w_ext: FloatArray,
    alpha: FloatArray | None = None,
    reactions: Mapping[str, FloatArray] | None = None,
) -> dict[str, FloatArray]:
    """The columns of a rigid run from its integrated states.

    Parameters
    ----------
    config : EngineConfig
        The run's config.
    rigid : RigidModel
        The numeric model bound to ``config``.
    t : ndarray
        Sample times [s].
    phi, omega : ndarray
        Block angle [rad] and speed [rad/s] at ``t``.
    e_diss, w_ext : ndarray
        Dissipated energy and external work integrated alongside [J].
    alpha : ndarray, optional
        Block acceleration [rad/s^2]; default that of the frictionless equation of motion
        (a run with friction passes its own, :mod:`rotcyl.rigid.friction_run`).
    reactions : mapping, optional
        The reaction columns [N, N m]; default those of :func:`rotcyl.loads.reaction_columns`
        (a run with friction passes the ones with its friction loads in them).

    Raises
    ------
    SolverError
        A column or the energy balance is not finite (:func:`require_finite`).
    """
    given = {"t": t, "phi": phi, "omega": omega, "e_diss": e_diss, "w_ext": w_ext}
    given.update({} if alpha is None else {"alpha": alpha})
    given.update({f"reaction:{k}": v for k, v in (reactions or {}).items()})

    def block(t: FloatArray, phi: FloatArray, omega: FloatArray, **b: FloatArray) -> Columns:
        """The columns of a block of samples (each formula is sample by sample)."""
        terms = rigid.terms(phi)
        accel = b.get("alpha")
        if accel is None:
            accel = eom_alpha(terms, omega)
        columns = mechanism_columns(config, t, phi, omega, accel)
        columns.update(
            energy_kinetic=0.5 * terms.J * omega**2,
            energy_potential=terms.V,
            energy_dissipated=b["e_diss"],
            work_external=b["w_ext"],
            reduced_inertia=terms.J,
        )
        columns.update(shaking_columns(config, phi, omega, accel))  # from dH/dt: any torque in it
        if reactions is None:
            columns.update(reaction_columns(config, phi, omega, accel))
        columns.update({k[9:]: v for k, v in b.items() if k.startswith("reaction:")})
        return columns

    with np.errstate(over="ignore", invalid="ignore"):  # overflow is reported just below
        columns = pointwise_in_chunks(block, given)
    require_finite(columns, "rigid")
    return columns
