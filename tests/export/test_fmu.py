"""The FMU: FMI 2.0 validation, and co-simulation against native runs and a closed form."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import numpy as np
import pytest

import rotcyl
from rotcyl.errors import ConfigError, OutputError

pytest.importorskip("fmpy")
pytest.importorskip("pythonfmu")
from fmpy.validation import validate_fmu  # noqa: E402

_RUNNER = """
import json, sys
import numpy as np
import fmpy
spec = json.loads(sys.argv[1])
table = spec.pop("input", None)
if table is not None:
    names = spec.pop("input_names")
    table = np.array([tuple(r) for r in table], dtype=[(n, float) for n in names])
res = fmpy.simulate_fmu(spec.pop("path"), input=table, **spec)
np.save(sys.argv[2], res, allow_pickle=False)
"""


def _simulate(
    path: Path, tmp: Path, input: np.ndarray | None = None, **options: object
) -> np.ndarray:
    """``fmpy.simulate_fmu`` in a Python of its own, as a simulation tool loads an FMU (a
    crash there is a failed test, not a lost pytest worker)."""
    spec: dict[str, object] = {"path": str(path), **options}
    if input is not None:
        spec["input"] = [list(map(float, row)) for row in input.tolist()]
        spec["input_names"] = list(input.dtype.names or ())
    out = tmp / f"result-{len(list(tmp.glob('result-*')))}.npy"
    done = subprocess.run(
        [sys.executable, "-c", _RUNNER, json.dumps(spec), str(out)],
        capture_output=True,
        text=True,
        timeout=600,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return np.load(out)


def _scale_relative(fmu: np.ndarray, native: np.ndarray) -> float:
    """max |FMU - native| over max |native|: relative to the signal's size (a shaft torque
    crosses zero, where a pointwise ratio means nothing)."""
    return float(np.max(np.abs(fmu - native)) / np.max(np.abs(native)))


def _load_step(name: str, t_step: float, t_end: float, before: float, after: float) -> np.ndarray:
    """fmpy's input table of a step in ``name`` at ``t_step`` (held over each step)."""
    return np.array(
        [(0.0, before), (t_step, before), (t_step, after), (t_end, after)],
        dtype=[("time", float), (name, float)],
    )


@pytest.fixture(scope="module")
def rigid_case(tmp_path_factory: pytest.TempPathFactory) -> tuple:
    # an offset piston and gravity: the reduced inertia and the speed vary over a turn
    cfg = rotcyl.preset(
        "paper",
        ["geometry.piston_com_offset=0.01", "simulation.t_end=0.4", "simulation.output_dt=0.01"],
    )
    path = tmp_path_factory.mktemp("fmu") / "rigid.fmu"
    return cfg, rotcyl.export_fmu(cfg, path)


@pytest.fixture(scope="module")
def tank_case(tmp_path_factory: pytest.TempPathFactory) -> tuple:
    # the pneumobil's engine from rest, tank and regulator (no vehicle: an FMU takes no
    # system); tight tolerances so that the step-by-step
    # and the one-piece integrations agree far inside the 1e-6 the check asks for
    cfg = rotcyl.preset(
        "pneumobil",
        [
            "simulation.t_end=0.3",
            "simulation.output_dt=0.005",
            "simulation.rtol=1e-9",
            "simulation.atol=1e-11",
        ],
    ).model_copy(update={"vehicle": None})  # the engine on its tank, loaded by a torque input
    path = tmp_path_factory.mktemp("fmu") / "tank.fmu"
    return cfg, rotcyl.export_fmu(cfg, path)


@pytest.mark.parametrize("case", ["rigid_case", "tank_case"])
@pytest.mark.slow
def test_fmu_passes_fmpy_validation(case: str, request: pytest.FixtureRequest) -> None:
    _, fmu = request.getfixturevalue(case)
    assert validate_fmu(str(fmu.path)) == []
    with zipfile.ZipFile(fmu.path) as zf:
        root = ElementTree.fromstring(zf.read("modelDescription.xml"))
        assert "resources/rotcyl_fmu.json" in zf.namelist()
        assert zf.read("resources/requirements.txt").decode().startswith("rotcyl==")
    variables = {v.get("name"): v for v in root.iter("ScalarVariable")}
    outputs = [v for v in variables.values() if v.get("causality") == "output"]
    assert outputs and all(v.get("initial") == "exact" for v in outputs)
    assert variables["omega_block"].find("Real").get("unit") == "rad/s"
    defined = {u.get("name") for u in root.iter("Unit")}
    used = {r.get("unit") for r in root.iter("Real") if r.get("unit")}
    assert used <= defined
    # every numeric key but the inputs and the run's own time grid is a parameter
    params = {n for n, v in variables.items() if v.get("causality") == "parameter"}
    assert {"geometry.stroke", "mass.block_inertia", "transmission.gear_ratio"} <= params
    assert "simulation.t_end" not in params and "load.output2_torque" not in params
    assert variables["initial.omega_block"].get("variability") == "fixed"
    assert variables["geometry.bore"].get("variability") == "tunable"


@pytest.mark.slow
def test_rigid_load_step_matches_the_native_run(rigid_case: tuple, tmp_path: Path) -> None:
    cfg, fmu = rigid_case
    t_step, t_end, load = 0.2, 0.4, 1.5
    res = _simulate(
        fmu.path,
        tmp_path,
        stop_time=t_end,
        output_interval=0.01,
        input=_load_step("load.output2_torque", t_step, t_end, 0.0, load),
        output=["omega_block", "phi_block", "torque_out2_shaft"],
    )
    # the native reference: two public runs, the second started from the first's end state
    first = rotcyl.simulate(cfg.with_values({"simulation.t_end": t_step}))
    second = rotcyl.simulate(
        cfg.with_values(
            {
                "simulation.t_end": t_end - t_step,
                "initial.phi_block": float(first["phi_block"][-1]),
                "initial.omega_block": float(first["omega_block"][-1]),
                "load.output2_torque": load,
            }
        )
    )
    np.testing.assert_allclose(res["time"], np.concatenate([first.t, t_step + second.t[1:]]))
    for column in ("omega_block", "phi_block", "torque_out2_shaft"):
        native = np.concatenate([first[column], second[column][1:]])
        assert _scale_relative(res[column], native) < 1e-6, column
    assert res["omega_block"][-1] < res["omega_block"][20] - 0.01  # the load slowed it


@pytest.mark.slow
def test_constant_inertia_load_step_is_the_closed_form(tmp_path: Path) -> None:
    # e = 0 (the Tusi couple moves the piston's centre at constant speed 2 r omega), no
    # gravity, no damping: J is constant and J omega' = -T, so omega falls linearly
    cfg = rotcyl.preset(
        "paper",
        ["environment.gravity=0", "simulation.rtol=1e-11", "simulation.atol=1e-12"],
    )
    m, r, ig = cfg.mass, cfg.geometry.crank_radius, cfg.transmission.gear_ratio
    inertia = (
        m.block_inertia
        + m.piston_inertia
        + m.aux_stone_inertia
        + 4.0 * m.crank_inertia
        + ig**2 * m.output1_inertia
        + m.output2_inertia
        + 4.0 * r**2 * (m.piston_mass + m.aux_stone_mass)
    )
    fmu = rotcyl.export_fmu(cfg, tmp_path / "j.fmu")
    load = 3.0
    res = _simulate(
        fmu.path,
        tmp_path,
        stop_time=0.5,
        output_interval=0.025,
        input=_load_step("load.output2_torque", 0.25, 0.5, 0.0, load),
        output=["omega_block"],
    )
    t = res["time"]
    expected = cfg.initial.omega_block - load / inertia * np.clip(t - 0.25, 0.0, None)
    np.testing.assert_allclose(res["omega_block"], expected, rtol=1e-9)


@pytest.mark.slow
def test_tank_engine_load_step_matches_the_native_run(tank_case: tuple, tmp_path: Path) -> None:
    cfg, fmu = tank_case
    t_step, t_end = 0.15, 0.3
    before = cfg.load.output2_torque
    after = before + 0.5
    outputs = [v.name for v in fmu.of("output")]
    assert {"p_tank", "air_mass_flow", "torque_out2_shaft"} <= set(outputs)
    res = _simulate(
        fmu.path,
        tmp_path,
        stop_time=t_end,
        output_interval=cfg.simulation.output_dt,
        input=_load_step("load.output2_torque", t_step, t_end, before, after),
        output=outputs,
    )
    native = rotcyl.simulate_steps(cfg, [(t_step, {"load.output2_torque": after})])
    on_grid = np.isin(native.t, res["time"])  # the native run also samples the release instant
    assert on_grid.sum() == res.size
    worst = {}
    for name in outputs:
        if name == "air_mass_flow":
            ref = native["mdot_supply1"] + native["mdot_supply2"]
        else:
            ref = native[name]
        worst[name] = _scale_relative(res[name], ref[on_grid])
    assert max(worst.values()) < 1e-6, worst
    # before the step, the FMU is the plain native run (its own start from rest)
    plain = rotcyl.simulate(cfg.with_values({"simulation.t_end": t_step}))
    grid = np.isin(plain.t, res["time"])
    head = res["time"] <= t_step + 1e-12
    assert _scale_relative(res["omega_block"][head], plain["omega_block"][grid]) < 1e-6


@pytest.mark.slow
def test_supply_pressure_is_an_input(tmp_path: Path) -> None:
    cfg = rotcyl.preset(
        "shop-air",
        [
            "simulation.t_end=0.2",
            "simulation.output_dt=0.01",
            "simulation.rtol=1e-9",
            "simulation.atol=1e-11",
        ],
    )
    fmu = rotcyl.export_fmu(cfg, tmp_path / "air.fmu")
    assert [v.name for v in fmu.of("input")] == [
        "load.output2_torque",
        "pneumatics.supply_pressure",
    ]
    p0 = cfg.pneumatics.supply_pressure
    table = np.array(
        [(0.0, 2.0, p0), (0.1, 2.0, p0), (0.1, 2.0, 8e5), (0.2, 2.0, 8e5)],
        dtype=[
            ("time", float),
            ("load.output2_torque", float),
            ("pneumatics.supply_pressure", float),
        ],
    )
    res = _simulate(
        fmu.path,
        tmp_path,
        stop_time=0.2,
        output_interval=0.01,
        input=table,
        output=["omega_block", "p_supply"],
    )
    native = rotcyl.simulate_steps(cfg, [(0.1, {"pneumatics.supply_pressure": 8e5})])
    on_grid = np.isin(native.t, res["time"])
    assert _scale_relative(res["omega_block"], native["omega_block"][on_grid]) < 1e-6
    assert res["p_supply"][-1] == pytest.approx(8e5)


@pytest.mark.slow
def test_a_tunable_parameter_set_by_the_master(rigid_case: tuple, tmp_path: Path) -> None:
    cfg, fmu = rigid_case
    res = _simulate(
        fmu.path,
        tmp_path,
        stop_time=0.2,
        output_interval=0.01,
        start_values={"damping.block": 0.05, "initial.omega_block": 25.0},
        output=["omega_block"],
    )
    native = rotcyl.simulate(
        cfg.with_values(
            {"damping.block": 0.05, "initial.omega_block": 25.0, "simulation.t_end": 0.2}
        )
    )
    assert _scale_relative(res["omega_block"], native["omega_block"]) < 1e-6


def test_refusals(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="simulation.model = 'elastic'"):
        rotcyl.export_fmu(rotcyl.preset("steel"), tmp_path / "e.fmu")
    with pytest.raises(ConfigError, match="simulation.model = 'mbs'"):
        rotcyl.export_fmu(rotcyl.preset("paper", ["simulation.model=mbs"]), tmp_path / "m.fmu")
    with pytest.raises(ConfigError, match="outputs entry 'p_tank'"):
        rotcyl.export_fmu(rotcyl.preset("paper"), tmp_path / "o.fmu", outputs=["p_tank"])
    with pytest.raises(OutputError, match="ending in .fmu"):
        rotcyl.export_fmu(rotcyl.preset("paper"), tmp_path / "e.zip")
    mine = tmp_path / "mine.fmu"
    mine.write_text("a user's file")
    with pytest.raises(OutputError, match="not an FMU rotcyl wrote"):
        rotcyl.export_fmu(rotcyl.preset("paper"), mine, overwrite=True)
    assert mine.read_text() == "a user's file"


def test_an_earlier_fmu_is_replaced_only_when_asked(tmp_path: Path) -> None:
    path = tmp_path / "e.fmu"
    first = rotcyl.export_fmu(rotcyl.preset("paper"), path, outputs=["omega_block", "p1"][:1])
    with pytest.raises(OutputError, match="overwrite"):
        rotcyl.export_fmu(rotcyl.preset("paper"), path)
    again = rotcyl.export_fmu(rotcyl.preset("paper"), path, overwrite=True)
    assert [v.name for v in first.of("output")] == ["omega_block"]
    assert len(again.of("output")) > 1 and validate_fmu(str(path)) == []
    assert [p.name for p in tmp_path.iterdir()] == ["e.fmu"]  # no temporary left behind
    assert math.isfinite(again.to_pandas().loc["omega_block", "start"])
    assert "FMI 2.0 co-simulation" in again.message


@pytest.mark.slow
def test_several_runs_in_one_process_then_garbage_collected(rigid_case, tmp_path: Path) -> None:
    """pythonfmu's loader releases a borrowed reference to the script's namespace at each
    instantiation; the script holds one more (``hold_globals``), so runs one after another
    in one process, each followed by a garbage collection, end cleanly (before: a
    segmentation fault in about one run in two)."""
    _cfg, fmu = rigid_case
    script = f"""
import gc, fmpy
for _ in range(4):
    res = fmpy.simulate_fmu({str(fmu.path)!r}, stop_time=0.05, output_interval=0.01,
                            output=["omega_block"])
    gc.collect()
print(float(res["omega_block"][-1]))
"""
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=600, check=False
    )
    assert done.returncode == 0, done.stderr[-2000:]
    assert math.isfinite(float(done.stdout.strip()))
