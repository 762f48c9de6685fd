"""docs/examples/quickstart.py runs end to end, and its numbers obey closed forms.

The script is executed with :func:`runpy.run_path` once per module, in a temporary
working folder, its output folder set by ``ROTCYL_QUICKSTART_OUT`` and Matplotlib on the
non-interactive Agg backend (no figure is shown). The checks use only the script's
globals and files, against oracles derived here by hand:

* the sweep (paper preset, constant drive torque T_d on the block, no air, friction or
  load): the reduced inertia is constant, so omega(t) = omega_0 + T_d t / (J_0 + I_o2)
  with J_0 = I_b + I_p + I_s + 4 I_c + i_g^2 I_o1 + 4 r^2 (m_p + m_s), written out from the
  paper preset's numbers (not from the script);
* the starting torque: by virtual work, with the chambers at p1 and p2 it is
  (p1 - p2) dV1/dphi, dV1/dphi = 2 r A sin(phi).
"""

from __future__ import annotations

import json
import math
import runpy
from pathlib import Path
from typing import Any

import numpy as np
import pytest

SCRIPT = Path(__file__).resolve().parents[2] / "docs" / "examples" / "quickstart.py"


@pytest.fixture(scope="module")
def quickstart(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    """The script's globals after one run (``OUT`` is a fresh temporary folder)."""
    work = tmp_path_factory.mktemp("quickstart")
    with pytest.MonkeyPatch.context() as mp:
        mp.chdir(work)
        mp.setenv("ROTCYL_QUICKSTART_OUT", str(work / "out"))
        mp.setenv("MPLBACKEND", "Agg")
        namespace = runpy.run_path(str(SCRIPT), run_name="__main__")
    namespace["_work"] = work
    return namespace


def test_script_is_percent_format() -> None:
    text = SCRIPT.read_text(encoding="utf-8")
    assert "format_name: percent" in text
    assert text.count("# %% [markdown]") >= 8
    # only the public face of the package
    imports = [ln for ln in text.splitlines() if ln.startswith(("import ", "from "))]
    assert all("rotcyl." not in ln for ln in imports), imports


@pytest.mark.slow
def test_writes_into_the_folder_it_was_given(quickstart: dict[str, Any]) -> None:
    out = quickstart["OUT"]
    assert out == quickstart["_work"] / "out"
    for png in ("omega_block.png", "starting_torque.png"):
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    saved = out / "shop-air-bore29"
    assert quickstart["folder"] == saved.resolve()
    for name in ("timeseries.csv", "summary.json", "config.toml", "rotcyl.json"):
        assert (saved / name).is_file(), name
    assert any((saved / "figures").glob("*.png"))
    assert "bore = 0.029" in (saved / "config.toml").read_text(encoding="utf-8")
    summary = json.loads((saved / "summary.json").read_text(encoding="utf-8"))
    assert summary["model"] == "rigid-pneumatic"
    # nothing was written into the working folder itself
    assert sorted(p.name for p in quickstart["_work"].iterdir()) == ["out"]


@pytest.mark.slow
def test_the_run_and_its_frame(quickstart: dict[str, Any]) -> None:
    run, frame = quickstart["run"], quickstart["frame"]
    assert run.config.geometry.bore == 0.029
    assert run.config.simulation.t_end == 0.5
    assert not run.outcome.stalled
    assert frame.index.name == "t"
    assert frame.index[-1] == pytest.approx(0.5)
    assert run.units["omega_block"] == "rad/s" and run.units["p1"] == "Pa"
    # started from rest, the air speeds the engine up
    assert frame["omega_block"].iloc[0] == 0.0
    assert frame["omega_block"].iloc[-1] > 10.0


def test_sweep_obeys_newtons_law(quickstart: dict[str, Any]) -> None:
    sweep = quickstart["sweep"]
    assert len(sweep) == 50
    inertia = sweep["output2_inertia"].to_numpy()
    np.testing.assert_allclose(inertia, np.geomspace(0.1, 10.0, 50), rtol=1e-15)
    omega = sweep["omega_end"].to_numpy()
    assert np.all(np.diff(omega) < 0.0)  # more inertia, less speed gained
    # paper preset by hand: unit masses and inertias, i_g = 0.5, r = 0.075 / 4
    r = 0.075 / 4.0
    j0 = 1.0 + 1.0 + 1.0 + 4.0 * 1.0 + 0.5**2 * 1.0 + 4.0 * r**2 * (1.0 + 1.0)
    expected = 20.0 + 10.0 * 0.2 / (j0 + inertia)
    # the exact solution is linear in t, which DOP853 at rtol 1e-10 integrates to
    # round-off; 1e-10 of the speed gain (about 0.1 to 0.3 rad/s) leaves a wide margin
    np.testing.assert_allclose(omega - 20.0, expected - 20.0, rtol=1e-10)
    assert sweep["relative_error"].abs().max() < 1e-12


def test_starting_torque_is_virtual_work(quickstart: dict[str, Any]) -> None:
    static = quickstart["static"]
    assert len(static) == 721
    phi = static.index.to_numpy()
    r, area = 0.075 / 4.0, math.pi * 0.032**2 / 4.0  # the shop-air preset
    expected = (static["p1_pa"] - static["p2_pa"]).to_numpy() * 2.0 * r * area * np.sin(phi)
    np.testing.assert_allclose(static["torque_nm"].to_numpy(), expected, rtol=0, atol=1e-12)
    # the peak: chamber 1 on 0.6 MPa supply, chamber 2 on ambient, near phi = 90 deg
    peak = (6.0e5 - 1.01325e5) * 2.0 * r * area
    assert static["torque_nm"].max() == pytest.approx(peak, rel=1e-3)
