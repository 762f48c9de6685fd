"""The revolution the parts are checked over: a steady cycle at the operating point.

Where the loads come from (nothing here re-derives a reaction):

* a config with ``[pneumatics]``: the cyclic steady state at the prescribed speed
  (:func:`rotcyl.coupled.cycle.steady_cycle`, as one point of the operating map), its
  reaction columns and chamber pressures; without a speed, at the engine's steady running
  speed under its load (:func:`rotcyl.studies.operating.running_speed`);
* a config without it: the block turned at the constant speed (``initial.omega_block``
  unless a speed is given) by whatever drive torque that takes, as ``rotcyl losses`` does:
  phi'' = 0, the reactions from :mod:`rotcyl.loads` (with the friction loads of
  ``[friction]`` in them, consistent by :class:`rotcyl.loads.friction.FrictionLaw`).

Both are at a constant block speed, so the samples are uniform in angle (the bearings'
revolutions too) and the last one, which repeats the first, is left out.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.loads import reaction_columns
from rotcyl.loads.friction import COUPLES, FrictionLaw
from rotcyl.loads.newton_euler import AppliedLoads
from rotcyl.rigid.numeric import RigidModel

#: Angles of the constant-speed revolution without an air drive.
POINTS = 720


@dataclass(frozen=True)
class Revolution:
    """One revolution at a constant block speed, with its loads.

    Attributes
    ----------
    config : EngineConfig
        The configuration the loads are of (its drive at ``supply_pressure``).
    speed : float
        Block speed [rad/s].
    source : {"steady_cycle", "operating_point", "constant_speed"}
        Where the revolution comes from (module docstring).
    phi : ndarray
        Block angles, uniform over one revolution, endpoint excluded [rad].
    columns : dict of str to ndarray
        The reaction columns [N, N m], and ``p1``, ``p2`` [Pa] with an air drive.
    supply_pressure : float or None
        Absolute supply pressure [Pa] (None: no air drive).
    mechanical_efficiency : float or None
        Shaft work over the work put in [-] (None: no output work, or not steady).
    converged : bool
        The steady cycle met its tolerance (True at constant speed without air).
    cycles : int
        Revolutions integrated (0 without air).
    """

    config: EngineConfig = field(repr=False)
    speed: float
    source: str
    phi: FloatArray = field(repr=False)
    columns: dict[str, FloatArray] = field(repr=False)
    supply_pressure: float | None = None
    mechanical_efficiency: float | None = None
    converged: bool = True
    cycles: int = 0


def check_speed(speed: float, name: str = "speed") -> float:
    """``speed`` as a float > 0 [rad/s], or a ConfigError naming ``name``."""
    if isinstance(speed, bool) or not isinstance(speed, int | float | np.floating | np.integer):
        raise ConfigError(f"{name} = {speed!r} is invalid: allowed is a block speed > 0 [rad/s]")
    value = float(speed)
    if not (math.isfinite(value) and value > 0.0):
        raise ConfigError(f"{name} = {speed!r} is invalid: allowed is a block speed > 0 [rad/s]")
    return value


def operating_revolution(config: EngineConfig, speed: float | None = None) -> Revolution:
    """The revolution at the operating point (module docstring).

    Parameters
    ----------
    config : EngineConfig
        With ``simulation.model = "rigid"``.
    speed : float, optional
        Prescribed block speed [rad/s]; default the config's operating point.

    Raises
    ------
    ConfigError
        Another model, or a bad speed.
    SolverError
        A steady cycle or the running speed that cannot be found.
    """
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for strength(): "
            "allowed is 'rigid' (the loads are the rigid model's reaction columns)"
        )
    if speed is not None:
        speed = check_speed(speed)
    if config.pneumatics is not None:
        return _air_revolution(config, speed)
    if speed is None:
        speed = check_speed(config.initial.omega_block, "initial.omega_block")
    return constant_speed_revolution(config, speed)


def _air_revolution(config: EngineConfig, speed: float | None, engine=None) -> Revolution:  # noqa: ANN001
    from rotcyl.coupled.cycle import steady_cycle
    from rotcyl.studies.map.operating import running_speed

    supply = config.constant_supply()
    if speed is None:
        op = running_speed(supply, engine=engine)
        steady, source = op.cycle, "operating_point"
    else:
        steady, source = steady_cycle(supply, speed, engine=engine), "steady_cycle"
    return from_steady_cycle(supply, steady, source)


def from_steady_cycle(config: EngineConfig, steady, source: str = "steady_cycle") -> Revolution:  # noqa: ANN001
    """The :class:`Revolution` of a :class:`rotcyl.coupled.cycle.SteadyCycle`."""
    from rotcyl.loads.newton_euler import REACTION_COLUMNS

    result = steady.result
    keep = slice(0, result.t.size - 1)  # the last sample repeats the first
    names = (*REACTION_COLUMNS, "p1", "p2")
    columns = {k: np.asarray(result[k], dtype=float)[keep].copy() for k in names}
    pneumatics = config.require_pneumatics("strength()")
    return Revolution(
        config=config,
        speed=float(steady.metrics.omega_mean),
        source=source,
        phi=np.asarray(result["phi_block"], dtype=float)[keep].copy(),
        columns=columns,
        supply_pressure=float(pneumatics.supply_pressure),
        mechanical_efficiency=steady.metrics.mechanical_efficiency,
        converged=bool(steady.converged),
        cycles=int(steady.cycles),
    )


def constant_speed_revolution(
    config: EngineConfig, speed: float, points: int = POINTS
) -> Revolution:
    """The block held at ``speed`` [rad/s] for one revolution, without an air drive."""
    phi = config.initial.phi_block + np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
    omega = np.full_like(phi, speed)
    friction_work = 0.0
    if config.friction.any:
        law = FrictionLaw(config)
        st = law.solve(phi, omega, lambda p, w: (np.zeros_like(p), np.full_like(p, np.inf)))
        columns = {k: np.asarray(v, dtype=float) for k, v in st.reactions.items()}
        period = 2.0 * math.pi / speed
        friction_work = sum(float(np.mean(st.losses[k])) * period for k in COUPLES)
    else:
        columns = reaction_columns(config, phi, omega, np.zeros_like(phi), AppliedLoads())
    ld, ig = config.load, config.transmission.gear_ratio
    out = 2.0 * math.pi * (ig * ld.output1_torque + ld.output2_torque)
    # the dampers' work, c(phi) phi'^2 over the revolution (as rotcyl losses)
    damping = float(np.mean(RigidModel(config).terms(phi).c)) * speed * 2.0 * math.pi
    efficiency = out / (out + damping + friction_work) if out > 0.0 else None
    return Revolution(config, float(speed), "constant_speed", phi, columns, None, efficiency)
