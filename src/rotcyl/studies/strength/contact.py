"""Hertz line contact: a stone's crowned flank on the flat flank of its groove.

Two cylinders of radii R1 and R2 (R2 = inf: a flat; negative: a concave seat) pressed
together along a line of length L by a force F (K. L. Johnson, Contact Mechanics,
Cambridge University Press, 1985, Sec. 4.2 and 4.3)::

    1/R  = 1/R1 + 1/R2                     relative radius
    1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2  contact modulus
    b    = sqrt(4 F R / (pi L E*))          half-width of the contact
    p0   = 2 F / (pi b L) = sqrt(F E* / (pi L R))   peak pressure

The largest shear stress below the surface is 0.300 p0 at a depth of 0.786 b, and first
yield (von Mises, nu = 0.3) is at p0 = 1.79 Y of the weaker body (Johnson, Sec. 4.3; 1.67 Y
by Tresca). The contact's safety factor is 1.79 Y / p0: a stress ratio, so the load could
grow by its square.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray

#: p0 at first yield over the yield strength of the weaker body (von Mises, nu = 0.3) [-].
YIELD_PRESSURE_FACTOR = 1.79


def contact_modulus(e1: float, nu1: float, e2: float, nu2: float) -> float:
    """E* [Pa]: 1/E* = (1 - nu1^2)/E1 + (1 - nu2^2)/E2."""
    return 1.0 / ((1.0 - nu1**2) / e1 + (1.0 - nu2**2) / e2)


def relative_radius(r1: float, r2: float = math.inf) -> float:
    """R [m]: 1/R = 1/R1 + 1/R2 (inf: flat; a concave R2 is negative, |R2| > R1)."""
    curvature = 1.0 / r1 + (0.0 if math.isinf(r2) else 1.0 / r2)
    if not curvature > 0.0:
        raise ValueError(f"radii {r1!r}, {r2!r}: the surfaces do not touch along a line")
    return 1.0 / curvature


@dataclass(frozen=True)
class LineContact:
    """Half-width [m], peak pressure [Pa] and the subsurface shear of a line contact."""

    half_width: FloatArray
    peak_pressure: FloatArray

    @property
    def max_shear(self) -> FloatArray:
        """0.300 p0 [Pa], at depth 0.786 b."""
        return 0.30 * self.peak_pressure

    @property
    def shear_depth(self) -> FloatArray:
        """0.786 b [m]."""
        return 0.786 * self.half_width


def line_contact(
    force: ArrayLike, length: float, radius: float, modulus: float
) -> LineContact:
    """Hertz line contact of ``force`` [N] (magnitude) over ``length`` [m].

    Parameters
    ----------
    force : array_like
        Normal force [N] (its magnitude is used).
    length : float
        Length of the contact line [m].
    radius : float
        Relative radius R [m] (:func:`relative_radius`).
    modulus : float
        Contact modulus E* [Pa] (:func:`contact_modulus`).
    """
    f = np.abs(np.asarray(force, dtype=float))
    half = np.sqrt(4.0 * f * radius / (math.pi * length * modulus))
    peak = np.sqrt(f * modulus / (math.pi * length * radius))
    return LineContact(half, peak)
