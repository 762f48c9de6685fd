"""The terminal events of an air-engine segment, as ``solve_ivp`` takes them.

Each is a function of time [s] and the scaled state with ``terminal`` set and the
``direction`` of its crossing: ``stall`` (the stall speed falls through 0), ``release``
(the net torque on the held shaft exceeds the threshold), ``depleted`` (the tank reaches
its minimum pressure), ``gas_range`` (CoolProp air leaves its single-phase gas region) and
``speed_error`` (a system run's speed error beyond its tolerance).
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from rotcyl.arrays import FloatArray

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.coupled.engine import Mode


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
        from rotcyl.coupled.system_engine import speed_error_event

        ev = speed_error_event(engine)
    else:
        raise ValueError(f"unknown event {name!r}")
    ev.terminal = True  # type: ignore[attr-defined]
    return ev
