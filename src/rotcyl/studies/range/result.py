"""The result of a range run (:class:`RangeResult`) and its files.

A saved range (``RangeResult.write_into``, ``rotcyl range --out DIR``) holds
``summary.json``, ``range.csv`` (the series; units: :func:`series_units`), for the full
method also the whole ``timeseries.csv``, and ``figures/range.png``
(:mod:`rotcyl.studies.range.figures`).
"""

from __future__ import annotations

import csv
import io
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.columns import file_column_info
from rotcyl.config.sections import EngineConfig
from rotcyl.output import writers
from rotcyl.results import Saveable, SimulationResult

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

#: How a range run can end (``RangeResult.stop``).
STOPS = {
    "pressure": "the tank fell to tank.minimum_pressure",
    "speed": "the speed left the tolerance band around the profile",
    "stall": "the engine stalled",
    "profile_end": "the profile ended (the tank held all of it)",
    "max_time": "max_time was reached (the tank still held the profile)",
}


@dataclass(frozen=True)
class RangeResult(Saveable):
    """How far the vehicle follows its speed profile on the tank.

    Attributes
    ----------
    method : {"averaged", "full"}
        The method that ran: the cycle-averaged engine (mean-value model) or every
        revolution resolved.
    method_reason : str
        Why that method (when the averaged one holds, and why it did not).
    distance : float
        Distance covered until the run stopped [m].
    run_time : float
        Time until it stopped [s].
    stop : str
        What stopped it: ``"pressure"``, ``"speed"``, ``"stall"``, ``"profile_end"`` or
        ``"max_time"`` (:data:`STOPS`).
    traction_work : float
        Work of the traction force on the vehicle, int F_t v dt [J] (what the wheels
        received).
    initial_exergy, final_exergy : float
        Closed-system exergy of the tank's air at the start and at the stop [J].
    air_used : float
        Air drawn from the tank [kg].
    initial_mass : float
        Air in the tank at the start [kg].
    tank_mass_residual, tank_energy_residual : float
        The tank's mass balance (m0 - m - air drawn) / m0 and first law
        (U - U0 + int h mdot dt - Q) / int h mdot dt [-].
    series : dict of str to ndarray
        The time series of ``range.csv`` (:data:`SERIES_UNITS`).
    config : EngineConfig
        The run's config (with its profile and controller).
    tolerance : float
        Speed band [m/s].
    details : dict
        Method facts for ``summary.json`` (table, tuned controller, solver).
    result : SimulationResult or None
        The full coupled run (``method="full"`` only).
    wall_time : float
        Computing time [s].
    """

    method: str
    method_reason: str
    distance: float
    run_time: float
    stop: str
    traction_work: float
    initial_exergy: float
    final_exergy: float
    air_used: float
    initial_mass: float
    tank_mass_residual: float
    tank_energy_residual: float
    series: dict[str, FloatArray] = field(repr=False)
    config: EngineConfig = field(repr=False)
    tolerance: float = float("nan")
    details: dict[str, Any] = field(default_factory=dict, repr=False)
    result: SimulationResult | None = field(default=None, repr=False)
    wall_time: float = float("nan")

    # ------------------------------------------------------------------ derived figures

    @property
    def exergy_share(self) -> float:
        """Traction work over the full tank's exergy [-]: the share delivered to the wheels."""
        return self.traction_work / self.initial_exergy

    @property
    def exergy_used(self) -> float:
        """Exergy the tank gave up until the stop [J]."""
        return self.initial_exergy - self.final_exergy

    @property
    def exergy_per_km(self) -> float:
        """Tank exergy spent per kilometre [J/km] (inf for no distance)."""
        return self.exergy_used / (self.distance / 1e3) if self.distance > 0 else math.inf

    @property
    def traction_energy_per_km(self) -> float:
        """Traction work per kilometre [J/km] (inf for no distance)."""
        return self.traction_work / (self.distance / 1e3) if self.distance > 0 else math.inf

    @property
    def air_per_km(self) -> float:
        """Air drawn per kilometre [kg/km] (inf for no distance)."""
        return self.air_used / (self.distance / 1e3) if self.distance > 0 else math.inf

    @property
    def mean_speed(self) -> float:
        """Distance over run time [m/s]."""
        return self.distance / self.run_time if self.run_time > 0 else 0.0

    # ------------------------------------------------------------------ the views

    @property
    def message(self) -> str:
        """The one line ``rotcyl range`` prints."""
        return (
            f"range ({self.method}): {self.distance / 1e3:.4g} km in {self.run_time:.4g} s "
            f"(mean {self.mean_speed * 3.6:.3g} km/h) until {STOPS[self.stop]}; "
            f"{self.exergy_per_km / 1e3:.4g} kJ of tank exergy per km, "
            f"{100.0 * self.exergy_share:.3g} % of the tank's exergy "
            f"({self.initial_exergy / 1e3:.4g} kJ) reached the wheels"
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return {
            "rotcyl_version": writers.version(),
            "method": self.method,
            "method_reason": self.method_reason,
            "distance_m": self.distance,
            "run_time_s": self.run_time,
            "mean_speed_m_s": self.mean_speed,
            "stop": self.stop,
            "stop_reason": STOPS[self.stop],
            "tolerance_m_s": self.tolerance,
            "traction_work_J": self.traction_work,
            "initial_exergy_J": self.initial_exergy,
            "final_exergy_J": self.final_exergy,
            "exergy_used_J": self.exergy_used,
            "exergy_share_to_wheels": self.exergy_share,
            "exergy_per_km_J": _finite(self.exergy_per_km),
            "traction_energy_per_km_J": _finite(self.traction_energy_per_km),
            "air_used_kg": self.air_used,
            "air_per_km_kg": _finite(self.air_per_km),
            "initial_tank_mass_kg": self.initial_mass,
            "tank_mass_residual": self.tank_mass_residual,
            "tank_energy_residual": self.tank_energy_residual,
            "wall_time_s": self.wall_time,
            "message": self.message,
            "details": self.details,
            "parameters": self.config.to_dict(),
        }

    def to_pandas(self) -> pandas.DataFrame:
        """``range.csv`` as a DataFrame indexed by ``t`` [s]; units in ``attrs["units"]``."""
        import pandas as pd

        data = {k: np.asarray(v, dtype=float) for k, v in self.series.items() if k != "t"}
        frame = pd.DataFrame(data, index=pd.Index(np.asarray(self.series["t"]), name="t"))
        frame.attrs["units"] = series_units(self.series)
        frame.attrs["method"] = self.method
        return frame

    def plot(self) -> Figure:
        """The range figure (``figures/range.png``): speed and set point, tank, distance."""
        from rotcyl.studies.range.figures import plot_range

        return plot_range(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``range.csv``, ``summary.json``, the full run's ``timeseries.csv`` and the figure."""
        folder = Path(folder)
        writers.write_text_atomic(folder / "range.csv", range_csv(self.series))
        if self.result is not None:
            writers.write_timeseries(folder / "timeseries.csv", self.result)
        if figures:
            from rotcyl.output import plotting

            plotting.save(self.plot(), folder / "figures" / "range.png")
        writers.write_json(folder / "summary.json", self.summary)


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def series_units(series: dict[str, FloatArray]) -> dict[str, str]:
    """The unit of each column of a range series."""
    out = {}
    for name in series:
        info = file_column_info("range.csv", name)
        out[name] = info.unit if info is not None else ""
    return out


def range_csv(series: dict[str, FloatArray]) -> str:
    """The ``range.csv`` text: a header row, then one row per sample."""
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\n")
    writer.writerow(list(series))
    data = np.column_stack([np.asarray(v, dtype=float) for v in series.values()])
    for row in data:
        writer.writerow([repr(float(v)) for v in row])
    return buf.getvalue()
