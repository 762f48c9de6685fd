"""The metrics of a sweep's runs: dotted paths into summary.json, or one column's statistic.

``signals.<column>.<statistic>`` (``mean``, ``min``, ``max``, ``amplitude``,
``frequency_hz``) is computed from the column alone, without building the whole summary
(about 70 ms a run, for the dominant frequency of every column); any other path is looked
up in the run's summary document (``cycle.shaft_power``, ``energy_balance_residual``).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from rotcyl.errors import ConfigError
from rotcyl.metrics import STATISTICS as METRIC_STATISTICS
from rotcyl.results import SimulationResult
from rotcyl.signals import dominant_frequency
from rotcyl.summary import summary

#: The statistics of ``signals.<column>.<statistic>`` (their units: :mod:`rotcyl.metrics`).
STATISTICS = tuple(METRIC_STATISTICS)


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


def _walk(doc: Any, path: str) -> Any:
    node = doc
    for part in path.split("."):
        if not isinstance(node, Mapping) or part not in node:
            return None
        node = node[part]
    return node


def _numeric_paths(doc: Any, prefix: str = "") -> list[str]:
    out: list[str] = []
    if isinstance(doc, Mapping):
        for k, v in doc.items():
            if k == "parameters":
                continue
            out += _numeric_paths(v, f"{prefix}{k}.")
    elif isinstance(doc, int | float):
        out.append(prefix.rstrip("."))
    return out


def metric_values(
    result: SimulationResult, metrics: Sequence[str], doc: Mapping[str, Any] | None = None
) -> list[float]:
    """The metrics of one run, in order (see the module docstring for the paths).

    Parameters
    ----------
    result : SimulationResult
        The run's columns.
    metrics : sequence of str
        Metric paths.
    doc : mapping, optional
        The run's summary document; built (about 70 ms) only when a path needs it.

    Raises
    ------
    ConfigError
        A path that names no number of this run (the valid paths listed, shortened).
    """
    values: list[float] = []
    for path in metrics:
        parts = path.split(".")
        if len(parts) == 3 and parts[0] == "signals" and parts[1] in result.columns:
            if parts[2] not in STATISTICS:
                raise ConfigError(
                    f"metric {path!r} is invalid: allowed statistics are {', '.join(STATISTICS)}"
                )
            values.append(_signal(result, parts[1], parts[2]))
            continue
        if doc is None:
            doc = summary(result)
        value = _walk(doc, path)
        if not isinstance(value, int | float):  # a bool counts: True 1, False 0
            known = _numeric_paths(doc)
            shown = ", ".join(p for p in known if not p.startswith("signals."))
            raise ConfigError(
                f"metric {path!r} is not a number of this run: allowed are "
                f"signals.<column>.<{'|'.join(STATISTICS)}> and {shown}"
            )
        values.append(float(value))
    return values
