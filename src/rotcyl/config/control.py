"""The ``[control]`` section: a PI controller that makes a measured speed follow a profile.

A frozen pydantic model like every section (:mod:`rotcyl.config_sections`); the checks
across sections (a vehicle speed needs ``[vehicle]``, an air actuator ``[pneumatics]``, the
limits inside what the drive allows) are :func:`rotcyl.config.system.check_system`, the
controller itself :mod:`rotcyl.loads.control`.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, field_validator, model_validator

from rotcyl.config.text import quote
from rotcyl.series_file import read_series

#: The actuators a ``[control]`` may act on, and the unit of their value.
ACTUATOR_UNITS = {"supply_pressure": "Pa", "cutoff": "rad", "drive_torque": "N m"}


class Section(BaseModel):
    """A frozen section that forbids unknown keys and non-finite numbers (as every section)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False, strict=False)


def finite_number(value: Any) -> bool:
    """A finite int or float that is not a bool."""
    return (
        isinstance(value, int | float)
        and not isinstance(value, bool)
        and math.isfinite(float(value))
    )


def pair_table(
    key: str, value: Any, first: str, least: int, allowed: str
) -> tuple[tuple[float, float], ...]:
    """Rows [x, y] of finite numbers with strictly increasing x (``first`` names x), as floats.

    Raises
    ------
    ValueError
        One line naming ``key`` and saying what is ``allowed``.
    """
    if (
        not isinstance(value, list | tuple)
        or len(value) < least
        or not all(
            isinstance(r, list | tuple) and len(r) == 2 and all(finite_number(v) for v in r)
            for r in value
        )
    ):
        raise ValueError(f"{key} = {quote(value)} is invalid: {allowed}")
    xs = [float(r[0]) for r in value]
    if any(b <= a for a, b in zip(xs, xs[1:], strict=False)):
        raise ValueError(f"{key} {first} {quote(xs)} do not increase: {allowed}")
    return tuple((float(r[0]), float(r[1])) for r in value)


class Control(Section):
    """A PI controller that makes a measured speed follow a profile (docs/system.md).

    u = clip(u0 + K_p e + I, u_min, u_max) with e = set speed - measured speed, and the
    integral state I' = K_i e + (u - u_raw) / T_t (back-calculation anti-windup,
    Astrom and Hagglund, Advanced PID Control, 2006, Sec. 3.5).

    Attributes
    ----------
    actuator : str
        ``"supply_pressure"`` (the regulator's set pressure [Pa]), ``"cutoff"``
        (``pneumatics.admission_end`` [rad]) or ``"drive_torque"`` (a torque driving the
        block [N m], added to ``load.block_drive_torque``).
    measure : str
        ``"vehicle_speed"`` [m/s] (needs ``[vehicle]``) or ``"block_speed"`` [rad/s].
    speed : float or None
        A constant set speed [measure unit]: m/s or rad/s, as ``measure``.
    steps : tuple of (float, float) or None
        Rows (t [s], speed): the set speed from each t on (before the first: its speed).
    profile_file : str or None
        A CSV of time and speed (:mod:`rotcyl.series_file`), interpolated linearly.
    profile_repeat : bool
        Repeat the file's profile (a drive cycle) instead of requiring it to cover the run.
    proportional_gain : float
        K_p [actuator unit/(measure unit)], e.g. Pa per m/s.
    integral_gain : float
        K_i [actuator unit/(measure unit s)], e.g. Pa per m.
    actuator_min, actuator_max : float
        Limits of u [actuator unit]: Pa, rad or N m, as ``actuator``.
    actuator_bias : float or None
        u0 [actuator unit]; default the config's own value of the actuator
        (``pneumatics.supply_pressure`` or ``tank.regulator_pressure``,
        ``pneumatics.admission_end``, 0 for a drive torque), clipped to the limits.
    tracking_time : float or None
        T_t of the anti-windup [s]; default K_p / K_i (the integral time), or 1 s with
        K_p = 0.
    """

    actuator: Literal["supply_pressure", "cutoff", "drive_torque"]
    measure: Literal["vehicle_speed", "block_speed"] = "vehicle_speed"
    speed: float | None = None
    steps: tuple[tuple[float, float], ...] | None = None
    profile_file: str | None = None
    profile_repeat: bool = False
    proportional_gain: float = Field(ge=0.0, le=1.0e12)
    integral_gain: float = Field(ge=0.0, le=1.0e12)
    actuator_min: float = Field(ge=-1.0e9, le=1.0e9)
    actuator_max: float = Field(ge=-1.0e9, le=1.0e9)
    actuator_bias: float | None = Field(default=None, ge=-1.0e9, le=1.0e9)
    tracking_time: float | None = Field(default=None, gt=0.0, le=1.0e6)

    @field_validator("steps", mode="before")
    @classmethod
    def _steps(cls, value: Any) -> Any:
        if value is None:
            return value
        allowed = (
            "allowed is a list of rows [t, speed] of finite numbers with strictly increasing t"
        )
        return pair_table("control.steps", value, "times", 1, allowed)

    @field_validator("profile_file")
    @classmethod
    def _file(cls, value: str | None) -> str | None:
        if value is None:
            return value
        return read_series(value, "speed", "control.profile_file").path

    @model_validator(mode="after")
    def _profile(self) -> Control:
        given = [k for k in ("speed", "steps", "profile_file") if getattr(self, k) is not None]
        if len(given) != 1:
            raise ValueError(
                f"control: {'both ' + ' and '.join(given) if given else 'no profile'} given: "
                "allowed is exactly one of control.speed, control.steps, control.profile_file"
            )
        if self.profile_file is not None:
            kind = read_series(self.profile_file, "speed", "control.profile_file").kind
            if kind != self.measure:
                raise ValueError(
                    f"control.profile_file {quote(Path(self.profile_file).name)} holds a "
                    f"{kind.replace('_', ' ')} and control.measure = {self.measure!r}: allowed "
                    "is a file in the measure's unit (m/s, km/h, mph for a vehicle speed; "
                    "rad/s, rpm for a block speed)"
                )
        if not self.actuator_min < self.actuator_max:
            raise ValueError(
                f"control.actuator_min = {self.actuator_min!r} is invalid: allowed is "
                f"actuator_min < actuator_max = {self.actuator_max!r}"
            )
        if not (self.proportional_gain > 0.0 or self.integral_gain > 0.0):
            raise ValueError(
                "control.proportional_gain = 0 and control.integral_gain = 0: allowed is a "
                "gain > 0 (a controller that acts)"
            )
        return self

    @property
    def tracking(self) -> float:
        """T_t of the anti-windup [s] (see the class docstring)."""
        if self.tracking_time is not None:
            return self.tracking_time
        if self.proportional_gain > 0.0 and self.integral_gain > 0.0:
            return self.proportional_gain / self.integral_gain
        return 1.0
