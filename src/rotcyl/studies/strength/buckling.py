"""Buckling of the rod under its peak compression: Euler's column with Johnson's parabola.

A column of length L, end-fixity factor K (effective length K L), area A and second moment
I has the slenderness lambda = K L / k with k = sqrt(I/A). Its critical stress (Budynas and
Nisbett, Shigley's Mechanical Engineering Design, 10th ed., 2015, Sec. 4-12 and 4-13)::

    Euler     sigma_cr = pi^2 E / lambda^2                  lambda >= lambda_1
    Johnson   sigma_cr = Sy - (Sy lambda / (2 pi))^2 / E     lambda <  lambda_1
    lambda_1 = sqrt(2 pi^2 E / Sy)

At lambda_1 both give Sy/2 with the same slope: the parabola is tangent to Euler's
hyperbola, and below it a short column fails by yielding rather than elastic buckling.
The critical load is P_cr = sigma_cr A, and the buckling safety factor is P_cr over the
largest compressive force of the cycle (the axial load only: the rod's bending is in
the stress check).

End fixity (theoretical K): ``pinned`` 1 (both ends free to turn, the conservative choice
for a rod screwed into its pistons), ``fixed`` 0.5, ``fixed-pinned`` 0.699, ``fixed-free`` 2.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Effective-length factor K of each end fixity [-].
FIXITY: dict[str, float] = {"pinned": 1.0, "fixed": 0.5, "fixed-pinned": 0.699, "fixed-free": 2.0}


def transition_slenderness(youngs_modulus: float, yield_strength: float) -> float:
    """lambda_1 = sqrt(2 pi^2 E / Sy), where Johnson meets Euler [-]."""
    return math.sqrt(2.0 * math.pi**2 * youngs_modulus / yield_strength)


def critical_stress(slenderness: float, youngs_modulus: float, yield_strength: float) -> float:
    """sigma_cr of a column of slenderness ``slenderness`` [Pa] (Euler or Johnson)."""
    if slenderness >= transition_slenderness(youngs_modulus, yield_strength):
        return math.pi**2 * youngs_modulus / slenderness**2
    return yield_strength - (yield_strength * slenderness / (2.0 * math.pi)) ** 2 / youngs_modulus


@dataclass(frozen=True)
class Column:
    """The rod as a column.

    Attributes
    ----------
    slenderness, transition : float
        lambda and lambda_1 [-].
    regime : {"euler", "johnson"}
    critical_load : float
        P_cr [N].
    """

    slenderness: float
    transition: float
    regime: str
    critical_load: float


def column(
    area: float,
    second_moment: float,
    length: float,
    fixity: str,
    youngs_modulus: float,
    yield_strength: float,
) -> Column:
    """The critical load of a column (module docstring).

    Parameters
    ----------
    area, second_moment : float
        A [m^2] and I [m^4] of the section.
    length : float
        Free length between lateral supports [m].
    fixity : str
        A key of :data:`FIXITY`.
    youngs_modulus, yield_strength : float
        E, Sy [Pa].
    """
    slenderness = FIXITY[fixity] * length / math.sqrt(second_moment / area)
    transition = transition_slenderness(youngs_modulus, yield_strength)
    stress = critical_stress(slenderness, youngs_modulus, yield_strength)
    regime = "euler" if slenderness >= transition else "johnson"
    return Column(slenderness, transition, regime, stress * area)
