"""Load laws on an output shaft ([load]): torque-speed polynomial and table, time series, generator.

Oracles: a mechanism of constant reduced inertia (massless piston unit and stone: every
body turns about a fixed axis, so J does not depend on phi and gravity does no work) with a
linear law T = b w runs down as w0 exp(-b t / J), J the sum of the inertias reduced to the
block; a constant torque from a file as w0 - T t / J; a generator turns the kinetic energy
it takes into eta times that as electrical energy. Tolerances: rtol 1e-10 on a smooth
exponential gives ~1e-9 relative; the numpy and compiled kernels evaluate the same
formulas, so they agree to rounding accumulated over the run (1e-12).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl import ConfigError

#: A constant-inertia engine (conftest.py) sampled for these runs.
RUN = ("simulation.t_end=2.0", "simulation.output_dt=0.01")


@pytest.fixture
def still(constant_inertia: tuple[str, ...]) -> list[str]:
    return [*constant_inertia, *RUN]


@pytest.mark.parametrize("kernel", ["numpy", "compiled"])
@pytest.mark.parametrize("output", [1, 2])
def test_linear_law_runs_down_exponentially(
    kernel: str, output: int, still: list[str], hand_inertia
) -> None:
    b = 0.8
    cfg = rotcyl.preset(
        "paper",
        [
            *still,
            f"load.torque_speed=[0, {b}]",
            f"load.law_output={output}",
            f"simulation.kernel='{kernel}'",
        ],
    )
    run = rotcyl.simulate(cfg)
    j = hand_inertia(cfg)
    ratio = cfg.transmission.gear_ratio if output == 1 else 1.0
    # T = b w_out on w_out = ratio w: the block sees ratio^2 b w
    expected = cfg.initial.omega_block * np.exp(-(ratio**2) * b * run.t / j)
    assert np.max(np.abs(run["omega_block"] / expected - 1.0)) < 1e-8
    # the law's own columns: its torque on its shaft and the work it took
    assert np.allclose(run["torque_load_law"], b * ratio * run["omega_block"], rtol=1e-12)
    kinetic = 0.5 * j * (cfg.initial.omega_block**2 - run["omega_block"] ** 2)
    assert np.allclose(run["work_load_law"], kinetic, rtol=1e-7, atol=1e-9)
    assert run.summary["energy_balance_residual"] < 1e-9


def test_table_equal_to_the_polynomial_gives_the_same_run(still: list[str]) -> None:
    b = 0.8
    poly = rotcyl.simulate(rotcyl.preset("paper", [*still, f"load.torque_speed=[0.5, {b}]"]))
    table = [[-10.0, 0.5 - 10.0 * b], [5.0, 0.5 + 5.0 * b], [40.0, 0.5 + 40.0 * b]]
    tab = rotcyl.simulate(rotcyl.preset("paper", [*still, f"load.torque_speed_table={table}"]))
    # linear between rows that lie on the line: the same law, to the solver's tolerance
    assert np.max(np.abs(tab["omega_block"] - poly["omega_block"])) < 1e-8


def test_kernels_agree_on_every_law_at_once(tmp_path, still: list[str]) -> None:
    path = tmp_path / "load.csv"
    path.write_text("time [ms],torque [N m]\n0,0.2\n1000,0.6\n3000,0.1\n")
    common = [
        *still,
        "load.torque_speed=[0.1, 0.05, 0.002]",
        "load.torque_speed_table=[[0, 0], [30, 0.4]]",
        f"load.load_file='{path}'",
        "load.generator_constant=0.03",
        "load.generator_efficiency=0.9",
        "mass.piston_mass=0.5",  # a varying inertia and gravity too
    ]
    runs = [
        rotcyl.simulate(rotcyl.preset("paper", [*common, f"simulation.kernel='{k}'"]))
        for k in ("numpy", "compiled")
    ]
    for name in ("omega_block", "work_load_law", "energy_electrical", "torque_out2_shaft"):
        assert np.allclose(runs[0][name], runs[1][name], rtol=1e-10, atol=1e-12), name
    assert max(r.summary["energy_balance_residual"] for r in runs) < 1e-8


def test_time_series_from_a_file_with_units(tmp_path, still: list[str], hand_inertia) -> None:
    path = tmp_path / "torque.csv"
    # a constant 2 N m, written in kN m against minutes, with a units row and comments
    path.write_text("# dynamometer ramp\ntime;torque\n[min];[kN m]\n0;0,002\n0,05;0,002\n")
    cfg = rotcyl.preset("paper", [*still, f"load.load_file='{path}'", "simulation.t_end=2.5"])
    run = rotcyl.simulate(cfg)
    expected = cfg.initial.omega_block - 2.0 * run.t / hand_inertia(cfg)
    assert np.max(np.abs(run["omega_block"] - expected)) < 1e-9
    assert np.allclose(run["torque_load_law"], 2.0)


def test_generator_turns_the_kinetic_energy_into_electrical_energy(
    still: list[str], hand_inertia
) -> None:
    k, eta = 0.5, 0.85
    cfg = rotcyl.preset(
        "paper", [*still, f"load.generator_constant={k}", f"load.generator_efficiency={eta}"]
    )
    run = rotcyl.simulate(cfg)
    j = hand_inertia(cfg)
    taken = 0.5 * j * (cfg.initial.omega_block**2 - run["omega_block"] ** 2)
    assert np.allclose(run["energy_electrical"], eta * taken, rtol=1e-7, atol=1e-9)
    assert np.allclose(run["power_electrical"], eta * k * run["omega_block"] ** 2, rtol=1e-12)


def test_table_refuses_speeds_outside_it_unless_asked(still: list[str], hand_inertia) -> None:
    table = "load.torque_speed_table=[[0, 0], [10, 1]]"  # the run starts at 20 rad/s
    with pytest.raises(ConfigError, match=r"^load\.torque_speed_table covers .* t = 0 s") as exc:
        rotcyl.simulate(rotcyl.preset("paper", [*still, table]))
    assert "\n" not in str(exc.value) and "torque_speed_extrapolate" in str(exc.value)
    run = rotcyl.simulate(
        rotcyl.preset("paper", [*still, table, "load.torque_speed_extrapolate=true"])
    )
    # extrapolated as the end segment, T = 0.1 w: the exponential of b = 0.1
    j = hand_inertia(run.config)
    assert math.isclose(run["omega_block"][-1], 20.0 * math.exp(-0.1 * 2.0 / j), rel_tol=1e-8)


def test_laws_on_the_compressed_air_engine_keep_its_energy_balance() -> None:
    base = [
        "simulation.t_end=0.2",
        "load.torque_speed=[0.2, 0.004]",
        "load.generator_constant=0.002",
    ]
    runs = [
        rotcyl.simulate(rotcyl.preset("shop-air", [*base, f"simulation.kernel='{k}'"]))
        for k in ("numpy", "compiled")
    ]
    for run in runs:
        assert run.summary["energy_balance_residual"] < 1e-5  # the preset's rtol 1e-7
        assert run["work_load_law"][-1] > 0.0
    # the same formulas: the runs agree to the solver's tolerance
    assert np.allclose(runs[0]["omega_block"], runs[1]["omega_block"], rtol=1e-5)


@pytest.mark.parametrize(
    ("override", "key"),
    [
        ("load.torque_speed=[1, 2, 3, 4]", "load.torque_speed"),
        ("load.torque_speed=[1, true]", "load.torque_speed"),
        ("load.torque_speed_table=[[0, 1], [0, 2]]", "load.torque_speed_table"),
        ("load.torque_speed_table=[[0, 1]]", "load.torque_speed_table"),
        ("load.law_output=3", "load.law_output"),
        ("load.generator_efficiency=1.5", "load.generator_efficiency"),
        ("load.load_file='/no/such/file.csv'", "load.load_file"),
    ],
)
def test_bad_law_input_is_one_line_naming_the_key(override: str, key: str) -> None:
    with pytest.raises(ConfigError) as exc:
        rotcyl.preset("paper", [override])
    message = str(exc.value)
    assert "\n" not in message and key in message


def test_a_file_without_units_or_too_short_is_refused(tmp_path) -> None:
    path = tmp_path / "bad.csv"
    path.write_text("time,torque\n0,1\n1,1\n")
    with pytest.raises(
        ConfigError, match=r"load\.load_file 'bad\.csv': column 'time' states no unit"
    ):
        rotcyl.preset("paper", [f"load.load_file='{path}'"])
    path.write_text("time [s],torque [N m]\n0,1\n1,1\n")
    with pytest.raises(ConfigError, match=r"covers t <= 1 s: allowed is a file that reaches"):
        rotcyl.simulate(rotcyl.preset("paper", [f"load.load_file='{path}'"]))


def test_a_relative_file_is_read_from_the_config_folder(tmp_path, monkeypatch) -> None:
    (tmp_path / "load.csv").write_text("t [s],torque [N m]\n0,1\n10,1\n")
    (tmp_path / "engine.toml").write_text('preset = "paper"\n[load]\nload_file = "load.csv"\n')
    monkeypatch.chdir("/")
    cfg = rotcyl.load_config(tmp_path / "engine.toml")
    assert cfg.load.load_file == str(tmp_path / "load.csv")
