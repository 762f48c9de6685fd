"""The compiled air-engine kernel against the numpy reference (PneumaticEngine.evaluate).

The oracle is the numpy right-hand side the kernel transcribes: the same formulas in the
same order, so the two agree to rounding on every state, including reverse flow, the
laminar band (pressure ratio above 0.999), closed, ramping and open ports, a tank above
and below its regulator, and each air-path section. Then whole runs: a steady cycle and a
free start-up with the compiled kernel and with the numpy one.
"""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from air_cases import CASES, HEAT, IDEAL_TANK, LEAKS, LINES, _coldest, _engine, _states  # noqa: F401
from helpers import EVERY_LOSS
from rotcyl.air.gas import CoolPropAir
from rotcyl.coupled.air_pack import MODES, choose_kernel
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import simulate_pneumatic
from rotcyl.errors import ConfigError


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.slow
def test_compiled_rhs_equals_numpy_evaluate(case: str) -> None:
    """dy/dt, the event quantities and the Jacobian of the kernel against numpy's.

    Norm: each component's error against the numpy value, relative to that component's
    magnitude over the draws (max |dy_i|). The two evaluate the same expressions in the
    same order; what may differ is rounding, in the rigid terms (a separately compiled
    expression, equal to 1e-12 of its scale, tests/rigid/test_compiled_terms.py) and in libm
    calls. Rounding of a term enters a component as an error on the scale of its largest
    terms, so a component that cancels to near zero (a net flow of opposite flows, the
    temperature rate of a chamber at balance) is measured on its own scale, not its
    momentary value; the net leak counter, zero to rounding without gaps, on the scale of
    the valve flows it is summed from. 1e-12 leaves four decades above double rounding (2.2e-16) for the
    few roundings each component goes through.
    """
    eng = _engine(case)
    air = eng.compiled_air()
    rng = np.random.default_rng(abs(hash(case)) % 2**32)
    states = _states(eng, rng, 300)
    for mode, code in MODES.items():
        ref, got, aux_ref, aux_got = [], [], [], []
        for y in states:
            z = y / eng.scale  # the solver's scaled state, as integrate hands it over
            dy, diag = eng.evaluate(z * eng.scale, mode)
            ref.append(dy / eng.scale)
            got.append(air.rhs(z, code))
            aux_ref.append([diag["net_torque_at_rest"], diag.get("p_tank", 0.0), *_coldest(diag)])
            aux_got.append(air.aux(z, code))
        ref, got = np.array(ref), np.array(got)
        assert np.all(np.isfinite(ref))
        scale = np.maximum(np.max(np.abs(ref), axis=0), 1e-300)
        if eng.drive.path is not None:  # the net leak counter: the valve flows it sums
            k0, off = eng.drive.extra_offset(eng.layout), eng.layout.offset
            flows = np.max(np.abs(ref[:, off + 4 : off + 8] * eng.scale[off + 4 : off + 8]))
            scale[k0] = max(scale[k0], flows / eng.scale[k0])
        err = np.max(np.abs(got - ref) / scale, axis=0)
        assert np.all(err <= 1e-12), (
            f"{case} {mode}: component {int(np.argmax(err))} {err.max():.2e}"
        )
        aux_ref, aux_got = np.array(aux_ref), np.array(aux_got)
        np.testing.assert_allclose(aux_got, aux_ref, rtol=1e-12, atol=1e-12 * np.abs(aux_ref).max())
        # both flow directions and the laminar band were drawn
        mdot = ref[:, 6:10]
        assert np.any(mdot > 0.0) and np.any(mdot < 0.0)
    # the Jacobian: the numpy path's forward differences (the same steps)
    dynamic = np.array(eng.dynamic_indices("free"), dtype=np.int64)
    for y in states[:20]:
        z = y / eng.scale
        jac = air.jac(z, MODES["free"], dynamic)
        f0 = eng.evaluate(z * eng.scale, "free")[0] / eng.scale
        for j in dynamic:
            step = 1.5e-8 * max(abs(z[j]), 1e-6)
            zj = z.copy()
            zj[j] += step
            col = (eng.evaluate(zj * eng.scale, "free")[0] / eng.scale - f0) / step
            # a difference quotient divides rounding by the step: 1e-12 |f| / 1.5e-8 |z|
            tol = 1e-12 * np.max(np.abs(f0)) / step + 1e-9 * np.max(np.abs(col))
            np.testing.assert_allclose(jac[:, j], col, rtol=0.0, atol=tol)


def test_laminar_band_and_reverse_flow_are_drawn() -> None:
    """The draws reach the laminar band (ratio > 0.999) and reverse flow on every port."""
    eng = _engine("shop-air")
    states = _states(eng, np.random.default_rng(1), 300)
    p_s = eng.pn.supply_pressure
    ratios, signs = [], []
    for y in states:
        _, d = eng.evaluate(y, "free")
        ratios += [min(p, p_s) / max(p, p_s) for p in d["p"]]
        signs.append(np.sign(d["mdot_supply"]) * (d["f_supply"] > 0))
    ratios = np.array(ratios)
    assert np.sum((ratios > 0.999) & (ratios < 1.0)) >= 10
    signs = np.array(signs)
    assert np.any(signs > 0) and np.any(signs < 0)


def _metric_values(metrics: object) -> dict[str, float]:
    return {k: float(v) for k, v in vars(metrics).items() if isinstance(v, float)}


@pytest.mark.parametrize("losses", [[], EVERY_LOSS], ids=["plain", "every-loss"])
@pytest.mark.slow
def test_steady_cycle_compiled_equals_numpy(losses: list[str]) -> None:
    """A steady cycle at 100 rad/s with either kernel: the same metrics and columns.

    Bound: the right-hand sides agree to rounding, so the runs differ by how the solver's
    steps react to rounding differences, which is the solver's global error (rtol 1e-7 per
    step): 1e-6 relative on each metric, and 1e-5 of each column's scale (the pressures and
    the joint forces at the port edges, where the flows steepen, carry the largest part;
    measured 5e-7 with every loss on, 0 without).
    """
    runs = {}
    for kernel in ("numpy", "compiled"):
        cfg = rotcyl.preset("shop-air", [*losses, f"simulation.kernel='{kernel}'"])
        runs[kernel] = steady_cycle(cfg, 100.0, max_cycles=6)
        assert runs[kernel].result.solver["kernel"] == kernel
    a, b = runs["numpy"], runs["compiled"]
    assert b.result.solver["compile_seconds"] > 0.0
    assert a.cycles == b.cycles
    ma, mb = _metric_values(a.metrics), _metric_values(b.metrics)
    for key, value in ma.items():
        assert mb[key] == pytest.approx(value, rel=1e-6, abs=1e-12), key
    for name, col in a.result.columns.items():
        other = b.result.columns[name]
        scale = max(float(np.max(np.abs(col))), 1e-300)
        np.testing.assert_allclose(other, col, rtol=0.0, atol=1e-5 * scale, err_msg=name)


@pytest.mark.parametrize("gas", [IDEAL_TANK, []], ids=["ideal", "real-gas"])
def test_free_start_compiled_equals_numpy(gas: list[str]) -> None:
    """A start from rest (held, released, free) with the tank: the same run either way.

    Bound as for the steady cycle (the solver's global error, rtol 1e-7): with the real gas
    the numba Helmholtz equation agrees with CoolProp's to rounding
    (``tests/air/test_helmholtz.py``), so the same bound holds.
    """
    runs = {}
    for kernel in ("numpy", "compiled"):
        cfg = rotcyl.preset(
            "pneumobil",
            [*gas, "simulation.t_end=0.08", f"simulation.kernel='{kernel}'",
             "simulation.method='LSODA'"],  # the kernels alone: one integrator
        )
        runs[kernel] = simulate_pneumatic(cfg, last_revolution_samples=0)
    a, b = runs["numpy"], runs["compiled"]
    assert a.solver["kernel"] == "numpy" and b.solver["kernel"] == "compiled"
    assert b.solver["release_time"] == pytest.approx(a.solver["release_time"], rel=1e-6)
    np.testing.assert_allclose(b.t, a.t, rtol=1e-6)  # the grid and the release time
    for name, col in a.columns.items():
        scale = max(float(np.max(np.abs(col))), 1e-300)
        np.testing.assert_allclose(b.columns[name], col, rtol=0.0, atol=1e-5 * scale, err_msg=name)


@pytest.mark.parametrize(
    ("preset", "overrides", "names"),
    [
        ("tribo-bronze", [], "[friction]"),
        ("shop-air", ["pneumatics.active_chambers=1"], "pneumatics.active_chambers"),
        ("shop-air", ["pneumatics.exhaust_pressure=1.5e5"], "pneumatics.exhaust_pressure"),
    ],
)
def test_compiled_kernel_refuses_what_it_cannot_run(
    preset: str, overrides: list[str], names: str
) -> None:
    """kernel = "compiled" with what it has no path for: one ConfigError line; "auto" runs numpy."""
    base = rotcyl.preset(preset, overrides)
    if base.pneumatics is None:
        base = base.with_drive(rotcyl.preset("shop-air").pneumatics)
    cfg = base.with_values({"simulation.kernel": "compiled"})
    with pytest.raises(ConfigError) as info:
        PneumaticEngine(cfg)
    text = str(info.value)
    assert "\n" not in text and "simulation.kernel" in text and names in text
    assert choose_kernel(base.with_values({"simulation.kernel": "auto"})) == "numpy"
    assert PneumaticEngine(base).kernel == "numpy"


def test_compiled_kernel_refuses_the_elastic_engine() -> None:
    """The compiled air kernel is the rigid engine's: "compiled" on the elastic one is refused."""
    from rotcyl.coupled.run import make_engine

    cfg = rotcyl.preset("shop-air", ["simulation.model='elastic'", "simulation.kernel='compiled'"])
    with pytest.raises(ConfigError, match="simulation.kernel"):
        make_engine(cfg)


def test_auto_and_numpy_choose() -> None:
    """ "auto" compiles the ideal-gas engine without friction; "numpy" keeps the reference."""
    cfg = rotcyl.preset("shop-air")
    assert choose_kernel(cfg) == "compiled"
    assert choose_kernel(cfg.with_values({"simulation.kernel": "numpy"})) == "numpy"


def test_kernel_records_the_helmholtz_file_it_calls() -> None:
    """numba's cache of compiled_air.py does not see a change of helmholtz.py: the digest
    line in compiled_air.py must be updated with it (which also recompiles the kernel)."""
    import hashlib
    from pathlib import Path

    from rotcyl.air import helmholtz
    from rotcyl.coupled import compiled_air

    digest = hashlib.sha256(Path(helmholtz.__file__).read_bytes()).hexdigest()
    assert compiled_air.HELMHOLTZ_SHA256 == digest, (
        "rotcyl/air/helmholtz.py changed: set HELMHOLTZ_SHA256 in "
        f"rotcyl/coupled/compiled_air.py to {digest}"
    )


def test_real_gas_is_compiled_by_auto() -> None:
    """CoolProp air runs on the compiled kernel under "auto" (its equation in numba)."""
    cfg = rotcyl.preset("pneumobil")
    assert cfg.pneumatics.gas == "coolprop"
    assert choose_kernel(cfg) == "compiled"
    assert PneumaticEngine(cfg).kernel == "compiled"


def test_air_above_the_condensing_temperature_is_a_gas_for_coolprop() -> None:
    """The gas-range prefilter's premise: CoolProp refuses no state warmer than
    max_condensing_temperature at p > 0 (dense and dilute, just above it and far above)."""
    from rotcyl.air.helmholtz import max_condensing_temperature

    gas = CoolPropAir()
    t_gas = max_condensing_temperature("Air")
    rng = np.random.default_rng(3)
    temps = np.concatenate([t_gas + rng.uniform(1e-9, 1.0, 150), rng.uniform(t_gas, 800.0, 150)])
    rhos = 10.0 ** rng.uniform(-3.0, np.log10(800.0), temps.size)
    refused = [(r, t, why) for r, t in zip(rhos, temps, strict=True) if (why := gas.outside_gas(r, t))]
    assert not refused, refused[:3]


def test_real_gas_kernel_falls_back_to_the_ideal_gas_outside_the_equation() -> None:
    """A trial iterate below the equation's lowest temperature (59.75 K) or where it has no
    finite state gets the ideal-gas values CoolPropAir.state(strict=False) gives, not NaN."""
    from rotcyl.coupled import compiled_air as ca

    eng = _engine("real-gas-tank")
    fp, gp = eng.compiled_air().packed.fp, eng.compiled_air().packed.gp
    gas = eng.drive.gas
    for rho, t in ((5e-8, 1.0), (1.0, 1.0), (10.0, 59.0)):
        got = ca.gas_state(rho, t, fp, gp)
        want = gas.state(5e-8, 1.0, strict=False) if (rho, t) == (5e-8, 1.0) else None
        cv = gas.gas_constant / 0.4
        expected = (rho * gas.gas_constant * t, cv * t, (cv + gas.gas_constant) * t, cv, 0.0)
        np.testing.assert_allclose(got, expected, rtol=1e-15)
        if want is not None:  # CoolProp raises there: the numpy path's own fallback
            np.testing.assert_allclose(got, [float(v) for v in vars(want).values()], rtol=1e-15)
    # inside the equation's range: CoolProp's value
    np.testing.assert_allclose(
        ca.gas_state(50.0, 250.0, fp, gp)[0], float(gas.state(50.0, 250.0).p), rtol=1e-13
    )


def test_kernel_records_the_gap_file_it_compiles() -> None:
    """The compiled kernel compiles rotcyl/air/gap.py's series_flow: as for helmholtz.py,
    numba's cache of compiled_air.py does not see a change of it, so its digest is pinned."""
    import hashlib
    from pathlib import Path

    from rotcyl.air import gap
    from rotcyl.coupled import compiled_air

    digest = hashlib.sha256(Path(gap.__file__).read_bytes()).hexdigest()
    assert compiled_air.GAP_SHA256 == digest, (
        "rotcyl/air/gap.py changed: set GAP_SHA256 in "
        f"rotcyl/coupled/compiled_air.py to {digest}"
    )
