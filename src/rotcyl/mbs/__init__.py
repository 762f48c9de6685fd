"""Independent multibody model of the engine (``simulation.model = "mbs"``), built with Exudyn.

The mechanism is assembled from bodies and joints (:mod:`rotcyl.mbs.build`) and integrated
by Exudyn (:mod:`rotcyl.mbs.solve`); the equations of motion are never written down here,
and neither :mod:`rotcyl.rigid.derive` nor :mod:`rotcyl.rigid.numeric` is used. The closed-form
kinematics only place the bodies and give consistent initial velocities.

The Tusi-couple loop is over-constrained by one planar equation; the model leaves out the
x component of the crank bearing at E (see :mod:`rotcyl.mbs.build`), so the E-bearing
x-force is zero by construction. :mod:`rotcyl.mbs.analysis` checks with Exudyn's DOF
analysis that the remaining constraints give one degree of freedom and no redundancy at
every angle.

``simulation.model = "mbs-compliant"`` (:mod:`rotcyl.mbs.compliant`) keeps E's x-equation
out too but puts radial spring-dampers of the ``[bearings]`` stiffnesses at O and E, so the
structure decides the radial load split (the check of the force method, ``rotcyl.loads``).

Data flow::

    EngineConfig -> build_mbs -> MbsModel (Exudyn system) -> simulate_mbs -> SimulationResult
"""

from rotcyl.extras import require

require("mbs")  # Exudyn comes with rotcyl[mbs]: the one-line hint if it is not installed

from rotcyl.errors import MbsSolverError  # noqa: E402 - after the check of the extra
from rotcyl.loads.newton_euler import REACTION_COLUMNS  # noqa: E402
from rotcyl.mbs.analysis import ConstraintAnalysis, constraint_analysis  # noqa: E402
from rotcyl.mbs.build import MbsModel, build_mbs  # noqa: E402
from rotcyl.mbs.solve import default_step, simulate_mbs  # noqa: E402

__all__ = [
    "REACTION_COLUMNS",
    "ConstraintAnalysis",
    "MbsModel",
    "MbsSolverError",
    "build_mbs",
    "constraint_analysis",
    "default_step",
    "simulate_mbs",
]
