"""Unit and meaning of every metric name the design studies accept, and of their files.

``sweep``, ``sensitivity`` and ``optimize`` measure each design by metrics: a number of the
run's ``summary.json`` by its dotted path (``cycle.shaft_power``,
``energy_balance_residual``) or a statistic of one time-series column
(``signals.omega_block.mean``). :func:`metric_info` gives each its unit and meaning, from
the table below and, for ``signals.*``, from the column registry (:mod:`rotcyl.columns`).
:func:`design_column_info` documents the columns of the design studies' CSV files
(``sweep.csv``, ``samples.csv``, ``history.csv``, ``sensitivity.csv``): the varied config
keys (their units from the section models, :mod:`rotcyl.config.keys`), the metrics and
the studies' own columns.
"""

from __future__ import annotations

import re
from collections.abc import Mapping
from types import MappingProxyType

from rotcyl.columns import Column, column_info
from rotcyl.config.keys import key_docs

#: The statistics of ``signals.<column>.<statistic>``: (unit, or None for the column's).
STATISTICS: Mapping[str, tuple[str | None, str]] = MappingProxyType(
    {
        "mean": (None, "time mean of"),
        "min": (None, "smallest sample of"),
        "max": (None, "largest sample of"),
        "amplitude": (None, "half the peak-to-peak of"),
        "frequency_hz": ("Hz", "dominant frequency (mean removed) of"),
    }
)

_E = "energy"
_F = "fraction"
_C = "count"


def _m(unit: str, quantity: str, meaning: str) -> Column:
    return Column(unit, quantity, meaning)


#: The numbers of a run's summary.json a metric may name, by dotted path.
SUMMARY_METRICS: Mapping[str, Column] = MappingProxyType(
    {
        "energy_balance_residual": _m(
            "-", _F, "max |E_kin + E_pot + E_diss - W_ext - E0| / max(E0, tiny) of the run"
        ),
        "constraint_residual": _m("-", _F, "largest constraint residual (mbs); 0 otherwise"),
        "stalled": _m("-", "flag", "1 when the air-driven run stalled"),
        "depleted": _m("-", "flag", "1 when the tank reached its minimum pressure"),
        # the last complete revolution of an air run, or the steady cycle (--study steady-cycle)
        "cycle.complete": _m("-", "flag", "1 when the run holds a complete revolution"),
        "cycle.converged": _m("-", "flag", "1 when the steady cycle met its tolerance"),
        "cycle.cycles": _m("-", _C, "revolutions integrated to the steady cycle"),
        "cycle.t_start": _m("s", "time", "start of the revolution the metrics are of"),
        "cycle.t_cycle": _m("s", "time", "duration of that revolution"),
        "cycle.omega_mean": _m("rad/s", "angular velocity", "mean block speed over it"),
        "cycle.indicated_work": _m("J", _E, "indicated work of both chambers per revolution"),
        "cycle.indicated_work1": _m("J", _E, "indicated work of chamber 1 per revolution"),
        "cycle.indicated_work2": _m("J", _E, "indicated work of chamber 2 per revolution"),
        "cycle.shaft_work": _m("J", _E, "shaft work per revolution"),
        "cycle.mean_torque": _m("N m", "torque", "mean shaft torque over the revolution"),
        "cycle.shaft_power": _m("W", "power", "mean shaft power over the revolution"),
        "cycle.air_mass": _m("kg", "mass", "air drawn from the supply per revolution"),
        "cycle.free_air_consumption": _m(
            "NL/min", "volume flow", "air use in normal litres per minute"
        ),
        "cycle.supply_exergy": _m("J", _E, "flow exergy of the air drawn per revolution"),
        "cycle.exergy_efficiency": _m("-", _F, "shaft work / flow exergy of the air used"),
        "cycle.isothermal_efficiency": _m(
            "-", _F, "shaft work / (m R T_a ln(p_s/p_a)) of the air used"
        ),
        "cycle.mechanical_efficiency": _m("-", _F, "shaft work / indicated work"),
        "cycle.mechanical_energy_change": _m(
            "J", _E, "change of kinetic and potential energy over the revolution"
        ),
        "cycle.speed_fluctuation": _m("-", _F, "(omega_max - omega_min) / omega_mean"),
        "cycle.steady": _m("-", "flag", "1 when the revolution is steady (efficiencies given)"),
        # the shaking loads over the last complete revolution
        "shaking.complete": _m("-", "flag", "1 when the run holds a complete revolution"),
        "shaking.t_start": _m("s", "time", "start of the revolution of the shaking metrics"),
        "shaking.t_end": _m("s", "time", "end of that revolution"),
        "shaking.speed_mean": _m("rad/s", "angular velocity", "mean block speed over it"),
        "shaking.speed_variation": _m("-", _F, "(max - min) / mean block speed over it"),
        "shaking.mean.force_x": _m("N", "force", "mean shaking force, x"),
        "shaking.mean.force_z": _m("N", "force", "mean shaking force, z"),
        "shaking.mean.moment": _m("N m", "torque", "mean shaking moment about O"),
        "shaking.peak_force": _m("N", "force", "largest magnitude of the shaking force"),
        "shaking.peak_moment": _m("N m", "torque", "largest magnitude of the shaking moment"),
        # friction ([friction])
        "friction_losses.total_j": _m("J", _E, "energy dissipated by friction over the run"),
        # the air balance of the air path ([leakage], [lines], [heat])
        "air_balance.mass_balance_residual": _m("-", _F, "chambers' air mass balance, relative"),
        "air_balance.air_energy_residual": _m("-", _F, "chambers' first law, relative"),
        "air_balance.energy_balance_residual": _m("-", _F, "mechanical energy balance, relative"),
        "air_balance.system_mass_residual": _m("-", _F, "the whole engine's air mass balance"),
        "air_balance.system_energy_residual": _m("-", _F, "the whole engine's first law"),
        # the solver's record
        "solver.rtol": _m("-", _F, "relative tolerance used"),
        "solver.atol": _m("-", _F, "absolute tolerance used"),
        "solver.wall_time_s": _m("s", "time", "wall time of the integration"),
        "solver.compile_seconds": _m("s", "time", "time spent loading or compiling the kernel"),
        "solver.nfev": _m("-", _C, "right-hand side evaluations"),
        "solver.njev": _m("-", _C, "Jacobian evaluations"),
        "solver.steps": _m("-", _C, "accepted steps"),
        "solver.rejected_steps": _m("-", _C, "rejected steps"),
        "solver.bdf_steps": _m("-", _C, "accepted steps of the compiled BDF stepper"),
        "solver.bdf_nfev": _m("-", _C, "right-hand sides of the compiled BDF stepper"),
        "solver.bdf_njev": _m("-", _C, "Jacobians of the compiled BDF stepper"),
        "solver.bdf_nlu": _m("-", _C, "LU factorisations of the compiled BDF stepper"),
        "solver.stalled": _m("-", "flag", "1 when the run stalled"),
        "solver.depleted": _m("-", "flag", "1 when the tank was depleted"),
        "solver.stuck": _m("-", "flag", "1 when friction held the engine at rest"),
        "solver.release_time": _m("s", "time", "when the held start was released"),
        "solver.stall_time": _m("s", "time", "when the run stalled (null: it did not)"),
        "solver.prescribed_speed": _m(
            "rad/s", "angular velocity", "the held block speed of a steady cycle (null: free)"
        ),
        "solver.f_fast_hz": _m("Hz", "frequency", "fastest natural frequency at the start"),
        "solver.f_slow_hz": _m("Hz", "frequency", "the slow motion's frequency"),
        "solver.stiffness_ratio": _m("-", _F, "f_fast / f_slow"),
        "solver.stiff_ratio_threshold": _m("-", _F, "ratio above which Radau is chosen"),
        "solver.n_steps": _m("-", _C, "multibody steps"),
        "solver.step": _m("s", "time", "multibody step size"),
        "solver.newton_iterations": _m("-", _C, "multibody Newton iterations"),
        "solver.newton_tolerance": _m("-", _F, "multibody Newton tolerance"),
        "solver.jacobian_evaluations": _m("-", _C, "multibody Jacobian evaluations"),
        "solver.constraint_residual_angle": _m(
            "rad", "angle", "block angle of the largest constraint residual"
        ),
    }
)

#: Metric paths by pattern: (regex, unit, quantity, meaning with ``{0}``).
_METRIC_PATTERNS: tuple[tuple[str, str, str, str], ...] = (
    (r"friction_losses\.energy_j\.(\w+)", "J", _E, "friction loss of couple {0} over the run"),
    (r"friction_losses\.share\.(\w+)", "-", _F, "share of couple {0} in the friction loss"),
)


def metric_info(path: str) -> Column | None:
    """The :class:`~rotcyl.columns.Column` (unit, quantity, meaning) of a metric, or None.

    Examples
    --------
    >>> from rotcyl.metrics import metric_info
    >>> metric_info("cycle.shaft_power").unit
    'W'
    >>> metric_info("signals.omega_block.amplitude").meaning
    "half the peak-to-peak of block speed phi'"
    """
    if path in SUMMARY_METRICS:
        return SUMMARY_METRICS[path]
    parts = path.split(".")
    if len(parts) == 3 and parts[0] == "signals" and parts[2] in STATISTICS:
        column = column_info(parts[1])
        if column is None:
            return None
        unit, text = STATISTICS[parts[2]]
        return Column(unit or column.unit, column.quantity, f"{text} {column.meaning}")
    for pattern, unit, quantity, meaning in _METRIC_PATTERNS:
        match = re.fullmatch(pattern, path)
        if match:
            return Column(unit, quantity, meaning.format(*match.groups()))
    return None


def key_column(key: str) -> Column | None:
    """A varied config key as a table column: its SI unit and meaning."""
    doc = key_docs().get(key)
    if doc is None:
        return None
    return Column(doc.unit or "-", "parameter", f"config key: {doc.meaning}")


#: The design studies' own columns, by file.
DESIGN_COLUMNS: Mapping[str, Mapping[str, Column]] = MappingProxyType(
    {
        "sweep.csv": {
            "design": _m("-", _C, "design number, from 0"),
            "status": _m("-", "status", "ok or failed"),
            "reason": _m("-", "text", "why the design failed (its one-line error)"),
        },
        "history.csv": {
            "evaluation": _m("-", _C, "evaluation number, from 0"),
            "penalised_objective": _m(
                "(objective unit)", "objective", "objective with the constraints' penalty"
            ),
            "generation": _m("-", _C, "generation of differential evolution"),
        },
        "sensitivity.csv": {
            "key": _m("-", "text", "the varied config key"),
            "S1": _m("-", _F, "Sobol' first-order index"),
            "S1_conf": _m("-", _F, "95 % bootstrap half-width of S1"),
            "ST": _m("-", _F, "Sobol' total index"),
            "ST_conf": _m("-", _F, "95 % bootstrap half-width of ST"),
            "mu_star": _m("(metric unit)", "elementary effect", "Morris mean |elementary effect|"),
            "mu_star_conf": _m("(metric unit)", "elementary effect", "95 % half-width of mu*"),
            "sigma": _m("(metric unit)", "elementary effect", "Morris standard deviation"),
            "mu": _m("(metric unit)", "elementary effect", "Morris mean elementary effect"),
        },
    }
)
_ALIASES = {"samples.csv": "sweep.csv"}  # sensitivity's design table is a sweep table


def design_column_info(file_name: str, column: str) -> Column | None:
    """The :class:`~rotcyl.columns.Column` of a design study's CSV column, or None."""
    name = _ALIASES.get(file_name, file_name)
    own = DESIGN_COLUMNS.get(name, {})
    if column in own:
        return own[column]
    return key_column(column) or metric_info(column)


def axis_label(name: str) -> str:
    """An axis label for a config key, a metric or a column: ``"geometry.bore [m]"``.

    The unit is that of :func:`key_column`, :func:`metric_info` or the column registry;
    a name none of them knows is returned as it is.

    Examples
    --------
    >>> from rotcyl.metrics import axis_label
    >>> axis_label("cycle.shaft_power"), axis_label("geometry.bore")
    ('cycle.shaft_power [W]', 'geometry.bore [m]')
    """
    info = key_column(name) or metric_info(name) or column_info(name)
    return f"{name} [{info.unit}]" if info is not None else name


#: The CSV files :func:`design_column_info` documents.
DESIGN_FILES = ("sweep.csv", "samples.csv", "history.csv", "sensitivity.csv")

__all__ = [
    "DESIGN_COLUMNS",
    "DESIGN_FILES",
    "STATISTICS",
    "SUMMARY_METRICS",
    "axis_label",
    "design_column_info",
    "key_column",
    "metric_info",
]
