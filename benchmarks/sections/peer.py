"""Against the peer: one shop-air chamber at 100 rad/s to a converged cycle, rotcyl vs PDSim.

The chamber, its ports and the convergence rule are those of :mod:`sections.peer_chamber`
(adiabatic, CoolProp's air, both converged to 1e-4 on the indicated work and supply air
per revolution). The reference is rotcyl's cycle at rtol 1e-10 and a cyclic tolerance
of 1e-8; each side's error is against it. PDSim's step error ``RK45_eps`` is the loosest
of a ladder whose indicated work and supply air are both within the cyclic tolerance of
the reference: with PDSim's own (trapezoidal) work, and, a second figure fairer to
PDSim's integrator, with a cubic-spline quadrature of its samples. Timed warm and interleaved:
rotcyl's ``steady_cycle`` with its engine built (single-acting, the numpy path), the
preset's two chambers on the compiled kernel (chamber 1 is the same chamber), and PDSim's
model built and solved. Without PDSim the rotcyl side is timed alone and the rows say why.
"""

from __future__ import annotations

import os
import time
from typing import Any

from timing import Row, finish, interleave, print_row

from sections import peer_chamber as pc
from sections.common import Context

#: PDSim's RK45 step errors tried, loosest first [K, kg].
LADDER = (1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10)
#: The reference: rotcyl at these tolerances.
REFERENCE = {"rtol": 1e-10, "atol": 1e-12, "tol": 1e-8}
TITLE = "one shop-air chamber at 100 rad/s to a converged cycle (adiabatic, CoolProp air)"


def relative(value: float, reference: float) -> float:
    """|value - reference| / |reference| [-]."""
    return abs(value - reference) / abs(reference)


def rotcyl_side(chambers: int) -> Any:
    """``() -> SteadyCycle`` of the chamber, one or both chambers working, the engine built."""
    from rotcyl.coupled.engine import PneumaticEngine

    config = pc.chamber_config((f"pneumatics.active_chambers={chambers}",))
    engine = PneumaticEngine(config.constant_supply())
    return lambda: pc.solve_rotcyl(config, engine)


def choose_eps(chamber: pc.Chamber, reference: tuple[float, float], quadrature: str) -> pc.PeerCycle:
    """The loosest :data:`LADDER` step error whose indicated work and supply air are both
    within :data:`pc.TOL` of ``reference`` = (W_ind [J], air [kg]) (the last one tried if none)."""
    last = None
    for eps in LADDER:
        start = time.perf_counter()
        cycle = pc.solve_pdsim(chamber, eps=eps, quadrature=quadrature)
        work = cycle.work if quadrature == "trapezoid" else cycle.work_spline
        err = relative(work, reference[0])
        err_air = relative(cycle.air_mass, reference[1])
        print(f"    PDSim eps {eps:.0e} ({quadrature}): W_ind {work:.7f} J, error {err:.1e}, "
              f"supply air error {err_air:.1e}, {cycle.cycles} revolutions, {cycle.steps} steps, "
              f"{time.perf_counter() - start:.2f} s", flush=True)
        last = cycle
        if max(err, err_air) <= pc.TOL:
            break
    assert last is not None
    return last


def pdsim_row(ctx: Context, name: str, label: str, rotcyl_call: Any, rotcyl_label: str,
              chamber: pc.Chamber, cycle: pc.PeerCycle, quadrature: str, reference: float,
              chambers: int = 1) -> None:
    """One row: ``rotcyl_call`` (A) against PDSim at ``cycle.eps`` (B), interleaved.

    rotcyl's chamber 1 is compared (``chambers`` 2: its supply air is half the engine's,
    the two chambers being the same at the cyclic steady state).
    """
    row = Row("peer", f"{TITLE}: {name} (warm)", rotcyl_label, label,
              error_kind="|W_ind - W_ref| / W_ref, W_ref rotcyl at rtol 1e-10, cyclic tol 1e-8",
              target="report the ratio (issue 24)")

    def pdsim() -> pc.PeerCycle:
        return pc.solve_pdsim(chamber, eps=cycle.eps, quadrature=quadrature)

    timings = interleave(rotcyl_call, pdsim, ctx.repeats)
    row.a_times, row.b_times = timings.a, timings.b
    ours, peer = timings.a_out, timings.b_out
    peer_work = peer.work if quadrature == "trapezoid" else peer.work_spline
    work = ours.metrics.indicated_work1
    row.a_error = relative(work, reference)
    row.b_error = relative(peer_work, reference)
    row.note = (f"ratio = PDSim / rotcyl; W_ind rotcyl {work:.6f} J, PDSim "
                f"{peer_work:.6f} J (differ by {relative(peer_work, work):.1e}); "
                f"supply air {ours.metrics.air_mass / chambers * 1e6:.4f} / {peer.air_mass * 1e6:.4f} mg; "
                f"{ours.cycles} / {peer.cycles} revolutions; PDSim {peer.steps} steps a "
                f"revolution; load {os.getloadavg()[0]:.2f}")
    row.this_run = f"rotcyl {row.a_median:.3f} s"
    row.against = f"PDSim {row.b_median:.3f} s: {row.ratio:.2f}x"
    print_row(finish(row))
    ctx.rows.append(row)


def run(ctx: Context) -> None:
    """The rows of the peer comparison (rotcyl alone when PDSim is missing)."""
    print(f"peer: {TITLE}, rotcyl vs PDSim", flush=True)
    single = rotcyl_side(1)
    missing = pc.pdsim_missing()
    if missing:
        row = Row("peer", f"{TITLE}: rotcyl steady_cycle (warm)", "rotcyl steady_cycle",
                  target="report the ratio (issue 24)", note=f"skipped PDSim: {missing}")
        timings = interleave(single, None, ctx.repeats)
        row.a_times = timings.a
        row.note += f"; W_ind {timings.a_out.metrics.indicated_work:.6f} J"
        print(f"    skipped PDSim: {missing}", flush=True)
        print_row(finish(row))
        ctx.rows.append(row)
        return
    ref = pc.solve_rotcyl(pc.chamber_config(), **REFERENCE)
    reference = ref.metrics.indicated_work
    air = (reference, ref.metrics.air_mass)
    print(f"    reference W_ind {reference:.7f} J (rotcyl, rtol 1e-10, {ref.cycles} revolutions)")
    chamber = pc.Chamber.from_config(pc.chamber_config())
    own = choose_eps(chamber, air, "trapezoid")
    spline = choose_eps(chamber, air, "spline")
    print(f"    PDSim samples at eps {own.eps:.0e}, spline quadrature: W_ind {own.work_spline:.7f} J "
          f"(error {relative(own.work_spline, reference):.1e}: the models agree; the trapezoid's "
          f"{relative(own.work, reference):.1e} is its quadrature)", flush=True)

    pdsim_row(ctx, "rotcyl single-acting (numpy path) vs PDSim's own indicated work",
              f"PDSim solve, RK45_eps {own.eps:.0e}", single, "rotcyl steady_cycle",
              chamber, own, "trapezoid", reference)
    pdsim_row(ctx, "rotcyl single-acting vs PDSim's samples by spline quadrature",
              f"PDSim solve, RK45_eps {spline.eps:.0e} + spline", single, "rotcyl steady_cycle",
              chamber, spline, "spline", reference)
    pair = rotcyl_side(2)
    pdsim_row(ctx, "rotcyl both chambers (compiled kernel, chamber 1 compared) vs PDSim's own",
              f"PDSim solve, RK45_eps {own.eps:.0e}", pair, "rotcyl steady_cycle, 2 chambers",
              chamber, own, "trapezoid", reference, chambers=2)
    pdsim_row(ctx, "rotcyl both chambers (compiled) vs PDSim's samples by spline quadrature",
              f"PDSim solve, RK45_eps {spline.eps:.0e} + spline", pair,
              "rotcyl steady_cycle, 2 chambers", chamber, spline, "spline", reference, chambers=2)
