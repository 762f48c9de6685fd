"""The elastic engine: rod and shaft compliance (the paper's full model, k1..k3).

``derive``  sympy Lagrange derivation from body positions, absolute and deflection coordinates
``numeric`` lambdify(cse=True) per variant (set of finite springs), on-disk cache
``simulate`` solve_ivp with automatic stiff-integrator choice -> SimulationResult
``modes``   natural frequencies, damping ratios, mode shapes, Campbell diagram
"""

from __future__ import annotations

from rotcyl.elastic.modes import campbell, modal_analysis, write_modes
from rotcyl.elastic.numeric import ElasticModel, load_derivation
from rotcyl.elastic.simulate import simulate_elastic

__all__ = [
    "ElasticModel",
    "campbell",
    "load_derivation",
    "modal_analysis",
    "simulate_elastic",
    "write_modes",
]
