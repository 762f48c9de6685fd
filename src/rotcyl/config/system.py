"""The engine in a system: ``[load]`` laws, ``[vehicle]`` and ``[control]`` sections.

``[load]`` keeps its three constant torques and gains optional laws on one output shaft
(``load.law_output``): a torque-speed polynomial or table, a time series from a CSV file,
a generator. ``[vehicle]`` puts the engine's output 2 on the road, and ``[control]`` holds
a speed profile with a PI controller on an actuator of the drive. Each is a frozen
pydantic model like every section (:mod:`rotcyl.config_sections`); the physics that uses
them is :mod:`rotcyl.loads.system` (docs/system.md has every key, unit and equation).

The checks across sections (a vehicle speed needs a ``[vehicle]``, an air actuator a
``[pneumatics]``, actuator limits inside what the drive allows) are
:func:`check_system`, which :class:`rotcyl.config_sections.EngineConfig` calls.
A file key (``load.load_file``, ``control.profile_file``) is read when the config is
validated (:mod:`rotcyl.series_file`); a relative path in a config file is taken from the
folder of that file (:func:`resolve_files`).
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

from pydantic import Field, field_validator

from rotcyl.config.control import Section, finite_number, pair_table
from rotcyl.config.text import quote
from rotcyl.errors import ConfigError
from rotcyl.series_file import read_series

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.config.sections import EngineConfig

#: The sections of this module a config may leave out entirely.
SYSTEM_SECTIONS = ("vehicle", "control")
#: ``[load]`` keys of the laws (besides the constant torques).
LAW_KEYS = (
    "torque_speed",
    "torque_speed_table",
    "load_file",
    "generator_constant",
)


class Load(Section):
    """Loads on the shafts: constant torques and, optionally, laws on one output.

    Every torque resists forward (+phi) rotation of its shaft, as ``output*_torque``
    does, and the laws on ``law_output`` add up.

    Attributes
    ----------
    output1_torque, output2_torque : float
        Constant torque resisting output 1 / 2 [N m].
    block_drive_torque : float
        Constant torque driving the block in +phi [N m].
    law_output : int
        The output shaft (1 or 2) the laws below act on, on its own speed.
    torque_speed : tuple of float or None
        Polynomial coefficients (a, b, c) of T = a + b w + c w^2 on that output's speed
        w [N m, N m s/rad, N m s^2/rad^2]; one to three numbers (the rest 0).
    torque_speed_table : tuple of (float, float) or None
        Rows (w [rad/s], T [N m]) with strictly increasing w, interpolated linearly.
    torque_speed_extrapolate : bool
        Beyond the table, continue its end segments; false: a speed outside the table is an
        error.
    load_file : str or None
        A CSV of time and torque (units in the header, :mod:`rotcyl.series_file`),
        interpolated linearly in time; it must cover the run.
    generator_constant : float
        k of a generator T = k w [N m s/rad] (0: none).
    generator_efficiency : float
        Electrical over mechanical power of the generator [-].
    """

    output1_torque: float
    output2_torque: float
    block_drive_torque: float
    law_output: Literal[1, 2] = 2
    torque_speed: tuple[float, ...] | None = None
    torque_speed_table: tuple[tuple[float, float], ...] | None = None
    torque_speed_extrapolate: bool = False
    load_file: str | None = None
    generator_constant: float = Field(default=0.0, ge=0.0, le=1.0e6)
    generator_efficiency: float = Field(default=1.0, gt=0.0, le=1.0)

    @field_validator("torque_speed", mode="before")
    @classmethod
    def _polynomial(cls, value: Any) -> Any:
        if value is None:
            return value
        if (
            not isinstance(value, list | tuple)
            or not 1 <= len(value) <= 3
            or not all(finite_number(v) for v in value)
        ):
            raise ValueError(
                f"load.torque_speed = {quote(value)} is invalid: allowed is a list of 1 to 3 "
                "finite numbers [a, b, c] of T = a + b w + c w^2 [N m, N m s/rad, N m s^2/rad^2]"
            )
        return tuple(float(v) for v in value) + (0.0,) * (3 - len(value))

    @field_validator("torque_speed_table", mode="before")
    @classmethod
    def _table(cls, value: Any) -> Any:
        if value is None:
            return value
        allowed = (
            "allowed is a list of at least 2 rows [w, T] of finite numbers [rad/s, N m] "
            "with strictly increasing w"
        )
        return pair_table("load.torque_speed_table", value, "speeds", 2, allowed)

    @field_validator("load_file")
    @classmethod
    def _file(cls, value: str | None) -> str | None:
        if value is None:
            return value
        return read_series(value, "torque", "load.load_file").path

    @property
    def has_laws(self) -> bool:
        """True when any law (polynomial, table, file, generator) is set."""
        return (
            self.torque_speed is not None
            or self.torque_speed_table is not None
            or self.load_file is not None
            or self.generator_constant > 0.0
        )


class Vehicle(Section):
    """A road vehicle on output shaft 2 (docs/system.md, "Vehicle").

    Attributes
    ----------
    mass : float
        Vehicle with driver [kg].
    wheel_radius : float
        Rolling radius of the driven wheels [m].
    final_drive_ratio : float
        Output-2 speed over wheel speed [-] (a chain from a 12-tooth sprocket on the
        engine to a 48-tooth one on the axle is 4).
    final_drive_efficiency : float
        Efficiency of the final drive [-], applied to the torque it carries in the
        direction the power flows.
    rolling_resistance : float
        Rolling resistance coefficient C_rr [-].
    drag_area : float
        Drag coefficient times frontal area, C_d A [m^2].
    air_density : float
        [kg/m^3].
    grade : float
        Road slope, rise over run [-] (0.05: 5 % uphill; negative downhill).
    drivetrain_inertia : float
        Wheels, axle and sprockets reflected to output shaft 2 [kg m^2]
        (sum of J_i (w_i / w_2)^2).
    gravity : float
        [m/s^2] (not ``environment.gravity``, which is the engine's plane of motion).
    wind_speed : float
        Head wind [m/s] (negative: tail wind).
    rolling_speed_scale : float
        Speed [m/s] over which rolling resistance builds up from standstill,
        C_rr m g cos(theta) tanh(v / scale) (a regularised sign).
    """

    mass: float = Field(gt=0.0, le=1.0e5)
    wheel_radius: float = Field(gt=0.0, le=10.0)
    final_drive_ratio: float = Field(gt=0.0, le=1.0e3)
    final_drive_efficiency: float = Field(default=1.0, gt=0.0, le=1.0)
    rolling_resistance: float = Field(default=0.0, ge=0.0, le=1.0)
    drag_area: float = Field(default=0.0, ge=0.0, le=100.0)
    air_density: float = Field(default=1.204, gt=0.0, le=100.0)
    grade: float = Field(default=0.0, ge=-1.0, le=1.0)
    drivetrain_inertia: float = Field(default=0.0, ge=0.0, le=1.0e4)
    gravity: float = Field(default=9.80665, ge=0.0, le=100.0)
    wind_speed: float = Field(default=0.0, ge=-100.0, le=100.0)
    rolling_speed_scale: float = Field(default=0.01, gt=0.0, le=10.0)


def has_system(config: EngineConfig) -> bool:
    """True when ``config`` has load laws, a ``[vehicle]`` or a ``[control]``."""
    return config.load.has_laws or config.vehicle is not None or config.control is not None


def refuse_system(config: EngineConfig, who: str, steady: bool = False) -> None:
    """Raise a one-line ConfigError when ``who`` (a function) cannot honour the system keys.

    ``steady`` True: ``who`` works on steady running (cyclic steady states at a speed), which
    honours the loads that depend on speed only (the torque-speed laws, a generator, the
    vehicle's road load); it refuses a time series (``load.load_file``) and a ``[control]``.
    """
    used = system_keys(config)
    if steady:
        used = [k for k in used if k in ("load.load_file", "[control]")]
    if not used:
        return
    allowed = (
        "a config without load.load_file and [control] (rotcyl.simulate and rotcyl.range run them)"
        if steady
        else "a config without load laws, [vehicle] and [control] (rotcyl.simulate and "
        "rotcyl.range run them)"
    )
    raise ConfigError(f"{who} cannot honour {', '.join(used)}: allowed is {allowed}")


def system_keys(config: EngineConfig) -> list[str]:
    """The system keys and sections ``config`` sets (``load.torque_speed``, ``[vehicle]``, ...)."""

    def given(key: str) -> bool:
        value = getattr(config.load, key)
        return value > 0.0 if key == "generator_constant" else value is not None

    used = [f"load.{k}" for k in LAW_KEYS if given(k)]
    return used + [f"[{s}]" for s in SYSTEM_SECTIONS if getattr(config, s) is not None]


def nominal_actuator(config: EngineConfig) -> float:
    """The config's own value of the controlled actuator [Pa, rad or N m]."""
    ctl = config.control
    assert ctl is not None
    if ctl.actuator == "supply_pressure":
        assert config.pneumatics is not None
        if config.tank is not None:
            return config.tank.regulator_pressure
        return config.pneumatics.supply_pressure
    if ctl.actuator == "cutoff":
        assert config.pneumatics is not None
        return config.pneumatics.admission_end
    return 0.0


def check_system(config: EngineConfig) -> None:
    """The checks across sections of the system keys (raises ValueError, one line)."""
    ctl = config.control
    if ctl is None:
        return
    if ctl.measure == "vehicle_speed" and config.vehicle is None:
        raise ValueError(
            "control.measure = 'vehicle_speed' needs a [vehicle] section: allowed is a "
            "[vehicle], or control.measure = 'block_speed'"
        )
    pn = config.pneumatics
    if ctl.actuator in ("supply_pressure", "cutoff") and pn is None:
        raise ValueError(
            f"control.actuator = {ctl.actuator!r} needs a [pneumatics] section: allowed is a "
            "compressed-air config, or control.actuator = 'drive_torque'"
        )
    if ctl.actuator == "supply_pressure":
        assert pn is not None
        inlet = config.tank.initial_pressure if config.tank is not None else pn.supply_pressure
        inlet_key = (
            "tank.initial_pressure" if config.tank is not None else "pneumatics.supply_pressure"
        )
        if not ctl.actuator_max <= inlet:
            raise ValueError(
                f"control.actuator_max = {ctl.actuator_max!r} is invalid for a supply pressure: "
                f"allowed is <= {inlet_key} = {inlet!r} [Pa] (the regulator's inlet)"
            )
        exhaust = pn.exhaust_sink_pressure
        if not ctl.actuator_min > exhaust:
            raise ValueError(
                f"control.actuator_min = {ctl.actuator_min!r} is invalid for a supply pressure: "
                f"allowed is above the exhaust pressure {exhaust!r} [Pa] (pneumatics."
                "exhaust_pressure, or ambient_pressure)"
            )
    if ctl.actuator == "cutoff":
        assert pn is not None
        from pydantic import ValidationError

        for key in ("actuator_min", "actuator_max"):
            value = getattr(ctl, key)
            try:
                type(pn).model_validate({**pn.model_dump(), "admission_end": value})
            except ValidationError as exc:
                reason = str(exc.errors(include_url=False)[0].get("msg", ""))
                reason = reason.removeprefix("Value error, ")
                raise ValueError(
                    f"control.{key} = {value!r} is invalid as pneumatics.admission_end: {reason}"
                ) from None


def resolve_files(data: Mapping[str, Any], folder: Path) -> dict[str, Any]:
    """``data`` with relative ``load.load_file`` and ``control.profile_file`` taken from ``folder``.

    A config file names its CSV files relative to itself, so that it runs from any
    working directory; absolute paths are kept.
    """
    out = dict(data)
    for section, key in (("load", "load_file"), ("control", "profile_file")):
        values = out.get(section)
        if isinstance(values, Mapping) and isinstance(values.get(key), str):
            path = Path(values[key]).expanduser()
            if not path.is_absolute():
                out[section] = {**values, key: str(folder / path)}
    return out


def check_run_coverage(config: EngineConfig, t_end: float) -> None:
    """Refuse a run that would leave the time range of a load file or a speed profile.

    Raises
    ------
    ConfigError
        ``load.load_file`` or ``control.profile_file`` (not repeated) ends before ``t_end``.
    """
    if config.load.load_file is not None:
        series = read_series(config.load.load_file, "torque", "load.load_file")
        if series.t[-1] < t_end:
            raise ConfigError(
                f"load.load_file {quote(Path(series.path).name)} covers t <= {series.t[-1]:g} s: "
                f"allowed is a file that reaches the run's end, t = {t_end:g} s"
            )
    ctl = config.control
    if ctl is not None and ctl.profile_file is not None and not ctl.profile_repeat:
        series = read_series(ctl.profile_file, "speed", "control.profile_file")
        if series.t[-1] < t_end:
            raise ConfigError(
                f"control.profile_file {quote(Path(series.path).name)} covers t <= "
                f"{series.t[-1]:g} s: allowed is a file that reaches the run's end, "
                f"t = {t_end:g} s, or control.profile_repeat = true"
            )
