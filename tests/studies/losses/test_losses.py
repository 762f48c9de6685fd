"""``rotcyl losses``: each couple's loss over a revolution at the operating point.

Oracles: the drive work from the block's Newton-Euler moment balance (the holding torque a
constant-speed drive must supply, integrated over the revolution) against the sum of the
output work, the dampers' and each couple's losses; the paper's product formula against its
own numbers (steel: 75 %); a bearing-only revolution against mu r |F_O| |omega| averaged.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import rotcyl
from rotcyl.cli.main import main
from rotcyl.config.parameters import preset_config
from rotcyl.errors import ConfigError
from rotcyl.loads import reactions
from rotcyl.loads.friction import COUPLES, FrictionLaw
from rotcyl.studies.losses.efficiency import PAPER_MATERIALS, mechanism_efficiency


@pytest.mark.parametrize("name", ["tribo-prototype", "tribo-steel", "tribo-bronze"])
def test_drive_work_is_output_plus_losses(name: str) -> None:
    cfg = rotcyl.preset(name)
    res = rotcyl.losses(cfg, points=360)
    # the holding torque of a constant-speed drive from the block's moment balance
    phi, omega = res.phi, np.full_like(res.phi, res.speed)
    law = FrictionLaw(cfg)
    st = law.solve(phi, omega, lambda p, w: (np.zeros_like(p), np.full_like(p, np.inf)))
    applied, _, _ = law.loads(phi, omega, st.reactions, None)
    balance = reactions(cfg, phi, omega, 0.0, applied=applied, include_residual=True)
    hold = -balance["block_moment_residual"]  # what the drive adds to close the balance
    drive_work = float(np.mean(hold)) * 2 * math.pi + 2 * math.pi * cfg.load.block_drive_torque
    # periodic integrand on uniform angles: the mean is exact to round-off (J', V' integrate
    # to zero)
    assert drive_work == pytest.approx(res.input_work, rel=1e-9)
    assert res.friction_work > 0.0
    assert 0.0 < res.efficiency < 1.0
    assert sum(res.shares.values()) == pytest.approx(1.0)


def test_paper_formula_with_the_paper_coefficients() -> None:
    steel = rotcyl.losses(rotcyl.preset("tribo-steel"))
    assert steel.paper_efficiency == pytest.approx(mechanism_efficiency(PAPER_MATERIALS[1]))
    assert steel.paper_efficiency == pytest.approx(0.749, abs=5e-4)  # the paper's "75 %"
    proto = rotcyl.losses(rotcyl.preset("tribo-prototype"))
    assert proto.paper_efficiency == pytest.approx(mechanism_efficiency(PAPER_MATERIALS[0]))


def test_bearing_only_revolution() -> None:
    mu, radius = 0.01, 0.01
    cfg = preset_config(
        "tribo-steel",
        [
            "friction.guide=0",
            "friction.pin=0",
            "friction.crank_bearing=0",
            "friction.gearbox_efficiency=1",
            f"friction.block_bearing={mu}",
            f"friction.block_bearing_radius={radius}",
        ],
    )
    res = rotcyl.losses(cfg, points=240)
    rx = reactions(cfg, res.phi, res.speed, 0.0)  # no other friction: its loads change nothing
    from rotcyl.loads import reaction_columns

    rx = reaction_columns(cfg, res.phi, np.full_like(res.phi, res.speed), np.zeros_like(res.phi))
    f_o = np.hypot(rx["force_O_x"], rx["force_O_z"])
    # tanh(r omega / v_s) = tanh(40) = 1 - 4e-35
    expected = mu * radius * float(np.mean(f_o)) * abs(res.speed) * res.period
    assert res.energy["block_bearing"] == pytest.approx(expected, rel=1e-12)
    assert all(res.energy[k] == 0.0 for k in COUPLES if k != "block_bearing")


def test_no_output_load_has_no_efficiency() -> None:
    res = rotcyl.losses(preset_config("tribo-steel", ["load.output2_torque=0"]))
    assert res.efficiency is None
    assert "no output load" in res.message


def test_refuses_a_config_without_friction() -> None:
    with pytest.raises(ConfigError, match="friction"):
        rotcyl.losses(rotcyl.preset("paper"))
    with pytest.raises(ConfigError, match="omega_block"):
        rotcyl.losses(preset_config("tribo-steel", ["initial.omega_block=0"]))


def test_cli_writes_the_table_summary_and_figure(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    cfg = tmp_path / "steel.toml"
    cfg.write_text('preset = "tribo-steel"\n')
    out = tmp_path / "out"
    assert main(["losses", str(cfg), "--out", str(out), "--points", "90"]) == 0
    line = capsys.readouterr().out.strip()
    assert line.startswith("losses at 40 rad/s") and "paper formula 74.9 %" in line
    summary = json.loads((out / "summary.json").read_text())
    assert summary["paper_efficiency"] == pytest.approx(0.749, abs=5e-4)
    assert (out / "figures" / "loss_breakdown.png").stat().st_size > 10_000
    header = (out / "losses.csv").read_text().splitlines()[0]
    assert header == "couple,energy_per_revolution_j,mean_power_w,share"
    with pytest.raises(SystemExit) as exit_info:  # argparse refuses it: exit 2
        main(["losses", str(cfg), "--out", str(tmp_path / "o2"), "--points", "3"])
    assert exit_info.value.code == 2
    assert "--points" in capsys.readouterr().err
