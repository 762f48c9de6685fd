"""The page's parts without a browser: sliders, the drawn mechanism, the numbers, the command.

Oracles:
- the Tusi-couple loop closure written out by hand (O = (0, 0), E = (r, 0),
  A = E + r (cos 2φ, sin 2φ), B = E - r (cos 2φ, sin 2φ), r = stroke/4) for the joints of
  every animation frame; the frames store millimetres rounded to 1e-4 mm, so the
  tolerance is 5e-5 mm (the rounding) plus round-off;
- the reduced inertia of a piston unit and stone whose centres of mass sit on the pins
  (and of a piston centre offset by e along u: + m (4 r e cos φ + e²)),
  derived by hand: both pins run on the crank circle at 2φ', so each body's centre moves
  at 2 r φ' while the piston unit and stone turn with the block, the crank at 2φ', output
  1 at i_g φ' and output 2 at φ'; J = I_block + I_piston + I_stone + 4 r² (m_piston +
  m_stone) + 4 I_crank + i_g² I_out1 + I_out2, constant in φ; the rigid model's J(φ)
  comes from its sympy derivation, so the two agree to round-off (1e-12 relative);
- a run at constant speed (paper preset: no load, no drive, no damping, piston centre
  on A, so gravity does no work over the piston's circle and the speed stays at its
  initial value to the solver tolerance 1e-10).
"""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest

import rotcyl
from rotcyl.app import controls, figures
from rotcyl.app.sketch import PARTS
from rotcyl.app.view import compute_view

ANGLES = (math.radians(30.0), 2.0, -4.0)


def hand_joints(r: float, phi: float) -> dict[str, tuple[float, float]]:
    c, s = math.cos(2.0 * phi), math.sin(2.0 * phi)
    return {"O": (0.0, 0.0), "E": (r, 0.0), "A": (r + r * c, r * s), "B": (r - r * c, -r * s)}


def hand_inertia(cfg: rotcyl.EngineConfig) -> float:
    m, r, i = cfg.mass, cfg.geometry.stroke / 4.0, cfg.transmission.gear_ratio
    return (
        m.block_inertia
        + m.piston_inertia
        + m.aux_stone_inertia
        + 4.0 * r**2 * (m.piston_mass + m.aux_stone_mass)
        + 4.0 * m.crank_inertia
        + i**2 * m.output1_inertia
        + m.output2_inertia
    )


# ------------------------------------------------------------------ sliders


def test_untouched_sliders_change_nothing() -> None:
    for name in ("paper", "shop-air"):
        cfg = rotcyl.preset(name)
        assert controls.overrides(cfg, controls.positions(cfg)) == {}


def test_a_moved_slider_sets_its_key_in_si_units() -> None:
    cfg = rotcyl.preset("shop-air")
    moved = controls.positions(cfg) | {
        "geometry.stroke": 90.0,  # [mm]
        "pneumatics.supply_pressure": 0.8,  # [MPa]
        "pneumatics.admission_end": 90.0,  # [deg]
        "mass.piston_mass": 0.0,  # log10 [kg]
    }
    got = controls.overrides(cfg, moved)
    assert got.keys() == {
        "geometry.stroke",
        "pneumatics.supply_pressure",
        "pneumatics.admission_end",
        "mass.piston_mass",
    }
    assert got["geometry.stroke"] == pytest.approx(0.090, rel=1e-15)
    assert got["pneumatics.supply_pressure"] == pytest.approx(8.0e5, rel=1e-15)
    assert got["pneumatics.admission_end"] == pytest.approx(math.pi / 2.0, rel=1e-15)
    assert got["mass.piston_mass"] == 1.0


def test_sliders_of_a_missing_section_are_off() -> None:
    start = controls.positions(rotcyl.preset("paper"))
    assert start["pneumatics.supply_pressure"] is None
    assert controls.overrides(rotcyl.preset("paper"), {"pneumatics.supply_pressure": 0.5}) == {}


def test_run_length_is_two_revolutions_at_the_initial_speed() -> None:
    assert controls.run_length(20.0) == pytest.approx(4.0 * math.pi / 20.0, rel=1e-15)
    assert controls.run_length(0.0) == pytest.approx(4.0 * math.pi / controls.REFERENCE_SPEED)
    assert controls.run_length(1.0) == controls.run_length(0.0)


def test_the_run_samples_every_degree_at_the_initial_speed() -> None:
    cfg = controls.run_config(rotcyl.preset("paper"), {"initial.omega_block": 40.0})
    assert cfg.simulation.output_dt == pytest.approx(2 * math.pi / 40.0 / 360, rel=1e-15)
    slow = controls.run_config(rotcyl.preset("paper"), {"initial.omega_block": 1.0})
    assert slow.simulation.output_dt == rotcyl.preset("paper").simulation.output_dt  # 1 ms is finer


def test_a_refused_combination_is_a_config_error_naming_the_keys() -> None:
    cfg = rotcyl.preset("shop-air")
    with pytest.raises(rotcyl.ConfigError, match="exhaust_start"):
        controls.run_config(cfg, {"pneumatics.admission_end": math.radians(200.0)})


# ------------------------------------------------------------------ drawing and numbers


@pytest.fixture(scope="module")
def paper_view():
    cfg = rotcyl.preset("paper").with_values({"geometry.stroke": 0.09, "initial.omega_block": 25.0})
    return compute_view(controls.run_config(cfg, {}))


def test_every_frame_draws_the_joints_at_the_closed_form_kinematics(paper_view) -> None:
    fig = figures.mechanism_figure(paper_view)
    times, angles = figures.animation_samples(paper_view)
    assert len(fig["frames"]) == figures.FRAMES == len(angles)
    r = paper_view.config.geometry.stroke / 4.0
    joints = PARTS.index("joints")
    for frame, phi in zip(fig["frames"], angles, strict=True):
        trace = frame["data"][joints]
        drawn = np.column_stack([trace["x"], trace["y"]])  # [mm]
        expected = np.array(list(hand_joints(r, float(phi)).values())) * 1e3
        np.testing.assert_allclose(drawn, expected, rtol=0.0, atol=5.0001e-5)
    # the frames span the first revolution at 25 rad/s (constant speed: phi = 25 t), the
    # end interpolated linearly between 1 ms samples of a straight line: round-off only
    np.testing.assert_allclose(
        angles[-1] - angles[0], 2 * math.pi * (1 - 1 / figures.FRAMES), rtol=1e-9
    )
    np.testing.assert_allclose(times[-1], 2 * math.pi * (1 - 1 / figures.FRAMES) / 25.0, rtol=1e-9)


@pytest.mark.parametrize("phi", ANGLES)
def test_the_pistons_ride_on_the_rod_stone_along_u(paper_view, phi: float) -> None:
    from rotcyl.app.sketch import outlines
    from rotcyl.output.mechanism import sketch_dimensions

    d = sketch_dimensions(paper_view.config)
    parts = outlines(d, phi)
    u = np.array([math.cos(phi), math.sin(phi)])
    a = np.array(hand_joints(d.crank_radius, phi)["A"])
    for n, side in ((1, 1.0), (2, -1.0)):
        centre = parts[f"piston{n}"][:4].mean(axis=0)
        np.testing.assert_allclose(centre, a + side * d.rod_half_length * u, atol=1e-15)


def test_numbers_against_hand_derived_physics(paper_view) -> None:
    cfg = paper_view.config
    n = paper_view.numbers
    assert n["inertia_min"] == pytest.approx(hand_inertia(cfg), rel=1e-12)
    assert n["inertia_max"] == pytest.approx(hand_inertia(cfg), rel=1e-12)
    assert n["omega_mean"] == pytest.approx(25.0, rel=1e-8)
    assert n["piston_speed_max"] == pytest.approx(2.0 * cfg.geometry.stroke / 4.0 * 25.0, rel=1e-8)
    assert n["t_end"] == pytest.approx(4.0 * math.pi / 25.0, rel=1e-12)
    assert "mean_torque" not in n


def test_the_inertia_plot_is_j_of_phi_with_an_offset_centre_of_mass() -> None:
    """Piston centre at (s + e) u: |v|^2 = w^2 (4 r^2 + 4 r e cos phi + e^2), by hand."""
    e = 0.012  # [m]
    cfg = rotcyl.preset("paper").with_values({"geometry.piston_com_offset": e})
    view = compute_view(controls.run_config(cfg, {}))
    trace = figures.inertia_figure(view)["data"][0]
    phi = np.radians(trace["x"])
    r, m = cfg.geometry.stroke / 4.0, cfg.mass.piston_mass
    expected = hand_inertia(cfg) + m * (4.0 * r * e * np.cos(phi) + e**2)
    np.testing.assert_allclose(trace["y"], expected, rtol=1e-12)  # round-off of J ~ 8 kg m^2
    assert np.ptp(trace["y"]) > 8.0 * r * e * m * 0.99  # the run covers the whole revolution


def test_air_figures_and_cycle_numbers() -> None:
    cfg = rotcyl.preset("shop-air")
    view = compute_view(controls.run_config(cfg, {"initial.omega_block": 150.0}))
    cycle = view.run.summary["cycle"]
    assert cycle["complete"]
    assert view.numbers["shaft_power"] == cycle["shaft_power"]
    pv = figures.pv_figure(view)
    assert [t["name"] for t in pv["data"]] == ["chamber 1", "chamber 2"]
    # one revolution: each chamber's volume sweeps A S, from dead volume to dead + A S
    swept = math.pi / 4 * cfg.geometry.bore**2 * cfg.geometry.stroke
    for trace in pv["data"]:
        v = np.array(trace["x"]) * 1e-6
        # sampled every degree at 150 rad/s (a little coarser as the engine speeds up): the
        # dead centres are missed by at most half a step, (1 - cos 0.5 deg) / 2 = 2e-5 of A S
        assert v.max() - v.min() == pytest.approx(swept, rel=1e-4)
    torque = figures.torque_figure(view)
    # the samples of the last revolution span 360 deg less at most one sample step
    step = math.degrees(view.numbers["omega_max"] * view.config.simulation.output_dt)
    assert 360.0 - step <= np.ptp(torque["data"][0]["x"]) <= 360.0


def test_the_api_page_serves_the_named_preset_first() -> None:
    page = rotcyl.app_page("shop-air")
    assert page.names[0] == "shop-air" and set(page.names) == set(rotcyl.preset_names())
    with pytest.raises(rotcyl.ConfigError, match="base = 'nope'"):
        page.base("nope")


# ------------------------------------------------------------------ command line


@pytest.mark.parametrize(
    "args, says", [(["--port", "70000"], "--port"), (["no-such.toml"], "no-such.toml")]
)
def test_bad_arguments_are_one_line_exit_2(args: list[str], says: str) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "rotcyl.cli", "app", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert proc.returncode == 2
    assert says in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "Traceback" not in proc.stderr


@pytest.mark.slow
def test_a_port_in_use_is_one_line_exit_2() -> None:
    import socket

    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]
        proc = subprocess.run(
            [sys.executable, "-m", "rotcyl.cli", "app", "--port", str(port)],
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert proc.returncode == 2
    assert f"--port {port}" in proc.stderr and len(proc.stderr.strip().splitlines()) == 1


# ------------------------------------------------------------------ entries, messages, downloads


def test_each_entry_shows_and_sets_its_slider_in_display_units() -> None:
    """The entry's value is the slider's in the display unit (kg, not log10 kg); a typed
    value sets the slider exactly (no snapping) inside its range and clips outside it."""
    for c in controls.CONTROLS:
        for position in np.linspace(c.low, c.high, 7):
            shown = c.shown(position)
            assert shown == (10.0**position if c.log else position)
            assert c.position_of(shown) == pytest.approx(position, abs=1e-12)
            assert c.entry_text(position) == pytest.approx(shown, rel=1e-3)
        assert c.position_of(c.shown(c.high) * 10.0 + 1.0) == c.high
        assert c.position_of(-1e9) == c.low
    stroke = next(c for c in controls.CONTROLS if c.key == "geometry.stroke")
    assert stroke.value(stroke.position_of(80.5)) == pytest.approx(0.0805)  # exact, not 80 or 81
    mass = next(c for c in controls.CONTROLS if c.key == "mass.piston_mass")
    assert mass.value(mass.position_of(0.3)) == pytest.approx(0.3)


def test_a_refused_window_is_said_in_the_sliders_degrees() -> None:
    page = rotcyl.app_page("shop-air")
    with pytest.raises(rotcyl.ConfigError) as refused:
        page.view("shop-air", {"pneumatics.admission_end": 330.0})
    shown = controls.in_slider_units(str(refused.value))
    assert "[170, 350] deg" in shown and "[0, 330] deg" in shown
    assert " rad" not in shown
    assert not re.search(r"\d\.\d{5,}", shown), shown  # no radians to 16 digits
    # a key of a degree slider: its value in degrees
    text = controls.in_slider_units("pneumatics.admission_end = 3.490658503988659 is invalid")
    assert text == "pneumatics.admission_end = 200 deg is invalid"


def test_the_downloads_are_the_run_shown(tmp_path) -> None:
    """config.toml runs again to the same run, bit for bit; timeseries.csv is its columns."""
    import csv
    import io

    page = rotcyl.app_page("paper")
    moved = {"initial.omega_block": 30.0, "geometry.piston_com_offset": 5.0}
    view = page.view("paper", moved)
    name, text = page.download("config.toml", "paper", moved)
    assert name == "config.toml"
    path = tmp_path / name
    path.write_text(text, encoding="utf-8")
    again = rotcyl.simulate(rotcyl.load_config(path))
    # every value resolved (the preset it came from is named in a comment, not a key)
    assert again.config.model_dump(exclude={"preset"}) == view.config.model_dump(exclude={"preset"})
    np.testing.assert_array_equal(again["omega_block"], view.run["omega_block"])
    name, text = page.download("timeseries.csv", "paper", moved)
    rows = list(csv.reader(io.StringIO(text)))
    assert name == "timeseries.csv" and rows[0] == view.run.column_names
    assert len(rows) - 1 == view.run.t.size
    np.testing.assert_array_equal([float(r[2]) for r in rows[1:]], view.run["omega_block"])
    with pytest.raises(rotcyl.ConfigError, match="what = 'x.txt' is invalid"):
        page.download("x.txt", "paper", moved)


def test_an_untouched_entry_shows_the_config_value_not_the_snapped_slider() -> None:
    """shop-air's 0.25 kg piston unit sits between the log slider's steps (10^-0.6 =
    0.2512 kg): the entry shows 0.25, the value that runs."""
    cfg = rotcyl.preset("shop-air")
    shown = controls.entries(cfg)
    assert shown["mass.piston_mass"] == 0.25 and shown["mass.block_inertia"] == 0.003
    assert shown["geometry.stroke"] == 75.0 and shown["pneumatics.admission_end"] == 120.0
    mass = next(c for c in controls.CONTROLS if c.key == "mass.piston_mass")
    assert mass.entry_text(controls.positions(cfg)["mass.piston_mass"]) == 0.2512
    assert controls.entries(rotcyl.preset("paper"))["pneumatics.supply_pressure"] is None
