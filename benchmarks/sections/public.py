"""What a user calls: ``rotcyl.simulate`` of the 100-revolution rigid case, whole.

The case of :mod:`sections.rigid` (offset + gravity, 20 rad/s, 100 revolutions, 31.4 s
simulated) sampled at 20,001 output times. Side A is the public call as a user makes it,
warm: ``rotcyl.simulate(config)``, every column read and the ``summary`` document built
(its spectra of every signal, the shaking orders); side B the naive route (sympy ->
lambdify without cse -> odeint at rtol = atol = 1e-10, lambdified before timing, only its
integration timed). Accuracy: both sides' phase error against the quadrature reference
and their speed error against the energy integral; rotcyl runs at the loosest rtol whose
errors are no larger than the baseline's (as in :mod:`sections.rigid`).

Beside it: the integrator alone (``simulate_rigid`` with the model built, the columns
computed once for the finiteness check) against the same baseline, and the summary alone
(every signal of the 20,001 samples, on a run whose columns are already computed), a
single figure against its target of 50 ms, with its CPU time (the machine is shared: a
wall time then includes the time other processes held the cores).
"""

from __future__ import annotations

import time
from typing import Any

import numpy as np
from timing import Row, finish, interleave, print_row

from sections.common import Context
from sections.oracles import OFFSET_CASE, phase_error, reference_phase, speed_error
from sections.rigid import NAIVE_RTOL, OMEGA0, REVOLUTIONS, RTOLS

#: Output samples of the case [-].
SAMPLES = 20_001


def case_config(rtol: float | None = None) -> Any:
    """The 100-revolution offset case on SAMPLES output times (atol = rtol / 100)."""
    import rotcyl

    t_end = REVOLUTIONS * 2 * np.pi / OMEGA0
    over = [*OFFSET_CASE, f"simulation.t_end={t_end!r}",
            f"simulation.output_dt={t_end / (SAMPLES - 1)!r}"]
    if rtol is not None:
        over += [f"simulation.rtol={rtol!r}", f"simulation.atol={rtol * 1e-2!r}"]
    return rotcyl.preset("paper", over)


def public_side(config: Any) -> Any:
    """``rotcyl.simulate``, every column read, the summary built: ``() -> (phi, omega)``."""
    import rotcyl

    def run() -> tuple[np.ndarray, np.ndarray]:
        result = rotcyl.simulate(config)
        columns = {name: np.asarray(result[name]) for name in result.column_names}
        assert result.summary["signals"]
        return columns["phi_block"], columns["omega_block"]

    return run


def integrator_side(config: Any) -> Any:
    """``simulate_rigid`` with the model built before: ``() -> (phi, omega)``."""
    from rotcyl.rigid.numeric import RigidModel
    from rotcyl.rigid.simulate import simulate_rigid

    model = RigidModel(config)

    def run() -> tuple[np.ndarray, np.ndarray]:
        result = simulate_rigid(config, model=model)
        return result["phi_block"], result["omega_block"]

    return run


def naive_side(config: Any, t: np.ndarray) -> Any:
    """The naive route's odeint on the lambdified acceleration: ``() -> (phi, omega)``."""
    from run import naive_derive, naive_integrate

    accel, _ = naive_derive()
    return lambda: naive_integrate(accel, config, t, NAIVE_RTOL)


def run_public(ctx: Context) -> None:
    """The three rows of this section."""
    import rotcyl
    from rotcyl.api.runs import run_summary

    print(f"public: rotcyl.simulate of the 100-revolution case, {SAMPLES} samples", flush=True)
    config = case_config()
    t = rotcyl.simulate(config).t
    ref = reference_phase(config, t)
    naive = naive_side(config, t)
    n_out = naive()
    n_phase, n_speed = phase_error(n_out[0], ref), speed_error(config, *n_out)
    rtol = RTOLS[-1]
    for candidate in RTOLS:
        phi, omega = integrator_side(case_config(candidate))()
        if phase_error(phi, ref) <= n_phase and speed_error(config, phi, omega) <= n_speed:
            rtol = candidate
            break
    chosen = case_config(rtol)
    kind = "max |phi - phi_ref| [rad], phi_ref from the quadrature of dphi/w(phi)"
    for label, side, target, goal in (
        ("rotcyl.simulate, columns + summary", public_side(chosen),
         ">= 2x faster than naive, error <= naive's", 2.0),
        ("simulate_rigid (the integrator)", integrator_side(chosen),
         "- (beside the public call)", None),
    ):
        row = Row("public", f"{label}, 100 rev, {SAMPLES} samples, vs naive odeint (warm)",
                  f"{label} (rtol {rtol:g})", f"naive odeint (rtol {NAIVE_RTOL:g})",
                  error_kind=kind, target=target)
        timings = interleave(side, naive, ctx.repeats)
        row.a_times, row.b_times = timings.a, timings.b
        row.a_error = phase_error(timings.a_out[0], ref)
        row.b_error = phase_error(timings.b_out[0], ref)
        a_speed, b_speed = speed_error(config, *timings.a_out), speed_error(config, *timings.b_out)
        row.note = f"speed error vs the energy integral: rotcyl {a_speed:.1e}, naive {b_speed:.1e}"
        if goal is not None:
            row.met = row.ratio >= goal and row.a_error <= row.b_error
        row.this_run = f"{label} {row.a_median * 1e3:.0f} ms (error {row.a_error:.1e} rad)"
        row.against = (f"naive odeint {row.b_median * 1e3:.0f} ms (error {row.b_error:.1e} rad):"
                       f" {row.ratio:.2f}x")
        print_row(finish(row))
        ctx.rows.append(row)

    # the summary alone, on a run whose columns are computed (a fresh document each call)
    run = rotcyl.simulate(chosen)
    run.result.columns.fill()
    cpu: list[float] = []

    def summarise() -> dict[str, Any]:
        start = time.process_time()
        doc = run_summary(run.result, run.outcome)
        cpu.append(time.process_time() - start)
        return doc

    row = Row("public", f"summary of {SAMPLES} samples, every signal (warm)",
              f"summary ({len(run.column_names) - 1} signals)", target="<= 50 ms")
    timings = interleave(summarise, None, ctx.repeats)
    row.a_times = timings.a
    row.met = row.a_median <= 0.05
    cpu_median = float(np.median(cpu[-ctx.repeats:]))
    row.note = f"CPU time median {cpu_median * 1e3:.0f} ms (wall includes other processes' share)"
    row.this_run = f"summary {row.a_median * 1e3:.0f} ms (CPU {cpu_median * 1e3:.0f} ms)"
    print_row(finish(row))
    ctx.rows.append(row)
