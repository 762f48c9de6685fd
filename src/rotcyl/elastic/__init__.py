"""The elastic model: rod and shaft compliance (the paper's full model, k1..k3).

``coordinates`` the generalised coordinates and their columns
``derive``      sympy Lagrange derivation from body positions, absolute and deflection coordinates
``numeric``     lambdify(cse=True) per variant (set of finite springs), on-disk cache
``simulate``    solve_ivp with automatic stiff-integrator choice -> SimulationResult

Its modes and Campbell diagram are a study: :mod:`rotcyl.studies.modes.modal`.
"""

from __future__ import annotations

from rotcyl.elastic.numeric import ElasticModel, load_derivation
from rotcyl.elastic.simulate import simulate_elastic

__all__ = ["ElasticModel", "load_derivation", "simulate_elastic"]
