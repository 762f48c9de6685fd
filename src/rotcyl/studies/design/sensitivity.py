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
analytic test function (Ishigami's) checks the estimators. The indices need every design,
so the study stops at the first design that fails, and before the others run it says
how many model runs it takes and, from the first one's time, about how long.

A small sample gives indices that mean nothing (S1 = 1.25 with an interval of 0.7 from
N = 8): :func:`sample_warning` says so when an interval is wider than
:data:`WIDEST_INTERVAL` (a Sobol' index is a share of the variance, so a 95 % half-width
above a tenth of it cannot rank keys), or for Morris when mu*'s interval is wider than
half the largest mu*; it is in the message and in summary.json.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.metrics import metric_info
from rotcyl.progress import ProgressFn
from rotcyl.results import Saveable
from rotcyl.studies.design.space import check_range, from_table
from rotcyl.studies.design.sweep import RunFn, Sweep, batchable, run_sweep
from rotcyl.studies.design.sweep_result import DesignFailed

if TYPE_CHECKING:  # pragma: no cover
    import pandas

METHODS = ("sobol", "morris")
#: Widest 95 % half-width of a Sobol' index that still ranks keys [-] (a tenth of the
#: variance); for Morris, of mu* relative to the largest mu*.
WIDEST_INTERVAL = {"sobol": 0.1, "morris": 0.5}
#: Columns of sensitivity.csv per method.
INDEX_COLUMNS = {
    "sobol": ("S1", "S1_conf", "ST", "ST_conf"),
    "morris": ("mu_star", "mu_star_conf", "sigma", "mu"),
}


def _problem(bounds: Mapping[str, Sequence[float]]) -> dict[str, Any]:
    if not bounds:
        raise ConfigError("a sensitivity study needs keys to vary: allowed is KEY=LOW:HIGH")
    bounds = {key: check_range(key, b, strict=True) for key, b in bounds.items()}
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


#: The seed SALib's ``sobol.analyze`` is given for ``seed = 0``: it takes a seed of 0 (a
#: falsy one) for none and draws its bootstrap resamples unseeded, so that the confidence
#: intervals of the default seed would differ from run to run.
ZERO_SEED = 2**32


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
            problem, y, calc_second_order=False, num_resamples=num_resamples,
            seed=seed if seed != 0 else ZERO_SEED,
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

    @property
    def warning(self) -> str:
        """'' when the intervals are narrow enough to rank keys, else why not (one line)."""
        return sample_warning(self.method, self.n, self.values)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return self.to_dict()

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
            "warning": self.warning or None,
            "sweep": self.sweep.to_dict(),
        }

    @property
    def message(self) -> str:
        main = "ST" if self.method == "sobol" else "mu_star"
        order = np.argsort(-self.values[main])
        top = ", ".join(
            f"{list(self.bounds)[i]} {main} {self.values[main][i]:.3g}" for i in order[:3]
        )
        warning = f"; {self.warning}" if self.warning else ""
        return (
            f"{self.method} sensitivity of {self.metric} over {len(self.sweep)} designs "
            f"({len(self.bounds)} keys): {top}{warning}"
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


def sample_warning(method: str, n: int, values: Mapping[str, FloatArray]) -> str:
    """Why indices of ``method`` from base sample ``n`` do not mean much ('' if they do).

    Parameters
    ----------
    method : {"sobol", "morris"}
    n : int
        The base sample (trajectories for Morris).
    values : mapping
        The indices (:data:`INDEX_COLUMNS`).
    """
    if method == "sobol":
        widths = {name: float(np.max(values[f"{name}_conf"])) for name in ("S1", "ST")}
        name, width = max(widths.items(), key=lambda item: item[1])
        if not width > WIDEST_INTERVAL["sobol"]:
            return ""
        return (
            f"the sample is too small for these indices to mean much: an {name} interval is "
            f"+-{width:.2g} (wider than {WIDEST_INTERVAL['sobol']:g}) at n = {n}; a larger "
            "n (a power of 2) narrows it as 1/sqrt(n)"
        )
    top = float(np.max(values["mu_star"]))
    width = float(np.max(values["mu_star_conf"]))
    if not (top > 0.0 and width > WIDEST_INTERVAL["morris"] * top):
        return ""
    return (
        f"the sample is too small for these indices to mean much: a mu_star interval is "
        f"+-{width:.3g}, more than half the largest mu_star {top:.3g}, at n = {n} "
        "trajectories; more trajectories narrow it"
    )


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
    announce: Callable[[str], None] | None = None,
    hint: str = "",
) -> Sensitivity:
    """Run the method's designs on ``config`` and estimate the indices of ``metric``.

    Parameters
    ----------
    announce : callable, optional
        Handed one line before the designs run: how many model runs the study takes and,
        when they run one by one, about how long (from the first design's time).
    hint : str
        Said after the reason when a design cannot give ``metric`` (e.g. the study that
        would).

    Raises
    ------
    ConfigError
        Bad keys, ranges, n or metric.
    RuntimeError
        A design failed (the indices need every design): its index and reason named;
        the study stops at that design.
    """
    x = samples(bounds, method, n, seed)
    space = from_table({k: x[:, j] for j, k in enumerate(bounds)})
    count = len(space)
    keys = f"{len(bounds)} key{'s' if len(bounds) != 1 else ''}"
    shown = metric if len(metric) <= 60 else quote(metric)  # a long name cut, as in errors
    runs = f"{method} sensitivity of {shown}: {count} model runs (N = {n}, {keys})"

    def estimate(seconds: float) -> None:
        if announce is not None:
            rest = count - 1  # the first ran alone; the others share the workers
            total = seconds * (1 + rest / max(1, min(workers, rest)))
            announce(
                f"{runs}; the first took {seconds:.3g} s, so about {duration(total)} "
                f"on {workers} worker{'s' if workers != 1 else ''}"
            )

    # a metric the registry does not know is announced by its error alone (one line)
    if announce is not None and batchable(config, bounds) and metric_info(metric) is not None:
        announce(f"{runs}, integrated together (batched rigid kernel)")
    try:
        sweep = run_sweep(
            config,
            space,
            [metric],
            run,
            workers=workers,
            progress=progress,
            require_all=True,
            first_done=estimate,
        )
    except DesignFailed as failed:
        raise RuntimeError(
            f"sensitivity needs every design: design {failed.index} of {count} failed "
            f"({failed.reason}); narrow the ranges" + (f", or: {hint}" if hint else "")
        ) from None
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


def duration(seconds: float) -> str:
    """``seconds`` [s] for a person: ``40 s``, ``12 min``, ``1 h 5 min``."""
    if seconds < 90.0:
        return f"{seconds:.2g} s"
    minutes = round(seconds / 60.0)
    if minutes < 60:
        return f"{minutes} min"
    return f"{minutes // 60} h {minutes % 60} min"
