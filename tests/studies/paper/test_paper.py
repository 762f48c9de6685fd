"""The paper report's key numbers against hand-derived values (not the program's output)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rotcyl.config.parameters import replace
from rotcyl.rigid.simulate import simulate_rigid
from rotcyl.studies.losses.efficiency import (
    PAPER_MATERIALS,
    FrictionCouples,
    couple_efficiency,
    mechanism_efficiency,
)
from rotcyl.studies.paper.data import (
    PAPER_ROWS,
    energy_swing,
    size_speed_swing_sources,
    torque_ripple_for_swing,
)
from rotcyl.studies.paper.study import run_paper

R = 0.075 / 4
G = 9.81
J0 = (
    1 + 1 + 1 + 4 * 1 + 0.25**1 * 1 + 1 + 4 * R**2 * 2
)  # I_b + I_p + I_s + 4 I_c + i_g^2 I_o1 + I_o2 + 4 r^2 (m_p + m_s)
D_W2 = 20.0**2 - 19.2**2  # the paper's swing: peak 20.0, amplitude 0.40


def test_hand_values():
    assert J0 == pytest.approx(8.2528125, rel=1e-15)
    assert energy_swing(J0, 20.0, 0.4) == pytest.approx(0.5 * J0 * D_W2, rel=1e-15)
    # a ripple T_a cos(k phi) does 2 T_a / k of work between speed extremes
    assert torque_ripple_for_swing(J0, 2) == pytest.approx(0.5 * J0 * D_W2, rel=1e-15)
    assert torque_ripple_for_swing(J0, 1) == pytest.approx(0.25 * J0 * D_W2, rel=1e-15)


def test_imbalance_matches_closed_form(paper_config):
    """1/2 (J0 + 4 r^2 dm) D(w^2) = 2 dm g r  =>  dm = J0 D / (4 g r - 4 r^2 D)."""
    dm_exact = J0 * D_W2 / (4 * G * R - 4 * R**2 * D_W2)
    sources = {s.key: s for s in size_speed_swing_sources(paper_config)}
    mass = sources["mass.piston_mass - mass.aux_stone_mass"]
    assert mass.value == pytest.approx(dm_exact, rel=1e-8)
    # V = dm g r sin 2 phi is least at 2 phi = 3 pi / 2 (or -pi/2): the speed peak
    assert np.sin(2 * mass.phi0) == pytest.approx(-1.0, abs=1e-10)
    # and a simulation of that set-up gives the paper's swing
    cfg = replace(
        paper_config, {"mass.piston_mass": 1.0 + mass.value, "initial.phi_block": mass.phi0}
    )
    res = simulate_rigid(cfg)
    w = res["omega_block"]
    assert w.max() == pytest.approx(20.0, rel=1e-9)
    assert 0.5 * np.ptp(w) == pytest.approx(0.40, rel=1e-6)
    # the offset cannot: hand bound without gravity, (J0 + e^2 + 4 r e)/(J0 + e^2 - 4 r e)
    # peaks at e = sqrt(J0'), far below the needed (20 / 19.2)^2
    offset = sources["geometry.piston_com_offset"]
    assert offset.value is None and offset.largest_swing < 0.4
    j_sym = J0 - 4 * R**2  # J without the piston's own 4 r^2 m_p (it is inside e-terms)
    e = np.linspace(0.01, 10, 20000)
    ratio = (j_sym + 4 * R**2 + e**2 + 4 * R * e) / (j_sym + 4 * R**2 + e**2 - 4 * R * e)
    assert np.sqrt(ratio.max()) < 20.0 / 19.2


def test_efficiencies_by_hand():
    steel = next(m for m in PAPER_MATERIALS if m.name == "steel")
    assert mechanism_efficiency(steel) == pytest.approx(0.96**2 * 0.92**2 * 0.98**2, rel=1e-15)
    assert round(100 * mechanism_efficiency(steel)) == 75  # the paper's "75 %"
    plastic = PAPER_MATERIALS[0]
    assert mechanism_efficiency(plastic) == pytest.approx(0.6**2 * 0.2**2 * 0.98**2, rel=1e-15)
    assert mechanism_efficiency(FrictionCouples("ideal", 0, 0, 0)) == 1.0
    assert couple_efficiency(0.25) == 0.75
    with pytest.raises(ValueError, match="out of range"):
        couple_efficiency(1.5)


@pytest.fixture(scope="module")
def paper_run(tmp_path_factory):
    """One ``rotcyl paper`` run (both models): its folder, summary document and report text."""
    folder = tmp_path_factory.mktemp("paper")
    doc = run_paper(folder)
    return folder, doc, (folder / "report.md").read_text()


@pytest.mark.slow
def test_paper_report_key_numbers(paper_run):
    tmp_path, doc, report = paper_run
    on_disk = json.loads((tmp_path / "summary.json").read_text())
    assert on_disk["paper_comparison"] == json.loads(json.dumps(doc["paper_comparison"]))
    rows = {r["quantity"]: r for r in doc["paper_comparison"]}
    assert len(rows) == len(PAPER_ROWS)
    hand = {
        "block angular velocity, mean [rad/s]": 20.0,
        "block angular velocity, 'amplitude' [rad/s]": 20.0,
        "piston velocity amplitude, x [m/s]": 2 * R * 20.0,
        "piston velocity amplitude, z [m/s]": 2 * R * 20.0,
        "output 1 angular velocity [rad/s]": 0.5 * 20.0,
        "output 2 angular velocity [rad/s]": 20.0,
        "switchboard angular velocity, mean [rad/s]": 20.0,
        "switchboard angular velocity, amplitude [rad/s]": 0.0,
    }
    # a peak read off samples every dt of a harmonic at 2 omega can miss the true peak by
    # up to 1 - cos(2 omega dt / 2) relative: 2.0e-4 at 20 rad/s and 1 ms
    sampled_peak = 1 - np.cos(20.0 * 1e-3)
    for quantity, value in hand.items():
        tol = sampled_peak if "piston" in quantity else 1e-9
        assert rows[quantity]["rotcyl_Lagrange"] == pytest.approx(value, rel=tol, abs=1e-9), (
            quantity
        )
        assert rows[quantity]["rotcyl_Lagrange"] <= value * (1 + 1e-12), quantity
        # the multibody model: fixed step h, index-3 velocities to O(h^2), about 1e-6
        assert rows[quantity]["rotcyl_multibody"] == pytest.approx(
            value, rel=tol + 2e-6, abs=2e-6
        ), quantity
    assert doc["reduced_inertia"]["mean"] == pytest.approx(J0, rel=1e-14)
    assert doc["reduced_inertia"]["max"] - doc["reduced_inertia"]["min"] < 1e-12
    assert doc["speed_swing"]["energy_swing_J"] == pytest.approx(0.5 * J0 * D_W2, rel=1e-12)
    osc = {r["quantity"]: r for r in doc["speed_swing"]["oscillating_comparison"]}
    amp = osc["switchboard angular velocity, amplitude [rad/s]"]
    assert amp["rotcyl_Lagrange"] == pytest.approx(0.40, rel=1e-6)
    assert amp["rotcyl_multibody"] == pytest.approx(0.40, rel=1e-5)
    effs = {e["name"]: e["efficiency"] for e in doc["efficiency"]}
    assert effs["steel"] == pytest.approx(0.96**2 * 0.92**2 * 0.98**2, rel=1e-15)
    for needle in ("74.92 %", "1.38 %", "8.2528125", "half of peak-to-peak", "peak value"):
        assert needle in report, needle
    for fig in (
        "block_speed",
        "piston_velocity",
        "output_speeds",
        "switchboard",
        "energy",
        "block_speed_setups",
    ):
        assert (tmp_path / "figures" / f"{fig}.png").stat().st_size > 1000


@pytest.mark.slow
def test_report_says_what_is_by_construction_and_what_no_set_up_fits(paper_run):
    _, doc, report = paper_run
    # the stroke is chosen for the paper's piston speed: 2 r omega0 = 0.75 m/s exactly
    assert 2 * R * 20.0 == pytest.approx(0.75, rel=1e-15)
    assert doc["consistency"]["piston_velocity_by_construction"] == pytest.approx(0.75, rel=1e-15)
    assert "matched by construction" in report
    assert "2 r φ̇(0) = 0.7500 m/s is the paper's 0.75 m/s" in report
    assert "ω_out1 = i_g φ̇ = 0.5 φ̇ and ω_out2 = φ̇" in report
    # the imbalanced set-up: outputs are i_g and 1 times its block speed at every instant
    osc = {r["quantity"]: r for r in doc["speed_swing"]["oscillating_comparison"]}
    mean = osc["block angular velocity, mean [rad/s]"]["rotcyl_Lagrange"]
    out1 = osc["output 1 angular velocity [rad/s]"]["rotcyl_Lagrange"]
    out2 = osc["output 2 angular velocity [rad/s]"]["rotcyl_Lagrange"]
    assert out1 == pytest.approx(0.5 * mean, rel=1e-12)
    assert out2 == pytest.approx(mean, rel=1e-12)
    assert f"{out1:.4f} / {out2:.4f} rad/s against the paper's 10.00 / 20.00" in report
    assert round(out1, 2) == 9.80 and round(out2, 2) == 19.60  # the brief's 9.80 / 19.60
    assert "implies 9.80 / 19.60" in report  # i_g x the paper's own mean 19.60
    # the x-peak bound: |v_x| <= |v_A| = 2 r phi', at the paper's largest block speed 20.01
    bound = 2 * R * 20.01
    assert doc["consistency"]["piston_velocity_bound"] == pytest.approx(bound, rel=1e-15)
    assert f"{bound:.4f}" == "0.7504"
    assert "2 r · 20.01 = 0.7504 m/s" in report
    x_peak = osc["piston velocity amplitude, x [m/s]"]["rotcyl_Lagrange"]
    assert x_peak <= bound and f"x {x_peak:.4f}" in report
    assert "No single set-up fits all of the paper's Section-5 numbers" in report
    assert "consistent with" not in report
    assert "the set-up the paper's numbers are consistent" not in report
