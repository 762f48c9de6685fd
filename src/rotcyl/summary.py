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

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.results import Outcome, SimulationResult
from rotcyl.signals import signal_metrics, signal_metrics_consuming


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


#: Derived columns a summary of lazy columns computes in one pass of their group [-]: each
#: is a column of memory while it waits for its metrics; fewer passes cost more time.
SUMMARY_COLUMNS_PER_PASS = 2


def signals(result: SimulationResult) -> dict[str, dict[str, float]]:
    """summary.json's ``signals``: :func:`signal_metrics` of every column but ``t``.

    Lazy columns (a rigid run) are summarised without ever holding them all: held columns
    as they are, the others computed :data:`SUMMARY_COLUMNS_PER_PASS` at a time in a pass
    of their group and used up by :func:`signal_metrics_consuming` (the same numbers).
    """
    names = [n for n in result.column_names if n != "t"]
    columns = result.columns
    if not isinstance(columns, LazyColumns):
        return {name: signal_metrics(result.t, columns[name]) for name in names}
    out: dict[str, dict[str, float]] = {}
    for group in columns.groups_of(names):
        for i in range(0, len(group), SUMMARY_COLUMNS_PER_PASS):
            part = group[i : i + SUMMARY_COLUMNS_PER_PASS]
            held = columns.held(part[0]) if len(part) == 1 else None
            if held is not None:
                out[part[0]] = signal_metrics(result.t, held)
                continue
            computed = columns.compute(part)
            for name in part:
                out[name] = signal_metrics_consuming(result.t, computed.pop(name))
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
