"""The model's prediction of each record, at the record's own abscissa.

Every record is simulated on its own config: the study's config with the record's
overrides, and the fitted values (:func:`record_values`). Per kind:

* ``coastdown``: a run of the mechanism without the air drive (``[pneumatics]``,
  ``[tank]`` and the air path are dropped: the air is off), from the record's first
  sample: ``initial.omega_block`` is its first speed (or the encoder angle's derivative
  there, from a quadratic fit over the first samples) unless overridden or fitted, and
  ``simulation.t_end`` is its duration. The encoder angle is compared from the first
  sample on (the encoder's zero needs not be the dead centre);
* ``timeseries``: a run of the config (any model, with or without air) to the record's
  last time, its columns at the record's times;
* ``torque_speed``: the cyclic steady state at each speed (the prescribed-speed study of
  the map and of ``sweep(study="steady-cycle")``), its mean shaft torque [N m], air flow
  m_air ω / 2π [kg/s] and free-air consumption [NL/min];
* ``indicator``: the steady state at the record's speed, the chamber's pressure at the
  measured angles (as ``pv-compare``: periodic linear interpolation of the simulated
  revolution of 720 samples).

Sampling. A record of uniform times (to 1e-9 of the step) is sampled by the run itself
(``simulation.output_dt`` its step), exactly at its times. Other times are read off a run
sampled 8 times finer by a cubic spline (error O(h^4) of that step).

Steady cycles are iterated to a relative change of :data:`STEADY_TOL` between revolutions
(the map's 1e-4 leaves a jump in the prediction as the count of revolutions changes with a
parameter, which a finite difference would see).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import build_config
from rotcyl.config.sections import EngineConfig
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.results import SimulationResult
from rotcyl.studies.identify.keys import FitParameter
from rotcyl.studies.identify.records import Record

#: Relative change of indicated work and air mass between revolutions at which a steady
#: cycle is taken as steady [-]; with the drive's rtol 1e-7 the change levels off near 1e-7.
STEADY_TOL = 1e-6
#: Revolutions a steady cycle may take at most [-].
STEADY_MAX_CYCLES = 60
#: Samples of the simulated revolution an indicator record is read from (as pv-compare).
INDICATOR_SAMPLES = 720
#: Finer sampling of a run read off by a spline, for records of non-uniform times [-].
SPLINE_REFINEMENT = 8
#: Samples of the start of an encoder record whose quadratic fit gives the initial speed.
ENCODER_START_SAMPLES = 7
_DRIVE_SECTIONS = ("pneumatics", "tank", "leakage", "lines", "heat")


@dataclass(frozen=True)
class RecordModel:
    """One record and the config it is simulated on (before the fitted values).

    Attributes
    ----------
    record : Record
    config : EngineConfig
        The study's config, the record's overrides, its initial state and sampling.
    exact : bool
        The run samples the record's times exactly (else a spline reads them off).
    batchable : bool
        The rigid batch (``simulate_many``) can run it with the fitted keys.
    """

    record: Record
    config: EngineConfig = field(repr=False)
    exact: bool = True
    batchable: bool = False

    @property
    def name(self) -> str:
        """The record's name."""
        return self.record.name


def _uniform_step(times: FloatArray) -> float | None:
    """The step of a uniform grid k·dt (k from an integer, t >= 0) holding ``times``, or None."""
    if times.size < 2:
        return None
    dt = float(times[-1] - times[0]) / (times.size - 1)
    k0 = times[0] / dt
    grid = (round(k0) + np.arange(times.size)) * dt
    if abs(k0 - round(k0)) > 1e-9 or np.max(np.abs(grid - times)) > 1e-9 * dt:
        return None
    return dt


def _without_drive(config: EngineConfig) -> EngineConfig:
    if config.pneumatics is None:
        return config
    data = config.to_dict()
    for section in _DRIVE_SECTIONS:
        data.pop(section, None)
    data.pop("preset", None)
    return build_config(data)


def _first_speed(record: Record) -> float:
    """The block speed at the record's first sample [rad/s] (speed, or encoder slope)."""
    chan = record.channels[0]
    if chan.name == "omega_block":
        return float(chan.values[0])
    k = min(ENCODER_START_SAMPLES, record.x.size)
    t = record.x[:k] - record.x[0]
    if k < 3:
        return float((chan.values[k - 1] - chan.values[0]) / (t[-1] if t[-1] > 0 else 1.0))
    return float(np.polyfit(t, chan.values[:k], 2)[1])


def _with(config: EngineConfig, values: Mapping[str, Any], who: str) -> EngineConfig:
    try:
        return config.with_values(dict(values))
    except ConfigError as exc:
        raise ConfigError(f"{who}: {exc}") from None


def record_model(config: EngineConfig, record: Record, keys: Sequence[str] = ()) -> RecordModel:
    """The :class:`RecordModel` of ``record`` on ``config`` (``keys``: the fitted keys).

    Raises
    ------
    ConfigError
        A bad override (the record named), or a kind the config cannot run.
    """
    who = f"record {quote(record.name)}"
    cfg = _with(config, record.overrides, who)
    kind = record.kind
    if kind in ("torque_speed", "indicator"):
        if cfg.pneumatics is None:
            raise ConfigError(
                f"{who} ({kind}) needs a [pneumatics] section: allowed is a compressed-air "
                "config (e.g. rotcyl.preset('shop-air'))"
            )
        if cfg.simulation.model != "rigid":
            raise ConfigError(
                f"{who} ({kind}): simulation.model = {cfg.simulation.model!r} is invalid: "
                "allowed is 'rigid' (the steady cycle runs on the rigid model)"
            )
        return RecordModel(record, cfg.constant_supply())
    if kind == "coastdown":
        cfg = _without_drive(cfg)
        start: dict[str, Any] = {}
        if "initial.omega_block" not in record.overrides:
            start["initial.omega_block"] = _first_speed(record)
        times = record.x - record.x[0]
    else:
        start, times = {}, record.x
    dt = _uniform_step(times)
    exact = dt is not None
    if dt is None:
        dt = float(np.min(np.diff(times))) / SPLINE_REFINEMENT
    start |= {"simulation.t_end": float(times[-1]), "simulation.output_dt": dt}
    samples = float(times[-1]) / dt + 2.0
    if samples > cfg.simulation.max_samples:
        start["simulation.max_samples"] = int(min(math.ceil(samples), 50_000_000))
    cfg = _with(cfg, start, who)
    return RecordModel(record, cfg, exact, runs_batched(cfg, keys))


def runs_batched(config: EngineConfig, keys: Sequence[str]) -> bool:
    """The rigid batch kernel runs this config and every key the fit varies (the sweep's
    rule: :func:`rotcyl.studies.sweep.batchable`)."""
    from rotcyl.studies.design.sweep import batchable

    return batchable(config, keys)


def acts_on(record: Record, key: str) -> bool:
    """Whether the config key ``key`` can change the prediction of ``record`` at all.

    Not on a coast-down: the keys of the air drive (dropped from its run). Not on a
    steady-cycle record (prescribed speed): the initial state.
    """
    section = key.partition(".")[0]
    if record.kind == "coastdown":
        return section not in _DRIVE_SECTIONS
    if record.kind in ("torque_speed", "indicator"):
        return section != "initial"
    return True


def record_values(
    params: Sequence[FitParameter], x: Sequence[float], record: Record
) -> dict[str, float]:
    """The config values a parameter vector sets in one record: the keys that act on it,
    the record's scoped keys last."""
    pairs = list(zip(params, x, strict=True))
    out = {p.config_key: float(v) for p, v in pairs if p.record is None}
    out |= {p.config_key: float(v) for p, v in pairs if p.record == record.name}
    return {k: v for k, v in out.items() if acts_on(record, k)}


# --------------------------------------------------------------------------- predictions


def _at_times(model: RecordModel, t: FloatArray, column: FloatArray) -> FloatArray:
    """``column`` sampled at ``t`` read at the record's times."""
    rec = model.record
    times = rec.x - rec.x[0] if rec.kind == "coastdown" else rec.x
    if model.exact:
        idx = np.clip(np.rint(times / model.config.simulation.output_dt).astype(int), 0, t.size - 1)
        if np.allclose(t[idx], times, rtol=0.0, atol=1e-9 * max(float(times[-1]), 1.0)):
            return column[idx]
    from scipy.interpolate import CubicSpline

    return CubicSpline(t, column)(times)


def channel_prediction(
    model: RecordModel, t: FloatArray, columns: Mapping[str, FloatArray]
) -> FloatArray:
    """The model vector of a time record (every channel, in order) from a run's columns."""
    parts = []
    for chan in model.record.channels:
        values = _at_times(model, t, np.asarray(columns[chan.name], dtype=float))
        if model.record.kind == "coastdown" and chan.name == "phi_block":
            values = values[1:] - values[0]
        parts.append(values)
    return np.concatenate(parts)


def measured_vector(record: Record) -> FloatArray:
    """The measured values of a record, in the order of its model vector."""
    parts = []
    for chan in record.channels:
        if record.kind == "coastdown" and chan.name == "phi_block":
            parts.append(chan.values[1:] - chan.values[0])
        else:
            parts.append(chan.values)
    return np.concatenate(parts)


def channel_sizes(record: Record) -> list[int]:
    """The length of each channel's part of the measured vector [-]."""
    relative = record.kind == "coastdown"
    return [c.values.size - (relative and c.name == "phi_block") for c in record.channels]


def sigma_vector(record: Record) -> list[FloatArray | None]:
    """Each channel's given noise, in the order of the model vector (None: estimated)."""
    out: list[FloatArray | None] = []
    for chan in record.channels:
        sigma = chan.sigma
        if sigma is not None and record.kind == "coastdown" and chan.name == "phi_block":
            sigma = sigma[1:]
        out.append(sigma)
    return out


def run_config(config: EngineConfig) -> SimulationResult:
    """One run of the model the config asks for (as :func:`rotcyl.simulate`, no summary)."""
    if config.pneumatics is not None:
        from rotcyl.coupled.run import simulate_pneumatic

        return simulate_pneumatic(config)
    model = config.simulation.model
    if model == "mbs":
        from rotcyl.mbs.solve import simulate_mbs

        return simulate_mbs(config)
    if model == "mbs-compliant":
        from rotcyl.mbs.compliant import simulate_compliant

        return simulate_compliant(config)
    if model == "elastic":
        from rotcyl.elastic.simulate import simulate_elastic

        return simulate_elastic(config)
    from rotcyl.rigid.simulate import simulate_rigid

    return simulate_rigid(config)


def steady_point(config: EngineConfig, record: Record, k: int) -> FloatArray:
    """The model values of steady point ``k`` of a torque_speed record (its channels)."""
    from rotcyl.coupled.cycle import steady_cycle

    speed = float(record.x[k])
    sc = steady_cycle(config, speed, tol=STEADY_TOL, max_cycles=STEADY_MAX_CYCLES)
    m = sc.metrics
    table = {
        "mean_torque": m.mean_torque,
        "air_flow": m.air_mass * speed / (2.0 * math.pi),
        "free_air_consumption": m.free_air_consumption,
    }
    return np.array([table[c.name] for c in record.channels], dtype=float)


def indicator_prediction(config: EngineConfig, record: Record) -> FloatArray:
    """The simulated chamber pressure at the measured angles [Pa] (as pv-compare)."""
    from rotcyl.studies.pv_compare.study import pressure_at_angles, simulated_revolution

    assert record.speed is not None
    _, _, angle, _, pressure, _ = simulated_revolution(
        config, record.speed, record.chamber, tol=STEADY_TOL, samples=INDICATOR_SAMPLES
    )
    return pressure_at_angles(angle, pressure, record.x)


def predict(model: RecordModel, values: Mapping[str, float]) -> FloatArray:
    """The model vector of one record with the fitted ``values`` set (one process)."""
    rec = model.record
    cfg = _with(model.config, values, f"record {quote(rec.name)} at the fitted values")
    if rec.kind == "torque_speed":
        points = [steady_point(cfg, rec, k) for k in range(rec.x.size)]
        return np.stack(points).T.reshape(-1)  # channel by channel, as measured_vector
    if rec.kind == "indicator":
        return indicator_prediction(cfg, rec)
    run = run_config(cfg)
    columns = {c.name: run[c.name] for c in rec.channels}
    return channel_prediction(model, run.t, columns)


def predict_batch(model: RecordModel, designs: Sequence[Mapping[str, float]]) -> FloatArray:
    """The model vectors of many designs of one rigid record, one stacked solve (rows)."""
    from rotcyl.rigid.batch import simulate_batch

    keys = sorted({k for d in designs for k in d})
    values = {k: np.array([d.get(k, _current(model.config, k)) for d in designs]) for k in keys}
    if not values:
        values = {"initial.omega_block": np.full(len(designs), model.config.initial.omega_block)}
    batch = simulate_batch(model.config, values)
    rows = []
    for i in range(len(designs)):
        phi, omega = batch.states[i, 0], batch.states[i, 1]
        names = {c.name for c in model.record.channels}
        if names <= {"phi_block", "omega_block"}:
            columns = {"phi_block": phi, "omega_block": omega}
        else:
            result = batch.result(i)
            columns = {n: result[n] for n in names}
        rows.append(channel_prediction(model, batch.t, columns))
    return np.stack(rows)


def _current(config: EngineConfig, key: str) -> float:
    section, _, name = key.partition(".")
    return float(getattr(getattr(config, section), name))
