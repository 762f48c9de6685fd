"""The result of ``rotcyl modes`` as an object: :class:`ModesStudy` and its files.

:func:`rotcyl.studies.modes.modal.modes` computes the modal analysis at the configured speed and
the Campbell diagram over a speed range and returns a :class:`ModesStudy`; nothing is
written until :meth:`ModesStudy.write_into` (or ``save``) is called. The files are those of
``rotcyl modes``: ``modes.csv`` (one row per mode), ``modes.json``, ``campbell.csv``,
``critical_speeds.csv``, ``figures/mode_shapes.png`` and ``figures/campbell.png``.
"""

from __future__ import annotations

import cmath
import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.config.parameters import EngineConfig
from rotcyl.output.writers import write_json, write_text_atomic
from rotcyl.results import Saveable
from rotcyl.studies.modes.modal import CampbellDiagram, ModalAnalysis, _csv, modes_document

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

    from rotcyl.output.animation_plan import Animation

#: The springs in modes.csv's column order.
_SPRING_ORDER = ("output1_shaft", "output2_shaft", "rod")


def modes_table(analysis: ModalAnalysis, springs: tuple[str, ...]) -> list[list[object]]:
    """The rows of modes.csv, header first: one row per mode.

    Parameters
    ----------
    analysis : ModalAnalysis
        The modes at one speed.
    springs : tuple of str
        The finite springs (the deflection columns, in :data:`_SPRING_ORDER`).
    """
    coords = list(analysis.coordinates)
    ordered = [s for s in _SPRING_ORDER if s in springs]
    rows: list[list[object]] = [
        [
            "mode",
            "spring",
            "frequency_hz",
            "damped_frequency_hz",
            "damping_ratio",
            "stable",
            "band_min_hz",
            "band_max_hz",
            "frozen_mean_hz",
            *(f"shape_{c}" for c in coords),
            *(f"deflection_{s}" for s in ordered),
            "averaged_frequency_hz",
            "averaged_damped_frequency_hz",
            "averaged_damping_ratio",
            "averaged_stable",
            "floquet_multiplier_abs",
            "floquet_multiplier_phase_rad",
        ]
    ]
    for m in analysis.modes:
        rows.append(
            [
                m.number,
                m.spring,
                m.frequency_hz,
                m.damped_frequency_hz,
                m.damping_ratio,
                m.stable,
                m.band_hz[0],
                m.band_hz[1],
                m.frozen_mean_hz,
                *(m.shape[c] for c in coords),
                *(m.deflection_shape[s] for s in ordered),
                m.averaged_frequency_hz,
                m.averaged_damped_frequency_hz,
                m.averaged_damping_ratio,
                m.averaged_stable,
                abs(m.multiplier),
                cmath.phase(m.multiplier),
            ]
        )
    return rows


def campbell_table(diagram: CampbellDiagram) -> list[list[object]]:
    """The rows of campbell.csv, header first: one row per block speed."""
    head: list[object] = ["speed_rad_s", "speed_rpm"]
    head += [f"{s}_hz" for s in diagram.springs]
    head += [f"order{k}_hz" for k in diagram.orders]
    rows: list[list[object]] = [head]
    for w, f in zip(diagram.speeds, diagram.frequencies_hz, strict=True):
        rows.append(
            [
                float(w),
                float(w) * 60 / (2 * math.pi),
                *(float(v) for v in f),
                *(k * abs(float(w)) / (2 * math.pi) for k in diagram.orders),
            ]
        )
    return rows


def critical_table(diagram: CampbellDiagram) -> list[list[object]]:
    """The rows of critical_speeds.csv, header first: one row per critical speed."""
    rows: list[list[object]] = [
        ["campbell_curve", "spring", "order", "speed_rad_s", "speed_rpm", "frequency_hz"]
    ]
    for c in diagram.critical:
        rows.append([c.mode, c.spring, c.order, c.speed, c.rpm, c.frequency_hz])
    return rows


#: Unit of each modes.csv column that is not a mode shape entry.
_UNITS = {
    "mode": "-",
    "spring": "-",
    "frequency_hz": "Hz",
    "damped_frequency_hz": "Hz",
    "damping_ratio": "-",
    "stable": "-",
    "band_min_hz": "Hz",
    "band_max_hz": "Hz",
    "frozen_mean_hz": "Hz",
    "averaged_frequency_hz": "Hz",
    "averaged_damped_frequency_hz": "Hz",
    "averaged_damping_ratio": "-",
    "averaged_stable": "-",
    "floquet_multiplier_abs": "-",
    "floquet_multiplier_phase_rad": "rad",
}


def _unit(column: str) -> str:
    if column in _UNITS:
        return _UNITS[column]
    # shape_piston_x and deflection_rod are lengths, the others angles
    return "m" if column in ("shape_piston_x", "deflection_rod") else "rad"


@dataclass(frozen=True)
class ModesStudy(Saveable):
    """Natural frequencies, damping, mode shapes and Campbell diagram of one configuration.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration.
    analysis : ModalAnalysis
        The modes at ``initial.omega_block``.
    diagram : CampbellDiagram
        Natural frequencies over the speed range, engine orders and critical speeds.
    """

    config: EngineConfig
    analysis: ModalAnalysis
    diagram: CampbellDiagram

    @property
    def summary(self) -> dict[str, Any]:
        """The ``modes.json`` document."""
        return modes_document(self.analysis, self.diagram)

    @property
    def message(self) -> str:
        """The one-line report: speed, each mode's frequency and spring, critical speeds."""
        freqs = ", ".join(f"{m.frequency_hz:.4g} Hz ({m.spring})" for m in self.analysis.modes)
        return (
            f"modes at {self.analysis.speed:g} rad/s: {freqs}; "
            f"{len(self.diagram.critical)} critical speeds"
        )

    def to_pandas(self) -> pandas.DataFrame:
        """The modes.csv table, indexed by ``mode`` (1, 2, ...); units in ``attrs["units"]``."""
        import pandas as pd

        head, *rows = modes_table(self.analysis, self.diagram.springs)
        frame = pd.DataFrame(rows, columns=[str(h) for h in head]).set_index("mode")
        frame.attrs["units"] = {str(c): _unit(str(c)) for c in head}
        frame.attrs["speed_rad_s"] = self.analysis.speed
        return frame

    def plot(self) -> Figure:
        """The Campbell diagram (natural frequencies, engine orders, critical speeds)."""
        from rotcyl.studies.modes.figures import plot_campbell

        return plot_campbell(self.diagram)

    def animate(self, fps: int = 25, frames_per_period: int = 24) -> Animation:
        """Each mode shape oscillating through one period: an ``Animation`` (see
        :func:`rotcyl.animate`)."""
        from rotcyl.studies.modes.animation import modes_animation

        return modes_animation(self, fps=fps, frames_per_period=frames_per_period)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write the files of ``rotcyl modes`` into the existing ``folder``."""
        folder = Path(folder)
        write_text_atomic(
            folder / "modes.csv", _csv(modes_table(self.analysis, self.diagram.springs))
        )
        write_text_atomic(folder / "campbell.csv", _csv(campbell_table(self.diagram)))
        write_text_atomic(folder / "critical_speeds.csv", _csv(critical_table(self.diagram)))
        write_json(folder / "modes.json", self.summary)
        if not figures:
            return
        from rotcyl.output import plotting
        from rotcyl.studies.modes import figures as modes_figures

        plotting.save(
            modes_figures.plot_mode_shapes(self.analysis), folder / "figures" / "mode_shapes.png"
        )
        plotting.save(
            modes_figures.plot_campbell(self.diagram), folder / "figures" / "campbell.png"
        )
