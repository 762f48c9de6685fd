"""What the page shows for one config: the run and the numbers read from it.

:func:`compute_view` runs :func:`rotcyl.simulate` on the config the sliders give
(:func:`rotcyl.app.controls.run_config`) and reads the numbers of the page's table from
the run's columns and, with ``[pneumatics]``, from its cycle metrics, and the texts of
the files the page downloads (:func:`download_text`). Pure: no Dash, no files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotcyl import api
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.results import Run

#: The numbers of the page's table: (name, label, unit). Air-only ones come last.
NUMBERS: tuple[tuple[str, str, str], ...] = (
    ("t_end", "simulated time", "s"),
    ("omega_mean", "mean block speed", "rad/s"),
    ("omega_min", "lowest block speed", "rad/s"),
    ("omega_max", "highest block speed", "rad/s"),
    ("piston_speed_max", "highest piston-unit speed", "m/s"),
    ("inertia_min", "reduced inertia J, least", "kg m^2"),
    ("inertia_max", "reduced inertia J, most", "kg m^2"),
    ("energy_balance_residual", "energy balance residual", "-"),
    ("mean_torque", "air cycle: mean torque", "N m"),
    ("shaft_power", "air cycle: shaft power", "W"),
    ("indicated_work", "air cycle: indicated work", "J"),
    ("free_air_consumption", "air cycle: free air", "NL/min"),
)


@dataclass(frozen=True)
class AppView:
    """One answer of the page.

    Attributes
    ----------
    config : EngineConfig
        The config that ran (with its run length ``simulation.t_end``).
    run : Run
        The run of :func:`rotcyl.simulate`.
    numbers : dict
        The table's numbers by name (:data:`NUMBERS`), in their units; the reduced
        inertia's only for a model with one (not ``elastic``), the air cycle's only with
        ``[pneumatics]`` and a complete revolution.
    notes : list of str
        Lines shown under the table: a stall, a missing revolution, an unsteady cycle.
    """

    config: EngineConfig
    run: Run
    numbers: dict[str, float]
    notes: list[str] = field(default_factory=list)

    @property
    def has_air(self) -> bool:
        """Whether the run has the compressed-air drive."""
        return self.config.pneumatics is not None

    def last_revolution(self) -> slice:
        """Samples of the run's last block revolution: from the first sample at most one
        revolution before the end (all samples if the run made no revolution)."""
        phi = self.run["phi_block"]
        before = np.flatnonzero(phi < phi[-1] - 2.0 * math.pi)
        return slice(int(before[-1]) + 1 if before.size else 0, None)

    def column(self, name: str) -> FloatArray:
        """One column of the run."""
        return np.asarray(self.run[name], dtype=float)


def run_cycle(run: Run) -> dict[str, object] | None:
    """The run's ``summary["cycle"]`` (its last revolution's metrics, or why none), without
    the rest of the summary (the spectra of every column) when that is not computed yet;
    None for a run without ``[pneumatics]``."""
    if run.config.pneumatics is None:
        return None
    held = run.__dict__.get("_summary")
    if held is not None:
        return held.get("cycle")
    from rotcyl.api.runs import pneumatic_cycle
    from rotcyl.coupled.run import forward_part

    return pneumatic_cycle(forward_part(run.result), run.config)


def _numbers(run: Run, cycle: dict[str, object] | None) -> dict[str, float]:
    omega = np.asarray(run["omega_block"], dtype=float)
    speed = np.hypot(run["piston_vx"], run["piston_vz"])
    found = {
        "t_end": float(run.t[-1]),
        "omega_mean": float(np.mean(omega)),
        "omega_min": float(np.min(omega)),
        "omega_max": float(np.max(omega)),
        "piston_speed_max": float(np.max(speed)),
        "energy_balance_residual": float(run.energy_balance_residual()),
    }
    if "reduced_inertia" in run.column_names:  # the reduced (1-DOF) mechanism only
        inertia = np.asarray(run["reduced_inertia"], dtype=float)
        found["inertia_min"] = float(np.min(inertia))
        found["inertia_max"] = float(np.max(inertia))
    if cycle and cycle.get("complete"):
        for name in ("mean_torque", "shaft_power", "indicated_work", "free_air_consumption"):
            found[name] = float(cycle[name])  # type: ignore[arg-type]
    return found


def _notes(run: Run, cycle: dict[str, object] | None) -> list[str]:
    notes = []
    if run.outcome.stalled:
        reason = run.outcome.stall_reason or "the block speed fell to zero"
        notes.append(f"stalled at t = {run.outcome.stall_time:.4g} s: {reason}")
    if cycle is not None and not cycle.get("complete"):
        notes.append(cycle.get("reason", "no complete revolution: no cycle metrics"))
    elif cycle is not None and not cycle.get("steady", True):
        notes.append("the last revolution is not a steady cycle (the engine is speeding up or slowing down)")
    return notes


def compute_view(config: EngineConfig) -> AppView:
    """Run ``config`` and read the page's numbers from the run.

    Parameters
    ----------
    config : EngineConfig
        The config to run as it is (its ``simulation.t_end`` included).

    Raises
    ------
    ConfigError
        A config :func:`rotcyl.simulate` refuses.
    RuntimeError
        The solver failed.
    """
    run = api.simulate(config)
    cycle = run_cycle(run)  # the page shows the cycle, not the summary's spectra
    return AppView(config=config, run=run, numbers=_numbers(run, cycle), notes=_notes(run, cycle))


def _config_text(view: AppView) -> str:
    from rotcyl.output.folder import config_toml

    return config_toml(view.config)


def _timeseries_text(view: AppView) -> str:
    from rotcyl.output.writers import timeseries_csv

    return timeseries_csv(view.run.result)


#: The files the page downloads: name -> its text from the view shown.
DOWNLOADS = {"config.toml": _config_text, "timeseries.csv": _timeseries_text}


def download_text(view: AppView, what: str) -> tuple[str, str]:
    """``(file name, text)`` of the run ``view`` shows: ``config.toml`` (the config that
    ran, its run length included: ``rotcyl simulate config.toml`` runs it again) or
    ``timeseries.csv`` (its columns, as ``rotcyl simulate`` writes them).

    Raises
    ------
    ConfigError
        An unknown ``what``.
    """
    if what not in DOWNLOADS:
        from rotcyl.errors import ConfigError

        raise ConfigError(f"what = {what!r} is invalid: allowed are {', '.join(DOWNLOADS)}")
    return what, DOWNLOADS[what](view)
