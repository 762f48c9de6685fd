"""Section properties of the parts: round (hollow) bars and rectangles.

The ``[parts]`` section itself is :class:`rotcyl.config_parts.Parts` (the config layer
reads it, and ``mass.from_parts`` derives masses from it); this module gives the study the
cross-sections it needs. Torsion of a rectangle: W. C. Young, R. G. Budynas, Roark's
Formulas for Stress and Strain, 7th ed., 2002, Table 10.7 case 4 (the largest shear stress
at the middle of the long sides)::

    tau_max = 3 T / (8 a b^2) [1 + 0.6095 (b/a) + 0.8865 (b/a)^2 - 1.8023 (b/a)^3 + 0.9100 (b/a)^4]

with 2a the long side and 2b the short side.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class RoundSection:
    """A round bar of diameter ``diameter`` with a bore ``bore`` [m]."""

    diameter: float
    bore: float = 0.0

    @property
    def area(self) -> float:
        """A [m^2]."""
        return math.pi * (self.diameter**2 - self.bore**2) / 4.0

    @property
    def second_moment(self) -> float:
        """I about a diameter [m^4]."""
        return math.pi * (self.diameter**4 - self.bore**4) / 64.0

    @property
    def section_modulus(self) -> float:
        """Z = I / (d/2) [m^3]: bending stress M / Z at the surface."""
        return self.second_moment / (0.5 * self.diameter)

    @property
    def torsion_modulus(self) -> float:
        """Z_p = J / (d/2) = 2 Z [m^3]: torsion stress T / Z_p at the surface."""
        return 2.0 * self.section_modulus

    @property
    def max_transverse_shear_factor(self) -> float:
        """tau_max / (V / A) at the neutral axis [-]: 4/3 for a solid bar, 2 for a thin tube."""
        if self.bore == 0.0:
            return 4.0 / 3.0
        ro, ri = self.diameter / 2.0, self.bore / 2.0
        return 4.0 / 3.0 * (ro**2 + ro * ri + ri**2) / (ro**2 + ri**2)


@dataclass(frozen=True)
class RectangleSection:
    """A rectangle of ``width`` (in the plane of the crank, across the arm) by ``thickness``
    (along the axis) [m]."""

    width: float
    thickness: float

    @property
    def area(self) -> float:
        """A [m^2]."""
        return self.width * self.thickness

    @property
    def in_plane_modulus(self) -> float:
        """Z for bending in the plane of the crank, t b^2 / 6 [m^3]."""
        return self.thickness * self.width**2 / 6.0

    @property
    def out_of_plane_modulus(self) -> float:
        """Z for bending out of the plane, b t^2 / 6 [m^3]."""
        return self.width * self.thickness**2 / 6.0

    def torsion_stress(self, torque: float) -> float:
        """Largest shear stress of a torque T [N m] (Roark, module docstring) [Pa]."""
        a = 0.5 * max(self.width, self.thickness)
        b = 0.5 * min(self.width, self.thickness)
        q = b / a
        return 3.0 * torque / (8.0 * a * b**2) * (
            1.0 + 0.6095 * q + 0.8865 * q**2 - 1.8023 * q**3 + 0.9100 * q**4
        )
