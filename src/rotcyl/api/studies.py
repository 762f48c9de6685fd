"""The studies by name: each checks its arguments and calls its study's entry, whose
docstring documents the arguments (an Examples section here runs as a doctest).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from rotcyl.api.checks import PERCENT, refuse_drive, require_drive, require_rigid
from rotcyl.config.sections import EngineConfig
from rotcyl.config.system import refuse_system
from rotcyl.progress import progress_bar

if TYPE_CHECKING:  # pragma: no cover - the studies are imported when called

    from rotcyl.studies.balancing.study import BalanceStudy
    from rotcyl.studies.compare.study import Comparison
    from rotcyl.studies.flywheel.study import FlywheelStudy
    from rotcyl.studies.losses.study import LossBreakdown
    from rotcyl.studies.map.study import OperatingMap
    from rotcyl.studies.modes.study import ModesStudy
    from rotcyl.studies.paper.study import PaperCase
    from rotcyl.studies.pv_compare.study import PVComparison
    from rotcyl.studies.slider_crank.study import SliderCrankComparison
    from rotcyl.studies.starting.study import StartingTorque
    from rotcyl.studies.tank.balance import TankRun










def compare(config: EngineConfig, *, progress: bool = False) -> Comparison:
    """The rigid (Lagrange) and the multibody (Exudyn) model on one config, compared.

    ``progress=True`` draws a progress bar on stderr when it is a terminal.

    Raises
    ------
    ConfigError
        A config with ``[pneumatics]`` (the multibody model has no air drive).

    Examples
    --------
    >>> import rotcyl
    >>> cmp = rotcyl.compare(rotcyl.preset("paper", ["simulation.t_end=0.05"]))
    >>> cmp.comparison["signals"]["omega_block"]["max_relative_difference"] < 1e-6
    True
    >>> cmp.message  # doctest: +ELLIPSIS
    'rigid vs mbs (block speed max relative difference ...)'
    """
    from rotcyl.studies.compare.study import compare as _compare

    refuse_drive(config, "compare()")
    with progress_bar("compare", PERCENT, "%", progress) as bar:
        return _compare(config, progress=bar)


def modes(
    config: EngineConfig, speeds: Sequence[float] | None = None, *, progress: bool = False
) -> ModesStudy:
    """Natural frequencies (Floquet), damping, mode shapes and the Campbell diagram.

    The arguments are those of :func:`~rotcyl.studies.modes.modal.modes`, documented there.

    Examples
    --------
    >>> import rotcyl
    >>> study = rotcyl.modes(rotcyl.preset("steel"), speeds=[0.0, 20.0])
    >>> study.message
    'modes at 20 rad/s: 15.56 Hz (output2_shaft), 20.22 Hz (output1_shaft), 3469 Hz (rod); 0 critical speeds'
    >>> study.to_pandas()["spring"].tolist()
    ['output2_shaft', 'output1_shaft', 'rod']
    """
    from rotcyl.studies.modes.modal import modes as _modes

    refuse_drive(config, "modes()")
    with progress_bar("modes", PERCENT, "%", progress) as bar:
        return _modes(config, speeds, progress=bar)


def _count(values: Sequence[float]) -> int:
    """Items of a grid axis for the progress bar (1 for a scalar; checked by the study)."""
    try:
        return len(values)
    except TypeError:
        return 1


def operating_map(
    config: EngineConfig,
    speeds: Sequence[float],
    pressures: Sequence[float],
    *,
    workers: int | None = None,
    tol: float = 1e-4,
    max_cycles: int = 40,
    progress: bool = False,
) -> OperatingMap:
    """Cyclic steady states over every block speed [rad/s] and supply pressure [Pa abs].

    The arguments are those of :func:`~rotcyl.studies.map.study.operating_map`, documented there.

    Examples
    --------
    One point (30 rad/s on 0.6 MPa abs), in this process:

    >>> import rotcyl
    >>> grid = rotcyl.operating_map(rotcyl.preset("shop-air"), [30.0], [6.0e5], workers=1)
    >>> point = grid.to_pandas().iloc[0]
    >>> point["status"], round(float(point["shaft_power_w"]), -1)
    ('ok', 260.0)
    """
    from rotcyl.studies.map.study import operating_map as _map

    require_drive(config, "operating_map()", steady=True)
    require_rigid(config, "operating_map()")
    total = _count(speeds) * _count(pressures)
    with progress_bar("map", total, "points", progress) as bar:
        return _map(
            config,
            speeds,
            pressures,
            workers=workers,
            tol=tol,
            max_cycles=max_cycles,
            progress=bar,
        )


def flywheel(
    config: EngineConfig, cs: float, speed: float | None = None, *, progress: bool = False
) -> FlywheelStudy:
    """The flywheel that holds the speed fluctuation to ``cs``, verified by a free run.

    The arguments are those of :func:`~rotcyl.studies.flywheel.study.flywheel_study`, documented there.

    Examples
    --------
    Not run as a doctest: the free runs that verify the design take about 15 s.

    >>> import rotcyl
    >>> study = rotcyl.flywheel(rotcyl.preset("shop-air"), 0.05, speed=100.0)  # doctest: +SKIP
    >>> study.message  # doctest: +SKIP
    'flywheel at 100 rad/s: dE = 5.546 J, I = 0.01109 kg m^2 <= mechanism 0.05527: ...'
    """
    from rotcyl.studies.flywheel.study import flywheel_study

    require_drive(config, "flywheel()")
    require_rigid(config, "flywheel()")
    with progress_bar("flywheel", PERCENT, "%", progress) as bar:
        return flywheel_study(config, cs, speed, progress=bar)


def tank_run(
    config: EngineConfig,
    method: Literal["averaged", "full"] = "averaged",
    *,
    progress: bool = False,
) -> TankRun:
    """The run on the config's ``[tank]`` to depletion or a stall.

    The arguments are those of :func:`~rotcyl.studies.tank.run.tank_run`, documented there.

    Examples
    --------
    Not run as a doctest: the averaged method's table of cyclic steady states takes
    seconds (about 3 s of computing for the ``pneumobil`` preset on the compiled kernel,
    7 s end to end on two cores; 29 s and 35 s on ``simulation.kernel = "numpy"``, with the
    same result to the digits below).

    >>> import rotcyl
    >>> run = rotcyl.tank_run(rotcyl.preset("pneumobil"))  # doctest: +SKIP
    >>> run.message  # doctest: +SKIP
    'tank run (averaged): 137 s until depleted at 0.8 MPa; shaft work 81.88 kJ = ...'
    """
    from rotcyl.studies.tank.run import tank_run as _tank

    require_drive(config, "tank_run()", tank=True, steady=True)
    require_rigid(config, "tank_run()")
    with progress_bar("tank", PERCENT, "%", progress) as bar:
        return _tank(config, method=method, progress=bar)


def starting_torque(
    config: EngineConfig,
    pressure: float | None = None,
    points: int = 721,
    closed: Literal["ambient", "isothermal"] = "ambient",
) -> StartingTorque:
    """The air's static torque against block angle, the load at rest and the no-start bands.

    The arguments are those of :func:`~rotcyl.studies.starting.study.starting_torque`, documented there.

    Examples
    --------
    >>> import rotcyl
    >>> start = rotcyl.starting_torque(rotcyl.preset("shop-air"), points=73)
    >>> start.supply_pressure, round(float(start.torque.max()), 2)
    (600000.0, 15.04)
    >>> start.to_pandas()[["phi_deg", "torque_nm", "load_at_rest_nm"]].shape
    (73, 3)
    """
    from rotcyl.studies.starting.study import starting_torque as _start

    require_drive(config, "starting_torque()")
    return _start(config, pressure=pressure, points=points, closed=closed)


def paper(with_multibody: bool = True, *, progress: bool = False) -> PaperCase:
    """The paper case end to end (the ``paper`` preset): what ``rotcyl paper`` reports.

    The arguments are those of :func:`~rotcyl.studies.paper.study.paper`, documented there.

    Examples
    --------
    >>> import rotcyl
    >>> case = rotcyl.paper(with_multibody=False)
    >>> case.result.model, round(float(case.result["omega_block"].mean()), 4)
    ('rigid', 20.0)
    """
    from rotcyl.studies.paper.study import paper as _paper

    with progress_bar("paper", PERCENT, "%", progress) as bar:
        return _paper(with_multibody, progress=bar)


def slider_crank(
    config: EngineConfig,
    rod_ratio: float = 0.25,
    *,
    speed: float | None = None,
    gas_force: Callable[[Any], Any] | None = None,
    split: Literal["mbs", "axial"] = "mbs",
    rod_mass: float | None = None,
    rod_inertia: float | None = None,
    points: int = 720,
) -> SliderCrankComparison:
    """The Tusi engine beside a slider-crank of the same stroke, bore, masses and friction.

    Both run one revolution at a constant speed under the same gas force, the
    slider-crank's at the same piston position (the same indicator diagram); see
    :mod:`rotcyl.studies.slider_crank.study`.

    The arguments are those of :func:`~rotcyl.studies.slider_crank.study.slider_crank_comparison`, documented there.

    Raises
    ------
    ConfigError
        A bad argument, or ``friction.guide`` without ``geometry.guide_length``.

    Examples
    --------
    A given gas force, F = -300 sin(phi) N on the piston unit (it drives the engine):

    >>> import numpy as np, rotcyl
    >>> cmp = rotcyl.slider_crank(
    ...     rotcyl.preset("shop-air"), 0.25, speed=30.0, gas_force=lambda phi: -300 * np.sin(phi)
    ... )
    >>> s, t = cmp.results["slider_crank"], cmp.results["tusi"]
    >>> round(s["side_force_gas_peak"], 2), round(t["piston_lateral_peak"], 2)
    (77.14, 17.05)
    >>> cmp.to_pandas()[["slider_side_force", "tusi_piston_lateral"]].shape
    (720, 2)
    """
    from rotcyl.studies.slider_crank.study import slider_crank_comparison

    refuse_system(config, "slider_crank()")
    return slider_crank_comparison(
        config,
        rod_ratio,
        speed=speed,
        gas_force=gas_force,
        split=split,
        rod_mass=rod_mass,
        rod_inertia=rod_inertia,
        points=points,
    )


def balance(config: EngineConfig, crank_only: bool = False) -> BalanceStudy:
    """The counterweights that cancel the rotating shaking force, verified by a re-run.

    The crank counterweight (``mass.crank_unbalance``, against the order-2 force of
    unequal piston and stone masses) and the block counterweight (``mass.block_unbalance``,
    against the order-1 force of a piston-unit offset) are found from the kinematics, the
    engine runs as configured and balanced, and the shaking orders of the two last
    revolutions are compared (:mod:`rotcyl.studies.balancing.study`).

    The arguments are those of :func:`~rotcyl.studies.balancing.study.balance`, documented there.

    Raises
    ------
    ConfigError
        A counterweight beyond the range of its key, or one the multibody model cannot
        build (a body of zero inertia).

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["simulation.t_end=0.4", "mass.aux_stone_mass=0.4"])
    >>> study = rotcyl.balance(cfg, crank_only=True)
    >>> round(study.weights.crank_unbalance, 6)  # -(m_p - m_s) r [kg m]
    -0.01125
    >>> f = study.to_pandas()
    >>> round(float(f.loc[2, "forward_before"]), 3), float(f.loc[2, "forward_after"]) < 1e-9
    (18.0, True)
    """
    from rotcyl.studies.balancing.study import balance as _balance

    refuse_system(config, "balance()")
    return _balance(config, crank_only=crank_only)


def losses(config: EngineConfig, *, points: int = 720) -> LossBreakdown:
    """Each friction couple's loss over one revolution at the operating point.

    The block turns at the constant speed ``initial.omega_block`` against the ``[load]``
    torques; the reactions, with the friction loads in them, set every couple's loss. The
    simulated mechanical efficiency (output work / drive work) stands beside the paper's
    product formula with the same coefficients (:mod:`rotcyl.studies.losses.study`).

    The arguments are those of :func:`~rotcyl.studies.losses.study.losses`, documented there.

    Raises
    ------
    ConfigError
        Without friction or at zero speed.

    Examples
    --------
    >>> import rotcyl
    >>> steel = rotcyl.losses(rotcyl.preset("tribo-steel"))
    >>> round(steel.efficiency, 3), round(steel.paper_efficiency, 3)
    (0.966, 0.749)
    >>> steel.to_pandas().loc["guides", "share"].round(2)
    np.float64(0.44)
    """
    from rotcyl.studies.losses.study import losses as _losses

    refuse_system(config, "losses()")
    return _losses(config, points=points)


def pv_compare(
    config: EngineConfig,
    measured_csv: str | Path,
    *,
    speed: float | None = None,
    chamber: int = 1,
) -> PVComparison:
    """A measured indicator record (angle or volume, pressure) against the simulated p-V loop.

    The arguments are those of :func:`~rotcyl.studies.pv_compare.study.pv_compare`, documented there.

    Raises
    ------
    ConfigError
        Without ``[pneumatics]``, a bad argument, or a file that cannot be read (one line).

    Examples
    --------
    >>> import pathlib, tempfile, rotcyl
    >>> folder = tempfile.TemporaryDirectory()
    >>> path = pathlib.Path(folder.name) / "indicator.csv"
    >>> rows = ["angle [deg],pressure [bar]"]
    >>> rows += [f"{a},{6.0 if a < 120 else 1.01325}" for a in range(0, 360, 5)]
    >>> _ = path.write_text("\\n".join(rows))
    >>> cmp = rotcyl.pv_compare(rotcyl.preset("shop-air"), path, speed=100.0)
    >>> cmp.measured.rows, cmp.source, round(cmp.speed, 1)
    (72, 'steady_cycle', 100.0)
    >>> 0.0 < cmp.work_simulated < cmp.work_measured  # the ideal square loop does more
    True
    >>> sorted(cmp.summary)[:3]
    ['ambient_pressure', 'chamber', 'indicated_work_measured']
    >>> folder.cleanup()
    """
    from rotcyl.studies.pv_compare.study import pv_compare as _pv

    require_drive(config, "pv_compare()")
    return _pv(config, measured_csv, speed=speed, chamber=chamber)
