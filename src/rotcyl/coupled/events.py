"""The terminal events of an air-engine segment, as ``solve_ivp`` takes them.

Each is a function of time [s] and the scaled state with ``terminal`` set and the
``direction`` of its crossing: ``stall`` (the stall speed falls through 0), ``release``
(the net torque on the held shaft exceeds the threshold), ``depleted`` (the tank reaches
its minimum pressure), ``gas_range`` (CoolProp air leaves its single-phase gas region) and
``speed_error`` (a system run's speed error beyond its tolerance, judged outside the
:class:`SpeedGrace`). The compiled BDF stepper evaluates the same events in its hooks
(:data:`rotcyl.coupled.air_module.STEPPER_HOOKS`,
:data:`rotcyl.coupled.system_engine.STEPPER_HOOKS`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from rotcyl.arrays import FloatArray
from rotcyl.loads import system_kernel as sk

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.coupled.engine import Mode


@dataclass(frozen=True)
class SpeedGrace:
    """When a range run's speed error is not judged: the start and the settling after steps.

    Attributes
    ----------
    grace : float
        Time after the start and after each step of the profile [s].
    step_times : tuple of float
        Times the profile steps [s] (within one period when ``period`` > 0).
    period : float
        Period of a repeated profile [s] (0: not repeated).
    """

    grace: float
    step_times: tuple[float, ...] = ()
    period: float = 0.0

    def __call__(self, t: float) -> bool:
        """True while the speed error is not judged at time ``t`` [s]."""
        if t < self.grace:
            return True
        local = t if self.period <= 0.0 else (t % self.period)
        return any(0.0 <= local - s < self.grace for s in self.step_times)

    def values(self) -> tuple[float, ...]:
        """The grace, the period, the step count and the step times, for the compiled
        stepper's hook (the same test, :data:`rotcyl.coupled.system_engine.STEPPER_HOOKS`)."""
        return (float(self.grace), float(self.period), float(len(self.step_times)),
                *(float(s) for s in self.step_times))  # fmt: skip


#: No grace: the speed error is judged at every time.
NO_GRACE = SpeedGrace(0.0)


def event_function(engine: Any, name: str, mode: Mode, aux: Any = None) -> Any:
    """The terminal event function ``name`` of ``engine`` on the scaled state, for
    ``solve_ivp`` (:meth:`rotcyl.coupled.engine.CoupledEngine.integrate` names them).

    ``aux``: the compiled kernel's (:meth:`~rotcyl.coupled.engine.CoupledEngine.compiled_kernel`),
    for the gas-range, release and depletion events; None evaluates them with the numpy
    ``evaluate``.
    """
    scale = engine.scale
    if name == "gas_range":
        # with the compiled kernel, air warmer than any condensing state of CoolProp's
        # air and at p > 0 everywhere is a gas without asking CoolProp (the same value)
        t_gas = float("inf")
        if aux is not None:
            from rotcyl.air.helmholtz import max_condensing_temperature

            t_gas = max_condensing_temperature("Air")

        def ev(t: float, z: FloatArray) -> float:
            if aux is not None:
                a = aux(z, mode, t)
                if a[2] > t_gas and a[3] > 0.0:
                    return 1.0
            return -1.0 if engine.outside_gas(z * scale, mode, t)[0] else 1.0

        ev.direction = -1.0  # type: ignore[attr-defined]
    elif name == "stall":

        def ev(t: float, z: FloatArray) -> float:
            return engine.stall_speed(z * scale)

        ev.direction = -1.0  # type: ignore[attr-defined]
    elif name == "release" and aux is not None:

        def ev(t: float, z: FloatArray) -> float:
            return float(aux(z, "held", t)[0]) - engine.release_threshold

        ev.direction = 1.0  # type: ignore[attr-defined]
    elif name == "depleted" and aux is not None:

        def ev(t: float, z: FloatArray) -> float:
            return float(aux(z, mode, t)[1]) - engine.tank.minimum_pressure  # type: ignore[union-attr]

        ev.direction = -1.0  # type: ignore[attr-defined]
    elif name == "release":

        def ev(t: float, z: FloatArray) -> float:
            _, d = engine.evaluate(z * scale, "held", t=t)
            return d["net_torque_at_rest"] - engine.release_threshold

        ev.direction = 1.0  # type: ignore[attr-defined]
    elif name == "depleted":

        def ev(t: float, z: FloatArray) -> float:
            _, d = engine.evaluate(z * scale, mode, t=t)
            return d["p_tank"] - engine.tank.minimum_pressure  # type: ignore[union-attr]

        ev.direction = -1.0  # type: ignore[attr-defined]
    elif name == "speed_error":
        ev = speed_error_event(engine)
    else:
        raise ValueError(f"unknown event {name!r}")
    ev.terminal = True  # type: ignore[attr-defined]
    return ev


def speed_error_event(engine: Any) -> Any:
    """The terminal event: |set speed - measured speed| reaches ``engine.speed_tolerance``.

    ``engine.speed_grace(t)`` is True while the error is not judged (the start, and the
    settling after a step of the profile); the event function is then the tolerance
    itself, so a run that is still outside the band when the grace ends stops there.
    """
    if engine.system is None:
        raise ValueError(
            "event 'speed_error' is invalid without a set speed: allowed with [vehicle] or "
            "load laws and [control]"
        )
    sp, scale = engine.system.sp, engine.scale
    tol = float(engine.speed_tolerance)
    grace = engine.speed_grace

    def ev(t: float, z: FloatArray) -> float:
        if grace(t):
            return tol
        omega = float(z[1] * scale[1])
        error = sk.set_speed(t, sp) - sk.measured_speed(omega, omega, sp)
        return tol - abs(error)

    ev.direction = -1.0  # type: ignore[attr-defined]
    return ev


def speed_error_limits(engine: Any) -> tuple[float, ...]:
    """The band [m/s or rad/s] and the grace's :meth:`SpeedGrace.values` for the compiled
    hook of the speed error (:data:`rotcyl.coupled.system_engine.STEPPER_HOOKS`).

    Raises
    ------
    TypeError
        ``engine.speed_grace`` not a :class:`SpeedGrace` (a Python function cannot be
        called from the compiled loop).
    """
    grace = engine.speed_grace
    if not isinstance(grace, SpeedGrace):
        raise TypeError(
            f"engine.speed_grace = {grace!r} is invalid for the compiled BDF stepper: "
            "allowed is a rotcyl.coupled.events.SpeedGrace"
        )
    return (float(engine.speed_tolerance), *grace.values())
