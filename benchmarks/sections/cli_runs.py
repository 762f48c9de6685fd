"""End to end through the CLI: the 10 x 10 shop-air map on 2 workers, and a 1 s start-up.

Each repeat is a fresh ``rotcyl`` process (what a user's command costs: start-up, imports,
the run, the files and figures), kernel compiled against numpy via ``--set
simulation.kernel=...``, interleaved. Disk caches (derivation, compiled code) are warmed by
one untimed smaller run of each kernel first; the derivation cache is this bench's own.
"""

from __future__ import annotations

import json
import statistics
from collections.abc import Callable
from pathlib import Path

from timing import Row, finish, interleave, print_row, run_command

from sections.common import Context, kernel_rows, kernel_set

MAP = ["--speeds", "20:200:10", "--pressures", "4e5:1e6:10", "--workers", "2"]
MAP_WARM = ["--speeds", "50:100:2", "--pressures", "5e5:6e5:2", "--workers", "2"]


def _cli(ctx: Context, command: list[str], kernel: str, out: str) -> Callable[[], float]:
    args = ctx.rotcyl(*command, "--out", str(ctx.work / out), "--overwrite", "--no-progress",
                      "--set", kernel_set(kernel))
    return lambda: run_command(args, ctx.env)


def _map_run(args: list[str], env: dict[str, str], summary: Path, computes: list[float]
             ) -> Callable[[], float]:
    """One ``rotcyl map`` process: its wall time [s]; the map's own wall time (the
    computation, ``wall_time_s`` of its summary.json) appended to ``computes``."""

    def run() -> float:
        elapsed = run_command(args, env)
        computes.append(float(json.loads(summary.read_text())["wall_time_s"]))
        return elapsed

    return run


def run_map(ctx: Context) -> None:
    """The 10 x 10 map (speeds 20..200 rad/s, 0.4..1 MPa) on 2 workers: with and without
    figures (kernel auto), then kernel compiled against numpy (with figures).

    The rows print the parts of the run (medians): the computation (the map's own wall
    time, loading the compiled kernel included), the start and the files (the run without
    figures less its computation: interpreter, imports, config, map.csv, summary.json) and
    the figures (the run with figures less the run without).
    """
    print("map: rotcyl map shop-air 10 x 10, 2 workers", flush=True)
    warm = ctx.rotcyl("map", "shop-air", *MAP_WARM, "--out", str(ctx.work / "map-warm"),
                      "--overwrite", "--no-progress")
    run_command(warm, ctx.env)  # the disk caches (derivation, compiled code)
    sides, computes = {}, {}
    for flags, label in (((), "with figures"), (("--no-figures",), "--no-figures")):
        out = ctx.work / "map"
        args = ctx.rotcyl("map", "shop-air", *MAP, *flags, "--out", str(out),
                          "--overwrite", "--no-progress")
        computes[label] = []
        sides[label] = _map_run(args, ctx.env, out / "summary.json", computes[label])
    timings = interleave(sides["with figures"], sides["--no-figures"], ctx.repeats,
                         warmup=False)
    compute = statistics.median(computes["--no-figures"] + computes["with figures"])
    bare = statistics.median(timings.b)
    parts = (f"parts: compute {compute:.2f} s, start and files {bare - compute:.2f} s, "
             f"figures {statistics.median(timings.a) - bare:.2f} s")
    print(f"   {parts}")
    for label, times, target in (("with figures", timings.a, 2.5),
                                 ("--no-figures", timings.b, 1.5)):
        row = Row("map", f"rotcyl map shop-air 10x10, 2 workers, {label} (end to end)",
                  f"rotcyl map {label}", timing="end to end", target=f"<= {target} s")
        row.a_times = times
        row.met = row.a_median <= target
        row.note = f"a fresh process each: start-up, imports, 100 steady cycles, files; {parts}"
        print_row(finish(row))
        ctx.rows.append(row)
    _map_methods(ctx)
    row = Row("map", "rotcyl map shop-air 10x10, 2 workers, kernel compiled vs numpy (end to end)",
              "", "", timing="end to end", target="-")
    timings = kernel_rows(
        ctx, row,
        lambda k: _cli(ctx, ["map", "shop-air", *MAP], k, f"map-{k}"),
        warm=lambda k: _cli(ctx, ["map", "shop-air", *MAP_WARM], k, f"map-warm-{k}"),
    )
    if timings is not None:
        row.note = "ratio = numpy / compiled"
    else:
        row.this_run = f"numpy {row.b_median:.1f} s"
    print_row(finish(row))
    ctx.rows.append(row)


def _map_methods(ctx: Context) -> None:
    """The same map --no-figures with ``simulation.method = "BDF"`` (the compiled BDF
    stepper, loaded before the workers fork) against the preset's LSODA (odeint's loop
    around the compiled right-hand side); the two agree to about 1e-6 of each metric
    (tests/studies/map/test_map.py)."""
    sides = {}
    for method in ("BDF", "LSODA"):
        out = ctx.work / f"map-{method}"
        args = ctx.rotcyl("map", "shop-air", *MAP, "--no-figures", "--out", str(out),
                          "--overwrite", "--no-progress", "--set", f"simulation.method={method}")
        run_command(args, ctx.env)  # the stepper's disk cache
        sides[method] = (lambda a=args: run_command(a, ctx.env))
    timings = interleave(sides["BDF"], sides["LSODA"], ctx.repeats, warmup=False)
    row = Row("map", "rotcyl map shop-air 10x10, 2 workers, --no-figures, BDF vs LSODA (end to end)",
              "simulation.method=BDF", "simulation.method=LSODA (the preset's)",
              timing="end to end", target="-")
    row.a_times, row.b_times = timings.a, timings.b
    row.note = "ratio = LSODA / BDF; the same points to about 1e-6"
    print_row(finish(row))
    ctx.rows.append(row)


def run_startup(ctx: Context) -> None:
    """``rotcyl simulate shop-air`` with t_end 1 s: the start-up from rest under load."""
    print("startup: rotcyl simulate shop-air, t_end 1 s, kernel compiled vs numpy", flush=True)
    row = Row("startup", "rotcyl simulate shop-air t_end=1 s (end to end)", "", "",
              timing="end to end", target="- (issue 13: end to end)")
    cmd = ["simulate", "shop-air", "--set", "simulation.t_end=1"]
    warm = ["simulate", "shop-air", "--set", "simulation.t_end=0.05"]
    timings = kernel_rows(ctx, row, lambda k: _cli(ctx, cmd, k, f"sim-{k}"),
                          warm=lambda k: _cli(ctx, warm, k, f"sim-warm-{k}"))
    if timings is not None:
        row.note = "ratio = numpy / compiled"
    else:
        row.this_run = f"numpy {row.b_median:.1f} s"
    print_row(finish(row))
    ctx.rows.append(row)
