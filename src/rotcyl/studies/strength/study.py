"""``rotcyl strength``: every part over one steady revolution, and which fails first.

Three steps: the revolution at the operating point (:mod:`.revolution`: the reaction
columns of a steady cycle, or of the block held at constant speed), each part's loads and
stresses over it (:mod:`.stresses`, :mod:`.checks`), and the report (:class:`StrengthReport`:
a row per part with its load, stress, safety factors and life; the weakest part and its
margin; the stress histories over the angle).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rotcyl.arrays import FloatArray
from rotcyl.config.parts import PartMasses, Parts, part_masses
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.results import Saveable
from rotcyl.studies.strength import checks
from rotcyl.studies.strength.checks import PartCheck
from rotcyl.studies.strength.fatigue import CRITERIA
from rotcyl.studies.strength.revolution import Revolution, operating_revolution

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure


@dataclass(frozen=True)
class StrengthReport(Saveable):
    """The parts checked over one revolution: the result of :func:`strength`.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration (with its ``[parts]``).
    revolution : Revolution
        The revolution and its loads (speed [rad/s], supply pressure [Pa], source).
    checks : tuple of PartCheck
        One row per part checked.
    histories : dict of str to ndarray
        Loads and stresses over the revolution (``stress_history.csv``), SI units.
    masses : PartMasses or None
        The parts' masses, where the rod, pistons and stones are given [kg, kg m^2].
    wall_time : float
        Wall time of the study [s].
    """

    config: EngineConfig = field(repr=False)
    revolution: Revolution = field(repr=False)
    checks: tuple[PartCheck, ...]
    histories: dict[str, FloatArray] = field(repr=False)
    masses: PartMasses | None = None
    wall_time: float = 0.0

    @property
    def speed(self) -> float:
        """Block speed of the revolution [rad/s]."""
        return self.revolution.speed

    @property
    def weakest(self) -> PartCheck | None:
        """The row of the smallest safety factor (None when no row has one)."""
        rated = [c for c in self.checks if c.safety_factor is not None]
        return min(rated, key=lambda c: c.safety_factor or math.inf) if rated else None

    @property
    def margin(self) -> float | None:
        """The weakest part's safety factor [-]."""
        weakest = self.weakest
        return None if weakest is None else weakest.safety_factor

    @property
    def shortest_life(self) -> PartCheck | None:
        """The rolling bearing of the shortest life (None without one)."""
        rolling = [c for c in self.checks if c.life_hours is not None]
        return min(rolling, key=lambda c: c.life_hours or math.inf) if rolling else None

    def part(self, name: str) -> PartCheck:
        """The row of part ``name`` (KeyError naming the parts checked)."""
        for c in self.checks:
            if c.part == name:
                return c
        raise KeyError(f"no part {name!r}: checked are {', '.join(c.part for c in self.checks)}")

    @property
    def message(self) -> str:
        """The one line ``rotcyl strength`` prints."""
        rev = self.revolution
        where = f"{rev.speed:.4g} rad/s"
        if rev.supply_pressure is not None:
            where += f", {rev.supply_pressure / 1e5:.3g} bar abs"
        text = f"strength at {where} ({rev.source.replace('_', ' ')}): "
        weakest = self.weakest
        if weakest is None:
            text += "no part has a safety factor"
        else:
            text += (
                f"weakest {weakest.part} ({weakest.limited_by}), safety factor "
                f"{weakest.safety_factor:.3g}"
            )
        life = self.shortest_life
        if life is not None:
            text += f"; shortest bearing life {life.life_hours:.3g} h ({life.part})"
        return text

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        from rotcyl.studies.strength.files import strength_summary

        return strength_summary(self)

    def to_pandas(self) -> pandas.DataFrame:
        """``strength.csv`` as a DataFrame indexed by ``part``; units in ``attrs["units"]``."""
        from rotcyl.studies.strength.files import strength_frame

        return strength_frame(self)

    def plot(self) -> Figure:
        """The figure ``figures/stress_histories.png``."""
        from rotcyl.studies.strength.figures import plot_stress_histories

        return plot_stress_histories(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``strength.csv``, ``stress_history.csv``, ``summary.json`` and the figure."""
        from rotcyl.studies.strength.files import write_strength

        write_strength(self, Path(folder), figures)


def _masses(config: EngineConfig, parts: Parts) -> PartMasses | None:
    if all(parts.has(g) for g in ("rod", "piston", "stone")):
        return part_masses(parts, config.geometry.bore)
    return None


def evaluate(
    revolution: Revolution, started: float | None = None, config: EngineConfig | None = None
) -> StrengthReport:
    """Check every part of ``revolution.config.parts`` over the revolution.

    ``config`` is the configuration the report keeps (default the revolution's own, which
    is the drive's constant supply: a ``[tank]`` left out).

    Raises
    ------
    ConfigError
        Without ``[parts]``, with no part to check, a part whose check needs another part's
        keys, or a material without the fatigue strength its check needs.
    """
    kept = config if config is not None else revolution.config
    config = revolution.config
    parts = require_parts(config)
    masses = _masses(config, parts)
    rows: list[PartCheck] = []
    histories: dict[str, FloatArray] = {"phi_rad": revolution.phi}
    if parts.has("rod"):
        if masses is None:
            missing = next(g for g in ("piston", "stone") if not parts.has(g))
            key = {"piston": "piston_length", "stone": "stone_length"}[missing]
            raise ConfigError(
                f"missing key parts.{key}: the rod's check needs the pistons and stones in "
                "[parts] (the masses along the rod and its free length)"
            )
        if config.geometry.piston_com_offset != 0.0:
            raise ConfigError(
                f"geometry.piston_com_offset = {config.geometry.piston_com_offset} is invalid "
                "with the rod in [parts]: allowed is 0 (the parts are symmetric about the rod stone)"
            )
        _add(rows, histories, checks.check_rod(revolution, parts, masses))
        if parts.piston_guide == "pistons":
            _add(rows, histories, checks.check_pistons(revolution, parts, masses))
    if parts.has("pin"):
        _add(rows, histories, checks.check_pins(revolution, parts))
    if parts.has("crank"):
        if not parts.has("pin"):
            raise ConfigError(
                "missing key parts.pin_overhang: the crank's check needs the pins "
                "(parts.pin_diameter, parts.pin_overhang: where their loads act)"
            )
        _add(rows, histories, checks.check_crank(revolution, parts))
    if parts.has("stone"):
        _add(rows, histories, checks.check_stones(revolution, parts))
    _add(rows, histories, checks.check_bearings(revolution, parts))
    if not rows:
        raise ConfigError(
            "[parts] has no part to check: allowed is at least one of the rod, the pins, the "
            "crank, the stones or a bearing (parts.block_bearing, parts.crank_bearing)"
        )
    wall = 0.0 if started is None else time.perf_counter() - started
    return StrengthReport(kept, revolution, tuple(rows), histories, masses, wall)


def _add(rows: list[PartCheck], histories: dict[str, FloatArray], got: Any) -> None:
    new_rows, new_hist = got
    rows.extend(new_rows)
    histories.update(new_hist)


def require_parts(config: EngineConfig) -> Parts:
    """``config.parts``, or a ConfigError that the strength study needs it."""
    if config.parts is None:
        raise ConfigError(
            "strength() needs a [parts] section: allowed is a config with the parts' "
            "dimensions and materials (see docs/strength.md)"
        )
    return config.parts


def with_criterion(config: EngineConfig, criterion: str | None) -> EngineConfig:
    """``config`` with ``parts.criterion`` set to ``criterion`` (None: as it is)."""
    require_parts(config)
    if criterion is None:
        return config
    if criterion not in CRITERIA:
        raise ConfigError(
            f"criterion = {criterion!r} is invalid: allowed are {', '.join(CRITERIA)}"
        )
    return config.with_values({"parts.criterion": criterion})


def strength(
    config: EngineConfig, speed: float | None = None, *, criterion: str | None = None
) -> StrengthReport:
    """Every part of ``[parts]`` checked over one steady revolution.

    Parameters
    ----------
    config : EngineConfig
        With ``[parts]``; ``simulation.model = "rigid"``.
    speed : float, optional
        Block speed [rad/s]; default the operating point (the running speed under the
        load with ``[pneumatics]``, else ``initial.omega_block``).
    criterion : {"goodman", "gerber", "soderberg"}, optional
        The fatigue criterion (default ``parts.criterion``).

    Returns
    -------
    StrengthReport
    """
    started = time.perf_counter()
    config = with_criterion(config, criterion)
    require_parts(config)
    return evaluate(operating_revolution(config, speed), started, config)
