"""``make bench``: wall times of rotcyl's main paths, as ratios against baselines run
in the same process on the same machine (the machine is shared and noisy, so every
number is the best of a few repeats and only ratios are meant to be compared).

1. derivation: cold (sympy, fresh cache folder) vs warm (cached source), in-process
   and as a fresh interpreter (what a user's command pays);
2. a rigid run of 100 revolutions vs a naive baseline (sympy -> lambdify without cse ->
   odeint, no cache) at equal accuracy against the closed-form energy integral;
3. ``rotcyl paper`` on a warm cache, as a subprocess;
4. the 2 s paper case through the rigid and the multibody model, with each model's
   error against the closed form;
5. the 2 s paper case with realistic steel compliance (preset ``steel``: rod k1 = 4.75e8 N/m,
   shafts k2 = 1.549e4 and k3 = 8.458e3 N m/rad) through the elastic model: wall time, the
   integrator it chose and why, its ratio to the rigid run, the same run forced onto
   DOP853, and the modal analysis with its Campbell diagram;
6. the compressed-air drive (preset ``shop-air``): one steady cycle at 100 rad/s (with
   the revolutions it took to converge), and the 10 x 10 operating map (speeds 20..200
   rad/s, pressures 0.4..1 MPa) on one worker and in parallel, with the speed-up
   (target: under 60 s on 2 cores); over the target, a profile of one steady cycle;
7. ``rotcyl.simulate_many`` against a loop of single runs of the same kind of designs
   (warm, interleaved, median and min of 5, both errors against the closed form);
8. ``rotcyl.sweep``: the batched rigid path against simulate_many alone, and a
   steady-cycle sweep in one process, on a pool of 2 and on a Dask LocalCluster of 2.

``python benchmarks/run.py [--only a,b] [--repeats N] [--out DIR]`` (``make bench``) runs
the sections of issue 13 instead, a module each in ``benchmarks/sections`` on the harness
``benchmarks/timing.py`` (two sides in turn, median and min of >= 5, errors of both sides
against the same oracle), and writes ``DIR/bench.md`` (the README Performance table) and
``DIR/bench.json``; ``--only legacy`` prints the figures above, ``--only tank`` the tank
run alone (about 5 minutes: its compiled-against-numpy slice and the full run).
"""

from __future__ import annotations

import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import bench_batch  # noqa: E402
import bench_mbs  # noqa: E402
from sections.oracles import closed_form_speed  # noqa: E402  (one energy integral)

from rotcyl.config.parameters import preset_config  # noqa: E402
from rotcyl.rigid.numeric import RigidModel, load_derivation  # noqa: E402
from rotcyl.rigid.simulate import simulate_rigid  # noqa: E402

OFFSET_CASE = ["geometry.piston_com_offset=0.05", "mass.piston_mass=30"]


def best_of(fn: Callable[[], Any], repeats: int = 3) -> tuple[float, Any]:
    """Smallest wall time of ``repeats`` calls [s], and the last return value."""
    best, out = float("inf"), None
    for _ in range(repeats):
        start = time.perf_counter()
        out = fn()
        best = min(best, time.perf_counter() - start)
    return best, out


def naive_derive() -> tuple[Callable[..., float], float]:
    """Baseline derivation: sympy, lambdify without cse, no cache. Returns (f, seconds)."""
    start = time.perf_counter()
    import sympy as sp

    from rotcyl.rigid.derive import derive_rigid

    model = derive_rigid()
    accel = sp.lambdify(
        (model.phi, model.omega, *model.params), model.acceleration, modules="numpy"
    )
    return accel, time.perf_counter() - start


def naive_integrate(
    accel: Callable[..., float], config: Any, t: np.ndarray, rtol: float
) -> tuple[np.ndarray, np.ndarray]:
    """Baseline integration: odeint on the no-cse lambdified acceleration."""
    from scipy.integrate import odeint

    from rotcyl.config.parameters import parameter_vector

    params = parameter_vector(config)

    def rhs(y: np.ndarray, _t: float) -> list[float]:
        return [y[1], accel(y[0], y[1], *params)]

    y = odeint(rhs, [config.initial.phi_block, config.initial.omega_block], t, rtol=rtol, atol=rtol)
    return y[:, 0], y[:, 1]


def subprocess_time(args: list[str], env: dict[str, str]) -> float:
    start = time.perf_counter()
    subprocess.run(args, check=True, env=env, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def main() -> int:
    print(
        "rotcyl benchmarks (best of 3 unless noted; ratios are what matter on a shared machine)\n"
    )
    cold_dir = tempfile.mkdtemp(prefix="rotcyl-bench-cache-")
    env = dict(os.environ, ROTCYL_CACHE_DIR=cold_dir)
    os.environ["ROTCYL_CACHE_DIR"] = cold_dir

    # 1. derivation
    cold_proc = subprocess_time(
        [sys.executable, "-c", "from rotcyl.rigid.numeric import load_derivation as l; l()"], env
    )
    warm_proc = min(
        subprocess_time(
            [sys.executable, "-c", "from rotcyl.rigid.numeric import load_derivation as l; l()"], env
        )
        for _ in range(3)
    )
    cold_in, _ = best_of(lambda: load_derivation(refresh=True), 1)
    warm_in, _ = best_of(lambda: RigidModel(preset_config("paper")))
    print("1. derivation")
    print(f"   cold, fresh interpreter     {cold_proc:8.3f} s")
    print(
        f"   warm, fresh interpreter     {warm_proc:8.3f} s   (cold/warm {cold_proc / warm_proc:6.1f}x)"
    )
    print(f"   cold, in process (sympy)    {cold_in:8.3f} s")
    print(
        f"   warm, in process (compile)  {warm_in:8.4f} s   (cold/warm {cold_in / warm_in:8.0f}x)\n"
    )

    # 2. rigid run of 100 revolutions vs the naive baseline, on a case whose speed varies
    t_end = 100 * 2 * np.pi / 20.0
    cfg = preset_config(
        "paper", [*OFFSET_CASE, f"simulation.t_end={t_end}", "simulation.output_dt=0.005"]
    )
    ours_t, res = best_of(lambda: simulate_rigid(cfg))
    ours_err = float(
        np.max(np.abs(res["omega_block"] - closed_form_speed(cfg, res["phi_block"]))) / 20.0
    )
    warm_total = warm_in + ours_t
    accel, naive_derive_t = naive_derive()
    chosen = None
    for rtol in (1e-8, 1e-9, 1e-10, 1e-11, 1e-12, 1e-13):
        naive_t, (phi, omega) = best_of(
            lambda rtol=rtol: naive_integrate(accel, cfg, res.t, rtol), 1
        )
        err = float(np.max(np.abs(omega - closed_form_speed(cfg, phi))) / 20.0)
        chosen = (rtol, naive_t, err)
        if err <= ours_err:
            break
    rtol, naive_t, naive_err = chosen  # type: ignore[misc]
    naive_total = naive_derive_t + naive_t
    print(
        f"2. rigid run, 100 revolutions ({t_end:.1f} s simulated, speed varies by "
        f"{100 * np.ptp(res['omega_block']) / 20:.1f} %)"
    )
    print(
        f"   rotcyl: warm load + DOP853  {warm_total:8.3f} s   error {ours_err:.1e}   nfev {res.solver['nfev']}"
    )
    print(f"   naive: sympy + lambdify     {naive_derive_t:8.3f} s")
    print(f"   naive: odeint (rtol {rtol:g})   {naive_t:8.3f} s   error {naive_err:.1e}")
    print(
        f"   ratio naive / rotcyl, end to end   {naive_total / warm_total:6.1f}x"
        f"{'' if naive_err <= ours_err else '   (naive did not reach our accuracy)'}"
    )
    print(f"   ratio naive / rotcyl, integration  {naive_t / ours_t:6.1f}x\n")

    # 3. rotcyl paper, warm
    with tempfile.TemporaryDirectory() as out:
        paper_t = min(
            subprocess_time([sys.executable, "-m", "rotcyl.cli", "paper", "--out", f"{out}/p", "--overwrite"], env)
            for _ in range(2)
        )
    print(f"3. rotcyl paper, warm cache    {paper_t:8.3f} s   (target < 10 s)\n")

    # 4. rigid vs multibody, 2 s paper case
    paper = preset_config("paper")
    rigid_t, rigid = best_of(lambda: simulate_rigid(paper, model=RigidModel(paper)))
    rigid_err = float(np.max(np.abs(rigid["omega_block"] - 20.0)) / 20.0)
    r = paper.geometry.crank_radius
    v_exact = (
        2
        * r
        * 20.0
        * np.stack([-np.sin(2 * rigid["phi_block"]), np.cos(2 * rigid["phi_block"])], axis=1)
    )
    v = np.stack([rigid["piston_vx"], rigid["piston_vz"]], axis=1)
    rigid_verr = float(np.max(np.abs(v - v_exact)) / np.max(np.abs(v_exact)))
    mbs_t, mbs = best_of(bench_mbs.run)
    print("4. 2 s paper case, rigid vs multibody")
    print(
        f"   rigid (Lagrange, DOP853)    {rigid_t:8.4f} s   speed error {rigid_err:.1e}   piston velocity error {rigid_verr:.1e}"
    )
    print(
        f"   multibody (Exudyn, h={mbs['step']:g}) {mbs_t:8.3f} s   speed error {mbs['omega_rel_error']:.1e}"
        f"   piston velocity error {mbs['piston_velocity_rel_error']:.1e}"
    )
    print(f"   ratio multibody / rigid     {mbs_t / rigid_t:8.0f}x   (target >= 100x)")
    cfg_off = preset_config("paper", [*OFFSET_CASE])
    from rotcyl.mbs import simulate_mbs

    m_off_t, m_off = best_of(lambda: simulate_mbs(cfg_off), 1)
    e_m = float(
        np.max(np.abs(m_off["omega_block"] - closed_form_speed(cfg_off, m_off["phi_block"]))) / 20.0
    )
    # rigid at the loosest tolerance that is still at least as accurate as the multibody run
    for rtol in (1e-6, 1e-7, 1e-8, 1e-9, 1e-10):
        cfg_r = preset_config(
            "paper", [*OFFSET_CASE, f"simulation.rtol={rtol}", f"simulation.atol={rtol * 1e-2}"]
        )
        r_off_t, r_off = best_of(lambda cfg_r=cfg_r: simulate_rigid(cfg_r))
        e_r = float(
            np.max(np.abs(r_off["omega_block"] - closed_form_speed(cfg_r, r_off["phi_block"])))
            / 20.0
        )
        if e_r <= e_m:
            break
    print(
        f"   offset case (speed varies), equal accuracy: multibody {m_off_t:.3f} s (error {e_m:.1e}), "
        f"rigid at rtol {rtol:g} {r_off_t:.4f} s (error {e_r:.1e}), ratio {m_off_t / r_off_t:.0f}x"
    )
    bench_elastic()
    bench_pneumatics()
    bench_batch.main(closed_form_speed)
    bench_batch.sweeps()
    return 0


def bench_elastic() -> None:
    """Section 5: the steel paper case through the elastic model."""
    from rotcyl.elastic.numeric import ElasticModel
    from rotcyl.elastic.simulate import simulate_elastic
    from rotcyl.studies.modes.modal import campbell, modal_analysis

    print()
    steel = preset_config("steel")
    model = ElasticModel(steel)
    simulate_elastic(steel, model=model)  # warm the deflection-coordinate derivation
    el_t, el = best_of(lambda: simulate_elastic(steel, model=model))
    rigid_cfg = preset_config("paper")
    rig_t, rig = best_of(lambda: simulate_rigid(rigid_cfg, model=RigidModel(rigid_cfg)))
    dop_t, dop = best_of(lambda: simulate_elastic(steel, model=model, method="DOP853"), 1)
    diff = float(np.max(np.abs(el["omega_block"] - rig["omega_block"])) / 20.0)
    diff_dop = float(
        np.max(np.abs(el["rod_force"] - dop["rod_force"])) / np.max(np.abs(dop["rod_force"]))
    )
    solver = el.solver
    print("5. 2 s paper case, elastic model with steel stiffness (preset steel)")
    print(
        f"   elastic ({solver['method']}, {solver['nfev']} evaluations)  {el_t:8.3f} s   "
        f"energy balance {el.energy_balance_residual():.1e}"
    )
    print(f"   why: {solver['reason']}")
    print(
        f"   rigid (Lagrange, DOP853)    {rig_t:8.4f} s   ratio elastic / rigid {el_t / rig_t:8.0f}x"
    )
    print(
        f"   elastic forced onto DOP853  {dop_t:8.3f} s   ({dop.solver['nfev']} evaluations; "
        f"{dop_t / el_t:.1f}x the automatic choice; rod forces agree to {diff_dop:.1e})"
    )
    print(
        f"   block speed elastic - rigid: {diff:.1e} of 20 rad/s (steel's O(1/k)); rod force "
        f"peak {np.max(np.abs(el['rod_force'])):.2f} N, shaft twists "
        f"{np.max(np.abs(el['twist_out1_shaft'])):.1e} / {np.max(np.abs(el['twist_out2_shaft'])):.1e} rad"
    )
    modes_t, analysis = best_of(lambda: modal_analysis(steel, model=model))
    speeds = np.linspace(0.0, 150.0, 61)
    camp_t, diagram = best_of(
        lambda: campbell(steel, speeds, analysis.excitation_orders, model=model), 1
    )
    freqs = ", ".join(f"{m.frequency_hz:.4g} Hz ({m.spring})" for m in analysis.modes)
    crit = ", ".join(f"{c.rpm:.0f} rpm ({c.spring} {c.order}x)" for c in diagram.critical)
    print(f"   modes at 20 rad/s            {modes_t:8.3f} s   {freqs}")
    print(f"   Campbell, 61 speeds          {camp_t:8.3f} s   critical: {crit}")


def bench_pneumatics() -> None:
    """Section 6: the shop-air compressed-air drive, one steady cycle and the operating map."""
    from rotcyl.air.shop_air import shop_air
    from rotcyl.coupled.cycle import steady_cycle
    from rotcyl.coupled.engine import PneumaticEngine
    from rotcyl.studies.map.study import operating_map

    print()
    config, _ = shop_air()
    engine = PneumaticEngine(config)
    cycle_t, sc = best_of(lambda: steady_cycle(config, 100.0, engine=engine))
    m = sc.metrics
    print("6. compressed-air drive (preset shop-air)")
    print(
        f"   steady cycle at 100 rad/s   {cycle_t:8.3f} s   {sc.cycles} revolutions to a change "
        f"of {sc.change:.1e} (tol {sc.tolerance:g}); {m.mean_torque:.3f} N m, "
        f"{m.shaft_power:.1f} W, exergy efficiency {m.exergy_efficiency:.3f}"
    )
    speeds, pressures = np.linspace(20.0, 200.0, 10), np.linspace(4.0e5, 1.0e6, 10)
    workers = max(2, os.cpu_count() or 1)
    seq_t, seq = best_of(lambda: operating_map(config, speeds, pressures, workers=1), 1)
    par_t, par = best_of(lambda: operating_map(config, speeds, pressures, workers=workers), 1)
    same = par.points == seq.points
    counts = ", ".join(f"{par.count(s)} {s}" for s in ("ok", "not_converged", "failed"))
    power = par.values("shaft_power")
    k = np.unravel_index(np.nanargmax(power), power.shape)
    print(f"   10 x 10 map, 1 worker       {seq_t:8.3f} s   ({seq_t / 100:.3f} s per point)")
    print(
        f"   10 x 10 map, {workers} workers      {par_t:8.3f} s   speed-up {seq_t / par_t:.2f}x "
        f"on {os.cpu_count()} cores (target < 60 s on 2 cores); identical to 1 worker: {same}"
    )
    print(
        f"   points: {counts}; peak power {np.nanmax(power):.0f} W at {speeds[k[1]]:g} rad/s, "
        f"{pressures[k[0]] / 1e5:.3g} bar"
    )
    if par_t > 60.0:
        import cProfile
        import io
        import pstats

        profiler = cProfile.Profile()
        profiler.runcall(steady_cycle, config, 100.0, engine=engine)
        text = io.StringIO()
        pstats.Stats(profiler, stream=text).sort_stats("tottime").print_stats(8)
        print("   over the target: where one steady cycle spends its time (tottime)")
        print("\n".join("   " + line for line in text.getvalue().splitlines() if line.strip()))


# --------------------------------------------------------------------------- sections (issue 13)
#: ``--only`` name -> module of benchmarks/sections, in the order they run.
SECTIONS = {
    "derivation": "sections.derivation",
    "rigid": "sections.rigid",
    "public": "sections.public",
    "mbs": "sections.mbs",
    "elastic": "sections.elastic",
    "cycle": "sections.cycle",
    "peer": "sections.peer",
    "map": "sections.cli_runs",
    "startup": "sections.cli_runs",
    "tank": "sections.tank",
    "batch": "sections.batch",
    "presets": "sections.presets",
    "memory": "sections.memory",
    "helmholtz": "sections.helmholtz",
    "identify": "sections.identify",
    "app": "sections.app",
    "animate": "sections.animate",
}
#: Not in the default run: ``legacy``, the earlier single-figure printout (:func:`main`).
NOT_DEFAULT = ("legacy",)


def run_sections(argv: list[str]) -> int:
    """``make bench``: the selected sections, then results/bench/bench.md and bench.json."""
    import argparse
    import importlib

    from report import earlier, machine, write
    from sections.common import Context

    names = [*SECTIONS, "legacy"]
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", default="", help=f"comma-separated sections of {names}; "
                        f"default all but {', '.join(NOT_DEFAULT)}")
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats per side (>= 5)")
    parser.add_argument("--out", default="results/bench", help="folder of bench.md / bench.json")
    parser.add_argument("--merge", action="store_true", help="keep the rows of other sections "
                        "from an earlier bench.json in --out (sections run in parts)")
    args = parser.parse_args(argv)
    chosen = [n.strip() for n in args.only.split(",") if n.strip()] or [
        n for n in SECTIONS if n not in NOT_DEFAULT
    ]
    unknown = [n for n in chosen if n not in names]
    if unknown or args.repeats < 1:
        print(f"run.py: error: --only {','.join(unknown)} is invalid: allowed are {names}"
              if unknown else "run.py: error: --repeats must be >= 1", file=sys.stderr)
        return 2
    info = machine()
    print(f"rotcyl benchmarks on {info['cpu']}, {info['cores']} cores, load {info['load_before']},"
          f" {info['date']}; {args.repeats} interleaved repeats per side\n", flush=True)
    ctx = Context(repeats=args.repeats)
    start = time.perf_counter()
    for name in chosen:
        if name == "legacy":
            main()
            continue
        module = importlib.import_module(SECTIONS[name])
        getattr(module, f"run_{name}", getattr(module, "run", None))(ctx)
    info.update(load_after=list(os.getloadavg()), wall_s=time.perf_counter() - start,
                sections=chosen, repeats=args.repeats)
    rows, runs = ctx.rows, [info]
    if args.merge:
        old_rows, old_runs = earlier(Path(args.out))
        kept = [r for r in old_rows if r.section not in chosen]
        rows = sorted([*kept, *ctx.rows], key=lambda r: [*SECTIONS, "legacy"].index(r.section))
        runs = [*old_runs, info]
    md, js = write(Path(args.out), rows, info, runs)
    print(f"load average after: {info['load_after']}; {info['wall_s']:.0f} s")
    print(f"wrote {md} and {js}\n")
    print(md.read_text())
    return 0


if __name__ == "__main__":
    sys.exit(run_sections(sys.argv[1:]))
