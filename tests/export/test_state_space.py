"""linearise: eigenvalues of the modes study, A B C D against the nonlinear model, closed form."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

import rotcyl
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.errors import ConfigError
from rotcyl.export.state_space import INPUTS
from rotcyl.studies.modes.modal import modal_analysis


def _nonlinear(cfg: rotcyl.EngineConfig, z: np.ndarray, phi: float, speed: float) -> tuple:
    """z' and the outputs of the nonlinear model at the state z about (phi, speed)."""
    model = ElasticModel(cfg)
    model._deflection()
    m = len(model.deflection_names) - 1
    p = np.concatenate([[phi], z[1 : m + 1]])
    pd = np.concatenate([[speed + z[0]], z[m + 1 :]])
    acc = model.rhs_deflection(0.0, np.concatenate([p, pd, [0.0, 0.0]]))[m + 1 : 2 * m + 2]
    q, qd, qdd = model.to_absolute(p[:, None], pd[:, None], acc[:, None])
    obs = model.observables(q, qd, qdd)
    obs["omega_block"] = qd[0]
    return np.concatenate([[acc[0]], pd[1:], acc[1:]]), obs


@pytest.mark.parametrize("speed", [20.0, 120.0])
def test_eigenvalues_are_the_modes_studys_averaged_ones(speed: float) -> None:
    cfg = rotcyl.preset("steel")
    lin = rotcyl.linearise(cfg, speed)
    modes = modal_analysis(cfg, speed, bands=False, floquet=False).modes
    lam = lin.eigenvalues
    oscillating = np.sort(np.abs(lam[lam.imag > 0]))
    expected = np.sort([2 * np.pi * m.averaged_frequency_hz for m in modes])
    np.testing.assert_allclose(oscillating, expected, rtol=1e-9)
    # and the rigid-rate root: no damping, so 0 (to round-off of the largest root)
    rigid = lam[np.argmin(np.abs(lam))]
    assert abs(rigid) < 1e-9 * np.max(np.abs(lam))


# symmetric unit (e = 0), no gravity, rigid rod: M, D, K do not depend on the angle, so the
# averaged linearisation is the nonlinear model's Jacobian at every angle (module docstring)
CASES = {
    "elastic shafts": ["environment.gravity=0", "stiffness.rod=inf", "damping.output1_shaft=1.5"],
    "one elastic shaft": [
        "environment.gravity=0",
        "stiffness.rod=inf",
        "stiffness.output1_shaft=inf",
        "damping.output2_shaft=2.0",
        "damping.output=0.2",
    ],
}


@pytest.mark.parametrize("case", sorted(CASES))
@pytest.mark.slow
def test_matrices_are_the_nonlinear_models_jacobian(case: str) -> None:
    cfg = rotcyl.preset("steel", CASES[case])
    speed = 50.0
    lin = rotcyl.linearise(cfg, speed)
    n = lin.A.shape[0]
    for phi in (0.3, 1.7):
        a_fd, c_fd = np.zeros_like(lin.A), np.zeros_like(lin.C)
        for j in range(n):
            # central differences, O(h^2) ~ 1e-12 of the curvature: far below the check
            h = 1e-6 * (1.0 + speed) if j == 0 else 1e-7
            step = np.zeros(n)
            step[j] = h
            fp, op = _nonlinear(cfg, step, phi, speed)
            fm, om = _nonlinear(cfg, -step, phi, speed)
            a_fd[:, j] = (fp - fm) / (2 * h)
            c_fd[:, j] = [(op[k][0] - om[k][0]) / (2 * h) for k in lin.outputs]
        b_fd, d_fd = np.zeros_like(lin.B), np.zeros_like(lin.D)
        for j, key in enumerate(INPUTS):
            v = getattr(cfg.load, key)
            fp, op = _nonlinear(cfg.with_values({f"load.{key}": v + 1e-3}), np.zeros(n), phi, speed)
            fm, om = _nonlinear(cfg.with_values({f"load.{key}": v - 1e-3}), np.zeros(n), phi, speed)
            b_fd[:, j] = (fp - fm) / 2e-3
            d_fd[:, j] = [(op[k][0] - om[k][0]) / 2e-3 for k in lin.outputs]
        for got, fd in ((lin.A, a_fd), (lin.B, b_fd), (lin.C, c_fd), (lin.D, d_fd)):
            # differences of O(1e-7) steps lose ~1e-9 of the largest entry to round-off
            assert np.max(np.abs(got - fd)) <= 1e-7 * max(np.max(np.abs(fd)), 1e-300)


def test_rigid_engine_is_the_closed_form() -> None:
    # every spring rigid: one state, the block speed; e = 0 gives the constant inertia
    # J = I_b + I_p + I_s + 4 I_c + i^2 I_o1 + I_o2 + 4 r^2 (m_p + m_s) and the reduced
    # damping c = c_b + 4 c_c + (1 + i^2) c_o + 2 r^2 c_p (<sin^2> = 1/2 of the sliding)
    cfg = rotcyl.preset(
        "paper",
        ["damping.block=0.3", "damping.crank=0.05", "damping.output=0.02", "damping.piston=4.0"],
    )
    m, d, r, i = cfg.mass, cfg.damping, cfg.geometry.crank_radius, cfg.transmission.gear_ratio
    J = (
        m.block_inertia + m.piston_inertia + m.aux_stone_inertia + 4 * m.crank_inertia
        + i**2 * m.output1_inertia + m.output2_inertia + 4 * r**2 * (m.piston_mass + m.aux_stone_mass)
    )  # fmt: skip
    c = d.block + 4 * d.crank + (1 + i**2) * d.output + 2 * r**2 * d.piston
    lin = rotcyl.linearise(cfg, 30.0)
    assert lin.states == ("omega_block",)
    np.testing.assert_allclose(lin.A, [[-c / J]], rtol=1e-12)
    np.testing.assert_allclose(lin.B, [[-i / J, -1 / J, 1 / J]], rtol=1e-12)
    # output 2 rigid on the block shaft: T = I_o2 phi'' + c_o phi' + T2
    row = lin.outputs.index("torque_out2_shaft")
    np.testing.assert_allclose(lin.C[row], [m.output2_inertia * (-c / J) + d.output], rtol=1e-12)
    np.testing.assert_allclose(
        lin.D[row],
        [-m.output2_inertia * i / J, 1 - m.output2_inertia / J, m.output2_inertia / J],
        rtol=1e-12,
    )


@pytest.mark.slow
def test_python_control_system_and_files(tmp_path: Path) -> None:
    control = pytest.importorskip("control")
    lin = rotcyl.linearise(rotcyl.preset("steel"), 50.0)
    sys_ = lin.system
    assert isinstance(sys_, control.StateSpace)
    assert list(sys_.state_labels) == list(lin.states)
    assert list(sys_.input_labels) == list(INPUTS)
    np.testing.assert_allclose(np.sort_complex(sys_.poles()), np.sort_complex(lin.eigenvalues))
    frame = lin.to_pandas()
    assert frame.loc[("state", "omega_block"), ("input", "output2_torque")] == lin.B[0, 1]
    assert frame.loc[("output", "torque_out2_shaft"), ("state", "twist_out2_shaft")] == -8458.0
    folder = lin.save(tmp_path / "ss")
    doc = json.loads((folder / "state_space.json").read_text())
    np.testing.assert_array_equal(np.array(doc["A"]), lin.A)
    assert [s["unit"] for s in doc["states"]][:2] == ["rad/s", "rad"]
    rows = (folder / "state_space.csv").read_text().splitlines()
    assert rows[0] == "matrix,row,column,value,row_unit,column_unit"
    assert len(rows) - 1 == lin.A.size + lin.B.size + lin.C.size + lin.D.size
    manifest = json.loads((folder / "rotcyl.json").read_text())
    for name, columns in manifest["columns"].items():
        assert all(v["meaning"] != "?" for v in columns.values()), name
    assert (folder / "figures" / "state_space.png").stat().st_size > 0
    assert "7 states" in lin.message


def test_refusals() -> None:
    with pytest.raises(ConfigError, match=r"\[pneumatics\]"):
        rotcyl.linearise(rotcyl.preset("shop-air"), 50.0)
    with pytest.raises(ConfigError, match=r"\[friction\]"):
        rotcyl.linearise(rotcyl.preset("paper", ["friction.drag_torque=0.1"]), 50.0)
    with pytest.raises(ConfigError, match="speed"):
        rotcyl.linearise(rotcyl.preset("paper"), float("nan"))
