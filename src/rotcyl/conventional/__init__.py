"""A conventional slider-crank engine, to set beside the Tusi engine.

(The package is ``conventional``, not ``slider_crank``: importing a subpackage of that
name would replace the API function ``rotcyl.slider_crank`` on the package.)

Three steps, as the other models::

    kinematics.py   exact closed-form piston x(theta), rod angle beta, lambda = R / l
    derive.py       Lagrange from body positions with sympy (crank, rod, piston)
    numeric.py      the derivation as cached numpy code: J, J', V, V', dx/dtheta, theta''
    reactions.py    Newton-Euler joint reactions: side force, crank-pin and bearing loads

and ``tusi.py``: the Tusi engine's own Newton-Euler loads under a gas force, from its
closed-form kinematics (:mod:`rotcyl.kinematics`), for the side-by-side comparison
(:mod:`rotcyl.studies.slider_crank.study`).
"""

from rotcyl.conventional.kinematics import SliderCrankMotion, motion, tusi_equivalent_angle
from rotcyl.conventional.numeric import SliderCrankModel, SliderCrankParameters
from rotcyl.conventional.reactions import SliderCrankLoads, slider_crank_loads
from rotcyl.conventional.tusi import TusiLoads, tusi_loads

__all__ = [
    "SliderCrankLoads",
    "SliderCrankModel",
    "SliderCrankMotion",
    "SliderCrankParameters",
    "TusiLoads",
    "motion",
    "slider_crank_loads",
    "tusi_equivalent_angle",
    "tusi_loads",
]
