"""The page's sliders: which config key each moves, its range and its display unit.

A slider shows a value in a display unit (mm, MPa, degrees, or the decade of a mass on a
log scale); :class:`Control` converts between the slider position, the value its number
entry shows and types (in the display unit, a mass in kg also on a log slider) and the SI
value of its config key. Only the sliders the user moved away from the base config's value become
overrides (:func:`overrides`), so an untouched slider never changes a config, not even by
rounding to its step or clipping to its range.

Pure: no Dash, no files.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass

from rotcyl.config.parameters import EngineConfig

#: Runs cover this many block revolutions at the initial speed [-] ...
REVOLUTIONS = 2.0
#: ... counted at no less than this speed, so a start from rest still runs (the shop-air
#: engine turns two revolutions in its first 0.45 s) and no run is longer than 0.838 s
#: (the page answers a slider within seconds); the paper preset's 20 rad/s is above it
#: [rad/s].
REFERENCE_SPEED = 15.0
#: Samples per revolution at that speed at least (a p-V loop drawn every degree) [-].
SAMPLES_PER_REVOLUTION = 360


@dataclass(frozen=True)
class Control:
    """One slider.

    Attributes
    ----------
    key : str
        Dotted config key it sets (``section.key``).
    label : str
        Text beside the slider.
    unit : str
        Display unit.
    low, high, step : float
        Slider range and step, in display units (in decades of the display value when
        ``log``).
    scale : float
        Display value = SI value * scale.
    log : bool
        The slider position is log10 of the display value.
    """

    key: str
    label: str
    unit: str
    low: float
    high: float
    step: float
    scale: float = 1.0
    log: bool = False

    @property
    def section(self) -> str:
        """The config section of :attr:`key`."""
        return self.key.split(".", 1)[0]

    @property
    def dom_id(self) -> str:
        """The slider's id in the page (``slider-section-key``)."""
        return "slider-" + self.key.replace(".", "-").replace("_", "-")

    def position(self, value: float) -> float:
        """Slider position of the SI ``value``, on the slider's steps and inside its range."""
        shown = value * self.scale
        raw = math.log10(shown) if self.log and shown > 0.0 else (self.low if self.log else shown)
        snapped = self.low + round((raw - self.low) / self.step) * self.step
        return round(min(max(snapped, self.low), self.high), 10)

    def value(self, position: float) -> float:
        """SI value at the slider ``position``."""
        shown = 10.0**position if self.log else position
        return shown / self.scale

    @property
    def entry_id(self) -> str:
        """The id of the number entry beside the slider (``slider-section-key-entry``)."""
        return self.dom_id + "-entry"

    def shown(self, position: float) -> float:
        """The display value at the slider ``position`` (what the entry shows)."""
        return 10.0**position if self.log else position

    def position_of(self, shown: float) -> float:
        """The slider position of a typed display value: not snapped to the steps (an entry
        is exact), clipped to the slider's range (a value <= 0 of a log slider: its low end)."""
        raw = math.log10(shown) if self.log and shown > 0.0 else (self.low if self.log else shown)
        return min(max(raw, self.low), self.high)

    def entry_text(self, position: float) -> float:
        """The display value at ``position``, rounded for the entry: 4 significant digits on
        a log slider, the step's decimals and two more on a linear one."""
        return self._rounded(self.shown(position))

    def entry_of(self, value: float) -> float:
        """The entry of the SI ``value`` itself (a base config's value, which the slider
        shows snapped to its steps): 0.25 kg, not the slider's 10^-0.6 = 0.2512 kg."""
        return self._rounded(value * self.scale)

    def _rounded(self, shown: float) -> float:
        if self.log:
            return float(f"{shown:.4g}")
        return round(shown, max(0, -math.floor(math.log10(self.step))) + 2)

    def marks(self) -> dict[float, str]:
        """Labels under the slider: its ends (and each decade of a log slider)."""
        if self.log:
            decades = range(math.ceil(self.low), math.floor(self.high) + 1)
            return {float(d): f"{10.0**d:g}" for d in decades}
        return {self.low: f"{self.low:g}", self.high: f"{self.high:g}"}


_DEG = 180.0 / math.pi

#: The sliders, top to bottom.
CONTROLS: tuple[Control, ...] = (
    Control("geometry.stroke", "stroke S", "mm", 20.0, 200.0, 1.0, scale=1e3),
    Control("geometry.bore", "bore", "mm", 10.0, 100.0, 1.0, scale=1e3),
    Control("geometry.piston_com_offset", "piston centre-of-mass offset", "mm", -50.0, 50.0, 1.0, scale=1e3),
    Control("mass.piston_mass", "piston unit mass", "kg", -2.0, 1.0, 0.05, log=True),
    Control("mass.block_inertia", "block inertia", "kg m^2", -4.0, 1.0, 0.05, log=True),
    Control("mass.output2_inertia", "output 2 inertia (flywheel)", "kg m^2", -4.0, 1.0, 0.05, log=True),
    Control("transmission.gear_ratio", "gear ratio i_g", "-", 0.1, 4.0, 0.05),
    Control("initial.omega_block", "initial block speed", "rad/s", 0.0, 300.0, 1.0),
    Control("load.output2_torque", "load on output 2", "N m", 0.0, 10.0, 0.1),
    Control("pneumatics.supply_pressure", "supply pressure (absolute)", "MPa", 0.15, 1.6, 0.01, scale=1e-6),
    Control("pneumatics.admission_end", "cut-off (admission end)", "deg", 30.0, 330.0, 5.0, scale=_DEG),
    Control("pneumatics.exhaust_start", "exhaust opens", "deg", 30.0, 355.0, 5.0, scale=_DEG),
)


def _get(config: EngineConfig, key: str) -> float | None:
    section, name = key.split(".", 1)
    part = getattr(config, section)
    return None if part is None else float(getattr(part, name))


def positions(config: EngineConfig) -> dict[str, float | None]:
    """Each slider's position for ``config`` (None: the config has no such section)."""
    found: dict[str, float | None] = {}
    for control in CONTROLS:
        value = _get(config, control.key)
        found[control.key] = None if value is None else control.position(value)
    return found


def entries(config: EngineConfig) -> dict[str, float | None]:
    """Each entry's value for ``config``: its own value in the display unit (None: the
    config has no such section)."""
    found: dict[str, float | None] = {}
    for control in CONTROLS:
        value = _get(config, control.key)
        found[control.key] = None if value is None else control.entry_of(value)
    return found


def overrides(config: EngineConfig, moved: Mapping[str, float | None]) -> dict[str, float]:
    """``{key: SI value}`` of the sliders whose position differs from ``config``'s.

    Parameters
    ----------
    config : EngineConfig
        The base config the sliders started from.
    moved : mapping
        Slider positions by config key; None or a key of a missing section is left out.
    """
    base = positions(config)
    changed: dict[str, float] = {}
    for control in CONTROLS:
        here = moved.get(control.key)
        if here is None or base[control.key] is None:
            continue
        if abs(float(here) - float(base[control.key])) > 1e-9 * control.step:
            changed[control.key] = control.value(float(here))
    return changed


def run_length(omega_block: float) -> float:
    """Simulated time of the page's run [s].

    :data:`REVOLUTIONS` revolutions at the initial block speed ``omega_block`` [rad/s],
    counted at :data:`REFERENCE_SPEED` at least.
    """
    return REVOLUTIONS * 2.0 * math.pi / max(abs(omega_block), REFERENCE_SPEED)


def run_config(config: EngineConfig, moved: Mapping[str, float]) -> EngineConfig:
    """The config the page runs: ``config`` with the ``moved`` values, the run length
    (:func:`run_length`) and a sampling interval of at most 1/:data:`SAMPLES_PER_REVOLUTION`
    of a revolution at the initial speed (the config's own ``simulation.output_dt`` if it
    is finer; sampling reads the solver's dense output and changes no step).

    Raises
    ------
    ConfigError
        A value or a combination the config refuses (one line, naming the key).
    """
    changed = config.with_values(dict(moved)) if moved else config
    t_end = run_length(changed.initial.omega_block)
    dt = min(changed.simulation.output_dt, t_end / (REVOLUTIONS * SAMPLES_PER_REVOLUTION))
    return changed.with_values({"simulation.t_end": t_end, "simulation.output_dt": dt})


def in_slider_units(message: str) -> str:
    """A config message in the units of the page's sliders: the valve angles in degrees.

    ``pneumatics.admission_end = 3.49066 ...`` becomes ``pneumatics.admission_end = 200
    deg ...`` and a window ``[2.96706, 6.10865] rad = [170, 350] deg`` becomes
    ``[170, 350] deg``; other text is kept.
    """
    import re

    message = re.sub(r"\[[^\]]*\] rad = (\[[^\]]*\] deg)", r"\1", message)
    for control in CONTROLS:
        if control.unit != "deg":
            continue
        message = re.sub(
            rf"\b{re.escape(control.key)} = (-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?)(?![\d.eE]| deg)",
            lambda m, c=control: f"{c.key} = {float(m[1]) * c.scale:.4g} deg",
            message,
        )
    return message
