"""Mechanical efficiency of the mechanism from its friction couples (paper, Section 5).

The paper treats the engine as six friction couples in series, on both sides of the
symmetric mechanism: two pistons in their cylinders (coefficient f_A), two stones in
the plate (f_B) and two rolling bearings (f_C). Each couple passes the fraction 1 - f
of the power, so the mechanism passes the product::

    eta = (1 - f_A)^2 (1 - f_B)^2 (1 - f_C)^2

This is the paper's estimate, not a friction model: it ignores the normal forces that
set the real losses. A later model can put an efficiency from simulated friction power
beside it.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class FrictionCouples:
    """Friction coefficients of one material set [-].

    Attributes
    ----------
    name : str
        Material set.
    piston_cylinder : float
        f_A, each piston in its cylinder.
    stone_plate : float
        f_B, each stone in the plate.
    bearing : float
        f_C, each rolling bearing.
    """

    name: str
    piston_cylinder: float
    stone_plate: float
    bearing: float


#: The paper's two material sets and coefficients (its ref. [46]).
PAPER_MATERIALS: tuple[FrictionCouples, ...] = (
    FrictionCouples(
        "prototype: PMMA cylinders / PTFE pistons, copper stones / PA6G", 0.40, 0.80, 0.02
    ),
    FrictionCouples("steel", 0.04, 0.08, 0.02),
)


def couple_efficiency(friction: float) -> float:
    """Efficiency of one friction couple, 1 - f [-]; f must lie in [0, 1]."""
    if not 0.0 <= friction <= 1.0:
        raise ValueError(
            f"friction coefficient {friction!r} is out of range: allowed is 0 <= f <= 1"
        )
    return 1.0 - friction


def mechanism_efficiency(couples: FrictionCouples, per_kind: int = 2) -> float:
    """Product of the couple efficiencies, ``per_kind`` couples of each kind [-]."""
    eta = 1.0
    for f in (couples.piston_cylinder, couples.stone_plate, couples.bearing):
        eta *= couple_efficiency(f) ** per_kind
    return eta
