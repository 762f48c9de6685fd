"""rotcyl.simulate_many: N rigid designs in one stacked solve, against single runs and a closed form.

Oracles:

* single ``rotcyl.simulate`` runs of the same designs (an independent integration with
  its own step sequence);
* the constant-inertia closed form. With e = 0 and no gravity the piston unit's and the
  stone's centres run on circles of radius r about E at twice the block speed, so (hand
  derivation, not the sympy one)
  J = I_b + I_p + I_s + 4 I_c + i_g^2 I_o1 + I_o2 + 4 r^2 (m_p + m_s) is constant and a
  constant drive torque T gives omega(t) = omega0 + T t / J exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl.rigid.batch import simulate_batch

#: The varying-speed case: offset piston unit, gravity and a drive torque (J and V vary).
VARYING = [
    "simulation.t_end=1.0",
    "geometry.piston_com_offset=0.01",
    "load.block_drive_torque=0.5",
    "simulation.rtol=1e-11",
    "simulation.atol=1e-13",
]


def _designs(n: int, seed: int = 3) -> dict[str, np.ndarray]:
    rng = np.random.default_rng(seed)
    return {
        "mass.piston_mass": rng.uniform(0.3, 3.0, n),
        "geometry.stroke": rng.uniform(0.04, 0.12, n),
        "load.block_drive_torque": rng.uniform(-0.5, 1.0, n),
        "initial.omega_block": rng.uniform(5.0, 30.0, n),
    }


def test_designs_equal_single_runs() -> None:
    """Every column of every design against its own run, relative to the column's size.

    At rtol 1e-11 the single runs' own global error is ~5e-11 of the largest positions
    (measured: 8.6e-9 at rtol 1e-10, 5.2e-11 at 1e-11, so it is the single run's error,
    not the batch's); 1e-9 leaves a 20x margin.
    """
    cfg = rotcyl.preset("paper", VARYING)
    values = _designs(12)
    batch = rotcyl.simulate_many(cfg, values)
    assert len(batch) == 12
    for i in (0, 5, 11):
        single = rotcyl.simulate(cfg.with_values({k: float(v[i]) for k, v in values.items()}))
        assert batch[i].column_names == single.column_names
        for name in single.column_names:
            scale = max(np.max(np.abs(single[name])), 1e-300)
            err = np.max(np.abs(batch[i][name] - single[name])) / scale
            assert err <= 1e-9, (i, name, err)


def test_constant_inertia_closed_form() -> None:
    """omega(t) = omega0 + T t / J with the hand-derived J, for every design (to 1e-10)."""
    cfg = rotcyl.preset("paper", ["environment.gravity=0", "simulation.t_end=0.5"])
    n = 40
    rng = np.random.default_rng(7)
    values = {
        "mass.piston_mass": rng.uniform(0.2, 5.0, n),
        "mass.aux_stone_mass": rng.uniform(0.2, 5.0, n),
        "geometry.stroke": rng.uniform(0.02, 0.2, n),
        "load.block_drive_torque": rng.uniform(-2.0, 2.0, n),
        "initial.omega_block": rng.uniform(10.0, 40.0, n),
    }
    batch = rotcyl.simulate_many(cfg, values)
    m = cfg.mass
    for i, run in enumerate(batch):
        r = values["geometry.stroke"][i] / 4.0
        j = (
            m.block_inertia
            + m.piston_inertia
            + m.aux_stone_inertia
            + 4.0 * m.crank_inertia
            + cfg.transmission.gear_ratio**2 * m.output1_inertia
            + m.output2_inertia
            + 4.0 * r**2 * (values["mass.piston_mass"][i] + values["mass.aux_stone_mass"][i])
        )
        expected = values["initial.omega_block"][i] + values["load.block_drive_torque"][i] * run.t / j
        # linear in t: DOP853 integrates it to round-off; 1e-10 of omega bounds the sum of
        # ~1e3 steps' rounding
        assert np.max(np.abs(run["omega_block"] - expected)) <= 1e-10 * np.max(np.abs(expected))
        assert run["reduced_inertia"] == pytest.approx(j, rel=1e-13)


def test_error_control_is_tightened_per_design() -> None:
    """The stacked solve runs at rtol / sqrt(N): no design is integrated more loosely."""
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.2"])
    batch = rotcyl.simulate_many(cfg, {"initial.omega_block": np.linspace(5.0, 25.0, 16)})
    assert batch.solver["applied_rtol"] == pytest.approx(cfg.simulation.rtol / 4.0)
    assert batch.solver["applied_atol"] == pytest.approx(cfg.simulation.atol / 4.0)
    assert batch.solver["designs_per_solve"] == 16


def test_chunks_do_not_change_the_designs() -> None:
    """7 designs in chunks of 3 against one stacked solve: each within both runs' error."""
    cfg = rotcyl.preset("paper", VARYING)
    values = _designs(7, seed=11)
    whole = simulate_batch(cfg, values)
    chunked = simulate_batch(cfg, values, chunk=3)
    assert chunked.solver["designs_per_solve"] == 3
    phi_scale = np.max(np.abs(whole.states[:, 0, :]))
    assert np.max(np.abs(whole.states - chunked.states)[:, 0, :]) <= 1e-9 * phi_scale


@pytest.mark.slow
def test_a_design_is_a_full_run(tmp_path) -> None:
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.1"])
    batch = rotcyl.simulate_many(cfg, {"mass.piston_mass": [1.0, 2.0]})
    run = batch[-1]
    assert run.config.mass.piston_mass == 2.0
    assert run.units["omega_block"] == "rad/s"
    assert abs(run.energy_balance_residual()) < 1e-9
    folder = run.save(tmp_path / "design1")
    assert (folder / "timeseries.csv").is_file() and (folder / "summary.json").is_file()
    table = batch.to_pandas()
    assert list(table.index) == [0, 1] and table.index.name == "design"
    assert table["mass.piston_mass"].tolist() == [1.0, 2.0]
    with pytest.raises(IndexError, match="2 designs"):
        batch[2]


@pytest.mark.parametrize(
    ("config", "values", "match"),
    [
        ("paper", {"simulation.t_end": [1.0, 2.0]}, "cannot vary in simulate_many"),
        ("paper", {"mass.piston_mass": [1.0, -1.0]}, r"design 1: mass.piston_mass = -1.0"),
        ("paper", {"mass.piston_mass": [1.0, math.nan]}, r"design 1: mass.piston_mass"),
        ("paper", {"mass.piston_mass": [1.0], "mass.block_inertia": [1.0, 2.0]}, "one length"),
        ("paper", {"mass.pistn_mass": [1.0]}, "did you mean 'mass.piston_mass'"),
        ("paper", {}, "needs values"),
        ("paper", {"mass.piston_mass": [[1.0]]}, "1-D array"),
        ("paper", {"mass.piston_mass": ["a"]}, "array of numbers"),
        ("shop-air", {"mass.piston_mass": [1.0]}, r"without \[pneumatics\]"),
    ],
)
def test_refused_with_one_line(config: str, values: dict, match: str) -> None:
    with pytest.raises(rotcyl.ConfigError, match=match) as info:
        rotcyl.simulate_many(rotcyl.preset(config), values)
    assert "\n" not in str(info.value)


@pytest.mark.parametrize(
    ("override", "match"),
    [
        ('simulation.model="mbs"', "allowed is 'rigid'"),
        ("friction.drag_torque=0.1", "friction"),
    ],
)
def test_configs_the_kernel_cannot_honour(override: str, match: str) -> None:
    with pytest.raises(rotcyl.ConfigError, match=match):
        rotcyl.simulate_many(rotcyl.preset("paper", [override]), {"mass.piston_mass": [1.0]})


def test_counterweights_in_the_batch_equal_single_runs() -> None:
    """mass.crank_unbalance / block_unbalance add gravity terms: batched like a single run."""
    cfg = rotcyl.preset("paper", VARYING)
    values = {
        "mass.crank_unbalance": np.array([0.0, -0.02, 0.03]),
        "mass.block_unbalance": np.array([0.01, 0.0, -0.02]),
        "geometry.stroke": np.array([0.05, 0.075, 0.1]),
    }
    batch = rotcyl.simulate_many(cfg, values)
    for i in range(3):
        single = rotcyl.simulate(cfg.with_values({k: float(v[i]) for k, v in values.items()}))
        for name in ("phi_block", "omega_block", "energy_potential", "shaking_force_x"):
            scale = max(np.max(np.abs(single[name])), 1e-300)
            assert np.max(np.abs(batch[i][name] - single[name])) / scale <= 1e-9, (i, name)
