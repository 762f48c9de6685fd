"""The ``summary.json`` document of one run (docs/conventions.md, section 7).

:func:`summary` is the document, :func:`signals` the metrics of every column in it,
computed without ever holding a run's lazy columns whole.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.lazy_columns import LazyColumns
from rotcyl.output.writers import version
from rotcyl.signals import metrics_of

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.results import Outcome, SimulationResult


def summary(result: SimulationResult, extra: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The summary.json document of one run (docs/conventions.md, section 7)."""
    out: dict[str, Any] = {
        "rotcyl_version": version(),
        "model": result.model,
        "parameters": result.config.to_dict(),
        "signals": signals(result),
        "energy_balance_residual": result.energy_balance_residual(),
        "constraint_residual": result.constraint_residual
        if result.constraint_residual is not None
        else 0.0,
        "solver": result.solver,
    }
    losses = _friction_losses(result)
    if losses:
        out["friction_losses"] = losses
    if extra:
        out.update(extra)
    return out


#: Values of the columns a summary windows at once [-] (4 MB): a short run's columns go
#: through one spectrum together (20 001 samples: 26 columns a batch), a long run's a
#: few at a time (never fewer than :data:`SUMMARY_COLUMNS_PER_PASS`) ...
SUMMARY_BATCH_VALUES = 1 << 19
#: ... and all the columns of a run at once if they hold this many values at most [-]
#: (8 MB: a rigid run of 20 001 samples, 34 columns, in one batch).
SUMMARY_ONE_BATCH_VALUES = 1 << 20
#: Lazy columns computed per pass of their group at least [-]: each is a column of memory
#: while it waits for its metrics; fewer passes cost more time.
SUMMARY_COLUMNS_PER_PASS = 2


def signals(result: SimulationResult) -> dict[str, dict[str, float]]:
    """summary.json's ``signals``: :func:`~rotcyl.signals.signal_metrics` of every column
    but ``t``, computed in batches of columns that share one spectrum computation
    (:func:`~rotcyl.signals.metrics_of`).

    Lazy columns that are not held (a long rigid run) are computed a batch at a time in
    one pass of their group and used up by the spectrum (windowed in place); held columns
    are copied into the batch's window.
    """
    names = [n for n in result.column_names if n != "t"]
    columns = result.columns
    n = len(result.t)
    per_batch = max(SUMMARY_COLUMNS_PER_PASS, SUMMARY_BATCH_VALUES // max(n, 1))
    if len(names) * n <= SUMMARY_ONE_BATCH_VALUES:
        per_batch = max(per_batch, len(names))
    lazy = isinstance(columns, LazyColumns)
    order = [n for group in columns.groups_of(names) for n in group] if lazy else names
    out: dict[str, dict[str, float]] = {}
    for i in range(0, len(order), per_batch):
        part = order[i : i + per_batch]
        if lazy and any(columns.held(k) is None for k in part):
            computed = columns.compute(part)
            owned = {k: columns.held(k) is None for k in part}
            values = [computed.pop(k) for k in part]
            metrics = metrics_of(result.t, values, consume=[owned[k] for k in part])
        else:
            metrics = metrics_of(result.t, [columns[k] for k in part])
        out.update(zip(part, metrics, strict=True))
    return {name: out[name] for name in names}


def _friction_losses(result: SimulationResult) -> dict[str, Any]:
    """Each friction couple's energy over the run [J] and share of the total [-], if any."""
    prefix = "power_loss_"
    names = [n for n in result.column_names if n.startswith(prefix)]
    if not names:
        return {}
    t = result.t
    energy = {
        n[len(prefix) :]: float(
            np.sum(0.5 * (result.columns[n][1:] + result.columns[n][:-1]) * np.diff(t))
        )
        for n in names
    }
    total = sum(energy.values())
    return {
        "energy_j": energy,
        "share": {k: (v / total if total > 0.0 else 0.0) for k, v in energy.items()},
        "total_j": total,
        "method": "trapezoidal rule over the samples of power_loss_<couple>",
    }


def outcome_lines(summary: Mapping[str, Any], outcome: Outcome) -> list[str]:
    """The lines an air-driven run's message adds: a stall, the last revolution's metrics.

    ``summary`` is the run's ``summary.json`` document, ``outcome`` its
    :class:`~rotcyl.results.Outcome`.
    """
    lines = []
    if outcome.stalled:
        reason = outcome.stall_reason or "the block speed fell to zero"
        lines.append(f"stalled at t = {outcome.stall_time:g} s: {reason}")
    cycle = summary.get("cycle", {})
    if not cycle.get("complete"):
        return [*lines, "no complete revolution: no cycle metrics"]
    efficiency = cycle.get("exergy_efficiency")
    shown = (
        f"exergy efficiency {efficiency:.3g}"
        if efficiency is not None
        else f"no efficiency ({cycle.get('efficiency_reason') or 'not steady'})"
    )
    lines.append(
        f"last revolution: {cycle['omega_mean']:.4g} rad/s, mean torque "
        f"{cycle['mean_torque']:.4g} N m, shaft power {cycle['shaft_power']:.4g} W, "
        f"air {cycle['free_air_consumption']:.4g} NL/min, {shown}"
    )
    return lines
