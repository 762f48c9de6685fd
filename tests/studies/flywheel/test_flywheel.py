"""Flywheel sizing: the turning-moment diagram, the textbook relation, the free-run check, CLI.

Oracles:

* a hand-derived diagram: full admission at a slow speed, where each chamber sits at the
  supply or the ambient pressure and T_pneu = (p_s - p_a) 2 r A |sin φ| in closed form;
* the textbook relation I ω² C_s = ΔE, exact for a constant reduced inertia and a torque
  that does not depend on the speed: the free-running engine's achieved C_s must approach
  the target as C_s → 0, its relative error shrinking in proportion to C_s (the pneumatic
  torque depends on the speed, which now fluctuates by C_s, at first order);
* the kinetic-energy swing ½ I (ω_max² - ω_min²) of a free run with a heavy flywheel;
* the rigid model's own reduced inertia, against the kinematic speed ratios.

The shop-air engine without its flywheel (J = 5.27e-3 kg m^2) keeps the runs short.
"""

from __future__ import annotations

import csv
import json
import math

import numpy as np
import pytest

from helpers import quasi_static_config, run, write_config
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.shop_air import shop_air
from rotcyl.config.parameters import preset_config, replace
from rotcyl.rigid.numeric import RigidModel
from rotcyl.studies.flywheel.files import flywheel_summary
from rotcyl.studies.flywheel.study import design_flywheel, speed_ratios
from rotcyl.studies.flywheel.turning_moment import periodic_integral, turning_moment

SHOP_AIR = "src/rotcyl/presets/shop-air.toml"
#: Any speed will do: the free runs carry the load that makes it their running speed.
SPEED = 270.0
#: Revolutions of the library's free runs: they start on the periodic solution (first
#: order in C_s), and the change of C_s between their last two is ~1e-6.
TURNS = 6


@pytest.fixture(scope="module")
def bare():
    """The shop-air engine and drive without the 0.05 kg m^2 flywheel on output 2."""
    return shop_air(["mass.output2_inertia=0"])


def test_periodic_integral_by_hand() -> None:
    """∫ (2 + cos 3φ + sin φ) dφ from 0, the mean removed: sin 3φ / 3 + 1 - cos φ."""
    phi = np.linspace(0.0, 2.0 * math.pi, 64, endpoint=False)
    got = periodic_integral(2.0 + np.cos(3.0 * phi) + np.sin(phi))
    np.testing.assert_allclose(got, np.sin(3.0 * phi) / 3.0 + 1.0 - np.cos(phi), atol=1e-14)
    fine = periodic_integral(np.cos(3.0 * phi), refine=4)
    x = np.linspace(0.0, 2.0 * math.pi, 256, endpoint=False)
    np.testing.assert_allclose(fine, np.sin(3.0 * x) / 3.0, atol=1e-14)


def test_speed_ratios_are_the_rigid_models() -> None:
    """k² of each shaft = the rise of the rigid model's J per unit inertia put there."""
    config = preset_config("shop-air")
    ratios = speed_ratios(config)
    base = RigidModel(config).terms(np.array([0.3, 2.0])).J
    for shaft, key in (("output2", "output2_inertia"), ("output1", "output1_inertia")):
        more = replace(config, {f"mass.{key}": getattr(config.mass, key) + 1.0})
        rise = RigidModel(more).terms(np.array([0.3, 2.0])).J - base
        np.testing.assert_allclose(rise, ratios[shaft] ** 2, rtol=1e-12)
    assert ratios["block"] == 1.0


def test_full_admission_diagram_by_hand() -> None:
    """Full admission at 1 rad/s, no gravity, loads or damping: T_net = K |sin φ|.

    K = (p_s - p_a) 2 r A. With T_net - mean = K (|sin φ| - 2/π) (period π), E = K (1 -
    cos φ - 2φ/π) on [0, π]; its extremes sit where sin φ = 2/π, at φ1 = asin(2/π) (min)
    and π - φ1 (max), so ΔE = 2K (cos φ1 + 2 φ1/π - 1) = 0.42103 K.

    Error budget (as in test_pneumatics_cycle, same set-up): the laminar pressure drop
    through the valves (2e-5 of p_s on each path), the 1e-3 rad port ramps (the chambers
    swap within them, ~1e-4), the dead volume (5e-6) and the Fourier quadrature of the
    kinks of |sin φ| (~1e-6): ~2e-4 in all, so 5e-4. The extremes' angles follow from
    where T_net crosses its mean (slope 0.77 K): 1e-4 K of torque moves them by ~1e-4
    rad, plus half the grid step 2π/(720·16) = 5.5e-4 rad.
    """
    config = preset_config("paper", ["environment.gravity=0"])
    g = config.geometry
    swept = ChamberGeometry(g.bore, g.crank_radius, 1.0).swept_volume
    ps, pa = 6.0e5, 101325.0
    config = quasi_static_config(
        config, swept, math.pi, 1e5, supply_pressure=ps, ambient_pressure=pa
    )
    moment = turning_moment(config, 1.0, rtol=1e-7, atol=1e-10, tol=1e-4)
    k = (ps - pa) * 2.0 * g.crank_radius * (0.25 * math.pi * g.bore**2)
    phi1 = math.asin(2.0 / math.pi)
    swing = 2.0 * k * (math.cos(phi1) + 2.0 * phi1 / math.pi - 1.0)
    assert moment.energy_swing == pytest.approx(swing, rel=5e-4)
    assert moment.mean_torque == pytest.approx(2.0 * k / math.pi, rel=5e-4)
    assert abs(moment.phi_energy_min % math.pi - phi1) < 1e-3
    assert abs(moment.phi_energy_max % math.pi - (math.pi - phi1)) < 1e-3
    # T_net is minus the prescribed run's holding torque, and the counters agree with E
    assert moment.hold_check < 1e-12
    assert moment.quadrature_check < 5e-4
    # away from the ports the torque is the closed form (the ramps hold their own 1e-3 rad)
    away = np.abs(np.sin(moment.phi)) > 0.05
    np.testing.assert_allclose(
        moment.net_torque[away], k * np.abs(np.sin(moment.phi[away])), rtol=5e-4
    )


def test_achieved_cs_approaches_the_target_in_proportion(bare) -> None:
    """Relative error of the achieved C_s at C_s and C_s/4: about four times smaller.

    error = a C_s (1 + β C_s + ...): the ratio of the errors is 4 (1 + β (C1 - C2)), and
    a band of ±25 % admits any next-order coefficient |β| < 55. The noise below the error
    is small: the sampled extremes of ω (720 per revolution) miss by ≲ 2e-5 of the swing,
    the settling leaves ~1e-6 (the last two revolutions agree to that), both under 3 % of
    the smaller error (~9e-4).
    """
    config, _ = bare
    errors = []
    for cs in (0.006, 0.0015):
        design = design_flywheel(config, cs, SPEED, revolutions=TURNS, compare=False)
        assert design.added_inertia > 0.0
        assert design.run.last_change < 1e-4
        errors.append(design.run.speed_fluctuation / cs - 1.0)
    assert errors[0] * errors[1] > 0.0
    assert 3.0 < errors[0] / errors[1] < 5.0


def test_energy_swing_is_the_kinetic_energy_swing_of_a_heavy_flywheel(bare) -> None:
    """C_s = 1e-3: ½ I (ω_max² - ω_min²) of the free run = ΔE of the diagram, to O(C_s).

    The first-order coefficient of this engine is ~0.6 (the achieved C_s above: 3.9e-3
    at C_s = 6e-3); the bound 1·C_s leaves room for it. The free run's reduced inertia is
    the required I at every sample: the flywheel went on output 2 through k2. Its mean
    speed differs from the constant-speed balance at second order (0.75 C_s² measured at
    C_s = 1e-3, 1.5e-3 and 6e-3; bound 2 C_s²).
    """
    config, _ = bare
    cs = 1e-3
    design = design_flywheel(config, cs, SPEED, revolutions=TURNS, compare=False)
    swing = design.run.kinetic_energy_swing
    assert swing == pytest.approx(design.moment.energy_swing, rel=cs)
    np.testing.assert_allclose(
        design.run.result["reduced_inertia"], design.required_inertia, rtol=1e-12
    )
    assert design.flywheel["output2"] == pytest.approx(design.added_inertia, rel=1e-15)
    assert design.run.omega_mean == pytest.approx(SPEED, rel=2.0 * cs**2)


def test_existing_inertia_suffices_at_the_running_speed(bare) -> None:
    """A target the bare mechanism already meets, at its running speed under the 2 N m load.

    Nothing is added and the run is the mechanism as it is; its C_s (~8.5e-3) is
    ΔE / (J ω²) to first order in C_s (0.55 % measured; bound 1·C_s, as above). At the
    running speed the load needs no trim beyond the operating-point search's residual.
    """
    config, _ = bare
    design = design_flywheel(config, 0.05, revolutions=TURNS)
    assert design.speed_source == "running_speed"
    assert abs(design.load_trim) < 1e-3 * config.load.output2_torque
    assert design.added_inertia == 0.0 and design.without is None
    assert design.required_inertia < design.moment.mean_inertia
    assert design.run.result["reduced_inertia"][0] == pytest.approx(design.moment.mean_inertia)
    cs = design.cs_without
    assert cs == design.run.speed_fluctuation
    assert cs == pytest.approx(design.cs_predicted_without, rel=cs)
    doc = flywheel_summary(design, 0.0)
    assert doc["existing_inertia_suffices"] is True and doc["inertia_added"] == 0.0
    assert "suffices" in doc["message"] and "\n" not in doc["message"]


@pytest.mark.slow
def test_cli_writes_the_outputs(capsys, tmp_path) -> None:
    """``rotcyl flywheel`` at a given speed on the bare engine with heavy block damping.

    The damping (0.05 N m s/rad) shortens the settling time constant to 0.6 s (14
    revolutions at 150 rad/s); the free runs carry the load that holds 150 rad/s.
    """
    cfg = write_config(
        tmp_path, 'preset = "shop-air"\n[mass]\noutput2_inertia = 0.0\n[damping]\nblock = 0.05\n'
    )
    out = tmp_path / "out"
    cs = 0.004
    code, stdout, _ = run(
        capsys, "flywheel", str(cfg), "--cs", str(cs), "--speed", "150", "--out", str(out)
    )
    assert code == 0
    line = stdout.strip()
    assert "\n" not in line and "dE" in line and "output 2" in line and "Cs" in line
    doc = json.loads((out / "summary.json").read_text())
    assert doc["message"] == line
    assert doc["speed_source"] == "given" and doc["operating_speed"] == pytest.approx(150.0)
    assert doc["inertia_required"] == pytest.approx(
        doc["energy_swing"] / (cs * doc["operating_speed"] ** 2), rel=1e-12
    )
    added = doc["inertia_required"] - doc["inertia_mean"]
    assert doc["inertia_added"] == pytest.approx(added, rel=1e-12)
    ig = doc["parameters"]["transmission"]["gear_ratio"]
    assert doc["flywheel"]["output2"] == pytest.approx(added, rel=1e-12)
    assert doc["flywheel"]["block"] == pytest.approx(added, rel=1e-12)
    assert doc["flywheel"]["output1"] == pytest.approx(added / ig**2, rel=1e-12)
    # first order in C_s (coefficient ~0.4 here, 1.6e-3 measured), settled
    assert abs(doc["cs_relative_error"]) < cs
    assert doc["cs_last_change"] < 1e-4
    assert doc["cs_without"] > 5.0 * cs
    assert doc["free_run"]["revolutions"] >= 5 and doc["wall_time_s"] > 0.0
    # issue 9: the balance residuals of the runs behind the design, and the efficiencies
    residuals = doc["residuals"]
    for key in ("energy_balance_residual", "mass_balance_residual", "air_energy_residual"):
        assert 0.0 <= residuals["worst"][key] < 1e-5, key
        for run_name in ("steady_cycle", "free_run", "free_run_without"):
            assert residuals[run_name][key] <= residuals["worst"][key]
    efficiency = doc["efficiency"]
    cycle = efficiency["steady_cycle"]
    # < 0 here: the heavy block damping (47 J a revolution at 150 rad/s) exceeds the
    # indicated work, the trim torque on the block pays the rest
    assert cycle["steady"] and cycle["exergy_efficiency"] < 1.0
    assert cycle["isothermal_efficiency"] == pytest.approx(cycle["exergy_efficiency"], rel=1e-12)
    # the free run starts on its periodic state: steady to the 1e-3 of the definition
    assert efficiency["free_run"]["steady"], efficiency["free_run"]
    with open(out / "turning_moment.csv", encoding="utf-8") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["phi", "net_torque", "fluctuation_energy", "pneumatic_torque"]
    table = np.array(rows[1:], dtype=float)
    assert table.shape == (720, 4)
    assert np.ptp(table[:, 2]) == pytest.approx(doc["energy_swing"], rel=1e-4)
    for name in ("turning_moment.png", "flywheel_speed.png"):
        assert (out / "figures" / name).stat().st_size > 0, name


@pytest.mark.parametrize(
    ("args", "needle"),
    [
        (["--cs", "0"], "--cs"),
        (["--cs", "abc"], "--cs"),
        (["--cs", "0.02", "--speed", "-1"], "--speed"),
    ],
)
def test_cli_refuses_bad_arguments(capsys, tmp_path, args: list[str], needle: str) -> None:
    out = tmp_path / "fw"
    try:
        code, _, err = run(capsys, "flywheel", SHOP_AIR, "--out", str(out), *args)
    except SystemExit as exc:  # argparse refuses it before the command runs
        code, err = exc.code, capsys.readouterr().err
    assert code == 2 and needle in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_needs_pneumatics(capsys, tmp_path) -> None:
    out = tmp_path / "fw"
    code, _, err = run(
        capsys, "flywheel", "src/rotcyl/presets/paper.toml", "--cs", "0.02", "--out", str(out)
    )
    assert code == 2 and "[pneumatics]" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_stall_under_the_load_fails_in_one_line(capsys, tmp_path) -> None:
    """No running speed under 50 N m: the operating-point search's SolverError, exit 1."""
    out = tmp_path / "fw"
    code, _, err = run(
        capsys,
        "flywheel",
        SHOP_AIR,
        "--set",
        "load.output2_torque=50",
        "--cs",
        "0.02",
        "--out",
        str(out),
    )
    assert code == 1 and "stalls" in err and len(err.strip().splitlines()) == 1
    assert not out.exists()
