"""``identify``: the parameter identification study, from records and keys to its result.

1. read each record (:mod:`~rotcyl.studies.identify.records`) and build its config
   (:func:`~rotcyl.studies.identify.residuals.record_model`);
2. check the keys to fit (:mod:`~rotcyl.studies.identify.keys`); a coast-down whose
   initial speed is not given gets it as a parameter of its own, ``NAME:initial.omega_block``
   (its first sample is noisy like the others), unless ``initial_speed="first"``;
3. fit (:mod:`~rotcyl.studies.identify.fit`), from every start, with the noise estimated
   where the records give none;
4. the statistics and identifiability at the optimum
   (:mod:`~rotcyl.studies.identify.uncertainty`), and the profile of one key if asked
   (:mod:`~rotcyl.studies.identify.profile`);
5. the predictions at the start and at the optimum, for the files and figures.

Pure: no files are written; the records are read.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.studies.identify.fit import Problem, multi_start
from rotcyl.studies.identify.jacobian import Evaluator, difference_step, model_noise
from rotcyl.studies.identify.keys import FitParameter, fit_parameter, parse_fit, valid_range
from rotcyl.studies.identify.profile import profile as profile_of
from rotcyl.studies.identify.records import Record, read_record
from rotcyl.studies.identify.residuals import (
    RecordModel,
    channel_sizes,
    measured_vector,
    record_model,
    runs_batched,
    sigma_vector,
)
from rotcyl.studies.identify.result import Identification
from rotcyl.studies.identify.uncertainty import uncertainty

#: Most starts of a multi-start fit [-].
MAX_STARTS = 1000
#: Model evaluations the progress bar expects of one start, per parameter vector row [-].
_ROWS_PER_START = 12

RecordSpec = str | Path | tuple[str | Path, Mapping[str, Any]] | Record


def _integer(name: str, value: Any, low: int, high: int) -> int:
    if (
        isinstance(value, bool)
        or not isinstance(value, int | np.integer)
        or not low <= value <= high
    ):
        raise ConfigError(
            f"{name} = {value!r} is invalid: allowed is an integer {low} <= {name} <= {high}"
        )
    return int(value)


def load_records(
    config: EngineConfig, records: Sequence[RecordSpec], kind: str | None, sigma: float | None
) -> list[Record]:
    """The records as read: paths, ``(path, options)`` pairs or :class:`Record` objects."""
    if isinstance(records, str | Path | Record):
        records = [records]
    if not records:
        raise ConfigError("records is empty: allowed is at least one measured record (a CSV file)")
    if sigma is not None and not (
        isinstance(sigma, int | float) and math.isfinite(sigma) and sigma > 0
    ):
        raise ConfigError(
            f"sigma = {sigma!r} is invalid: allowed is a number > 0 (the column's unit)"
        )
    ambient = config.pneumatics.ambient_pressure if config.pneumatics is not None else 101325.0
    out: list[Record] = []
    for spec in records:
        if isinstance(spec, Record):
            out.append(spec)
            continue
        path, options = spec if isinstance(spec, tuple) else (spec, {})
        out.append(read_record(path, options, kind=kind, sigma=sigma, ambient_pressure=ambient))
    names = [r.name for r in out]
    for name in names:
        if names.count(name) > 1:
            raise ConfigError(
                f"records: two records are named {quote(name)}: allowed are distinct names "
                "(rename a file, or give it name = ... in its [record] table)"
            )
    return out


def _initial_speed_parameters(
    models: Sequence[RecordModel], params: Sequence[FitParameter]
) -> list[FitParameter]:
    """``NAME:initial.omega_block`` of each coast-down whose initial speed is not set."""
    fitted = {(p.record, p.config_key) for p in params}
    out = []
    for m in models:
        rec = m.record
        if rec.kind != "coastdown" or "initial.omega_block" in rec.overrides:
            continue
        if (rec.name, "initial.omega_block") in fitted or (None, "initial.omega_block") in fitted:
            continue
        start = m.config.initial.omega_block
        lo, hi, _, _ = valid_range("initial.omega_block")
        out.append(
            fit_parameter(
                f"{rec.name}:initial.omega_block", "initial.omega_block", rec.name, start, (lo, hi)
            )
        )
    return out


def _check_points(models: Sequence[RecordModel], params: Sequence[FitParameter]) -> None:
    total = 0
    for m in models:
        acting = sum(1 for p in params if p.record in (None, m.name))
        points = measured_vector(m.record).size
        total += points
        if points < acting:
            raise ConfigError(
                f"record {quote(m.name)} has {points} measured values: allowed are at least as "
                f"many as the parameters that act on it ({acting})"
            )
    if total <= len(params):
        raise ConfigError(
            f"records hold {total} measured values for {len(params)} parameters: allowed are "
            "more values than parameters (the noise is estimated from the rest)"
        )


def identify(
    config: EngineConfig,
    records: Sequence[RecordSpec],
    fit: Mapping[str, Sequence[float] | None] | Sequence[str],
    *,
    kind: str | None = None,
    sigma: float | None = None,
    initial_speed: str = "fit",
    starts: int = 1,
    seed: int = 0,
    workers: int = 1,
    profile: str | None = None,
    absolute_sigma: bool = False,
    max_nfev: int = 200,
    progress: ProgressFn | None = None,
) -> Identification:
    """Fit config keys to measured records (module docstring; :func:`rotcyl.identify`)."""
    begin = time.perf_counter()
    starts = _integer("starts", starts, 1, MAX_STARTS)
    workers = _integer("workers", workers, 1, 4096)
    max_nfev = _integer("max_nfev", max_nfev, 1, 100_000)
    seed = _integer("seed", seed, 0, 2**32 - 1)
    if initial_speed not in ("fit", "first"):
        raise ConfigError(
            f"initial_speed = {initial_speed!r} is invalid: allowed are 'fit' and 'first'"
        )
    recs = load_records(config, records, kind, sigma)
    models = [record_model(config, r) for r in recs]
    params = parse_fit(config, fit, {m.name: m.config for m in models})
    if initial_speed == "fit":
        params += _initial_speed_parameters(models, params)
    if profile is not None and profile not in [p.key for p in params]:
        raise ConfigError(
            f"profile = {profile!r} is invalid: allowed is one of the fitted keys "
            f"({', '.join(p.key for p in params)})"
        )
    models = [
        dataclasses.replace(
            m,
            batchable=runs_batched(
                m.config, [p.config_key for p in params if p.record in (None, m.name)]
            ),
        )
        for m in models
    ]
    _check_points(models, params)
    measured = np.concatenate([measured_vector(m.record) for m in models])
    groups, given, offset = [], [], 0
    for m in models:
        for sig, size in zip(sigma_vector(m.record), channel_sizes(m.record), strict=True):
            groups.append(slice(offset, offset + size))
            given.append(sig)
            offset += size
    p = len(params)
    budget = (starts * _ROWS_PER_START + (2 * 6 * 6 if profile else 0)) * (2 * p + 2) * len(models)
    with Evaluator(models, params, workers, progress, budget) as evaluator:
        problem = Problem(
            evaluator, measured, groups, given, params, difference_step(models), model_noise(models)
        )
        x0 = np.array([q.initial for q in params])
        initial_model = evaluator(x0[None, :])[0]
        best, fits, passes = multi_start(problem, starts, seed, max_nfev)
        jac = problem.weighted_jacobian(best.x)
        weighted = problem.residuals(best.x)
        unc = uncertainty(jac, weighted, best.x, params, [r.kind for r in recs], absolute_sigma)
        prof = None
        if profile is not None:
            k = [q.key for q in params].index(profile)
            s2 = 1.0 if absolute_sigma else unc.s2  # the scale of the covariance
            prof = profile_of(problem, best.x, k, float(unc.standard_error[k]), s2, unc.quantile)
        fitted_model = evaluator(best.x[None, :])[0]
        evaluations, calls = evaluator.evaluations, evaluator.calls
    if progress is not None:
        progress(1.0)
    estimates = {
        q.config_key: float(v) for q, v in zip(params, best.x, strict=True) if q.record is None
    }
    identified = config.with_values(estimates)
    estimated = tuple(
        (m.name, chan.name)
        for m in models
        for sig, chan in zip(sigma_vector(m.record), m.record.channels, strict=True)
        if sig is None
    )
    return Identification(
        config=config,
        identified=identified,
        records=tuple(recs),
        params=tuple(params),
        estimate=best.x,
        uncertainty=unc,
        fits=tuple(fits),
        measured=measured,
        sigma=problem.sigma.copy(),
        sigma_estimated=estimated,
        initial_model=initial_model,
        fitted_model=fitted_model,
        profile=prof,
        evaluations=int(evaluations),
        model_calls=int(calls),
        noise_passes=int(passes),
        absolute_sigma=bool(absolute_sigma),
        difference_step=float(problem.step),
        wall_time=time.perf_counter() - begin,
        batched=tuple(m.name for m in models if m.batchable),
        workers=workers,
        seed=seed,
    )
