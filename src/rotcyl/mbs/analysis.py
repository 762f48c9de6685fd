"""Degree-of-freedom and redundancy analysis of the multibody model over a revolution.

At each block angle the system is built in its closed-form placement and handed to
Exudyn's :func:`exudyn.ComputeSystemDegreeOfFreedom`, which counts the degrees of
freedom and the redundant constraints from the rank of the constraint Jacobian. The
smallest singular value of that Jacobian is reported as well: a full rank with a
singular value bounded away from zero over the whole revolution is what makes the set of
constraints regular at every angle, not only at the sampled ones.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import exudyn
import numpy as np
from numpy.typing import ArrayLike

from rotcyl.mbs.build import MbsModel, build_mbs

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig


@dataclass(frozen=True)
class ConstraintAnalysis:
    """Result of :func:`constraint_analysis`, one entry per angle.

    Attributes
    ----------
    phi : ndarray
        Block angles [rad].
    degrees_of_freedom : ndarray of int
        Exudyn's numerical degree of freedom.
    redundant_constraints : ndarray of int
        Exudyn's number of redundant constraint equations.
    n_coordinates : int
        Number of ODE2 coordinates.
    n_constraints : int
        Number of constraint equations.
    min_singular_value : ndarray
        Smallest singular value of the constraint Jacobian dC/dq [mixed units, m or 1].
    """

    phi: np.ndarray
    degrees_of_freedom: np.ndarray
    redundant_constraints: np.ndarray
    n_coordinates: int
    n_constraints: int
    min_singular_value: np.ndarray


def constraint_jacobian(model: MbsModel) -> np.ndarray:
    """Constraint Jacobian dC/dq of the assembled system at its initial state.

    Parameters
    ----------
    model : MbsModel
        An assembled model.

    Returns
    -------
    ndarray
        Shape (n_constraints, n_coordinates).
    """
    mbs = model.mbs
    settings = exudyn.SimulationSettings()
    settings.solution.file.write = False
    settings.staticSolver.verboseMode = 0
    solver = exudyn.MainSolverStatic()
    solver.InitializeSolver(mbs, settings)
    n2 = solver.GetODE2size()
    solver.ComputeJacobianODE2RHS(
        mbs, scalarFactor_ODE2=-1.0, scalarFactor_ODE2_t=0.0, scalarFactor_ODE1=0.0
    )
    solver.ComputeJacobianAE(
        mbs,
        scalarFactor_ODE2=1.0,
        scalarFactor_ODE2_t=0.0,
        scalarFactor_ODE1=1.0,
        velocityLevel=False,
    )
    jac = np.array(solver.GetSystemJacobian())
    solver.FinalizeSolver(mbs, settings)
    return jac[:n2, n2:].T


def constraint_analysis(config: EngineConfig, phi: ArrayLike) -> ConstraintAnalysis:
    """Exudyn's DOF and redundancy count of the model at each block angle.

    Parameters
    ----------
    config : EngineConfig
        Engine configuration (geometry and masses; the state is set by ``phi``).
    phi : array_like
        Block angles [rad].

    Returns
    -------
    ConstraintAnalysis
        Per angle: degree of freedom, redundant constraints, smallest singular value.
    """
    angles = np.atleast_1d(np.asarray(phi, dtype=float))
    dof, red, smin = [], [], []
    n2 = nae = 0
    for angle in angles:
        model = build_mbs(config, phi0=float(angle), omega0=0.0)
        info = exudyn.ComputeSystemDegreeOfFreedom(model.mbs, autoAssemble=False)
        dof.append(int(info["degreeOfFreedom"]))
        red.append(int(info["redundantConstraints"]))
        n2, nae = int(info["nODE2"]), int(info["nAE"])
        smin.append(float(np.linalg.svd(constraint_jacobian(model), compute_uv=False).min()))
    return ConstraintAnalysis(
        phi=angles,
        degrees_of_freedom=np.array(dof),
        redundant_constraints=np.array(red),
        n_coordinates=n2,
        n_constraints=nae,
        min_singular_value=np.array(smin),
    )
