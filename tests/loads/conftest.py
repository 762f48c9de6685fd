"""The constant-inertia engine the load, vehicle and control checks run on.

Massless piston unit and stone: every body turns about a fixed axis, so the reduced inertia
J does not depend on phi and gravity does no work; no damping unless a test adds it.
"""

from __future__ import annotations

from collections.abc import Callable

import pytest

import rotcyl

#: The overrides of the paper preset that make its inertia constant.
CONSTANT_INERTIA = (
    "mass.piston_mass=0",
    "mass.aux_stone_mass=0",
    "damping.block=0",
    "damping.crank=0",
    "damping.output=0",
    "damping.piston=0",
)


@pytest.fixture(scope="session")
def constant_inertia() -> tuple[str, ...]:
    """Overrides of the paper preset for a constant reduced inertia and no damping."""
    return CONSTANT_INERTIA


@pytest.fixture(scope="session")
def hand_inertia() -> Callable[[rotcyl.EngineConfig], float]:
    """J of the constant-inertia engine, summed by hand from its bodies [kg m^2]."""

    def inertia(cfg: rotcyl.EngineConfig) -> float:
        m, ig = cfg.mass, cfg.transmission.gear_ratio
        return (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + ig**2 * m.output1_inertia
            + m.output2_inertia
        )

    return inertia
