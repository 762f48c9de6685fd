"""The result of an identification: estimates, statistics, predictions; tables and figures.

:class:`Identification` is what :func:`rotcyl.identify` returns: ``to_pandas()`` is the
table of ``fit.csv``, ``summary`` the document of ``summary.json``, ``message`` the lines
the command prints, ``plot()`` a figure, ``save(folder)`` every file
(:mod:`~rotcyl.studies.identify.files`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.results import Saveable
from rotcyl.studies.identify.fit import LocalFit
from rotcyl.studies.identify.keys import FitParameter
from rotcyl.studies.identify.profile import Profile
from rotcyl.studies.identify.records import Record
from rotcyl.studies.identify.residuals import channel_sizes
from rotcyl.studies.identify.uncertainty import Uncertainty

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

#: Columns of ``fit.csv`` and their units (``unit``: the key's own).
FIT_COLUMNS: dict[str, str] = {
    "key": "-",
    "unit": "-",
    "initial": "unit",
    "estimate": "unit",
    "standard_error": "unit",
    "ci95_lower": "unit",
    "ci95_upper": "unit",
    "lower_bound": "unit",
    "upper_bound": "unit",
    "at_bound": "-",
}
#: Two optima agree when their costs differ by less than this, relatively [-].
SAME_OPTIMUM = 1e-6


@dataclass(frozen=True)
class ChannelFit:
    """One channel of one record: measured, start and fitted model, noise (model vector order)."""

    record: str
    name: str
    unit: str
    index: FloatArray  # positions of its values along the record's abscissa
    measured: FloatArray
    sigma: FloatArray
    initial: FloatArray
    fitted: FloatArray
    sigma_estimated: bool

    @property
    def residual(self) -> FloatArray:
        """Fitted minus measured [unit]."""
        return self.fitted - self.measured

    def rms(self, initial: bool = False) -> float:
        """RMS of the residual at the optimum (or at the start) [unit]."""
        model = self.initial if initial else self.fitted
        return float(np.sqrt(np.mean((model - self.measured) ** 2)))


@dataclass(frozen=True)
class Identification(Saveable):
    """Parameters identified from measured records (see :mod:`rotcyl.studies.identify`).

    Attributes
    ----------
    config : EngineConfig
        The study's config (the start values).
    identified : EngineConfig
        The config with the estimates of the keys fitted for every record (what
        ``identified.toml`` holds, runnable by ``rotcyl simulate``).
    records : tuple of Record
    params : tuple of FitParameter
        The fitted parameters, record-scoped ones (``NAME:key``) included.
    estimate : ndarray
        The estimates, in ``params`` order [their units].
    uncertainty : Uncertainty
        Covariance, standard errors, intervals, correlation, singular values, findings.
    fits : tuple of LocalFit
        Every start's local optimum (the first from the config's values).
    measured, sigma, initial_model, fitted_model : ndarray
        The measured vector, its noise, and the model at the start and at the estimate.
    sigma_estimated : tuple of (str, str)
        (record, channel) whose noise was estimated from the residuals.
    profile : Profile or None
    evaluations, model_calls, noise_passes : int
        Model evaluations, calls of the evaluator, fits of the noise iteration [-].
    wall_time : float
        [s].
    """

    config: EngineConfig = field(repr=False)
    identified: EngineConfig = field(repr=False)
    records: tuple[Record, ...] = field(repr=False)
    params: tuple[FitParameter, ...]
    estimate: FloatArray
    uncertainty: Uncertainty = field(repr=False)
    fits: tuple[LocalFit, ...] = field(repr=False)
    measured: FloatArray = field(repr=False)
    sigma: FloatArray = field(repr=False)
    sigma_estimated: tuple[tuple[str, str], ...]
    initial_model: FloatArray = field(repr=False)
    fitted_model: FloatArray = field(repr=False)
    profile: Profile | None = field(repr=False, default=None)
    evaluations: int = 0
    model_calls: int = 0
    noise_passes: int = 1
    absolute_sigma: bool = False
    difference_step: float = 0.0
    wall_time: float = 0.0
    batched: tuple[str, ...] = ()
    workers: int = 1
    seed: int = 0

    # ------------------------------------------------------------------ views

    @property
    def keys(self) -> list[str]:
        """The fitted keys, in order."""
        return [p.key for p in self.params]

    @property
    def values(self) -> dict[str, float]:
        """``{key: estimate}``."""
        return {p.key: float(v) for p, v in zip(self.params, self.estimate, strict=True)}

    @property
    def best(self) -> LocalFit:
        """The local fit kept (the lowest cost)."""
        return min(self.fits, key=lambda f: f.cost)

    @property
    def identifiable(self) -> bool:
        """Every parameter is determined by the records."""
        return self.uncertainty.identifiable

    def at_bound(self) -> list[bool]:
        """Each estimate at (within 1e-6 of its scale of) a finite bound."""
        return [
            any(math.isfinite(b) and abs(x - b) <= 1e-6 * p.scale for b in (p.lower, p.upper))
            for p, x in zip(self.params, self.estimate, strict=True)
        ]

    def channels(self) -> list[ChannelFit]:
        """Every record's channels, measured beside the model, in the measured vector's order."""
        out, offset = [], 0
        estimated = set(self.sigma_estimated)
        for rec in self.records:
            for chan, size in zip(rec.channels, channel_sizes(rec), strict=True):
                part = slice(offset, offset + size)
                index = np.arange(rec.x.size)[rec.x.size - size :]
                out.append(
                    ChannelFit(
                        rec.name,
                        chan.name,
                        chan.unit,
                        index,
                        self.measured[part],
                        self.sigma[part],
                        self.initial_model[part],
                        self.fitted_model[part],
                        (rec.name, chan.name) in estimated,
                    )
                )
                offset += size
        return out

    def residual_rms(self) -> dict[str, dict[str, float]]:
        """``{record: {channel: RMS residual at the optimum}}`` [channel units]."""
        out: dict[str, dict[str, float]] = {}
        for ch in self.channels():
            out.setdefault(ch.record, {})[ch.name] = ch.rms()
        return out

    def fit_table(self) -> dict[str, list[Any]]:
        """The columns of ``fit.csv`` (:data:`FIT_COLUMNS`)."""
        u = self.uncertainty
        return {
            "key": self.keys,
            "unit": [p.unit for p in self.params],
            "initial": [p.initial for p in self.params],
            "estimate": [float(v) for v in self.estimate],
            "standard_error": [float(v) for v in u.standard_error],
            "ci95_lower": [float(v) for v in u.lower],
            "ci95_upper": [float(v) for v in u.upper],
            "lower_bound": [p.lower for p in self.params],
            "upper_bound": [p.upper for p in self.params],
            "at_bound": [int(b) for b in self.at_bound()],
        }

    def to_pandas(self) -> pandas.DataFrame:
        """The fit table (``fit.csv``) indexed by ``key``; units in ``attrs["units"]``."""
        import pandas as pd

        frame = pd.DataFrame(self.fit_table()).set_index("key")
        frame.attrs["units"] = {p.key: p.unit for p in self.params}
        return frame

    def start_spread(self) -> dict[str, Any]:
        """How the starts ended: the distinct local optima, and the spread at the best.

        Two starts reached the same optimum when their costs agree to :data:`SAME_OPTIMUM`
        of the larger of the cost and 1 (a cost is half a χ²: 1e-6 of it is nothing) and
        their estimates to 1e-3 of each parameter's scale.
        """
        scales = np.array([p.scale for p in self.params])

        def same(f: LocalFit, o: LocalFit) -> bool:
            close = abs(f.cost - o.cost) <= SAME_OPTIMUM * max(o.cost, 1.0)
            return close and bool(np.all(np.abs(f.x - o.x) <= 1e-3 * scales))

        optima: list[LocalFit] = []
        for f in sorted(self.fits, key=lambda f: f.cost):
            if not any(same(f, o) for o in optima):
                optima.append(f)
        reached = [f for f in self.fits if same(f, optima[0])]
        spread = {
            p.key: float(max(abs(f.x[i] - self.estimate[i]) for f in reached) / p.scale)
            for i, p in enumerate(self.params)
        }
        return {
            "starts": len(self.fits),
            "reached_best": len(reached),
            "distinct_optima": len(optima),
            "costs": [f.cost for f in self.fits],
            "max_relative_deviation_at_best": spread,
        }

    @property
    def message(self) -> str:
        """The lines the command prints: the fit, each estimate, each finding."""
        u = self.uncertainty
        n_rec = len(self.records)
        verdict = "identifiable" if self.identifiable else "NOT identifiable"
        lines = [
            f"identify: {len(self.params)} parameters from {n_rec} record{'s' * (n_rec > 1)} "
            f"({u.n} values): cost {self.best.cost:.6g}, s^2 = {u.s2:.4g}, condition number "
            f"{u.condition_number:.3g}; {verdict}"
        ]
        for p, x, se in zip(self.params, self.estimate, u.standard_error, strict=True):
            lines.append(f"  {p.key} = {x:.6g} +/- {se:.2g} {p.unit} (start {p.initial:.6g})")
        if self.sigma_estimated:
            names = ", ".join(f"{r}:{c}" for r, c in self.sigma_estimated)
            lines.append(f"  noise estimated from the residuals for {names}")
        if not self.best.converged:
            lines.append(f"  the fit did not converge: {self.best.message}")
        lines += [f"  {f.text}" for f in u.findings]
        return "\n".join(lines)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        from rotcyl.studies.identify.files import summary_document

        return summary_document(self)

    def plot(self, which: str | None = None) -> Figure:
        """A figure: a record's fit (its name, default the first), ``"correlation"`` or
        ``"profile"``."""
        from rotcyl.studies.identify import figures

        if which == "correlation":
            return figures.plot_correlation(self)
        if which == "profile":
            if self.profile is None:
                raise ValueError("plot('profile'): the identification has no profile (profile=KEY)")
            return figures.plot_profile(self.profile, self.params)
        name = which or self.records[0].name
        return figures.plot_record(self, name)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write fit.csv, identified.toml, residuals_<record>.csv, summary.json and figures/."""
        from rotcyl.studies.identify.files import write_identification

        write_identification(self, Path(folder), figures)
