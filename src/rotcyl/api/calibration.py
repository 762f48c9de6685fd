"""Calibration: config keys fitted to measured records, with their uncertainty.

``identify``  weighted least squares over coast-downs, torque-speed points, indicator
              records and time series; standard errors, intervals, correlations and the
              combinations the records cannot determine (``docs/identify.md``)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from rotcyl.config.sections import EngineConfig
from rotcyl.progress import progress_bar

if TYPE_CHECKING:  # pragma: no cover - the study is imported when called
    from rotcyl.studies.identify.records import Record
    from rotcyl.studies.identify.result import Identification


def identify(
    config: EngineConfig,
    records: Sequence[str | Path | tuple[str | Path, Mapping[str, Any]] | Record],
    fit: Mapping[str, Sequence[float] | None] | Sequence[str],
    *,
    kind: str | None = None,
    sigma: float | None = None,
    initial_speed: Literal["fit", "first"] = "fit",
    starts: int = 1,
    seed: int = 0,
    workers: int = 1,
    profile: str | None = None,
    absolute_sigma: bool = False,
    max_nfev: int = 200,
    progress: bool = False,
) -> Identification:
    """Identify config keys from measured records: weighted least squares with uncertainty.

    Parameters
    ----------
    config : EngineConfig
        The engine; its values of the fitted keys are the start.
    records : sequence
        Measured records: CSV files (``coastdown``, ``torque_speed``, ``indicator`` or
        ``timeseries``, named in the file's ``[record]`` table or by ``kind``), each a path,
        a ``(path, {option or config key: value})`` pair (``{"mass.output2_inertia":
        0.05}``: that record ran with a known added inertia), or a
        :class:`~rotcyl.studies.identify.Record` (:mod:`rotcyl.studies.identify.records`).
    fit : mapping or sequence of str
        ``{key: (low, high) | None}``: the numeric config keys to fit, with bounds inside
        the key's valid range (None: that range); ``NAME:key`` fits a key for record NAME
        only.
    kind : str, optional
        The kind of records that name none.
    sigma : float, optional
        The noise of single-channel records that give none, in their column's unit;
        otherwise estimated from the residuals.
    initial_speed : {"fit", "first"}
        A coast-down's initial speed, when its record does not set
        ``initial.omega_block``: fitted as ``NAME:initial.omega_block`` (its first sample is
        as noisy as the others), or taken from the first sample.
    starts, seed : int
        Local fits from the config's values and ``starts - 1`` Latin-hypercube points in
        the bounds (seeded); the best is kept, every optimum reported.
    workers : int
        Processes for the model runs that cannot be batched (rigid coast-downs and time
        records are integrated together through the batch of :func:`simulate_many`).
    profile : str, optional
        A fitted key whose profile likelihood is computed.
    absolute_sigma : bool
        The given sigma are exact: covariance (JᵀJ)⁻¹ and normal intervals, instead of
        s²(JᵀJ)⁻¹ and t intervals.
    max_nfev : int
        Residual evaluations of one local fit at most.
    progress : bool
        A progress bar of the model evaluations on stderr (only on a terminal).

    Returns
    -------
    Identification
        ``values``, ``to_pandas()`` (fit.csv), ``uncertainty`` (covariance, standard
        errors, 95 % intervals, correlation, singular values, findings), ``identified``
        (the config with the estimates), ``summary``, ``message``, ``plot()``,
        ``save(folder)``.

    Raises
    ------
    ConfigError
        A record, key, bound or option that cannot be used (one line naming it).
    SolverError
        A model run failed.

    Examples
    --------
    A coast-down made by the model itself with a known block damping, fitted from a start
    40 % off; its initial speed is given, so that only the damping is fitted:

    >>> import pathlib, tempfile, rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=1", "simulation.output_dt=0.05",
    ...                               "damping.block=0.05"])
    >>> run = rotcyl.simulate(cfg)
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "coast.csv"
    >>> rows = ["t [s],omega [rad/s]"]
    >>> rows += [f"{t!r},{w!r}" for t, w in zip(run["t"].tolist(), run["omega_block"].tolist())]
    >>> _ = path.write_text("\\n".join(rows))
    >>> ident = rotcyl.identify(cfg.with_values({"damping.block": 0.03}),
    ...                         [(path, {"kind": "coastdown", "initial.omega_block": 20.0})],
    ...                         {"damping.block": (0.0, 1.0)})
    >>> round(ident.values["damping.block"], 9), ident.identifiable
    (0.05, True)
    >>> list(ident.to_pandas().columns[:3])
    ['unit', 'initial', 'estimate']
    >>> folder.cleanup()
    """
    from rotcyl.studies.identify import identify as _identify

    with progress_bar("identify", 1.0, "%", progress) as bar:
        return _identify(
            config,
            records,
            fit,
            kind=kind,
            sigma=sigma,
            initial_speed=initial_speed,
            starts=starts,
            seed=seed,
            workers=workers,
            profile=profile,
            absolute_sigma=absolute_sigma,
            max_nfev=max_nfev,
            progress=bar,
        )
