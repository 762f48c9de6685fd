"""``rotcyl.simulate_many`` against a loop of single ``rotcyl.simulate`` runs.

Both sides integrate the same designs of the varying-speed free run (offset piston unit,
gravity; 1 s simulated), warm (derivation cached, model compiled before timing), in
turn (batch, loop, batch, loop, ...), five repeats each; median and min are printed.
Each side's accuracy is printed as its largest error against the closed-form energy
integral 1/2 J(phi) w^2 + V(phi) = E0 over the designs it ran; the batch's error is the
larger one only if it says so.
"""

from __future__ import annotations

import statistics
import time
from collections.abc import Callable

import numpy as np

import rotcyl

#: Designs per batch call, and per timed loop of single runs (the loop's rate is per design).
N_BATCH = 4096
N_LOOP = 64
REPEATS = 5


def _designs(n: int) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(2026)
    return {
        "mass.piston_mass": rng.uniform(5.0, 40.0, n),
        "initial.omega_block": rng.uniform(10.0, 30.0, n),
    }


def _error(run: rotcyl.Run, closed_form: Callable[..., np.ndarray]) -> float:
    omega = run["omega_block"]
    return float(np.max(np.abs(omega - closed_form(run.config, run["phi_block"]))) / omega[0])


def main(closed_form: Callable[..., np.ndarray]) -> None:
    base = rotcyl.preset(
        "paper", ["geometry.piston_com_offset=0.05", "simulation.t_end=1.0"]
    )
    batch_values, loop_values = _designs(N_BATCH), _designs(N_LOOP)
    rotcyl.simulate_many(base, {k: v[:2] for k, v in batch_values.items()})  # warm both
    rotcyl.simulate(base)
    batch_times: list[float] = []
    loop_times: list[float] = []
    batch = runs = None
    for _ in range(REPEATS):
        start = time.perf_counter()
        batch = rotcyl.simulate_many(base, batch_values)
        batch_times.append(time.perf_counter() - start)
        start = time.perf_counter()
        runs = [
            rotcyl.simulate(base.with_values({k: float(v[i]) for k, v in loop_values.items()}))
            for i in range(N_LOOP)
        ]
        loop_times.append(time.perf_counter() - start)
    assert batch is not None and runs is not None
    batch_err = max(_error(batch[i], closed_form) for i in range(0, N_BATCH, N_BATCH // 64))
    loop_err = max(_error(r, closed_form) for r in runs)
    rate_b = [60.0 * N_BATCH / t for t in batch_times]
    rate_l = [60.0 * N_LOOP / t for t in loop_times]
    print("7. rotcyl.simulate_many vs a loop of rotcyl.simulate (1 s rigid runs, warm, interleaved)")
    print(
        f"   batch of {N_BATCH}: median {statistics.median(batch_times):.2f} s, min "
        f"{min(batch_times):.2f} s = {statistics.median(rate_b):,.0f} designs/min (max "
        f"{max(rate_b):,.0f}); error {batch_err:.1e} (64 designs checked)"
    )
    print(
        f"   loop of {N_LOOP}:    median {statistics.median(loop_times):.2f} s, min "
        f"{min(loop_times):.2f} s = {statistics.median(rate_l):,.0f} designs/min; "
        f"error {loop_err:.1e}"
    )
    print(
        f"   ratio (designs/min, medians) {statistics.median(rate_b) / statistics.median(rate_l):.0f}x"
        f"{'' if batch_err <= loop_err else '   (the batch is LESS accurate here)'}"
        "   (target >= 1e5 designs/min on 2 cores)\n"
    )


def sweeps(repeats: int = 3) -> None:
    """8. rotcyl.sweep: the batched rigid path, the process pool and Dask, designs/min.

    The rigid sweep (4096 designs of 1 s, metric signals.omega_block.max) against the same
    designs through simulate_many alone shows what the per-design metrics cost; the
    steady-cycle sweep (8 shop-air cut-off angles at 150 rad/s) runs one by one, on a pool
    of 2 and on a Dask LocalCluster of 2, the same designs each time, in turn.
    """
    base = rotcyl.preset("paper", ["geometry.piston_com_offset=0.05", "simulation.t_end=1.0"])
    values = _designs(N_BATCH)
    vary_rigid = {k: v for k, v in values.items()}
    times: dict[str, list[float]] = {"sweep (batch)": [], "simulate_many": []}
    for _ in range(repeats):
        start = time.perf_counter()
        rotcyl.sweep(base, designs=vary_rigid, metrics=["signals.omega_block.max"])
        times["sweep (batch)"].append(time.perf_counter() - start)
        start = time.perf_counter()
        rotcyl.simulate_many(base, vary_rigid)
        times["simulate_many"].append(time.perf_counter() - start)
    print("8. rotcyl.sweep (designs per minute, median of", repeats, "interleaved)")
    for name, ts in times.items():
        print(f"   {name:28s} {N_BATCH} designs  median {statistics.median(ts):7.2f} s"
              f"  = {60 * N_BATCH / statistics.median(ts):>10,.0f} designs/min")
    air = rotcyl.preset("shop-air")
    vary = {"pneumatics.admission_end": (1.2, 2.6, 8)}
    kw = {"metrics": ["cycle.shaft_power"], "study": "steady-cycle", "speed": 150.0}
    ways = {
        "steady cycles, 1 process": {"workers": 1},
        "steady cycles, pool of 2": {"workers": 2},
        "steady cycles, Dask LocalCluster 2": {"workers": 2, "scheduler": "local"},
    }
    cycle_times: dict[str, list[float]] = {k: [] for k in ways}
    tables = {}
    for _ in range(repeats):
        for name, extra in ways.items():
            start = time.perf_counter()
            tables[name] = rotcyl.sweep(air, vary, **kw, **extra).to_pandas()
            cycle_times[name].append(time.perf_counter() - start)
    first = next(iter(tables.values()))
    same = all(t.equals(first) for t in tables.values())
    one = statistics.median(cycle_times["steady cycles, 1 process"])
    for name, ts in cycle_times.items():
        med = statistics.median(ts)
        print(f"   {name:34s} 8 designs  median {med:6.2f} s  = {60 * 8 / med:6.1f} designs/min"
              f"  ({one / med:4.2f}x the single process)")
    print(f"   the three tables are {'identical' if same else 'NOT identical'}"
          " (the Dask time includes starting its cluster)\n")
