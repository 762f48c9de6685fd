"""The two independent formulations agree: the sympy-Lagrange rigid model (solve_ivp)
and the Exudyn multibody model (bodies and joints, index-3 DAE)."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.mbs import simulate_mbs
from rotcyl.rigid.simulate import simulate_rigid

EVERYTHING_ON = [
    "geometry.piston_com_offset=0.012",
    "mass.piston_mass=2.0",
    "mass.aux_stone_mass=0.4",
    "mass.block_inertia=0.02",
    "mass.crank_inertia=0.005",
    "mass.output1_inertia=0.01",
    "mass.output2_inertia=0.01",
    "mass.piston_inertia=0.003",
    "mass.aux_stone_inertia=0.001",
    "damping.piston=4.0",
    "damping.block=0.002",
    "damping.crank=0.001",
    "damping.output=0.001",
    "load.output1_torque=0.3",
    "load.output2_torque=0.1",
    "load.block_drive_torque=0.6",
    "simulation.t_end=1.0",
]


def rel(a, b):
    return float(np.max(np.abs(a - b)) / np.max(np.abs(b)))


@pytest.mark.parametrize(
    "overrides",
    [
        EVERYTHING_ON,
        [
            *EVERYTHING_ON,
            "initial.omega_block=5.0",
            "initial.phi_block=1.3",
            "transmission.gear_ratio=2.5",
        ],
    ],
    ids=["loaded", "slow-geared"],
)
@pytest.mark.slow
def test_mbs_agrees_with_lagrange(overrides):
    config = preset_config("paper", overrides)
    rigid, mbs = simulate_rigid(config), simulate_mbs(config)
    np.testing.assert_allclose(mbs.t, rigid.t, atol=1e-12)
    # the speed must really vary, or the comparison proves little
    assert np.ptp(rigid["omega_block"]) > 0.1 * np.mean(np.abs(rigid["omega_block"]))
    for column in ("omega_block", "omega_crank", "omega_out1", "omega_out2"):
        assert rel(mbs[column], rigid[column]) <= 1e-6, column
    for column in (
        "piston_vx",
        "piston_vz",
        "energy_kinetic",
        "energy_dissipated",
        "work_external",
    ):
        assert rel(mbs[column], rigid[column]) <= 1e-5, column
    assert rigid.energy_balance_residual() < 1e-9
    assert mbs.energy_balance_residual() < 1e-6
