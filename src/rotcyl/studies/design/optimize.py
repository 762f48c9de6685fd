"""A bounded design optimisation over the sweep's metrics: differential evolution (scipy).

Problem: minimise (``min:M``) or maximise (``max:M``) one metric over box bounds of config
keys, subject to constraints ``M2>=X`` / ``M2<=X`` on other metrics (or the same one).

Method: :func:`scipy.optimize.differential_evolution` with ``vectorized=True`` and
``updating="deferred"``, so each generation's whole population runs as one sweep (the
batched rigid kernel or the process pool of :func:`rotcyl.studies.design.sweep.run_sweep`),
without the gradient polish (metrics of simulations are not smooth to round-off).
Constraints enter as an exact penalty: the objective of a design plus
:data:`PENALTY` times its violations, each relative to its bound (or absolute for a
bound of 0); with a penalty weight above the objective's sensitivity the constrained
optimum is the penalised one. A metric a design cannot give (its run failed, or the
efficiency of a revolution that is not steady) is a violation of 1 (an objective it
cannot give counts as 0 besides), so such a design is infeasible and ranked by how much
it lacks; if no design of the first generation gives the objective, the optimisation
stops there with the reason (one line).

The history (every design evaluated, its metrics, its penalised objective) and the best
feasible design, written as a config file that ``rotcyl simulate`` runs, are saved.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig, to_toml
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.results import Saveable
from rotcyl.studies.design.space import check_range, from_table
from rotcyl.studies.design.sweep import RunFn, run_sweep

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Weight of a relative constraint violation against the objective [-].
PENALTY = 1.0e6
_CONSTRAINT = re.compile(r"^\s*([A-Za-z0-9_.]+)\s*(>=|<=)\s*([-+0-9.eE]+)\s*$")


@dataclass(frozen=True)
class Constraint:
    """``metric >= bound`` or ``metric <= bound``."""

    metric: str
    sense: str
    bound: float

    def violation(self, value: float) -> float:
        """How far ``value`` is outside, relative to |bound| (absolute when bound is 0)."""
        if not math.isfinite(value):
            return math.inf
        gap = self.bound - value if self.sense == ">=" else value - self.bound
        return max(gap, 0.0) / (abs(self.bound) if self.bound != 0 else 1.0)

    def __str__(self) -> str:
        return f"{self.metric}{self.sense}{self.bound:g}"


def parse_constraint(text: str) -> Constraint:
    """``"cycle.shaft_power>=500"`` as a :class:`Constraint`."""
    match = _CONSTRAINT.match(text)
    allowed = "allowed is METRIC>=NUMBER or METRIC<=NUMBER with a finite NUMBER"
    if match is None:
        raise ConfigError(f"constraint {quote(text)} is invalid: {allowed}")
    try:
        bound = float(match.group(3))
    except ValueError:  # "1-2", "1e", "+-3": the characters of a number, not one
        raise ConfigError(
            f"constraint {quote(text)} is invalid: {quote(match.group(3))} is not a number; "
            f"{allowed}"
        ) from None
    if not math.isfinite(bound):
        raise ConfigError(f"constraint {quote(text)} is invalid: {allowed}")
    return Constraint(match.group(1), match.group(2), bound)


def parse_objective(text: str) -> tuple[str, str]:
    """``"max:M"`` / ``"min:M"`` (``"M"``: minimised) as ``(sense, metric)``."""
    sense, sep, metric = text.partition(":")
    if not sep:
        sense, metric = "min", text
    if sense not in ("min", "max") or not metric.strip():
        raise ConfigError(f"objective {quote(text)} is invalid: allowed is min:METRIC or max:METRIC")
    return sense, metric.strip()


@dataclass(frozen=True)
class Optimum(Saveable):
    """The result of an optimisation.

    Attributes
    ----------
    config : EngineConfig
        The base config.
    objective : tuple of (str, str)
        ``(sense, metric)``.
    constraints : tuple of Constraint
    bounds : dict
        ``{key: (low, high)}``.
    best : dict of str to float or None
        The best feasible design (None: no feasible design found).
    best_metrics : dict of str to float
        Its metrics.
    history : ndarray
        Shape (evaluations, K + M + 2): keys, metrics, penalised objective, generation.
    metrics : tuple of str
        Metric columns of ``history``.
    generations : int
    converged : bool
    message_text : str
        The optimiser's own message.
    """

    config: EngineConfig
    objective: tuple[str, str]
    constraints: tuple[Constraint, ...]
    bounds: dict[str, tuple[float, float]]
    best: dict[str, float] | None
    best_metrics: dict[str, float]
    history: FloatArray = field(repr=False)
    metrics: tuple[str, ...]
    generations: int
    converged: bool
    message_text: str

    @property
    def best_config(self) -> EngineConfig:
        """The base config with the best design set (ConfigError when none is feasible)."""
        if self.best is None:
            raise ConfigError("no feasible design was found: widen the bounds or the constraints")
        return self.config.with_values(self.best)

    def to_pandas(self) -> pandas.DataFrame:
        """The history: one row per evaluation."""
        import pandas as pd

        names = [*self.bounds, *self.metrics, "penalised_objective", "generation"]
        frame = pd.DataFrame(self.history, columns=names)
        frame["generation"] = frame["generation"].astype(int)
        frame.index.name = "evaluation"
        return frame

    def to_dict(self) -> dict[str, Any]:
        return {
            "objective": {"sense": self.objective[0], "metric": self.objective[1]},
            "constraints": [str(c) for c in self.constraints],
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "best": self.best,
            "best_metrics": self.best_metrics,
            "evaluations": int(self.history.shape[0]),
            "generations": self.generations,
            "converged": self.converged,
            "optimizer": "scipy.optimize.differential_evolution (vectorized, deferred, no polish)",
            "optimizer_message": self.message_text,
            "penalty": PENALTY,
        }

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return self.to_dict()

    @property
    def message(self) -> str:
        """The one line the CLI prints: the best design, or why none is feasible."""
        if self.best is None:
            return f"no feasible design in {self.history.shape[0]} evaluations"
        design = ", ".join(f"{k} = {v:.6g}" for k, v in self.best.items())
        sense, metric = self.objective
        return (
            f"{sense} {metric} = {self.best_metrics[metric]:.6g} at {design} "
            f"({self.history.shape[0]} evaluations, {self.generations} generations"
            f"{'' if self.converged else ', not converged'})"
        )

    def plot(self) -> Any:
        from rotcyl.studies.design.optimize_figures import history_figure

        return history_figure(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """``history.csv``, ``summary.json``, ``best.toml`` (if feasible) and figures."""
        from rotcyl.output.writers import write_json, write_text_atomic

        write_text_atomic(folder / "history.csv", self.to_pandas().to_csv())
        write_json(folder / "summary.json", self.to_dict())
        if self.best is not None:
            write_text_atomic(folder / "best.toml", to_toml(self.best_config, with_preset=False))
        if figures:
            from rotcyl.studies.design.optimize_figures import write_optimize_figures

            write_optimize_figures(self, folder / "figures")


def run_optimize(
    config: EngineConfig,
    bounds: Mapping[str, Sequence[float]],
    objective: str,
    run: RunFn,
    *,
    constraints: Sequence[str] = (),
    popsize: int = 10,
    maxiter: int = 40,
    tol: float = 1e-6,
    seed: int = 0,
    workers: int = 1,
    progress: ProgressFn | None = None,
    hint: str = "",
) -> Optimum:
    """Optimise ``objective`` over ``bounds`` (module docstring).

    Parameters
    ----------
    popsize : int
        Population per key [-] (scipy's ``popsize``).
    maxiter : int
        Generations at most.
    tol : float
        scipy's relative convergence tolerance of the population's objective spread.
    hint : str
        Said after the reason when no design of the first generation gives the
        objective (e.g. the study that would).

    Raises
    ------
    ConfigError
        Bad objective, constraints, bounds or settings; a metric that is not one; no
        design of the first generation gives the objective.
    """
    from scipy.optimize import differential_evolution

    sense, metric = parse_objective(objective)
    cons = tuple(parse_constraint(c) for c in constraints)
    if not bounds:
        raise ConfigError("optimize needs keys to vary: allowed is KEY=LOW:HIGH")
    bounds = {key: check_range(key, b, strict=True) for key, b in bounds.items()}
    for name, value, low in (("popsize", popsize, 2), ("maxiter", maxiter, 1)):
        if not (isinstance(value, int) and value >= low):
            raise ConfigError(f"{name} = {value!r} is invalid: allowed is an integer >= {low}")
    keys = list(bounds)
    metrics = tuple(dict.fromkeys([metric, *(c.metric for c in cons)]))
    rows: list[FloatArray] = []
    generation = 0
    sign = 1.0 if sense == "min" else -1.0

    def penalised(x: FloatArray) -> FloatArray:
        nonlocal generation
        designs = np.atleast_2d(x.T)  # (S, K)
        space = from_table({k: designs[:, j] for j, k in enumerate(keys)})
        try:
            sweep = run_sweep(config, space, metrics, run, workers=workers)
        except (TypeError, ValueError) as exc:  # scipy would replace them by its own words
            raise _Stop(exc) from exc
        f = np.empty(len(designs))
        for i in range(len(designs)):
            vals = dict(zip(metrics, sweep.values[i], strict=True))
            f[i] = penalised_objective(sign * vals[metric], [(c, vals[c.metric]) for c in cons])
            rows.append(np.array([*designs[i], *sweep.values[i], f[i], generation]))
        if generation == 0 and not np.any(np.isfinite(sweep.values[:, 0])):
            why = next((r for r in sweep.reason if r), "")
            raise _Stop(
                ConfigError(
                    f"no design of the first generation ({len(designs)} designs) gives "
                    f"{metric}: {why}" + (f"; {hint}" if hint else "")
                )
            )
        generation += 1
        if progress is not None:
            progress(min(1.0, generation / (maxiter + 1)))
        return f

    try:
        res = differential_evolution(
            penalised,
            [tuple(map(float, bounds[k])) for k in keys],
            popsize=popsize,
            maxiter=maxiter,
            tol=tol,
            seed=seed,
            polish=False,
            vectorized=True,
            updating="deferred",
        )
    except _Stop as stop:
        raise stop.error from None
    history = np.array(rows)
    m = len(metrics)
    best, best_metrics = None, {}
    feasible = [
        r
        for r in history
        if all(math.isfinite(v) for v in r[len(keys) : len(keys) + m])
        and all(c.violation(r[len(keys) + metrics.index(c.metric)]) == 0.0 for c in cons)
    ]
    if feasible:
        top = min(feasible, key=lambda r: sign * r[len(keys)])
        best = {k: float(top[j]) for j, k in enumerate(keys)}
        best_metrics = {name: float(top[len(keys) + j]) for j, name in enumerate(metrics)}
    return Optimum(
        config=config,
        objective=(sense, metric),
        constraints=cons,
        bounds={k: (float(b[0]), float(b[1])) for k, b in bounds.items()},
        best=best,
        best_metrics=best_metrics,
        history=history,
        metrics=metrics,
        generations=generation,
        converged=bool(res.success),
        message_text=str(res.message),
    )


class _Stop(Exception):
    """Carries an error out of scipy's optimiser, which rewords a TypeError or ValueError."""

    def __init__(self, error: Exception) -> None:
        super().__init__(str(error))
        self.error = error


def penalised_objective(objective: float, constraints: Sequence[tuple[Constraint, float]]) -> float:
    """``objective + PENALTY * violation * max(1, |objective|)`` of one design.

    Parameters
    ----------
    objective : float
        The signed objective (minimised); ``nan`` when the design cannot give it.
    constraints : sequence of (Constraint, float)
        Each constraint with the design's value of its metric (``nan``: cannot give it).

    Returns
    -------
    float
        Finite: a metric the design cannot give is a violation of 1 (the objective then
        counts as 0), so an infeasible design is still ranked by how much it lacks.
    """
    violation = 0.0
    if not math.isfinite(objective):
        objective, violation = 0.0, 1.0
    for constraint, value in constraints:
        violation += 1.0 if not math.isfinite(value) else constraint.violation(value)
    return objective + PENALTY * violation * max(1.0, abs(objective))
