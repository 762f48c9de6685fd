"""Weighted least squares over all records: bounded, scaled, multi-start, noise estimated.

The fit minimises S(x) = Σ_i ((y_i(x) - m_i) / σ_i)^2 over every measured value m_i of
every record, y(x) the model vector (:class:`~rotcyl.studies.identify.jacobian.Evaluator`),
with :func:`scipy.optimize.least_squares` (trust-region reflective, bounded), in the
scaled variables z = x / scale (each parameter's typical size, so that the trust region
and the tolerances treat every parameter alike), the Jacobian from
:func:`~rotcyl.studies.identify.jacobian.jacobian`.

Noise. A channel with a given σ (a sigma column or option) keeps it. The others are
estimated from the residuals: the first pass weighs each by the RMS of its measured values,
then each unknown channel's σ is set to its residual RMS scaled by n / (n - p) and the fit
is repeated from the previous optimum, until the σ change by less than
:data:`SIGMA_RTOL` (at most :data:`SIGMA_PASSES` passes). One channel alone needs one pass
(the weight of a lone channel does not move the optimum).

A trial step whose run fails (a solver failure, or values the config refuses together)
returns infinite residuals: least_squares rejects the step and shrinks its trust region.

Multi-start. ``starts`` > 1 adds starts drawn by a Latin hypercube (scipy.stats.qmc, seeded)
inside the bounds (an infinite side replaced by the start ± 3 scales for the draw); every
start is fitted, the best is kept, and all local optima are reported.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc

from rotcyl.arrays import FloatArray
from rotcyl.errors import ConfigError
from rotcyl.studies.identify.jacobian import Evaluator, jacobian
from rotcyl.studies.identify.keys import FitParameter

#: Relative change of the estimated noise at which its iteration stops [-] (the estimate's
#: own scatter is 1/sqrt(2 n), 5 % for 200 values: finer would only cost fits).
SIGMA_RTOL = 1e-2
#: Fits at most while the noise is estimated [-].
SIGMA_PASSES = 6
#: Tolerances of least_squares (relative: cost, step in the scaled variables, gradient).
FTOL, XTOL, GTOL = 1e-8, 1e-10, 1e-12


@dataclass(frozen=True)
class LocalFit:
    """One local least-squares solution.

    Attributes
    ----------
    start, x : ndarray
        Start and optimum, physical units.
    cost : float
        S(x) / 2 at the optimum, with the final weights [-].
    nfev, njev : int
        Residual and Jacobian evaluations of least_squares [-].
    status : int
        least_squares' status (> 0: converged; 0: evaluation budget spent).
    message : str
        least_squares' message.
    """

    start: FloatArray
    x: FloatArray
    cost: float
    nfev: int
    njev: int
    status: int
    message: str

    @property
    def converged(self) -> bool:
        """A tolerance was met (not the budget spent)."""
        return self.status > 0


@dataclass
class Problem:
    """The weighted residuals of the records, as a function of the parameter vector.

    Attributes
    ----------
    evaluate : Evaluator
    measured : ndarray
        The measured vector.
    groups : list of slice
        Each channel's slice of the measured vector.
    given : list of ndarray or None
        Each channel's given σ (None: estimated).
    params : list of FitParameter
    step : float
        Relative finite-difference step.
    noise : float
        The model's own relative noise (its solver tolerance) [-]: no step of the fit is
        resolved below a tenth of it (least_squares' xtol).
    sigma : ndarray
        The current σ of every measured value (set by :meth:`estimate_sigma`).
    """

    evaluate: Evaluator
    measured: FloatArray
    groups: list[slice]
    given: list[FloatArray | None]
    params: list[FitParameter]
    step: float
    noise: float = 1e-12
    sigma: FloatArray = field(init=False)

    def __post_init__(self) -> None:
        self.sigma = np.empty_like(self.measured)
        for g, s in zip(self.groups, self.given, strict=True):
            if s is not None:
                self.sigma[g] = s
            else:
                rms = float(np.sqrt(np.mean(self.measured[g] ** 2)))
                self.sigma[g] = rms if rms > 0.0 else 1.0

    @property
    def scales(self) -> FloatArray:
        """Each parameter's scale [its unit]."""
        return np.array([p.scale for p in self.params])

    def residuals(self, x: FloatArray) -> FloatArray:
        """Weighted residuals (y(x) - m) / σ at ``x`` [-]."""
        return (self.evaluate(x[None, :])[0] - self.measured) / self.sigma

    def weighted_jacobian(self, x: FloatArray, free: Sequence[bool] | None = None) -> FloatArray:
        """d(weighted residuals)/dx at ``x`` [1/unit of each parameter]."""
        return jacobian(self.evaluate, x, self.params, self.step, free) / self.sigma[:, None]

    def local_fit(
        self, start: FloatArray, free: Sequence[bool] | None = None, max_nfev: int = 200
    ) -> LocalFit:
        """least_squares from ``start`` over the ``free`` parameters (others held)."""
        free_mask = np.ones(start.size, bool) if free is None else np.asarray(free, bool)
        scale = self.scales[free_mask]
        lower = np.array([p.lower for p in self.params])[free_mask] / scale
        upper = np.array([p.upper for p in self.params])[free_mask] / scale
        base = np.asarray(start, dtype=float).copy()

        def full(z: FloatArray) -> FloatArray:
            x = base.copy()
            x[free_mask] = z * scale
            return x

        def fun(z: FloatArray) -> FloatArray:
            if np.array_equal(z, z0):  # the start: its failure is the caller's error
                return self.residuals(full(z))
            try:
                return self.residuals(full(z))
            except (RuntimeError, ConfigError):  # a trial step the model cannot run:
                return np.full(self.measured.size, np.inf)  # rejected, the region shrinks

        def jac(z: FloatArray) -> FloatArray:
            return self.weighted_jacobian(full(z), free_mask)[:, free_mask] * scale

        z0 = np.clip(base[free_mask] / scale, lower, upper)
        sol = least_squares(
            fun,
            z0,
            jac=jac,
            bounds=(lower, upper),
            method="trf",
            x_scale=1.0,
            ftol=FTOL,
            xtol=max(XTOL, 0.1 * self.noise),
            gtol=GTOL,
            max_nfev=max_nfev,
        )
        return LocalFit(
            start=np.asarray(start, dtype=float),
            x=full(sol.x),
            cost=float(sol.cost),
            nfev=int(sol.nfev),
            njev=int(sol.njev or 0),
            status=int(sol.status),
            message=str(sol.message),
        )

    def estimate_sigma(self, residuals: FloatArray) -> float:
        """Set each unknown channel's σ from unweighted ``residuals``; the largest relative change."""
        n, p = self.measured.size, len(self.params)
        factor = n / max(n - p, 1)
        change = 0.0
        for g, s in zip(self.groups, self.given, strict=True):
            if s is not None:
                continue
            rms = float(np.sqrt(np.mean(residuals[g] ** 2) * factor))
            floor = 1e-12 * max(float(np.sqrt(np.mean(self.measured[g] ** 2))), 1e-300)
            new = max(rms, floor)
            old = float(self.sigma[g][0])
            change = max(change, abs(new - old) / old)
            self.sigma[g] = new
        return change

    @property
    def estimated(self) -> bool:
        """Some channel's noise is estimated from the residuals."""
        return any(s is None for s in self.given)


def fit_with_noise(
    problem: Problem, start: FloatArray, max_nfev: int = 200
) -> tuple[LocalFit, int]:
    """A local fit, repeated while the unknown noise is estimated; ``(fit, passes)``."""
    fit = problem.local_fit(start, max_nfev=max_nfev)
    if not problem.estimated:
        return fit, 1
    lone = len(problem.groups) == 1
    passes, nfev, njev = 1, fit.nfev, fit.njev
    for passes in range(1, SIGMA_PASSES + 1):
        unweighted = problem.residuals(fit.x) * problem.sigma
        change = problem.estimate_sigma(unweighted)
        if lone or change < SIGMA_RTOL or passes == SIGMA_PASSES:
            break
        fit = problem.local_fit(fit.x, max_nfev=max_nfev)
        nfev, njev = nfev + fit.nfev, njev + fit.njev
    cost = 0.5 * float(np.sum(problem.residuals(fit.x) ** 2))
    return LocalFit(
        np.asarray(start, dtype=float), fit.x, cost, nfev, njev, fit.status, fit.message
    ), passes


def start_points(params: Sequence[FitParameter], starts: int, seed: int) -> FloatArray:
    """The config's start, then ``starts - 1`` Latin-hypercube points in the bounds (rows)."""
    x0 = np.array([p.initial for p in params])
    if starts <= 1:
        return x0[None, :]
    lo = np.array([p.lower if math.isfinite(p.lower) else p.initial - 3 * p.scale for p in params])
    hi = np.array([p.upper if math.isfinite(p.upper) else p.initial + 3 * p.scale for p in params])
    unit = qmc.LatinHypercube(d=len(params), seed=seed).random(starts - 1)
    inside = 1e-6 + (1.0 - 2e-6) * unit  # strictly inside open bounds
    return np.vstack([x0, lo + inside * (hi - lo)])


def multi_start(
    problem: Problem, starts: int, seed: int, max_nfev: int = 200
) -> tuple[LocalFit, list[LocalFit], int]:
    """Fit from every start; ``(best, all, passes of the noise estimate)``.

    With estimated noise the weights are those of the best start's final pass; every
    start's cost is given with those weights.
    """
    points = start_points(problem.params, starts, seed)
    fits, passes = [], 1
    for x0 in points:
        sigma = problem.sigma.copy()
        fit, n_pass = fit_with_noise(problem, x0, max_nfev)
        fits.append((fit, problem.sigma.copy(), n_pass))
        problem.sigma = sigma  # each start begins from the same weights
    best_fit, best_sigma, passes = min(fits, key=lambda f: f[0].cost)
    problem.sigma = best_sigma
    out = []
    for fit, _, _ in fits:
        cost = 0.5 * float(np.sum(problem.residuals(fit.x) ** 2)) if starts > 1 else fit.cost
        out.append(LocalFit(fit.start, fit.x, cost, fit.nfev, fit.njev, fit.status, fit.message))
    best = min(out, key=lambda f: f.cost)
    return best, out, passes
