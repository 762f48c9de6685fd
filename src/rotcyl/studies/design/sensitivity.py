"""Global sensitivity of one metric to config keys: Sobol' indices and Morris screening (SALib).

* ``sobol``: Saltelli's extension of the Sobol' sequence, N (K + 2) designs for K keys
  (N a power of 2); first-order indices S1 and total indices ST with bootstrap
  confidence intervals (95 %, ``num_resamples`` resamples) from ``SALib.analyze.sobol``.
  S1_i is the share of the metric's variance explained by key i alone, ST_i that of key i
  with all its interactions.
* ``morris``: N trajectories of K + 1 one-at-a-time steps on a 4-level grid, the mean
  absolute elementary effect mu* (with its bootstrap interval) and its spread sigma from
  ``SALib.analyze.morris``: a cheap screening, in the metric's units.

The designs run through :func:`rotcyl.studies.design.sweep.run_sweep` (batched rigid kernel or
process pool); :func:`analyse` takes any vectorised function instead, which is how an
analytic test function (Ishigami's) checks the estimators.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.results import Saveable
from rotcyl.studies.design.space import from_table
from rotcyl.studies.design.sweep import RunFn, Sweep, run_sweep

if TYPE_CHECKING:  # pragma: no cover
    import pandas

METHODS = ("sobol", "morris")
#: Columns of sensitivity.csv per method.
INDEX_COLUMNS = {
    "sobol": ("S1", "S1_conf", "ST", "ST_conf"),
    "morris": ("mu_star", "mu_star_conf", "sigma", "mu"),
}


def _problem(bounds: Mapping[str, Sequence[float]]) -> dict[str, Any]:
    if not bounds:
        raise ConfigError("a sensitivity study needs keys to vary: allowed is KEY=LOW:HIGH")
    for key, b in bounds.items():
        if len(b) != 2 or not float(b[0]) < float(b[1]):
            raise ConfigError(f"range of {key} is invalid: allowed is LOW:HIGH with LOW < HIGH")
    return {
        "num_vars": len(bounds),
        "names": list(bounds),
        "bounds": [[float(b[0]), float(b[1])] for b in bounds.values()],
    }


def samples(bounds: Mapping[str, Sequence[float]], method: str, n: int, seed: int) -> FloatArray:
    """The designs the method needs, shape (designs, K)."""
    problem = _problem(bounds)
    if method == "sobol":
        from SALib.sample import sobol

        if n < 2 or n & (n - 1):
            raise ConfigError(f"n = {n} is invalid for Sobol' indices: allowed is a power of 2 >= 2")
        return np.asarray(sobol.sample(problem, n, calc_second_order=False, seed=seed))
    if method == "morris":
        from SALib.sample import morris

        if n < 2:
            raise ConfigError(f"n = {n} is invalid for Morris: allowed are >= 2 trajectories")
        return np.asarray(morris.sample(problem, n, num_levels=4, seed=seed))
    raise ConfigError(f"method {method!r} is invalid: allowed are {', '.join(METHODS)}")


def indices(
    bounds: Mapping[str, Sequence[float]],
    method: str,
    x: FloatArray,
    y: FloatArray,
    seed: int,
    num_resamples: int = 200,
) -> dict[str, FloatArray]:
    """The indices of ``method`` from the designs ``x`` and the metric ``y`` at them."""
    problem = _problem(bounds)
    if not np.ptp(y) > 0.0:  # a metric no key moves: no variance to share, every index is 0
        return {name: np.zeros(len(bounds)) for name in INDEX_COLUMNS[method]}
    if method == "sobol":
        from SALib.analyze import sobol

        res = sobol.analyze(
            problem, y, calc_second_order=False, num_resamples=num_resamples, seed=seed
        )
    else:
        from SALib.analyze import morris

        res = morris.analyze(problem, x, y, num_resamples=num_resamples, seed=seed)
    return {name: np.asarray(res[name], dtype=float) for name in INDEX_COLUMNS[method]}


def analyse(
    bounds: Mapping[str, Sequence[float]],
    evaluate: Callable[[FloatArray], FloatArray],
    method: str = "sobol",
    n: int = 1024,
    seed: int = 0,
) -> dict[str, FloatArray]:
    """Indices of a vectorised function ``evaluate(x[designs, K]) -> y[designs]``."""
    x = samples(bounds, method, n, seed)
    return indices(bounds, method, x, np.asarray(evaluate(x), dtype=float), seed)


@dataclass(frozen=True)
class Sensitivity(Saveable):
    """Sensitivity indices of one metric, and the sweep that computed them.

    Attributes
    ----------
    config : EngineConfig
        The base config.
    metric : str
        The metric path.
    method : str
        ``sobol`` or ``morris``.
    bounds : dict
        ``{key: (low, high)}``.
    n, seed : int
        Base sample size (trajectories for Morris) and seed.
    values : dict of str to ndarray
        The indices (:data:`INDEX_COLUMNS`), one entry per key.
    sweep : Sweep
        Every design run, with the metric.
    """

    config: EngineConfig
    metric: str
    method: str
    bounds: dict[str, tuple[float, float]]
    n: int
    seed: int
    values: dict[str, FloatArray]
    sweep: Sweep = field(repr=False)

    def to_pandas(self) -> pandas.DataFrame:
        """One row per key, one column per index."""
        import pandas as pd

        frame = pd.DataFrame(self.values, index=pd.Index(list(self.bounds), name="key"))
        return frame

    def to_dict(self) -> dict[str, Any]:
        return {
            "metric": self.metric,
            "method": self.method,
            "n": self.n,
            "seed": self.seed,
            "designs": len(self.sweep),
            "bounds": {k: list(v) for k, v in self.bounds.items()},
            "indices": {
                key: {name: float(v[i]) for name, v in self.values.items()}
                for i, key in enumerate(self.bounds)
            },
            "confidence": "95 % bootstrap intervals (half widths, *_conf)",
            "sweep": self.sweep.to_dict(),
        }

    @property
    def message(self) -> str:
        main = "ST" if self.method == "sobol" else "mu_star"
        order = np.argsort(-self.values[main])
        top = ", ".join(
            f"{list(self.bounds)[i]} {main} {self.values[main][i]:.3g}" for i in order[:3]
        )
        return (
            f"{self.method} sensitivity of {self.metric} over {len(self.sweep)} designs "
            f"({len(self.bounds)} keys): {top}"
        )

    def plot(self) -> Any:
        from rotcyl.studies.design.sensitivity_figures import sensitivity_figure

        return sensitivity_figure(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """``sensitivity.csv``, ``samples.csv`` (the sweep table), ``summary.json``, figures."""
        from rotcyl.output.writers import write_json, write_text_atomic
        from rotcyl.studies.design.sweep_result import table_pieces

        write_text_atomic(folder / "sensitivity.csv", self.to_pandas().to_csv())
        write_text_atomic(folder / "samples.csv", table_pieces(self.sweep))
        write_json(folder / "summary.json", self.to_dict())
        if figures:
            from rotcyl.studies.design.sensitivity_figures import write_sensitivity_figures

            write_sensitivity_figures(self, folder / "figures")


def run_sensitivity(
    config: EngineConfig,
    bounds: Mapping[str, Sequence[float]],
    metric: str,
    run: RunFn,
    *,
    method: str = "sobol",
    n: int = 256,
    seed: int = 0,
    workers: int = 1,
    progress: ProgressFn | None = None,
) -> Sensitivity:
    """Run the method's designs on ``config`` and estimate the indices of ``metric``.

    Raises
    ------
    ConfigError
        Bad keys, ranges, n or metric.
    RuntimeError
        A design failed (the indices need every design): its index and reason named.
    """
    x = samples(bounds, method, n, seed)
    space = from_table({k: x[:, j] for j, k in enumerate(bounds)})
    sweep = run_sweep(config, space, [metric], run, workers=workers, progress=progress)
    failed = [i for i, s in enumerate(sweep.status) if s != "ok"]
    if failed:
        raise RuntimeError(
            f"sensitivity needs every design: design {failed[0]} failed ({sweep.reason[failed[0]]})"
            f"; {len(failed)} of {len(sweep)} failed: narrow the ranges"
        )
    values = indices(bounds, method, x, sweep.values[:, 0], seed)
    return Sensitivity(
        config=config,
        metric=metric,
        method=method,
        bounds={k: (float(b[0]), float(b[1])) for k, b in bounds.items()},
        n=n,
        seed=seed,
        values=values,
        sweep=sweep,
    )
