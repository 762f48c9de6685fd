"""Outputs of ``rotcyl flywheel``: summary.json, turning_moment.csv, figures, the message."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rotcyl.coupled.cycle import CycleMetrics, balance_residuals
from rotcyl.output.writers import version
from rotcyl.studies.flywheel.study import FlywheelDesign
from rotcyl.studies.flywheel.turning_moment import TurningMoment

if TYPE_CHECKING:  # pragma: no cover
    import pandas

#: Columns of ``turning_moment.csv`` with their units.
TURNING_MOMENT_UNITS: dict[str, str] = {
    "phi": "rad",
    "net_torque": "N m",
    "fluctuation_energy": "J",
    "pneumatic_torque": "N m",
}


def flywheel_message(d: FlywheelDesign) -> str:
    """The one-line result of a flywheel design (what ``rotcyl flywheel`` prints)."""
    m = d.moment
    head = (
        f"flywheel at {m.speed:.4g} rad/s: dE = {m.energy_swing:.4g} J, "
        f"I = {d.required_inertia:.4g} kg m^2"
    )
    if d.added_inertia > 0.0:
        return (
            f"{head} (mechanism {m.mean_inertia:.4g}): add {d.flywheel['output2']:.4g} kg m^2 "
            f"on output 2 -> Cs {d.run.speed_fluctuation:.4g} (target {d.cs_target:g}, "
            f"{d.cs_without:.4g} without)"
        )
    return (
        f"{head} <= mechanism {m.mean_inertia:.4g}: the existing inertia suffices, add 0 kg m^2 "
        f"on output 2 -> Cs {d.run.speed_fluctuation:.4g} as it is (target {d.cs_target:g})"
    )


def turning_moment_csv(moment: TurningMoment) -> str:
    """The turning_moment.csv text: phi [rad], net_torque [N m], fluctuation_energy [J],
    pneumatic_torque [N m], one row per uniform angle of the revolution."""
    rows = ["phi,net_torque,fluctuation_energy,pneumatic_torque"]
    for row in zip(
        moment.phi, moment.net_torque, moment.energy, moment.pneumatic_torque, strict=True
    ):
        rows.append(",".join(repr(float(v)) for v in row))
    return "\n".join(rows) + "\n"


def turning_moment_frame(moment: TurningMoment) -> pandas.DataFrame:
    """The ``turning_moment.csv`` table as a DataFrame indexed by ``phi`` [rad].

    Columns ``net_torque`` [N m], ``fluctuation_energy`` [J], ``pneumatic_torque`` [N m];
    ``attrs["units"]`` has the unit of each column and of the index.
    """
    import pandas as pd

    frame = pd.DataFrame(
        {
            "net_torque": [float(v) for v in moment.net_torque],
            "fluctuation_energy": [float(v) for v in moment.energy],
            "pneumatic_torque": [float(v) for v in moment.pneumatic_torque],
        },
        index=pd.Index([float(v) for v in moment.phi], name="phi"),
    )
    frame.attrs["units"] = dict(TURNING_MOMENT_UNITS)
    return frame


def _efficiency(metrics: CycleMetrics | None) -> dict[str, Any] | None:
    """Efficiencies of a revolution (None when it is not steady or uses no air, with why)."""
    if metrics is None:
        return None
    return {
        "exergy_efficiency": metrics.exergy_efficiency,
        "isothermal_efficiency": metrics.isothermal_efficiency,
        "steady": metrics.steady,
        "mechanical_energy_change": metrics.mechanical_energy_change,
        "efficiency_reason": metrics.efficiency_reason,
    }


def flywheel_summary(design: FlywheelDesign, wall_time: float) -> dict[str, Any]:
    """The summary.json document of a flywheel design (SI units, see ``units``).

    ``efficiency`` holds the exergy and isothermal efficiencies of the steady cycle at
    the operating speed (``steady_cycle``) and of the last revolution of the free run
    (``free_run``); ``residuals`` the balance residuals of the steady cycle, the free
    run and the run without the flywheel, with ``worst`` the largest of each.
    """
    d, m = design, design.moment
    run = d.run
    residuals: dict[str, Any] = {
        "steady_cycle": balance_residuals(m.steady.result),
        "free_run": run.residuals,
        "free_run_without": d.without.residuals if d.without else None,
    }
    runs = [r for r in residuals.values() if r]
    residuals["worst"] = {key: max(r[key] for r in runs) for key in runs[0]}
    return {
        "rotcyl_version": version(),
        "parameters": m.steady.result.config.to_dict(),
        "operating_speed": m.speed,
        "speed_source": d.speed_source,
        "cs_target": d.cs_target,
        "energy_swing": m.energy_swing,
        "mean_net_torque": m.mean_torque,
        "phi_energy_max": m.phi_energy_max,
        "phi_energy_min": m.phi_energy_min,
        "inertia_required": d.required_inertia,
        "inertia_mean": m.mean_inertia,
        "inertia_added": d.added_inertia,
        "flywheel": d.flywheel,
        "speed_ratios": d.ratios,
        "cs_achieved": run.speed_fluctuation,
        "cs_relative_error": run.speed_fluctuation / d.cs_target - 1.0,
        "cs_without": d.cs_without,
        "cs_without_predicted": d.cs_predicted_without,
        "cs_previous_revolution": run.previous_fluctuation,
        "cs_last_change": run.last_change,
        "existing_inertia_suffices": d.added_inertia == 0.0,
        "free_run": {
            "revolutions": run.revolutions,
            "revolutions_without": d.without.revolutions if d.without else None,
            "mean_speed": run.omega_mean,
            "start_angle": run.start_angle,
            "start_speed": run.start_speed,
            "kinetic_energy_swing": run.kinetic_energy_swing,
            "load_trim_torque": d.load_trim,
            "output2_inertia": run.result.config.mass.output2_inertia,
            "block_drive_torque": run.result.config.load.block_drive_torque,
            "torque_speed_slope": d.torque_slope,
            "time_constant": d.time_constant,
            "time_constant_without": d.time_constant_without,
            "cs_last_change_without": d.without.last_change if d.without else None,
        },
        "efficiency": {
            "steady_cycle": _efficiency(m.steady.metrics),
            "free_run": _efficiency(run.metrics),
        },
        "residuals": residuals,
        "checks": {
            "hold_torque": m.hold_check,
            "quadrature": m.quadrature_check,
            "cyclic_change": m.steady.change,
            "cyclic_converged": m.steady.converged,
        },
        "units": {
            "operating_speed": "rad/s",
            "energy_swing": "J",
            "mean_net_torque": "N m",
            "phi_energy_max": "rad",
            "inertia_*, flywheel.*": "kg m^2",
            "cs_*, speed_ratios.*, checks.*, efficiency.*, residuals.*": "-",
            "efficiency.*.mechanical_energy_change": "J",
            "free_run.mean_speed, free_run.start_speed": "rad/s",
            "free_run.output2_inertia": "kg m^2",
            "free_run.load_trim_torque, free_run.block_drive_torque": "N m",
            "free_run.torque_speed_slope": "N m s/rad",
            "free_run.time_constant*": "s",
            "wall_time_s": "s",
        },
        "wall_time_s": wall_time,
        "message": flywheel_message(d),
    }
