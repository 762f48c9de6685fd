"""Figure defects of issue 9, read back from the Figure objects.

* a read-only HOME: no Matplotlib warning on stderr (MPLCONFIGDIR made private);
* constant signals (round-off of 1e-9 rad/s, 1e-17 J) are drawn on a sensible range and
  titled "constant to 1e-09", while a real ripple keeps its tight range;
* a run of many revolutions draws its piston velocity over the last 3.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from rotcyl.config.parameters import EngineConfig
from rotcyl.output import plotting
from rotcyl.results import BASE_COLUMNS, SimulationResult
from rotcyl.studies.compare import figures as compare_figures

T = np.linspace(0.0, 2.0, 2001)
#: round-off of a constant-speed run: +-1e-9 rad/s on 20 rad/s (the mbs paper case: 3.6e-9)
NOISE = np.random.default_rng(9).uniform(-1.0, 1.0, T.size)


def result(config: EngineConfig, model: str = "rigid", **columns: np.ndarray) -> SimulationResult:
    """A synthetic run at a constant 20 rad/s (plus round-off), columns overridable."""
    omega = 20.0 + 1e-9 * NOISE
    phi = 20.0 * T
    cols = {name: np.zeros_like(T) for name in BASE_COLUMNS}
    cols.update(
        t=T,
        phi_block=phi,
        omega_block=omega,
        omega_crank=2.0 * omega,
        omega_out1=0.5 * omega,
        omega_out2=omega,
        piston_vx=-0.75 * np.sin(2 * phi),
        piston_vz=0.75 * np.cos(2 * phi),
        energy_kinetic=1650.0 + 1e-13 * NOISE,
        energy_potential=1e-17 * NOISE,
    )
    cols.update(columns)
    return SimulationResult(model, config, T, cols, solver={})


def ylim_half(axis) -> float:
    lo, hi = axis.get_ylim()
    return 0.5 * (hi - lo)


# --------------------------------------------------------------------------- 4: read-only HOME


@pytest.mark.slow
def test_read_only_home_prints_no_matplotlib_warning(tmp_path: Path) -> None:
    """Before: 'mkdir -p failed for path .../.config/matplotlib' and 'Matplotlib created a
    temporary cache directory ...' on stderr of every run."""
    home = tmp_path / "home"
    home.mkdir()
    # files where the folders should be: not writable even for root
    (home / ".config").write_text("")
    (home / ".cache").write_text("")
    home.chmod(0o555)
    tmp = tmp_path / "tmp"
    tmp.mkdir()
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "PYTHONWARNINGS")
    }
    env.update(HOME=str(home), TMPDIR=str(tmp))
    code = (
        "import rotcyl.output.plotting as p\nimport matplotlib\n"
        "fig = p.Figure(); fig.subplots().plot([0, 1], [0, 1]); fig.text(0.5, 0.5, 'x')\n"
        f"fig.savefig({str(tmp_path / 'f.png')!r})\n"
        "print(matplotlib.get_configdir())\n"
    )
    try:
        proc = subprocess.run(
            [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
        )
    finally:
        home.chmod(0o755)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""
    folder = Path(proc.stdout.strip())
    assert folder.parent == tmp and folder.is_dir()


@pytest.mark.slow
def test_read_only_home_no_warning_from_any_command_figures(tmp_path: Path) -> None:
    """The map, flywheel and tank figure modules import Matplotlib themselves: the command
    line sets the folder before any command, so their import is quiet too."""
    home = tmp_path / "home"
    home.mkdir()
    (home / ".config").write_text("")
    (home / ".cache").write_text("")
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("MPLCONFIGDIR", "XDG_CONFIG_HOME", "XDG_CACHE_HOME", "PYTHONWARNINGS")
    }
    env.update(HOME=str(home), TMPDIR=str(tmp_path))
    code = (
        "import contextlib, io, rotcyl.cli\n"
        "with contextlib.redirect_stdout(io.StringIO()):\n"
        "    rotcyl.cli.main(['presets'])\n"
        "import rotcyl.studies.map.figures, rotcyl.studies.flywheel.figures\n"
        "import rotcyl.studies.tank.run\n"
    )
    proc = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120
    )
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr == ""


@pytest.mark.slow
def test_config_dir_left_alone_when_set_or_writable(tmp_path: Path) -> None:
    env = {k: v for k, v in os.environ.items() if k not in ("XDG_CONFIG_HOME", "XDG_CACHE_HOME")}
    code = "import os, rotcyl.output.plotting; print(os.environ.get('MPLCONFIGDIR', '-'))"
    mine = tmp_path / "mine"
    env_set = {**env, "MPLCONFIGDIR": str(mine), "HOME": str(tmp_path)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env_set)
    assert out.stdout.strip() == str(mine)
    env_home = {k: v for k, v in env.items() if k != "MPLCONFIGDIR"}
    env_home["HOME"] = str(tmp_path)  # writable
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env_home)
    assert out.stdout.strip() == "-"


# --------------------------------------------------------------------------- 5: constant signals


def test_constant_block_speed(paper_config: EngineConfig) -> None:
    """Before: y range 20 +- 1e-9 with nine-decimal ticks, title 'Functional block'."""
    (axis,) = plotting.plot_block_speed(result(paper_config)).axes
    lo, hi = axis.get_ylim()
    assert abs(0.5 * (lo + hi) - 20.0) < 1e-8 and abs(ylim_half(axis) - 0.2) < 1e-9
    assert "constant to 1e-09" in axis.get_title()


def test_constant_overlay_and_differences(paper_config: EngineConfig) -> None:
    rigid = result(paper_config)
    mbs = result(paper_config, "mbs", omega_block=20.0 - 2e-9 * NOISE[::-1])
    fig = compare_figures.plot_overlay(
        [rigid, mbs], ["omega_block", ("energy_potential", "work_external")]
    )
    speed, energy = fig.axes
    assert ylim_half(speed) > 0.199 and "constant to 1e-09" in speed.get_title()
    # zero energies on the scale of the kinetic energy, 1650 J: +-16.5 J, not +-1e-17 J
    assert ylim_half(energy) >= 16.0 and "constant to 1e-09" in energy.get_title()
    fig = compare_figures.plot_differences(mbs, rigid, ["omega_block", ("piston_vx", "piston_vz")])
    diff, piston = fig.axes
    # a 3e-9 rad/s difference on the 40 rad/s scale of the angular velocities
    assert ylim_half(diff) > 0.199 and "constant to 1e-09" in diff.get_title()
    assert ylim_half(piston) >= 0.005  # zero difference: +-1 % of the 0.75 m/s scale


def test_constant_energy_balance(paper_config: EngineConfig) -> None:
    """Before: the residual panel drew a 1e-17 J round-off over a 2e-17 J range."""
    fig = plotting.plot_energy(result(paper_config))
    _, bottom = fig.axes
    assert ylim_half(bottom) >= 16.0  # 1 % of 1650 J
    assert "constant to 1e-09" in bottom.get_title()


def test_real_ripple_keeps_its_range(paper_config: EngineConfig) -> None:
    """A 1e-3 rad/s ripple is a signal: drawn on its own range, no note."""
    ripple = result(paper_config, omega_block=20.0 + 1e-3 * np.sin(2 * np.pi * T))
    (axis,) = plotting.plot_block_speed(ripple).axes
    assert ylim_half(axis) < 2e-3 and "constant" not in axis.get_title()
    fig = compare_figures.plot_differences(ripple, result(paper_config), ["omega_block"])
    assert ylim_half(fig.axes[0]) < 2e-3 and not fig.axes[0].get_title()


# --------------------------------------------------------------------------- 6: run-up


def test_run_up_piston_velocity_shows_last_three_revolutions(paper_config: EngineConfig) -> None:
    """Before: all 40 revolutions drawn, a solid block of colour."""
    alpha = 40.0 * np.pi  # phi = alpha t^2 / 2: 40 revolutions in 2 s
    phi = 0.5 * alpha * T**2
    run_up = result(
        paper_config,
        phi_block=phi,
        omega_block=alpha * T,
        piston_vx=-0.0375 * 2 * alpha * T * np.sin(2 * phi),
        piston_vz=0.0375 * 2 * alpha * T * np.cos(2 * phi),
    )
    (axis,) = plotting.plot_piston_velocity(run_up).axes
    x = axis.get_lines()[0].get_xdata()
    t_start = np.sqrt(2.0 * (phi[-1] - 3 * 2 * np.pi) / alpha)  # 3 revolutions before the end
    assert x[-1] == T[-1]
    assert abs(x[0] - t_start) <= T[1] - T[0]
    assert "last 3 of 40 revolutions" in axis.get_title()


def test_short_run_piston_velocity_is_drawn_whole(paper_config: EngineConfig) -> None:
    (axis,) = plotting.plot_piston_velocity(result(paper_config)).axes  # 6.4 revolutions
    np.testing.assert_array_equal(axis.get_lines()[0].get_xdata(), T)
    assert "last" not in axis.get_title()


def test_pv_loop_of_a_fast_run_is_drawn_from_the_dense_last_revolution() -> None:
    """A 1 ms output grid gives ~26 points per revolution at 240 rad/s; the bold loop is
    drawn from the run's dense samples of its last revolution (720 intervals)."""
    from rotcyl import api
    from rotcyl.output.air_figures import plot_pv_diagram

    run = api.simulate(api.preset("shop-air", ["simulation.t_end=0.5"]))
    dense = run.result.last_revolution
    assert dense is not None
    fig = plot_pv_diagram(run.result)
    bold = [line for line in fig.axes[0].get_lines() if line.get_linewidth() > 1.0]
    assert len(bold) == 2
    for i, line in enumerate(bold, start=1):
        x, y = line.get_data()
        assert len(x) == len(dense["t"]) - 1 >= 720
        np.testing.assert_allclose(x, 1e6 * dense[f"V{i}"][1:], rtol=1e-15)
        np.testing.assert_allclose(y, 1e-5 * dense[f"p{i}"][1:], rtol=1e-15)
