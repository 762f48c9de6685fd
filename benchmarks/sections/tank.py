"""The pneumobil tank run, ``rotcyl tank pneumobil --method full``, to depletion.

The compiled BDF stepper against solve_ivp's LSODA (both on the compiled kernel): one
fresh ``rotcyl`` process each, timed once (a run takes minutes, so no repeats), with
``simulation.t_end`` set beyond the run (the preset's 5 s is the start-up), killed after
:data:`TIMEOUT`; both results printed. Its baseline, the numpy
kernel, would take tens of minutes for the whole run, so the ratio is measured on the same
engine and tank over the first :data:`SLICE` seconds (the start from rest and the first
revolutions at speed, CoolProp air on both sides): ``rotcyl simulate pneumobil``, fresh
processes, kernel compiled against numpy, interleaved.
"""

from __future__ import annotations

import json
import subprocess
from collections.abc import Callable

from timing import Row, finish, print_row, run_command

from sections.common import Context, kernel_rows, kernel_set

TIMEOUT = 25 * 60.0
T_END = 400.0
#: Simulated seconds of the like-with-like slice [s].
SLICE = 2.0


def _slice(ctx: Context, kernel: str, t_end: float) -> Callable[[], float]:
    # the kernels alone, on one integrator (the preset's BDF would be solve_ivp's on numpy)
    args = ctx.rotcyl("simulate", "pneumobil", "--set", f"simulation.t_end={t_end}",
                      "--set", kernel_set(kernel), "--set", "simulation.method=LSODA",
                      "--out", str(ctx.work / f"tank-{kernel}"), "--overwrite",
                      "--no-progress", "--no-figures")  # fmt: skip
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
    """The full run as a user runs it (the preset's compiled BDF stepper) against
    solve_ivp's LSODA, one run each.

    Both on the compiled kernel, in fresh processes after a short warm-up run of each (the
    disk caches filled), the new side first; both results printed (run time, shaft work,
    air used), the ratio old / new.
    """
    print(f"tank: rotcyl tank pneumobil --method full, compiled BDF stepper vs solve_ivp "
          f"LSODA (one run each, timeout {TIMEOUT / 60:.0f} min)", flush=True)
    row = Row("tank", "rotcyl tank pneumobil --method full, to depletion (end to end)",
              "the preset: method BDF (compiled stepper)", "method LSODA (solve_ivp)",
              timing="end to end", target="<= 30 s")
    results = {}
    for side, method in (("a", "BDF"), ("b", "LSODA")):
        out = ctx.work / f"tank-full-{method}"
        warm = ctx.rotcyl("simulate", "pneumobil", "--set", "simulation.t_end=0.05", "--set",
                          f"simulation.method={method}", "--out", str(out), "--overwrite",
                          "--no-progress", "--no-figures")
        run_command(warm, ctx.env)
        # the preset's own method (BDF) as a user runs it; LSODA set
        chosen = () if method == "BDF" else ("--set", f"simulation.method={method}")
        args = ctx.rotcyl("tank", "pneumobil", "--method", "full", "--set",
                          f"simulation.t_end={T_END}", *chosen, "--out", str(out),
                          "--overwrite", "--no-progress")  # fmt: skip
        try:
            setattr(row, f"{side}_times", [run_command(args, ctx.env, timeout=TIMEOUT)])
        except subprocess.TimeoutExpired:
            print(f"  {method}: > {TIMEOUT / 60:.0f} min (killed)", flush=True)
            continue
        doc = json.loads((out / "summary.json").read_text(encoding="utf-8"))
        results[method] = doc
        print(f"  {method}: {doc['run_time_s']:.4f} s to depletion, {doc['shaft_work_J']:.1f} J "
              f"shaft work, {doc['air_used_kg']:.5f} kg air "
              f"({getattr(row, side + '_times')[0]:.1f} s wall)", flush=True)
    if row.a_times:
        row.met = row.a_median <= 30.0
    if len(results) == 2:
        new, old = results["BDF"], results["LSODA"]
        row.note = (
            f"one run each; run time {new['run_time_s']:.4f} vs {old['run_time_s']:.4f} s, "
            f"shaft work {new['shaft_work_J']:.1f} vs {old['shaft_work_J']:.1f} J"
        )
    else:
        row.note = "one run each (too long for repeats)"
    print_row(finish(row))
    ctx.rows.append(row)
