"""A measured indicator record against the simulated p-V loop at the same speed and supply.

The measured record (:mod:`rotcyl.studies.pv_compare.indicator_file`) is one chamber's pressure
against its angle from that cylinder's TDC, or against its volume, over one cycle
(one block revolution). The simulated loop is the same chamber's over one revolution:

* with ``speed`` given, the cyclic steady state at that prescribed block speed
  (:func:`rotcyl.coupled.cycle.steady_cycle`, the supply held at its set point);
* without it, a free run of the config (its load, its supply, its tank) to
  ``simulation.t_end``, and its last revolution, sampled densely.

Indicated work of one cycle, both from the same definition W = ∮ (p - p_a) dV
(= ∮ p dV on a closed loop): the measured one by the trapezoidal rule along the record,
closed from its last sample back to its first (divided by the revolutions it spans);
the simulated one from the run's own integral (column ``work_indicated<i>``). A record
without a volume column gets its volume from the angle and the config's geometry,
V(θ) = V_dead + 2 r A (1 - cos θ). With an angle column the pressures are compared
point by point: the simulated pressure is interpolated (periodic in θ) at the measured
angles, giving the RMS, largest and mean error.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.valve import TDC_ANGLES
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Saveable
from rotcyl.studies.pv_compare.indicator_file import IndicatorRecord, read_indicator

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

TWO_PI = 2.0 * math.pi

#: Columns of ``pv_measured.csv`` (the record, in SI, with the simulated pressure beside it).
MEASURED_COLUMNS = {
    "angle_rad": "rad",
    "volume_m3": "m^3",
    "p_measured_pa": "Pa",
    "p_simulated_pa": "Pa",
}
#: Columns of ``pv_simulated.csv`` (the simulated revolution of the chamber).
SIMULATED_COLUMNS = {"angle_rad": "rad", "volume_m3": "m^3", "pressure_pa": "Pa"}


def loop_work(volume: FloatArray, pressure: FloatArray) -> float:
    """∮ p dV along the samples, closed from the last back to the first [J] (trapezoids)."""
    v = np.append(volume, volume[0])
    p = np.append(pressure, pressure[0])
    return float(np.sum(0.5 * (p[1:] + p[:-1]) * np.diff(v)))


@dataclass(frozen=True)
class PVComparison(Saveable):
    """A measured p-V loop beside the simulated one: the result of ``rotcyl pv-compare``.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration.
    measured : IndicatorRecord
        The record as read (SI).
    chamber : int
        The chamber it belongs to (1 or 2).
    speed : float
        Block speed of the simulated revolution [rad/s].
    source : str
        ``"steady_cycle"`` (prescribed speed) or ``"free_run"``.
    measured_volume : ndarray
        The record's volume, or the one its angles give [m^3].
    sim_angle, sim_volume, sim_pressure : ndarray
        The simulated revolution: angle from the chamber's TDC in [0, 2π) [rad], volume
        [m^3], absolute pressure [Pa].
    work_measured, work_simulated : float
        Indicated work of one cycle [J].
    p_simulated_at_measured : ndarray or None
        The simulated pressure at the measured angles [Pa] (None without angles).
    """

    config: EngineConfig = field(repr=False)
    measured: IndicatorRecord = field(repr=False)
    chamber: int
    speed: float
    source: str
    measured_volume: FloatArray = field(repr=False)
    sim_angle: FloatArray = field(repr=False)
    sim_volume: FloatArray = field(repr=False)
    sim_pressure: FloatArray = field(repr=False)
    work_measured: float
    work_simulated: float
    p_simulated_at_measured: FloatArray | None = field(repr=False, default=None)

    @property
    def metrics(self) -> dict[str, float | None]:
        """Error metrics: work error, and with angles the pressure errors [Pa] and [-]."""
        p_meas = self.measured.pressure
        out: dict[str, float | None] = {
            "work_error": self.work_simulated - self.work_measured,
            "work_error_relative": (self.work_simulated - self.work_measured)
            / abs(self.work_measured)
            if self.work_measured != 0.0
            else None,
            "peak_pressure_measured": float(np.max(p_meas)),
            "peak_pressure_simulated": float(np.max(self.sim_pressure)),
            "pressure_rms_error": None,
            "pressure_max_error": None,
            "pressure_mean_error": None,
            "pressure_rms_error_relative": None,
        }
        sim = self.p_simulated_at_measured
        if sim is not None:
            err = sim - p_meas
            span = float(np.max(p_meas) - np.min(p_meas))
            out.update(
                pressure_rms_error=float(np.sqrt(np.mean(err**2))),
                pressure_max_error=float(np.max(np.abs(err))),
                pressure_mean_error=float(np.mean(err)),
                pressure_rms_error_relative=float(np.sqrt(np.mean(err**2)) / span)
                if span > 0.0
                else None,
            )
        return out

    @property
    def message(self) -> str:
        """The one line ``rotcyl pv-compare`` prints."""
        m = self.metrics
        rel = m["work_error_relative"]
        text = (
            f"pv-compare, chamber {self.chamber} at {self.speed * 30.0 / math.pi:.1f} rpm: "
            f"indicated work measured {self.work_measured:.4g} J, simulated "
            f"{self.work_simulated:.4g} J" + (f" ({100.0 * rel:+.1f} %)" if rel is not None else "")
        )
        if m["pressure_rms_error"] is not None:
            text += (
                f"; pressure RMS error {m['pressure_rms_error'] / 1e5:.3g} bar"
                f" ({100.0 * (m['pressure_rms_error_relative'] or 0.0):.1f} % of the measured range)"
            )
        return text

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        pn = self.config.require_pneumatics("pv_compare()")
        return {
            "measured_file": self.measured.path,
            "rows": self.measured.rows,
            "chamber": self.chamber,
            "speed_rad_s": self.speed,
            "speed_rpm": self.speed * 30.0 / math.pi,
            "simulated_from": self.source,
            "supply_pressure": pn.supply_pressure,
            "ambient_pressure": pn.ambient_pressure,
            "indicated_work_measured": self.work_measured,
            "indicated_work_simulated": self.work_simulated,
            **self.metrics,
            "message": self.message,
        }

    def _measured_table(self) -> dict[str, FloatArray]:
        rec = self.measured
        nan = np.full(rec.rows, np.nan)
        return {
            "angle_rad": rec.angle if rec.angle is not None else nan,
            "volume_m3": self.measured_volume,
            "p_measured_pa": rec.pressure,
            "p_simulated_pa": self.p_simulated_at_measured
            if self.p_simulated_at_measured is not None
            else nan,
        }

    def to_pandas(self) -> pandas.DataFrame:
        """The measured record (``pv_measured.csv``) as a DataFrame; units in ``attrs``."""
        import pandas as pd

        frame = pd.DataFrame(self._measured_table())
        frame.attrs["units"] = dict(MEASURED_COLUMNS)
        return frame

    def plot(self) -> Figure:
        """The figure ``figures/pv_compare.png``: the two p-V loops (and p against angle)."""
        from rotcyl.studies.pv_compare.figures import plot_pv_compare

        rec = self.measured
        return plot_pv_compare(
            self.measured_volume,
            rec.pressure,
            rec.angle,
            self.sim_angle,
            self.sim_volume,
            self.sim_pressure,
            self.chamber,
            self.speed,
        )

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``pv_measured.csv``, ``pv_simulated.csv``, ``summary.json`` and
        ``figures/pv_compare.png`` into the existing ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / "pv_measured.csv", _csv(self._measured_table()))
        simulated = {
            "angle_rad": self.sim_angle,
            "volume_m3": self.sim_volume,
            "pressure_pa": self.sim_pressure,
        }
        write_text_atomic(folder / "pv_simulated.csv", _csv(simulated))
        write_json(folder / "summary.json", self.summary)
        if figures:
            from rotcyl.output import plotting

            plotting.save(self.plot(), folder / "figures" / "pv_compare.png")


def _csv(table: dict[str, FloatArray]) -> str:
    rows = [",".join(table)]
    for values in zip(*table.values(), strict=True):
        rows.append(",".join("" if not np.isfinite(v) else f"{v:.17g}" for v in values))
    return "\n".join(rows) + "\n"


def simulated_revolution(
    config: EngineConfig,
    speed: float | None,
    chamber: int,
    *,
    tol: float = 1e-4,
    samples: int = 720,
) -> tuple[float, str, FloatArray, FloatArray, FloatArray, float]:
    """(speed, source, angle, volume, pressure, indicated work) of one simulated revolution.

    With ``speed``, the steady cycle at that speed to the relative change ``tol`` between
    revolutions, sampled ``samples`` times; without, the free run's last revolution.
    """
    from rotcyl.coupled.cycle import steady_cycle
    from rotcyl.coupled.run import simulate_pneumatic

    i = chamber
    if speed is not None:
        sc = steady_cycle(config, speed, tol=tol, samples_per_cycle=samples)
        run, source = sc.result, "steady_cycle"
    else:
        dense = simulate_pneumatic(config).last_revolution_result()
        if dense is None:
            raise ConfigError(
                "pv_compare(): the free run holds no full revolution (it stalled or is too "
                "short); allowed is a longer simulation.t_end, or a prescribed speed"
            )
        run, source = dense, "free_run"
        t = run.t
        speed = TWO_PI / float(t[-1] - t[1])
        run = dataclasses.replace(run, t=t[1:], columns={k: v[1:] for k, v in run.columns.items()})
    phi = run["phi_block"]
    angle = np.mod(phi - TDC_ANGLES[i - 1], TWO_PI)
    work = float(run[f"work_indicated{i}"][-1] - run[f"work_indicated{i}"][0])
    # one revolution: drop the last sample (it repeats the first angle)
    return float(speed), source, angle[:-1], run[f"V{i}"][:-1], run[f"p{i}"][:-1], work


def pressure_at_angles(angle: FloatArray, pressure: FloatArray, at: FloatArray) -> FloatArray:
    """The simulated pressure of a revolution (``angle`` in [0, 2π)) at the angles ``at``
    [rad] (any range): linear interpolation, periodic in the angle [Pa]."""
    order = np.argsort(angle)
    return np.interp(np.mod(at, TWO_PI), angle[order], pressure[order], period=TWO_PI)


def pv_compare(
    config: EngineConfig,
    measured: str | Path,
    *,
    speed: float | None = None,
    chamber: int = 1,
) -> PVComparison:
    """Compare a measured indicator record with the simulated p-V loop (module docstring).

    Parameters
    ----------
    config : EngineConfig
        With ``[pneumatics]``: the engine and its supply (and any air-path losses).
    measured : str or Path
        CSV file of (angle or volume, pressure) of one chamber over one cycle.
    speed : float, optional
        Block speed of the measurement [rad/s], > 0: simulated at that prescribed
        speed. Default: a free run of the config, its last revolution.
    chamber : {1, 2}
        The chamber the record belongs to (its angle counts from that cylinder's TDC).

    Returns
    -------
    PVComparison

    Raises
    ------
    ConfigError
        Without ``[pneumatics]``, a bad ``speed`` or ``chamber``, or a file the reader
        refuses (one line).
    """
    pn = config.require_pneumatics("pv_compare()")
    if isinstance(chamber, bool) or chamber not in (1, 2):
        raise ConfigError(f"chamber = {chamber!r} is invalid: allowed are 1 and 2")
    if speed is not None and not (
        isinstance(speed, (int, float)) and math.isfinite(speed) and speed > 0.0
    ):
        raise ConfigError(f"speed = {speed!r} is invalid: allowed is a block speed > 0 [rad/s]")
    record = read_indicator(measured, pn.ambient_pressure)
    geometry = ChamberGeometry(config.geometry.bore, config.geometry.crank_radius, pn.dead_volume)
    if record.volume is not None:
        volume = record.volume
    else:
        assert record.angle is not None
        volume = geometry.volumes(np.asarray(record.angle, dtype=float))[0][0]
    revolutions = 1.0
    if record.angle is not None:
        revolutions = max(1.0, round(float(np.ptp(record.angle)) / TWO_PI))
    work_measured = loop_work(volume, record.pressure - pn.ambient_pressure) / revolutions
    omega, source, angle, v_sim, p_sim, work_sim = simulated_revolution(
        config if speed is None else config.constant_supply(), speed, chamber
    )
    at_measured = None
    if record.angle is not None:
        at_measured = pressure_at_angles(angle, p_sim, np.asarray(record.angle, dtype=float))
    return PVComparison(
        config=config,
        measured=record,
        chamber=chamber,
        speed=omega,
        source=source,
        measured_volume=np.asarray(volume, dtype=float),
        sim_angle=angle,
        sim_volume=v_sim,
        sim_pressure=p_sim,
        work_measured=work_measured,
        work_simulated=work_sim,
        p_simulated_at_measured=at_measured,
    )
