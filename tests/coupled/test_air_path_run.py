"""Full runs with every loss on: mass and energy balances, and what the losses do."""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from helpers import EVERY_LOSS
from rotcyl.coupled.cycle import balance_residuals, steady_cycle
from rotcyl.coupled.path_columns import system_balance_residuals
from rotcyl.coupled.run import simulate_pneumatic

LEAKS_ONLY = [item for item in EVERY_LOSS if item.startswith("leakage.")]


@pytest.mark.parametrize(
    ("preset", "losses", "t_end", "refine"),
    [
        ("shop-air", EVERY_LOSS, 0.15, True),
        ("pneumobil", EVERY_LOSS, 0.04, False),
        ("shop-air", LEAKS_ONLY, 0.15, False),
        # the balances through the numpy reference too (the default "auto" runs compiled)
        ("shop-air", [*EVERY_LOSS, "simulation.kernel='numpy'"], 0.15, False),
        # and the compiled kernel with a tank (pneumobil's CoolProp air runs numpy)
        ("pneumobil", [*EVERY_LOSS, "pneumatics.gas='ideal'"], 0.04, False),
    ],
)
@pytest.mark.slow
def test_balances_close_with_every_loss_on(
    preset: str, losses: list[str], t_end: float, refine: bool
) -> None:
    """shop-air on a constant supply; pneumobil on its tank (the tank feeds the regulator);
    leakage without lines (the gaps end at the ambient and start at the supply)."""
    cfg = rotcyl.preset(preset, losses)
    coarse = simulate_pneumatic(cfg, t_end=t_end, last_revolution_samples=0)
    runs = [coarse]
    if refine:
        runs.append(
            simulate_pneumatic(cfg, t_end=t_end, rtol=1e-10, atol=1e-12, last_revolution_samples=0)
        )
    assert not coarse.solver["stalled"]
    if "p_regulator" in coarse.columns:  # the regulator's characteristic, sample by sample
        p_set = coarse["p_supply"]
        expected = p_set - cfg.lines.regulator_droop * coarse["mdot_regulator"]
        np.testing.assert_allclose(coarse["p_regulator"], expected, rtol=1e-12)
        assert np.all(coarse["mdot_regulator"] >= 0.0)  # non-relieving
    assert coarse["mass_leak"][-1] > 0.0 and coarse["mass_to_ambient"][-1] > 0.0
    for run in runs:
        res = {**balance_residuals(run), **system_balance_residuals(run)}
        # mass: the counters are sums of the very flows the balances use, so only round-off
        assert res["mass_balance_residual"] < 1e-12
        assert res["system_mass_residual"] < 1e-12
        # energy: the first law holds to the solver's accuracy (rtol 1e-7: ~1e-6)
        assert res["air_energy_residual"] < 1e-5
        assert res["system_energy_residual"] < 1e-5
    if refine:  # and it is the solver's: a tighter tolerance shrinks it
        coarse_res, fine_res = system_balance_residuals(coarse), system_balance_residuals(runs[1])
        assert fine_res["system_energy_residual"] < 0.1 * coarse_res["system_energy_residual"]


def test_leakage_lowers_the_efficiency_and_raises_the_air_use() -> None:
    omega = 120.0
    leaks = LEAKS_ONLY
    plain = steady_cycle(rotcyl.preset("shop-air"), omega, tol=1e-3, samples_per_cycle=90)
    lossy = steady_cycle(rotcyl.preset("shop-air", leaks), omega, tol=1e-3, samples_per_cycle=90)
    mp, ml = plain.metrics, lossy.metrics
    assert ml.air_mass > mp.air_mass
    assert ml.indicated_work < mp.indicated_work
    assert ml.isothermal_efficiency < mp.isothermal_efficiency
    # the air drawn counts what bypasses the chambers (plate leak supply -> exhaust)
    r = lossy.result
    drawn = r["mass_from_supply"][-1] - r["mass_from_supply"][0]
    assert ml.air_mass == pytest.approx(drawn, rel=1e-3)


def test_path_without_losses_reproduces_the_plain_drive() -> None:
    """[heat] at its defaults enters the network code with today's physics: two
    implementations of the same drive (the plain right-hand side and the air path's
    network) agree to the solver tolerance."""
    plain = simulate_pneumatic(rotcyl.preset("shop-air"), t_end=0.1, rtol=1e-10, atol=1e-12)
    cfg = rotcyl.preset("shop-air", ["heat.model='constant'"])
    assert cfg.heat is not None
    path = simulate_pneumatic(cfg, t_end=0.1, rtol=1e-10, atol=1e-12)
    assert "mass_from_supply" in path.columns and "mass_from_supply" not in plain.columns
    for name in ("p1", "p2", "T1", "m1", "omega_block", "work_indicated1", "mass_supply"):
        scale = float(np.max(np.abs(plain[name])))
        assert np.max(np.abs(path[name] - plain[name])) < 1e-6 * scale, name
    # with no leaks and no lines, the boundary counters are the valve flows
    np.testing.assert_allclose(path["mass_from_supply"], path["mass_supply"], rtol=1e-12)
    np.testing.assert_allclose(path["mass_to_ambient"], path["mass_exhaust"], rtol=1e-12)


@pytest.mark.slow
def test_elastic_engine_runs_the_air_path() -> None:
    """The same path on the elastic mechanism (its block speed drives Annand's h)."""
    cfg = rotcyl.preset("shop-air", [*EVERY_LOSS, "simulation.model=elastic", "stiffness.rod=1e7"])
    run_ = simulate_pneumatic(cfg, t_end=0.01, last_revolution_samples=0)
    assert run_.model == "elastic-pneumatic"
    res = {**balance_residuals(run_), **system_balance_residuals(run_)}
    assert res["system_mass_residual"] < 1e-12 and res["system_energy_residual"] < 1e-5
    assert res["air_energy_residual"] < 1e-5
    assert np.all(run_["heat_coefficient1"][run_["omega_block"] > 1.0] > 0.0)
