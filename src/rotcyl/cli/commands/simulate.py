"""``rotcyl simulate``: one run of a config, its files and the outcome in a line or three."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

from rotcyl.cli.arguments import PROGRESS, progress, run_arguments
from rotcyl.cli.command import Study
from rotcyl.cli.commands.export import FORMAT
from rotcyl.cli.library import api

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.results import Run


def message(run: Run, args: argparse.Namespace) -> str:
    """The lines ``rotcyl simulate`` prints: the run, and for the air drive its outcome."""
    lines = [
        f"{run.model} run of {float(run.t[-1]):g} s written to {args.out} "
        f"(energy balance residual {run.energy_balance_residual():.2e})"
    ]
    if run.config.pneumatics is None:
        return lines[0]
    if run.outcome.stalled:
        reason = run.outcome.stall_reason or "the block speed fell to zero"
        lines.append(f"stalled at t = {run.outcome.stall_time:g} s: {reason}")
    cycle = run.summary["cycle"]
    if cycle["complete"]:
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
    else:
        lines.append("no complete revolution: no cycle metrics")
    return "\n".join(lines)


COMMANDS = (
    Study(
        "simulate",
        help="one run: timeseries.csv, summary.json, figures/",
        arguments=(*run_arguments(), PROGRESS, FORMAT),
        call=lambda args, config: api.simulate(config, progress=progress(args)),
        message=message,
        save=lambda args: {"format": args.format},
    ),
)
