"""The metrics of a sweep's runs: dotted paths into summary.json, or one column's statistic.

``signals.<column>.<statistic>`` (``mean``, ``min``, ``max``, ``amplitude``,
``frequency_hz``) is computed from the column alone, without building the whole summary
(about 70 ms a run, for the dominant frequency of every column); any other path is looked
up in the run's summary document (``cycle.shaft_power``, ``energy_balance_residual``).

A path that names no number of any run is a user error (:class:`ConfigError`). A path a
run has but this design cannot give is not: a cycle metric of a run without a complete
revolution (``cycle.complete`` false), or an efficiency of a revolution that is not
steady (``null``, with ``efficiency_reason``), is ``nan`` with that reason, and the sweep
keeps the design as a failed row (the optimiser as infeasible). Paths that no design of a
study can give are refused before any design runs (:func:`check_study_metrics`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, NamedTuple

import numpy as np

from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.metrics import STATISTICS as METRIC_STATISTICS
from rotcyl.metrics import metric_info
from rotcyl.results import SimulationResult
from rotcyl.signals import dominant_frequency
from rotcyl.summary import summary

#: The statistics of ``signals.<column>.<statistic>`` (their units: :mod:`rotcyl.metrics`).
STATISTICS = tuple(METRIC_STATISTICS)
#: Metrics only the steady-cycle study gives (``rotcyl simulate`` has no such key).
STEADY_CYCLE_ONLY = ("cycle.converged", "cycle.cycles")
#: Summary sections of ``rotcyl simulate`` the steady-cycle study does not give.
STEADY_CYCLE_HEADS = ("cycle", "signals")


class DesignMetrics(NamedTuple):
    """The metrics of one design: ``values`` in order (``nan`` where it cannot give one)
    and ``reason``, '' when every metric was given, else why the first was not."""

    values: list[float]
    reason: str


def _signal(result: SimulationResult, column: str, stat: str) -> float:
    x = result.columns[column]
    if stat == "mean":
        return float(np.mean(x))
    if stat == "min":
        return float(np.min(x))
    if stat == "max":
        return float(np.max(x))
    if stat == "amplitude":
        return float(0.5 * np.ptp(x))
    return dominant_frequency(result.t, x)


_MISSING = object()


def _walk(doc: Any, path: str) -> tuple[Any, str]:
    """The value at ``path`` (``_MISSING`` when there is none) and why this run lacks it.

    The reason is '' unless the path ends in ``null`` (then the ``efficiency_reason`` or
    ``reason`` beside it) or passes a section of this run marked ``"complete": false``
    (then that section's ``reason``): a metric the run has but cannot give.
    """
    node = doc
    for part in path.split("."):
        if isinstance(node, Mapping) and node.get("complete") is False:
            return _MISSING, str(node.get("reason") or "its section is not complete")
        if not isinstance(node, Mapping) or part not in node:
            return _MISSING, ""
        parent, node = node, node[part]
    if node is None:
        why = parent.get("efficiency_reason") or parent.get("reason") or "null in summary.json"
        return None, str(why)
    return node, ""


def _numeric_paths(doc: Any, prefix: str = "") -> list[str]:
    out: list[str] = []
    if isinstance(doc, Mapping):
        for k, v in doc.items():
            if k == "parameters":
                continue
            out += _numeric_paths(v, f"{prefix}{k}.")
    elif isinstance(doc, int | float) or (doc is None and metric_info(prefix.rstrip(".")) is not None):
        # a null is a number this run did not give only where the registry has a number
        # (``cycle.exergy_efficiency`` of an unsteady revolution; not ``solver.event``)
        out.append(prefix.rstrip("."))
    return out


def design_metrics(
    result: SimulationResult, metrics: Sequence[str], doc: Mapping[str, Any] | None = None
) -> DesignMetrics:
    """The metrics of one design, in order (see the module docstring for the paths).

    Parameters
    ----------
    result : SimulationResult
        The run's columns.
    metrics : sequence of str
        Metric paths.
    doc : mapping, optional
        The run's summary document; built (about 70 ms) only when a path needs it.

    Returns
    -------
    DesignMetrics
        The values, ``nan`` for a metric this design cannot give, and the reason of the
        first such metric ('' when every metric was given).

    Raises
    ------
    ConfigError
        A path that names no number of this run (the valid paths listed, shortened).
    """
    values: list[float] = []
    reason = ""
    for path in metrics:
        parts = path.split(".")
        if len(parts) == 3 and parts[0] == "signals" and parts[1] in result.columns:
            if parts[2] not in STATISTICS:
                raise ConfigError(
                    f"metric {quote(path)} is invalid: allowed statistics are {', '.join(STATISTICS)}"
                )
            values.append(_signal(result, parts[1], parts[2]))
            continue
        if doc is None:
            doc = summary(result)
        value, why = _walk(doc, path)
        if why:
            values.append(math.nan)
            reason = reason or f"{path} is not available: {why}"
            continue
        if value is _MISSING or not isinstance(value, int | float):  # a bool counts: 1, 0
            known = _numeric_paths(doc)
            shown = ", ".join(p for p in known if not p.startswith("signals."))
            raise ConfigError(
                f"metric {quote(path)} is not a number of this run: allowed are "
                f"signals.<column>.<{'|'.join(STATISTICS)}> and {shown}"
            )
        values.append(float(value))
    return DesignMetrics(values, reason)


def metric_values(
    result: SimulationResult, metrics: Sequence[str], doc: Mapping[str, Any] | None = None
) -> list[float]:
    """The values of :func:`design_metrics` (``nan`` where the design cannot give one)."""
    return design_metrics(result, metrics, doc).values


def check_study_metrics(config: Any, metrics: Sequence[str], study: str) -> None:
    """Refuse, before any design runs, a metric that no design of ``study`` can give.

    Parameters
    ----------
    config : EngineConfig
        The base config (a ``cycle.*`` metric needs its ``[pneumatics]``).
    metrics : sequence of str
        Metric paths.
    study : {"simulate", "steady-cycle"}
        What each design runs.

    Raises
    ------
    ConfigError
        One line: the metric, why no design gives it and which study does.
    """
    for path in metrics:
        head = path.partition(".")[0]
        if head == "cycle" and config.pneumatics is None:
            raise ConfigError(
                f"metric {path!r} is invalid: the config has no [pneumatics] section, so no "
                "design has an air cycle; allowed are signals.<column>.<statistic> and the "
                "other numbers of summary.json (e.g. energy_balance_residual)"
            )
        if study == "simulate" and path in STEADY_CYCLE_ONLY:
            raise ConfigError(
                f"metric {path!r} is invalid with study='simulate': only the steady-cycle "
                "study gives it (study='steady-cycle', speed=W [rad/s])"
            )
        if study == "steady-cycle" and head not in STEADY_CYCLE_HEADS:
            raise ConfigError(
                f"metric {path!r} is invalid with study='steady-cycle', which gives cycle.* "
                "and signals.<column>.<statistic>: the runs of study='simulate' give it"
            )
