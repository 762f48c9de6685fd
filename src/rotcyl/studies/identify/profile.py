"""The profile likelihood of one parameter: its interval without the linearisation.

The parameter θ_k is held at each value of a grid around its estimate while the others are
fitted again (warm-started from the neighbouring grid point, walking outward from the
estimate). With S(θ_k) the weighted sum of squares of that constrained fit, S_min the
optimum's and s² the residual variance factor, the profile is

    Δ(θ_k) = (S(θ_k) - S_min) / s²

and its 95 % interval is where Δ <= q², q the quantile of the Wald intervals (t with
n - p degrees of freedom; for a model linear in its parameters both intervals agree
exactly). A profile that does not cross q² inside the grid or the bounds leaves that side
of the interval open (reported as such): the records do not bound the parameter there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.studies.identify.fit import Problem

#: Grid points on each side of the estimate [-].
SIDE_POINTS = 6
#: Half-width of the grid in standard errors [-].
WIDTH_SE = 4.0


@dataclass(frozen=True)
class Profile:
    """The profile of one parameter.

    Attributes
    ----------
    key : str
    values : ndarray
        Grid of the held parameter, increasing [its unit].
    delta : ndarray
        Δ at each value [-].
    threshold : float
        q² [-].
    lower, upper : float
        The profile's 95 % interval [its unit]; NaN on a side the profile leaves open.
    others : ndarray
        The other parameters at each grid point (rows, the fit's order, the held one included).
    """

    key: str
    values: FloatArray = field(repr=False)
    delta: FloatArray = field(repr=False)
    threshold: float
    lower: float
    upper: float
    others: FloatArray = field(repr=False)


def _crossing(values: FloatArray, delta: FloatArray, threshold: float) -> float:
    """Where ``delta`` (from the estimate outward) first rises through ``threshold``."""
    for a in range(1, values.size):
        if delta[a] >= threshold:
            d0, d1 = delta[a - 1], delta[a]
            w = (threshold - d0) / (d1 - d0) if d1 != d0 else 0.0
            return float(values[a - 1] + w * (values[a] - values[a - 1]))
    return math.nan


def profile(
    problem: Problem,
    estimate: FloatArray,
    index: int,
    standard_error: float,
    s2: float,
    quantile: float,
    max_nfev: int = 100,
) -> Profile:
    """The profile of parameter ``index`` (module docstring) from the fit's ``estimate``."""
    par = problem.params[index]
    x_hat = float(estimate[index])
    half = (
        WIDTH_SE * standard_error
        if math.isfinite(standard_error) and standard_error > 0
        else 0.5 * max(abs(x_hat), par.scale)
    )
    lo, hi = max(par.lower, x_hat - half), min(par.upper, x_hat + half)
    s_min = float(np.sum(problem.residuals(estimate) ** 2))
    free = np.ones(estimate.size, bool)
    free[index] = False
    threshold = quantile**2
    sides = []
    for end in (lo, hi):
        grid = np.linspace(x_hat, end, SIDE_POINTS + 1)[1:]
        x = estimate.copy()
        rows, deltas = [], []
        for value in grid:
            x[index] = value
            if free.any():
                x = problem.local_fit(x, free=free, max_nfev=max_nfev).x
            s = float(np.sum(problem.residuals(x) ** 2))
            rows.append(x.copy())
            deltas.append((s - s_min) / s2 if s2 > 0 else math.inf)
        sides.append((grid, np.array(deltas), np.array(rows)))
    (g_lo, d_lo, r_lo), (g_hi, d_hi, r_hi) = sides
    values = np.concatenate([g_lo[::-1], [x_hat], g_hi])
    delta = np.concatenate([d_lo[::-1], [0.0], d_hi])
    others = np.vstack([r_lo[::-1], estimate[None, :], r_hi])
    lower = _crossing(np.concatenate([[x_hat], g_lo]), np.concatenate([[0.0], d_lo]), threshold)
    upper = _crossing(np.concatenate([[x_hat], g_hi]), np.concatenate([[0.0], d_hi]), threshold)
    return Profile(par.key, values, delta, threshold, lower, upper, others)
