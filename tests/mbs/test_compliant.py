"""The compliant multibody model converges to the force method's split as stiffness grows.

The oracle is :func:`rotcyl.loads.redundant_force` with rigid pins and guides (the
compliant model keeps them rigid joints) on the Newton-Euler reactions of the compliant
run's own motion. The model's deviation is the shift mode's dynamic amplification and its
damper's share, both O(1/k) (``rotcyl.mbs.compliant``): measured 8.1e-3, 8.1e-4, 8.1e-5,
8.1e-6 of the largest reaction at k_O = 1e6 ... 1e9 N/m.
"""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.loads import REACTION_COLUMNS, reactions, redundant_force, self_stress
from rotcyl.mbs import simulate_mbs
from rotcyl.mbs.compliant import simulate_compliant

BASE = [
    "simulation.t_end=0.2",
    "mass.piston_mass=2.0",
    "mass.aux_stone_mass=0.5",
    "damping.block=0.01",
]


def _split_error(k_o: float, k_e: float) -> tuple[float, float]:
    cfg = preset_config(
        "paper",
        [*BASE, f"bearings.block_radial_stiffness={k_o}", f"bearings.crank_radial_stiffness={k_e}"],
    )
    res = simulate_compliant(cfg)
    base = reactions(cfg, res["phi_block"], res["omega_block"], res["alpha_block"])
    stiff = {
        "block_radial_stiffness": k_o,
        "crank_radial_stiffness": k_e,
        "pin_stiffness": np.inf,
        "guide_stiffness": np.inf,
    }
    x = redundant_force(base, self_stress(res["phi_block"]), stiff)
    late = res["t"] > 0.08  # the start transient decays at 200 1/s: e^-16 by then
    scale = max(float(np.max(np.abs(base[c]))) for c in REACTION_COLUMNS)
    return float(np.max(np.abs(res["force_E_x"] - x)[late])) / scale, float(np.max(np.abs(x)))


def test_converges_to_the_force_method_as_one_over_k() -> None:
    soft, x_peak = _split_error(1e7, 1e7 / 3)
    stiff, _ = _split_error(1e8, 1e8 / 3)
    # E takes 1/4 of the 45 N x-load of (m_p - m_s) 4 r W^2 at its peak
    assert x_peak == pytest.approx(0.25 * 1.5 * 4 * 0.01875 * 400, rel=1e-3)
    assert stiff < 1e-4
    # first order in 1/k: ten times stiffer, ten times closer (measured 10.00)
    assert soft / stiff == pytest.approx(10.0, rel=0.1)


def test_soft_crank_bearing_is_the_rigid_multibody_split() -> None:
    cfg = preset_config(
        "paper",
        [*BASE, "bearings.block_radial_stiffness=1e8", "bearings.crank_radial_stiffness=1e5"],
    )
    res = simulate_compliant(cfg)
    ref = simulate_mbs(preset_config("paper", [*BASE, 'simulation.model="mbs"']))
    late = res["t"] > 0.08
    scale = max(float(np.max(np.abs(ref[c]))) for c in REACTION_COLUMNS)
    # the share of E is k_E / (k_O + k_E) = 1e-3 of the x-load (measured 5.6e-4 of the scale)
    for col in REACTION_COLUMNS:
        assert float(np.max(np.abs(res[col] - ref[col])[late])) < 1e-3 * scale, col


def test_multibody_models_refuse_friction() -> None:
    cfg = preset_config("paper", ['simulation.model="mbs"', "friction.drag_torque=0.1"])
    with pytest.raises(ConfigError, match="friction"):
        simulate_mbs(cfg)
    with pytest.raises(ConfigError, match="friction"):
        simulate_compliant(cfg)


def test_reachable_from_the_api_with_documented_columns() -> None:
    import rotcyl
    from rotcyl.columns import column_info

    run = rotcyl.simulate(
        preset_config("paper", ['simulation.model="mbs-compliant"', "simulation.t_end=0.05"])
    )
    assert run.model == "mbs-compliant"
    # the block centre gives way by ~ load / (k_O + k_E): micrometres at most here
    assert 0.0 < float(np.max(np.abs(run["bearing_shift"]))) < 1e-5
    assert all(column_info(name) is not None for name in run.result.columns)
