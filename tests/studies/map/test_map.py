"""The operating map: grid points against direct steady cycles, the closed form, the CLI.

Oracles: a direct :func:`steady_cycle` call at the same point (a second path, without the
pool and with its own rigid model), the sequential map against the parallel one, the
quasi-static isothermal cut-off cycle in closed form (set-up and error budget of
``tests/coupled/test_cycle.py``), and the physics that more supply pressure gives more
torque at a fixed speed.
"""

from __future__ import annotations

import csv
import io
import json
import math
import subprocess
import sys

import numpy as np
import pytest

from helpers import quasi_static_drive, run, write_config
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.shop_air import shop_air
from rotcyl.config.parameters import build_config
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.errors import ConfigError, SolverError
from rotcyl.studies.map import point as map_point
from rotcyl.studies.map.figures import write_map_figures
from rotcyl.studies.map.files import map_csv, write_map
from rotcyl.studies.map.study import CSV_COLUMNS, check_pressures, operating_map

SPEEDS = np.array([60.0, 150.0])  # [rad/s]
PRESSURES = np.array([3.0e5, 8.0e5])  # [Pa]
PA = 101325.0  # [Pa]


@pytest.fixture(scope="module")
def shop():
    return shop_air()


@pytest.fixture(scope="module")
def parallel_map(shop):
    config, _ = shop
    return operating_map(config, SPEEDS, PRESSURES, workers=2)


@pytest.fixture(scope="module")
def sequential_map(shop):
    config, _ = shop
    return operating_map(config, SPEEDS, PRESSURES, workers=1)


def test_map_point_equals_direct_steady_cycle(shop, parallel_map):
    """Pool worker (shared rigid model, engine per point) vs a fresh direct call."""
    config, pn = shop
    assert parallel_map.workers == 2
    for i_p, i_w in ((0, 0), (1, 1)):
        point = parallel_map.point(i_p, i_w)
        assert point.supply_pressure == PRESSURES[i_p] and point.speed == SPEEDS[i_w]
        drive = pn.model_copy(update={"supply_pressure": PRESSURES[i_p]})
        direct = steady_cycle(config.with_drive(drive), SPEEDS[i_w])
        assert point.status == "ok" and direct.converged
        assert point.cycles == direct.cycles
        for name, value in direct.metrics.to_dict().items():
            if isinstance(value, float):
                assert point.value(name) == pytest.approx(value, rel=1e-12, abs=1e-15), name
            else:  # steady, efficiency_reason
                assert getattr(point.metrics, name) == value, name


def test_parallel_and_sequential_maps_are_identical(parallel_map, sequential_map):
    assert sequential_map.workers == 1
    assert parallel_map.points == sequential_map.points  # every float to the last bit
    assert map_csv(parallel_map) == map_csv(sequential_map)


def test_a_map_on_the_compiled_bdf_stepper_agrees_with_lsoda(shop, parallel_map):
    """``simulation.method = "BDF"`` runs each revolution in the compiled BDF stepper
    (loaded before the workers fork), the preset's LSODA in odeint's loop: two
    integrators at rtol 1e-7 whose cycles agree far inside the cycle tolerance (1e-4).
    Measured: 2.3e-6 relative at most here (air mass, exergy efficiency), 1.5e-6 on the
    10 x 10 shop-air map; compared to 1e-5."""
    config, _ = shop
    bdf = operating_map(config.with_values({"simulation.method": "BDF"}), SPEEDS, PRESSURES,
                        workers=2)
    for name in ("mean_torque", "shaft_power", "indicated_work", "air_mass",
                 "exergy_efficiency", "mechanical_efficiency"):
        assert np.allclose(bdf.values(name), parallel_map.values(name), rtol=1e-5, atol=0.0), name
    assert [p.cycles for p in bdf.points] == [p.cycles for p in parallel_map.points]
    assert [p.status for p in bdf.points] == ["ok"] * len(bdf.points)


def test_the_map_loads_the_bdf_stepper_before_its_workers_fork() -> None:
    """After :meth:`PointSolver.prepare` on BDF, an engine made in the same process (as a
    forked worker's are) finds the stepper loaded and does not warm it again; before it,
    in a new process, it is not (a process of its own: this one may have loaded it)."""
    script = (
        "from rotcyl.air.shop_air import shop_air\n"
        "from rotcyl.coupled.engine import PneumaticEngine\n"
        "from rotcyl.studies.map.point import PointSolver\n"
        "config = shop_air()[0].with_values({'simulation.method': 'BDF'})\n"
        "solver = PointSolver(config)\n"
        "def loaded():\n"
        "    engine = PneumaticEngine(config.constant_supply(), rigid=solver.rigid)\n"
        "    return engine.compiled_air()._stepper_loaded\n"
        "before = loaded()\n"
        "solver.prepare()\n"
        "print(before, loaded())\n"
    )
    proc = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True,
                          timeout=600, check=False)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert proc.stdout.split() == ["False", "True"]


def test_torque_rises_with_supply_pressure(parallel_map):
    torque = parallel_map.values("mean_torque")
    assert torque.shape == (PRESSURES.size, SPEEDS.size)
    assert np.all(np.diff(torque, axis=0) > 0.0)
    power = parallel_map.values("shaft_power")
    np.testing.assert_allclose(power, torque * SPEEDS[None, :], rtol=1e-12)


def test_isothermal_cut_off_closed_form_through_the_map(paper_config):
    """T_mean = 2 W / 2π per revolution, W = p_s V_c (1 + ln(V_s/V_c)) - p_a V_s per chamber.

    Set-up of ``test_cut_off_isothermal`` (slow speed 1 rad/s, C = 1e-7 m^3/(s Pa),
    V_dead = 1e-4 V_s, h = 1e5 W/(m^2 K), rtol 1e-7), at two supply pressures; that
    module's error budget (≈1e-4) justifies the 1e-3 bound.
    """
    g = paper_config.geometry
    swept = ChamberGeometry(g.bore, g.crank_radius, 1.0).swept_volume
    theta = 2.0 * math.pi / 3.0
    pn = quasi_static_drive(swept, theta, 1.0e5, ambient_pressure=PA)
    data = {**paper_config.to_dict(), "pneumatics": pn.model_dump()}
    config = build_config(data, ["simulation.rtol=1e-7", "simulation.atol=1e-10"])
    pressures = np.array([4.0e5, 8.0e5])
    result = operating_map(config, [1.0], pressures, workers=2)
    vc = 0.5 * swept * (1.0 - math.cos(theta))
    for i, p_s in enumerate(pressures):
        point = result.point(i, 0)
        assert point.status == "ok"
        work = p_s * vc * (1.0 + math.log(swept / vc)) - PA * swept
        assert abs(point.value("mean_torque") / (2.0 * work / (2.0 * math.pi)) - 1.0) < 1e-3


def test_check_pressures_names_the_parameter_and_the_bound(shop):
    _, pn = shop
    with pytest.raises(
        ConfigError, match=r"^pressures\[1\] = 101325 Pa is invalid: allowed .*101325"
    ):
        check_pressures(pn, [4e5, PA])
    with pytest.raises(
        ConfigError, match=r"^pressures\[0\] = 2e\+08 Pa is invalid: .*<= 1e\+08 Pa"
    ):
        check_pressures(pn, [2e8])
    np.testing.assert_array_equal(check_pressures(pn, [2e5, 1e8]), [2e5, 1e8])


@pytest.mark.slow
def test_failed_and_not_converged_points_are_flagged(shop, tmp_path, monkeypatch):
    config, _ = shop
    real = map_point.steady_cycle

    def flaky(cfg, omega, **kw):
        if cfg.pneumatics.supply_pressure > 7e5:
            raise SolverError("solve_ivp failed: step size too small (method LSODA)")
        return real(cfg, omega, **kw)

    monkeypatch.setattr(map_point, "steady_cycle", flaky)
    doc = write_map(
        config, tmp_path, [100.0], [5e5, 8e5], workers=1, tol=1e-9, max_cycles=2, progress=False
    )
    rows = list(csv.DictReader(io.StringIO((tmp_path / "map.csv").read_text())))
    assert [r["status"] for r in rows] == ["not_converged", "failed"]
    assert float(rows[0]["mean_torque_nm"]) > 0.0 and rows[0]["cycles"] == "2"
    assert math.isnan(float(rows[1]["mean_torque_nm"])) and "step size" in rows[1]["reason"]
    assert doc["counts"] == {"ok": 0, "not_converged": 1, "failed": 1}
    assert doc["failed"][0]["supply_pressure_pa"] == 8e5
    assert "1 not converged, 1 failed" in doc["message"]

    with pytest.raises(SolverError, match="all 2 points failed; first: solve_ivp failed"):
        operating_map(config, [100.0, 120.0], [8e5], workers=1)


@pytest.mark.slow
def test_contour_figures_from_a_grid(parallel_map, tmp_path):
    paths = write_map_figures(parallel_map, tmp_path)
    assert [p.name for p in paths] == ["torque_speed.png", "power_speed.png", "efficiency_map.png"]
    assert all(p.stat().st_size > 0 for p in paths)


@pytest.mark.slow
def test_cli_map_writes_csv_summary_and_figures(tmp_path, capsys):
    cfg = write_config(tmp_path, 'preset = "shop-air"\n')
    out = tmp_path / "map"
    code, stdout, stderr = run(
        capsys,
        "map",
        str(cfg),
        "--out",
        str(out),
        "--speeds",
        "60:120:2",
        "--pressures",
        "6e5:6e5:1",
        "--workers",
        "2",
    )
    assert code == 0, stderr
    assert stdout.startswith("map of 2 points (2 speeds x 1 pressure) in ")
    assert " on 2 workers; peak power " in stdout and stdout.count("\n") == 1
    assert stdout.rstrip().endswith(f"; written to {out}")
    assert stderr == ""  # no progress bar: stderr is not a terminal here
    rows = list(csv.DictReader(io.StringIO((out / "map.csv").read_text())))
    assert tuple(rows[0]) == CSV_COLUMNS and len(rows) == 2
    assert {r["status"] for r in rows} == {"ok"}
    assert float(rows[0]["speed_rpm"]) == pytest.approx(60.0 * 60.0 / (2.0 * math.pi))
    doc = json.loads((out / "summary.json").read_text())
    assert doc["grid"]["speeds_rad_s"] == [60.0, 120.0]
    assert doc["grid"]["supply_pressures_pa"] == [6e5]
    assert doc["workers"] == 2 and doc["tolerance"] == 1e-4 and doc["wall_time_s"] > 0.0
    assert doc["counts"] == {"ok": 2, "not_converged": 0, "failed": 0}
    peak = doc["peak_power"][0]["peak"]
    assert peak["shaft_power_w"] == max(float(r["shaft_power_w"]) for r in rows)
    assert stdout.strip() == f"{doc['message']}; written to {out}"  # the file's says no files
    for name in ("torque_speed.png", "power_speed.png", "efficiency_map.png"):
        assert (out / "figures" / name).stat().st_size > 0, name


@pytest.mark.parametrize(
    ("toml", "options", "needle"),
    [
        # the library names its parameter, pressures[i] (the CLI may map it to the flag)
        ('preset = "shop-air"\n', ["--pressures", "1e5:6e5:3"], "100000 Pa is invalid"),
        ('preset = "shop-air"\n', ["--pressures", "4e5:2e8:2"], "2e+08 Pa is invalid"),
        ('preset = "shop-air"\n', ["--speeds", "0:10:3"], "--speeds '0:10:3' is invalid"),
        ('preset = "paper"\n', [], "needs a [pneumatics] section"),
    ],
)
def test_cli_map_bad_input_exits_2_writing_nothing(tmp_path, capsys, toml, options, needle):
    cfg = write_config(tmp_path, toml)
    defaults = {"--speeds": "60:120:2", "--pressures": "4e5:6e5:2"}
    defaults.update(dict(zip(options[::2], options[1::2], strict=True)))
    args = [item for pair in defaults.items() for item in pair]
    code, stdout, stderr = run(capsys, "map", str(cfg), "--out", str(tmp_path / "m"), *args)
    assert code == 2
    assert stdout == "" and stderr.count("\n") == 1 and needle in stderr, stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]


def test_cli_map_all_points_failed_exits_1_writing_nothing(tmp_path, capsys, monkeypatch):
    def broken(*args, **kwargs):
        raise SolverError("solve_ivp failed: non-finite solution (method LSODA)")

    monkeypatch.setattr(map_point, "steady_cycle", broken)
    cfg = write_config(tmp_path, 'preset = "shop-air"\n')
    options = ["--speeds", "50:60:2", "--pressures", "5e5:5e5:1", "--workers", "1"]
    out = ["--out", str(tmp_path / "m"), "--no-progress"]
    code, _, stderr = run(capsys, "map", str(cfg), *out, *options)
    assert code == 1 and "all 2 points failed" in stderr and stderr.count("\n") == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.toml"]
