"""``rotcyl.identify``: a rigid coast-down fit of 3 parameters over 2 records (issue 25).

The records are the built engine's own runs (the shop-air mechanism, air off, brake off,
from 60 rad/s for 3 s at 50 Hz): one without the flywheel on output 2 and one with its
known 0.05 kg m^2; no noise, so each side's error is its recovery error. The fit: the
block inertia, the block damping and a constant resisting torque on output 2, from 30 %
off (plus each record's initial speed, fitted as the study does by default).

A: the default route (the Jacobians' 2p = 10 vectors of a record in one rigid batch, as
``rotcyl.simulate_many``; single runs for the residuals), one process. B: every run one
by one on the compiled kernel (``simulation.kernel = "compiled"`` keeps the batch out) in a
process pool of 2 workers. Target: under 30 s on 2 cores.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from timing import Row, finish, interleave, print_row

from sections.common import Context

TRUE = {"mass.block_inertia": 3.0e-3, "damping.block": 1.0e-3, "load.output2_torque": 0.01}
FLYWHEEL = 0.05  # [kg m^2] on output 2 in the second record


def _records(folder: Path) -> tuple[Any, list[tuple[Path, dict[str, float]]]]:
    import rotcyl
    from rotcyl.config.parameters import build_config

    data = rotcyl.preset("shop-air").to_dict()
    data.pop("pneumatics")
    data.pop("preset", None)
    truth = build_config(data).with_values({
        **TRUE, "initial.omega_block": 60.0, "simulation.t_end": 3.0,
        "simulation.output_dt": 0.02, "simulation.rtol": 1e-10, "simulation.atol": 1e-12,
    })
    records = []
    for name, inertia in (("free", 0.0), ("flywheel", FLYWHEEL)):
        run = rotcyl.simulate(truth.with_values({"mass.output2_inertia": inertia}))
        path = folder / f"{name}.csv"
        rows = ["t [s],omega [rad/s]"] + [
            f"{t!r},{w!r}" for t, w in zip(run["t"].tolist(), run["omega_block"].tolist(), strict=True)
        ]
        path.write_text("\n".join(rows) + "\n", encoding="utf-8")
        records.append((path, {"kind": "coastdown", "mass.output2_inertia": inertia}))
    return truth, records


def _error(ident: Any) -> float:
    return max(abs(ident.values[k] / v - 1.0) for k, v in TRUE.items())


def run(ctx: Context) -> None:
    """One row: the batched fit (A) against the pool of single runs (B)."""
    import rotcyl

    print("identify: rigid coast-down fit, 3 parameters over 2 records", flush=True)
    folder = Path(tempfile.mkdtemp(prefix="identify-", dir=ctx.work))
    truth, records = _records(folder)
    start = truth.with_values({k: 1.3 * v for k, v in TRUE.items()})
    pooled = start.with_values({"simulation.kernel": "compiled"})

    def batched() -> Any:
        return rotcyl.identify(start, records, dict.fromkeys(TRUE))

    def pool() -> Any:
        return rotcyl.identify(pooled, records, dict.fromkeys(TRUE), workers=2)

    timings = interleave(batched, pool, ctx.repeats)
    row = Row("identify", "identify: rigid coast-down, 3 keys + 2 initial speeds, 2 records",
              "batched Jacobians, 1 process", "single runs, pool of 2",
              a_times=timings.a, b_times=timings.b,
              error_kind="max |estimate / true - 1| of the 3 keys (noise-free records) [-]",
              target="< 30 s on 2 cores")
    row.a_error, row.b_error = _error(timings.a_out), _error(timings.b_out)
    row.met = row.a_median < 30.0 and row.a_error <= 1e-6
    evals = timings.a_out.evaluations
    row.note = (f"ratio = pool / batched; {evals} model evaluations (A), "
                f"{timings.b_out.evaluations} (B)")
    print_row(finish(row))
    ctx.rows.append(row)
