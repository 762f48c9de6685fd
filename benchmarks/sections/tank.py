"""The pneumobil tank run, ``rotcyl tank pneumobil --method full``, to depletion.

One fresh ``rotcyl`` process, timed once (a run takes minutes, so no repeats), with ``simulation.t_end`` set beyond the run
(the preset's 5 s is the start-up), killed after :data:`TIMEOUT`. Its baseline, the numpy
kernel, would take tens of minutes for the whole run, so the ratio is measured on the same
engine and tank over the first :data:`SLICE` seconds (the start from rest and the first
revolutions at speed, CoolProp air on both sides): ``rotcyl simulate pneumobil``, fresh
processes, kernel compiled against numpy, interleaved.
"""

from __future__ import annotations

import subprocess
from collections.abc import Callable

from timing import Row, finish, print_row, run_command

from sections.common import Context, kernel_rows, kernel_set

TIMEOUT = 25 * 60.0
T_END = 400.0
#: Simulated seconds of the like-with-like slice [s].
SLICE = 2.0


def _slice(ctx: Context, kernel: str, t_end: float) -> Callable[[], float]:
    args = ctx.rotcyl("simulate", "pneumobil", "--set", f"simulation.t_end={t_end}",
                      "--set", kernel_set(kernel), "--out", str(ctx.work / f"tank-{kernel}"),
                      "--overwrite", "--no-progress", "--no-figures")
    return lambda: run_command(args, ctx.env)


def run(ctx: Context) -> None:
    """The slice, compiled against numpy; then the full run, one side, one repeat."""
    print(f"tank: rotcyl simulate pneumobil, t_end {SLICE:g} s, kernel compiled vs numpy",
          flush=True)
    row = Row("tank", f"rotcyl simulate pneumobil t_end={SLICE:g} s, CoolProp air (end to end)",
              "", "", timing="end to end", target="- (the full run's baseline)")
    timings = kernel_rows(ctx, row, lambda k: _slice(ctx, k, SLICE),
                          warm=lambda k: _slice(ctx, k, 0.05))
    if timings is not None:
        row.note = "ratio = numpy / compiled; --no-figures"
    print_row(finish(row))
    ctx.rows.append(row)
    _full(ctx)


def _full(ctx: Context) -> None:
    """One row, one side, one repeat."""
    print(f"tank: rotcyl tank pneumobil --method full (one run, timeout {TIMEOUT / 60:.0f} min)",
          flush=True)
    row = Row("tank", "rotcyl tank pneumobil --method full, to depletion (end to end)",
              "kernel auto, 1 run", timing="end to end", target="<= 3 min")
    args = ctx.rotcyl("tank", "pneumobil", "--method", "full", "--set",
                      f"simulation.t_end={T_END}", "--out", str(ctx.work / "tank"),
                      "--overwrite", "--no-progress")
    try:
        row.a_times = [run_command(args, ctx.env, timeout=TIMEOUT)]
        row.met = row.a_median <= 180.0
        row.this_run = f"{row.a_median / 60:.1f} min"
    except subprocess.TimeoutExpired:
        row.this_run = f"> {TIMEOUT / 60:.0f} min (killed)"
        row.met = False
    row.note = "a single run (too long for repeats)"
    print_row(finish(row))
    ctx.rows.append(row)
