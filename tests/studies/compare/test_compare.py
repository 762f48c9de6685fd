"""Tests of the model-against-model comparison (``rotcyl.studies.compare.study``).

The synthetic oracles are built on the dyadic grid t = k / 1024 on [0, 1] s, on which the
extrema of sin(2 pi t) and cos(2 pi t) are sampled exactly (t = 0, 1/4, 1/2):

    reference omega_block = 2 + cos(2 pi t)      max |b| = 3, amplitude 1
    candidate omega_block = b + 1e-3 sin(2 pi t) max |a - b| = 1e-3 at t = 1/4, rel 1e-3 / 3
    reference piston_vx   = 0.75 sin(4 pi t)     candidate (1 + 1e-4) b: rel 1e-4
    reference alpha_block = 0,  candidate 1e-6 sin(2 pi t): measured against the largest
        reference angular speed squared, (2 * 3 rad/s)^2 = 36 rad/s^2 (omega_crank = 2 omega)
    reference energy_potential = 0, candidate 1e-12 sin(2 pi t): measured against the
        largest reference energy, max energy_kinetic = 100 + 50 = 150 J
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from rotcyl.config.parameters import EngineConfig, preset_config
from rotcyl.loads import REACTION_COLUMNS
from rotcyl.output.writers import read_timeseries
from rotcyl.results import BASE_COLUMNS, SimulationResult
from rotcyl.studies.compare import figures as compare_figures
from rotcyl.studies.compare.study import (
    TINY,
    ZERO_FRACTION,
    compare_results,
    comparison_markdown,
    run_compare,
)

TOP_KEYS = {
    "rotcyl_version",
    "models",
    "difference",
    "relative_difference",
    "zero_fraction",
    "n_samples",
    "t_end",
    "signals",
    "energy_balance_residual",
    "constraint_residual",
    "solver",
    "wall_time_s",
    "wall_time_ratio",
    "parameters",
    "parameter_differences",
}
RUN_KEYS = TOP_KEYS | {"total_wall_time_s", "total_wall_time_ratio", "files"}
SIGNAL_KEYS = {
    "quantity",
    "unit",
    "max_abs_difference",
    "t_at_max_abs_difference",
    "max_relative_difference",
    "relative_scale",
    "relative_scale_basis",
    "mean",
    "amplitude",
}

#: A short, asymmetric, damped and loaded case: the block speed varies.
RUN_OVERRIDES = [
    "simulation.t_end=0.3",
    "mass.piston_mass=2",
    "geometry.piston_com_offset=0.01",
    "damping.piston=5.0",
    "damping.block=0.02",
    "damping.crank=0.01",
    "damping.output=0.01",
    "load.output1_torque=0.4",
    "load.output2_torque=0.3",
]


def _reference_columns(t: np.ndarray) -> dict[str, np.ndarray]:
    cols = {name: 1.0 + (i + 1) * t for i, name in enumerate(BASE_COLUMNS)}
    omega = 2.0 + np.cos(2 * np.pi * t)
    cols.update(
        t=t,
        omega_block=omega,
        omega_crank=2.0 * omega,
        omega_out1=0.5 * omega,
        omega_out2=omega.copy(),
        alpha_block=np.zeros_like(t),
        piston_vx=0.75 * np.sin(4 * np.pi * t),
        energy_kinetic=100.0 + 50.0 * np.cos(2 * np.pi * t),
        energy_potential=np.zeros_like(t),
        energy_dissipated=10.0 * t,
        work_external=-5.0 * t,
        reduced_inertia=np.ones_like(t),  # reference only: not compared
        zero_signal=np.zeros_like(t),  # unknown quantity, zero in both
    )
    return cols


@pytest.fixture()
def synthetic(paper_config: EngineConfig) -> tuple[SimulationResult, SimulationResult]:
    t = np.arange(1025) / 1024.0
    ref = _reference_columns(t)
    cand = {k: v.copy() for k, v in ref.items() if k != "reduced_inertia"}
    wave = np.sin(2 * np.pi * t)
    cand["omega_block"] = ref["omega_block"] + 1e-3 * wave
    cand["piston_vx"] = (1.0 + 1e-4) * ref["piston_vx"]
    cand["alpha_block"] = 1e-6 * wave
    cand["energy_potential"] = 1e-12 * wave
    cand["piston_sdot"] = np.ones_like(t)  # candidate only: not compared
    b = SimulationResult(
        "rigid", paper_config, t, ref, solver={"method": "DOP853", "wall_time_s": 0.5}
    )
    a = SimulationResult(
        "mbs", paper_config, t, cand, solver={"wall_time_s": 2.0}, constraint_residual=1e-15
    )
    return a, b


def test_compare_results_oracles(synthetic: tuple[SimulationResult, SimulationResult]) -> None:
    a, b = synthetic
    c = compare_results(a, b)
    assert set(c) == TOP_KEYS
    assert c["models"] == {"candidate": "mbs", "reference": "rigid"}
    assert c["difference"] == "mbs - rigid"
    assert c["n_samples"] == 1025 and c["t_end"] == 1.0
    expected = [n for n in BASE_COLUMNS if n != "t"] + ["zero_signal"]
    assert list(c["signals"]) == expected  # shared columns only, reference order

    s = c["signals"]["omega_block"]
    assert set(s) == SIGNAL_KEYS
    assert s["unit"] == "rad/s"
    assert s["max_abs_difference"] == pytest.approx(1e-3, rel=1e-12)
    assert s["t_at_max_abs_difference"] == 0.25
    assert s["relative_scale"] == 3.0 and s["relative_scale_basis"] == "reference"
    assert s["max_relative_difference"] == pytest.approx(1e-3 / 3.0, rel=1e-12)
    assert s["amplitude"]["rigid"] == pytest.approx(1.0, rel=1e-15)
    assert s["amplitude"]["mbs"] == pytest.approx(0.5 * np.ptp(a["omega_block"]), rel=1e-15)
    assert s["mean"]["rigid"] == pytest.approx(float(np.mean(b["omega_block"])), rel=1e-15)

    vx = c["signals"]["piston_vx"]
    assert vx["max_abs_difference"] == pytest.approx(0.75e-4, rel=1e-10)
    assert vx["max_relative_difference"] == pytest.approx(1e-4, rel=1e-10)

    for name in ("phi_block", "omega_crank", "piston_z", "energy_kinetic"):
        assert c["signals"][name]["max_abs_difference"] == 0.0
        assert c["signals"][name]["max_relative_difference"] == 0.0


def test_zero_reference_uses_quantity_scale(
    synthetic: tuple[SimulationResult, SimulationResult],
) -> None:
    c = compare_results(*synthetic)
    pot = c["signals"]["energy_potential"]
    assert pot["relative_scale_basis"] == "quantity" and pot["relative_scale"] == 150.0
    assert pot["max_abs_difference"] == pytest.approx(1e-12, rel=1e-12)
    assert pot["max_relative_difference"] == pytest.approx(1e-12 / 150.0, rel=1e-12)
    alpha = c["signals"]["alpha_block"]
    assert alpha["unit"] == "rad/s^2"
    assert alpha["relative_scale_basis"] == "quantity" and alpha["relative_scale"] == 36.0
    assert alpha["max_relative_difference"] == pytest.approx(1e-6 / 36.0, rel=1e-12)
    # a non-zero reference below the round-off threshold counts as zero as well
    diss = c["signals"]["energy_dissipated"]
    assert diss["relative_scale_basis"] == "reference" and diss["relative_scale"] == 10.0
    assert ZERO_FRACTION * 150.0 < 10.0
    # unknown quantity, zero in both: well defined, zero
    zero = c["signals"]["zero_signal"]
    assert zero["relative_scale"] == TINY and zero["max_relative_difference"] == 0.0
    assert zero["unit"] == ""


def test_compare_results_run_facts(synthetic: tuple[SimulationResult, SimulationResult]) -> None:
    a, b = synthetic
    c = compare_results(a, b)
    assert c["wall_time_s"] == {"mbs": 2.0, "rigid": 0.5}
    assert c["wall_time_ratio"] == 4.0
    assert c["constraint_residual"] == {"mbs": 1e-15, "rigid": 0.0}
    assert c["energy_balance_residual"]["rigid"] == b.energy_balance_residual()
    assert c["solver"]["rigid"]["method"] == "DOP853"
    assert c["parameters"] == b.config.to_dict()
    assert c["parameter_differences"] == {}
    json.dumps(c)  # JSON-ready as it is


def test_compare_results_rejects(
    synthetic: tuple[SimulationResult, SimulationResult], paper_config: EngineConfig
) -> None:
    a, b = synthetic
    with pytest.raises(ValueError, match="two models"):
        compare_results(b, b)
    short = SimulationResult(
        "mbs", paper_config, a.t[:-1], {k: v[:-1] for k, v in a.columns.items()}
    )
    with pytest.raises(ValueError, match="time grids differ"):
        compare_results(short, b)
    shifted = SimulationResult("mbs", paper_config, a.t + 1e-3, a.columns)
    with pytest.raises(ValueError, match="time grids differ"):
        compare_results(shifted, b)


def test_parameter_differences(paper_config: EngineConfig) -> None:
    other = preset_config("paper", ['simulation.model="mbs"', "mass.piston_mass=2"])
    t = np.arange(11) / 8.0
    cols = _reference_columns(t)
    a = SimulationResult("mbs", other, t, cols)
    b = SimulationResult("rigid", paper_config, t, cols)
    diff = compare_results(a, b)["parameter_differences"]
    assert diff == {"mass.piston_mass": {"mbs": 2.0, "rigid": 1.0}}  # simulation.model ignored


def test_markdown_and_figures(synthetic: tuple[SimulationResult, SimulationResult]) -> None:
    a, b = synthetic
    text = comparison_markdown(compare_results(a, b))
    assert text.startswith("# Model comparison: mbs against rigid")
    assert "| `omega_block` | rad/s | 1.000e-03 | 3.333e-04 |" in text
    assert "| `energy_potential`* | J |" in text
    assert "Wall-time ratio mbs / rigid: 4 (solve)." in text
    fig = compare_figures.plot_overlay([b, a], ["omega_block", ("piston_vx", "piston_vz")])
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    assert len(fig.axes[1].lines) == 4
    fig = compare_figures.plot_differences(a, b, ["omega_block", ("omega_out1", "omega_out2")])
    assert len(fig.axes) == 2
    drawn = fig.axes[0].lines[0].get_ydata()
    np.testing.assert_array_equal(drawn, a["omega_block"] - b["omega_block"])
    with pytest.raises(ValueError, match="time grids differ"):
        compare_figures.plot_differences(
            SimulationResult("mbs", a.config, a.t[:5], {k: v[:5] for k, v in a.columns.items()}),
            b,
            ["omega_block"],
        )


@pytest.fixture(scope="module")
def compared(tmp_path_factory: pytest.TempPathFactory):
    config = preset_config("paper", RUN_OVERRIDES)
    folder = tmp_path_factory.mktemp("compare")
    return config, folder, run_compare(config, folder)


@pytest.mark.slow
def test_run_compare_files(compared) -> None:
    config, folder, result = compared
    names = sorted(p.relative_to(folder).as_posix() for p in folder.rglob("*") if p.is_file())
    figures = [
        "figures/differences.png",
        "figures/overlay_block_speed.png",
        "figures/overlay_energy.png",
        "figures/overlay_output_speeds.png",
        "figures/overlay_piston_velocity.png",
    ]
    assert names == sorted(
        ["comparison.json", "comparison.md", "timeseries_mbs.csv", "timeseries_rigid.csv", *figures]
    )
    for name in figures:
        assert (folder / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert sorted(result["files"]["figures"]) == figures
    n = round(config.simulation.t_end / config.simulation.output_dt) + 1
    for model in ("rigid", "mbs"):
        series = read_timeseries(folder / f"timeseries_{model}.csv")
        assert list(series)[: len(BASE_COLUMNS)] == list(BASE_COLUMNS)
        assert series["t"].size == n
    text = (folder / "comparison.md").read_text(encoding="utf-8")
    assert text.startswith("# Model comparison: mbs against rigid")
    assert "| `omega_block` |" in text and "total wall time" in text


@pytest.mark.slow
def test_run_compare_json(compared) -> None:
    config, folder, result = compared
    doc = json.loads((folder / "comparison.json").read_text(encoding="utf-8"))
    assert set(doc) == RUN_KEYS
    assert doc["models"] == {"candidate": "mbs", "reference": "rigid"}
    assert doc["parameters"] == config.to_dict()
    assert doc["parameter_differences"] == {}
    base = [c for c in BASE_COLUMNS if c != "t"]
    assert list(doc["signals"])[: len(base)] == base
    # both models write the shaking loads and the reactions (rotcyl.loads, in the same
    # split): compared too
    shared = {"shaking_force_x", "shaking_force_z", "shaking_moment", *REACTION_COLUMNS}
    assert shared <= set(doc["signals"])
    for name, s in doc["signals"].items():
        assert set(s) == SIGNAL_KEYS, name
        assert set(s["mean"]) == set(s["amplitude"]) == {"mbs", "rigid"}
        assert math.isfinite(s["max_relative_difference"]), name
    for key in ("energy_balance_residual", "constraint_residual", "wall_time_s", "solver"):
        assert set(doc[key]) == {"mbs", "rigid"}, key
    assert doc["wall_time_s"]["rigid"] == doc["solver"]["rigid"]["wall_time_s"] > 0
    assert doc["total_wall_time_s"]["mbs"] >= doc["wall_time_s"]["mbs"] > 0
    assert doc["signals"]["omega_block"] == result["signals"]["omega_block"]


def test_run_compare_models_agree(compared) -> None:
    _, _, result = compared
    signals = result["signals"]
    # two independent formulations: the speeds agree to 1e-6 of the signal
    assert signals["omega_block"]["max_relative_difference"] <= 1e-6
    for name in ("omega_crank", "omega_out1", "omega_out2", "piston_vx", "piston_vz"):
        assert signals[name]["max_relative_difference"] <= 1e-6, name
    # the case is not trivial: the block speed varies over the run
    assert signals["omega_block"]["amplitude"]["rigid"] > 1e-2
    for model in ("rigid", "mbs"):
        assert result["energy_balance_residual"][model] < 1e-8
    assert result["constraint_residual"]["mbs"] < 1e-9
