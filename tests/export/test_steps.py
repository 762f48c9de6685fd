"""simulate_steps: a run continued from its state under changed values."""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from rotcyl.errors import ConfigError


def test_no_step_is_the_plain_run() -> None:
    for cfg in (
        rotcyl.preset("paper", ["simulation.t_end=0.1", "geometry.piston_com_offset=0.01"]),
        rotcyl.preset("shop-air", ["simulation.t_end=0.05"]),
    ):
        plain, steps = rotcyl.simulate(cfg), rotcyl.simulate_steps(cfg, [])
        grid = np.isin(plain.t, steps.t)  # the air run also samples its release instant
        assert grid.sum() == steps.t.size
        for name in ("omega_block", "phi_block", "energy_dissipated", "torque_out2_shaft"):
            np.testing.assert_array_equal(steps[name], np.asarray(plain[name])[grid])


def test_a_load_step_continues_from_the_state() -> None:
    cfg = rotcyl.preset("paper", ["simulation.t_end=0.2", "geometry.piston_com_offset=0.01"])
    run = rotcyl.simulate_steps(cfg, [(0.1, {"load.output2_torque": 2.0})])
    first = rotcyl.simulate(cfg.with_values({"simulation.t_end": 0.1}))
    second = rotcyl.simulate(
        cfg.with_values(
            {
                "simulation.t_end": 0.1,
                "initial.phi_block": float(first["phi_block"][-1]),
                "initial.omega_block": float(first["omega_block"][-1]),
                "load.output2_torque": 2.0,
            }
        )
    )
    np.testing.assert_allclose(run.t, np.linspace(0.0, 0.2, 201), atol=1e-15)
    native = np.concatenate([first["omega_block"], second["omega_block"][1:]])
    np.testing.assert_allclose(run["omega_block"], native, rtol=1e-12)
    # the external work runs on across the pieces: the energy balance holds for the whole run
    assert run.energy_balance_residual() < 1e-8
    assert run.summary["steps"] == [{"time": 0.1, "load.output2_torque": 2.0}]


def test_a_stall_ends_the_run_as_natively() -> None:
    cfg = rotcyl.preset("shop-air", ["simulation.t_end=0.4"])
    run = rotcyl.simulate_steps(cfg, [(0.2, {"load.output2_torque": 40.0})])
    assert run.outcome.stalled and 0.2 < run.outcome.stall_time < 0.4
    assert run.t[-1] == pytest.approx(run.outcome.stall_time)
    assert abs(run["omega_block"][-1]) < 1e-6


@pytest.mark.parametrize(
    ("steps", "match"),
    [
        ([(0.0105, {"load.output2_torque": 1.0})], "multiples of simulation.output_dt"),
        ([(0.5, {"load.output2_torque": 1.0})], "0 < time < simulation.t_end"),
        ([(0.01, {"initial.omega_block": 1.0})], r"\[initial\] and \[simulation\]"),
        ([(0.01, {"geometry.stroke": -1.0})], "geometry.stroke"),
        ([(0.02, {}), (0.01, {})], "increasing"),
    ],
)
def test_bad_steps_are_refused(steps: list, match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        rotcyl.simulate_steps(rotcyl.preset("paper", ["simulation.t_end=0.1"]), steps)


def test_models_that_cannot_be_continued_are_refused() -> None:
    with pytest.raises(ConfigError, match="simulation.model = 'elastic'"):
        rotcyl.simulate_steps(rotcyl.preset("steel", ["simulation.t_end=0.01"]), [])
