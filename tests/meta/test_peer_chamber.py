"""The peer comparison (benchmarks/sections/peer*.py): the same chamber in rotcyl and PDSim.

The scalar ISO 6358 flow function and volume law given to PDSim are checked against
rotcyl's own (:func:`rotcyl.air.flow.mass_flow`, :class:`rotcyl.air.chamber.ChamberGeometry`);
with PDSim installed, the converged cycles of both programs must agree in indicated work
and supply air; without it, the bench section must time rotcyl alone and say why.
"""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks"
sys.path.insert(0, str(BENCH))

from sections import peer  # noqa: E402
from sections import peer_chamber as pc  # noqa: E402
from sections.common import Context  # noqa: E402

from rotcyl.air.chamber import ChamberGeometry  # noqa: E402
from rotcyl.air.flow import mass_flow  # noqa: E402
from rotcyl.air.valve import window_fraction  # noqa: E402

MISSING = pc.pdsim_missing()
needs_pdsim = pytest.mark.skipif(bool(MISSING), reason=MISSING or "PDSim installed")


@pytest.fixture(scope="module")
def config():  # noqa: ANN201 - an EngineConfig
    return pc.chamber_config()


def test_the_chamber_is_adiabatic_single_acting_coolprop_air(config) -> None:  # noqa: ANN001
    pn = config.pneumatics
    assert (pn.gas, pn.wall_heat_coefficient, pn.active_chambers) == ("coolprop", 0.0, 1)


def test_flow_function_is_rotcyl_iso6358_law(config) -> None:  # noqa: ANN001
    chamber = pc.Chamber.from_config(config)
    pn = config.pneumatics
    # ratios from choked (r < b = 0.3) through the ellipse to the laminar cubic (r > 0.999)
    ratios = [0.05, 0.3, 0.31, 0.6, 0.95, 0.998, 0.9990001, 0.9995, 0.99999, 1.0]
    # angles: closed, in the opening ramp, fully open, in the closing ramp, both ports
    thetas = [0.0, 0.05, 1.0, 2.05, 3.0, 4.5, 6.05, 6.2]
    for port, cond, b, (start, end) in (
        (chamber.supply, pn.supply_conductance, pn.supply_critical_ratio,
         (pn.admission_start, pn.admission_end)),
        (chamber.exhaust, pn.exhaust_conductance, pn.exhaust_critical_ratio,
         (pn.exhaust_start, pn.exhaust_end)),
    ):
        for theta in thetas:
            fraction = float(window_fraction(theta, start, end, pn.port_ramp))
            for p_up, t_up in ((6.0e5, 293.15), (2.5e5, 180.0)):
                for r in ratios:
                    ours = pc.iso6358_flow(p_up, t_up, r * p_up, port, theta)
                    expected = float(mass_flow(p_up, t_up, r * p_up, 293.15, fraction * cond, b))
                    # the same arithmetic in another order: a few ulps
                    assert ours == pytest.approx(expected, rel=1e-13, abs=1e-300)
    assert any(pc.iso6358_flow(6e5, 293.15, 3e5, chamber.supply, t) == 0.0 for t in thetas)


def test_volume_law_is_rotcyl_chamber_1(config) -> None:  # noqa: ANN001
    chamber = pc.Chamber.from_config(config)
    g, pn = config.geometry, config.pneumatics
    geometry = ChamberGeometry(g.bore, g.crank_radius, pn.dead_volume)
    for theta in np.linspace(0.0, 2.0 * math.pi, 13):
        (v1, _), (dv1, _) = geometry.volumes(float(theta))
        v, dv = chamber.volume(float(theta))
        assert v == pytest.approx(v1, rel=1e-15)
        assert dv == pytest.approx(dv1, rel=1e-12, abs=1e-20)
    assert chamber.volume(math.pi)[0] == pytest.approx(pn.dead_volume + chamber.swept_volume)


@needs_pdsim
@pytest.mark.slow
def test_pdsim_and_rotcyl_converge_to_the_same_cycle(config) -> None:  # noqa: ANN001
    ours = pc.solve_rotcyl(config)
    work, air = ours.metrics.indicated_work, ours.metrics.air_mass
    chamber = pc.Chamber.from_config(config)
    coarse = pc.solve_pdsim(chamber, eps=1e-6)
    fine = pc.solve_pdsim(chamber, eps=1e-7)
    assert fine.change < pc.TOL and ours.converged
    # PDSim's trajectory: a cubic spline through its ~430 samples integrates p dV to
    # ~1e-7 (measured), rotcyl's default tolerances give ~3e-7 against rtol 1e-10; a
    # modelling difference (the ideal gas, Z = 0.998 at 6 bar; the enthalpy of the air
    # drawn back) would show at 1e-4 to 1e-3
    assert fine.work_spline == pytest.approx(work, rel=1e-5)
    # PDSim's own trapezoidal work is second order in its steps: 1.3e-3 and 5.5e-4 off
    # at these two step errors (measured), converging towards rotcyl's
    coarse_gap, fine_gap = abs(coarse.work - work), abs(fine.work - work)
    assert fine_gap < coarse_gap / 1.5
    assert fine.work == pytest.approx(work, rel=1e-3)
    # the supply air (PDSim's trapezoidal mean flow): 4.5e-5 off at eps 1e-7 (measured)
    assert fine.air_mass == pytest.approx(air, rel=1e-4)


@pytest.mark.slow
def test_section_times_rotcyl_alone_and_says_why_without_pdsim(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    message = "PDSim not installed (No module named 'PDSim')"
    monkeypatch.setattr(pc, "pdsim_missing", lambda: message)
    ctx = Context(repeats=1)
    peer.run(ctx)
    (row,) = ctx.rows
    assert row.section == "peer" and len(row.a_times) == 1 and not row.b_times
    assert row.note.startswith(f"skipped PDSim: {message}")
    assert f"    skipped PDSim: {message}\n" in capsys.readouterr().out
