"""A model advanced step by step from its state, with inputs held over each step.

What the FMU's ``doStep`` and a run with loads that change at given times
(:func:`rotcyl.export.steps.simulate_steps`) share: the state of a run is kept, and each
:meth:`Stepper.advance` integrates it from the current time to a later one under the
current config (its loads, supply pressure and every other value held), never from 0
again. A change of config between two steps (:meth:`Stepper.set_config`) acts from the
current state on.

Two mechanisms keep a state that continues a run exactly:

* the rigid engine without an air drive: the state is the block angle and speed
  (``initial.phi_block``, ``initial.omega_block``) with the dissipated energy and the
  external work carried over; each step is the native rigid run
  (:func:`rotcyl.rigid.simulate.simulate_rigid`) from that state;
* the compressed-air engine on the rigid or the elastic mechanism
  (:class:`~rotcyl.coupled.engine.CoupledEngine`): the whole state vector (chambers, tank,
  air path, integrals) continues through :meth:`CoupledEngine.integrate`, with the start
  from rest, the release of the shaft and the stall of :func:`rotcyl.coupled.run.simulate_pneumatic`.

A stall (the block speed falling through 0 under load) ends a native run. The stepper
either does the same (``on_stall="stop"``: no further samples) or holds the shaft at rest
(``on_stall="hold"``, the FMU): the chambers go on filling and the shaft is released when
the drive torque exceeds the load again, by the rule of a start from rest.

The elastic engine without an air drive and the multibody models are refused: their
state (spring deflections, constraint coordinates) cannot be handed on.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, Literal

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.sections import EngineConfig
from rotcyl.errors import ConfigError

StallPolicy = Literal["stop", "hold"]

#: Mode switches (release, stall) one step may make before it holds the shaft [-].
MAX_SWITCHES = 50


@dataclass(frozen=True)
class EngineState:
    """The state a run continues from.

    Attributes
    ----------
    t : float
        Time [s].
    model : str
        ``"rigid"``, ``"rigid-pneumatic"`` or ``"elastic-pneumatic"``.
    values : tuple of float
        The state vector, unscaled (SI): the rigid engine's [phi, omega, E_diss, W_ext]
        [rad, rad/s, J, J]; the compressed-air engine's the layout of
        :mod:`rotcyl.coupled.engine`.
    mode : str
        ``"free"`` or ``"held"`` (the shaft at rest while the chambers fill).
    stopped : bool
        The run ended (a stall with ``on_stall="stop"``, or the tank depleted).
    """

    t: float
    model: str
    values: tuple[float, ...]
    mode: str = "free"
    stopped: bool = False


def require_steppable(config: EngineConfig, who: str) -> None:
    """Refuse, on one line naming the key, a config whose run cannot be continued."""
    model = config.simulation.model
    if config.pneumatics is None and model != "rigid":
        raise ConfigError(
            f"simulation.model = {model!r} is invalid for {who}: allowed is 'rigid', or "
            "'rigid' / 'elastic' with [pneumatics] (the state of this model's run cannot be "
            "continued step by step)"
        )
    if config.pneumatics is not None and model not in ("rigid", "elastic"):
        raise ConfigError(  # pragma: no cover - the config's own validation refuses it
            f"simulation.model = {model!r} is invalid with [pneumatics] for {who}: allowed "
            "are 'rigid' and 'elastic'"
        )


def _column_rows(columns: Mapping[str, Any], rows: FloatArray) -> dict[str, FloatArray]:
    """The rows ``rows`` of every column (lazy columns computed here)."""
    from rotcyl.lazy_columns import LazyColumns

    names = list(columns)
    got = columns.compute(names) if isinstance(columns, LazyColumns) else columns
    return {n: np.asarray(got[n], dtype=float)[rows] for n in names}


class Stepper:
    """One run, advanced step by step (see the module docstring).

    Parameters
    ----------
    config : EngineConfig
        The run's config; the state starts from its ``[initial]`` at t = 0.
    on_stall : {"stop", "hold"}
        What a stall does: end the run (as a native run), or hold the shaft at rest until
        the drive can turn it again.

    Raises
    ------
    ConfigError
        A model whose state cannot be handed on (:func:`require_steppable`).
    """

    def __init__(self, config: EngineConfig, on_stall: StallPolicy = "stop") -> None:
        require_steppable(config, "a run continued step by step")
        if on_stall not in ("stop", "hold"):
            raise ValueError(f"on_stall = {on_stall!r} is invalid: allowed are 'stop', 'hold'")
        self.on_stall: StallPolicy = on_stall
        self.t = 0.0
        self.stopped = False
        #: why the run ended (``"stall"``, ``"depleted"``) or None
        self.stop_reason: str | None = None
        #: the stalls and releases so far: (time [s], "stall" or "release")
        self.events: list[tuple[float, str]] = []
        self._air = config.pneumatics is not None
        self._config = config
        self._build(config)
        if self._air:
            eng = self._engine
            self.y = eng.initial_state(config.initial.phi_block, config.initial.omega_block)
            self.mode = "free"
            if config.initial.omega_block == 0.0:
                _, d0 = eng.evaluate(self.y, "held")
                if d0["net_torque_at_rest"] <= eng.release_threshold:
                    self.mode = "held"
        else:
            self.y = np.array([config.initial.phi_block, config.initial.omega_block, 0.0, 0.0])
            self.mode = "free"

    # ------------------------------------------------------------------ the config

    @property
    def config(self) -> EngineConfig:
        """The config the next step runs under."""
        return self._config

    @property
    def model(self) -> str:
        """The model's name (as ``Run.model``)."""
        if not self._air:
            return "rigid"
        return str(self._engine.model_name)

    def _build(self, config: EngineConfig) -> None:
        if self._air:
            from rotcyl.coupled.engine import IMPLICIT_METHODS
            from rotcyl.coupled.run import make_engine, solver_settings

            self._engine = make_engine(config)
            method = None
            sim = config.simulation
            if (
                self._engine.model_name == "elastic-pneumatic"
                and sim.elastic_method in IMPLICIT_METHODS
            ):
                method = sim.elastic_method
            self._settings = solver_settings(config, method, None, None)
        else:
            from rotcyl.rigid.numeric import RigidModel

            previous = getattr(self, "_rigid", None)
            self._rigid = RigidModel(config) if previous is None else previous.bound_to(config)

    def set_config(self, config: EngineConfig) -> None:
        """Run the next steps under ``config`` (new loads, pressures, parameters), from the
        current state.

        Raises
        ------
        ConfigError
            A config of another model, or one whose state has another layout (a section
            added or removed).
        """
        old = self._config
        if (
            (config.pneumatics is None) != (old.pneumatics is None)
            or ((config.tank is None) != (old.tank is None))
            or config.simulation.model != old.simulation.model
        ):
            raise ConfigError(
                "a continued run keeps its model: simulation.model, [pneumatics] and [tank] "
                "cannot change between steps"
            )
        self._config = config
        self._build(config)
        if self._air and self._engine.n_states != self.y.size:
            raise ConfigError(
                "a continued run keeps its state: this change alters the air path's states "
                "([leakage], [lines], [heat]); allowed are changes of values only"
            )

    # ------------------------------------------------------------------ the state

    @property
    def state(self) -> EngineState:
        """The current state (a copy)."""
        return EngineState(
            t=self.t,
            model=self.model,
            values=tuple(float(v) for v in self.y),
            mode=self.mode,
            stopped=self.stopped,
        )

    def sample(self) -> dict[str, float]:
        """Every column of the run at the current state (time ``self.t``)."""
        if self._air:
            from rotcyl.coupled.engine import Segment
            from rotcyl.coupled.run import assemble_result

            seg = Segment(t=np.array([self.t]), y=self.y[:, None].copy(), mode=self.mode)  # type: ignore[arg-type]
            result = assemble_result(self._engine, [seg], {})
            columns = _column_rows(result.columns, np.array([0]))
        else:
            # the first row of a short native run is its initial state, exactly
            result = self._rigid_run(1e-9 * max(1.0, abs(self.t)), None)
            columns = _column_rows(result.columns, np.array([0]))
            columns["t"] = np.array([self.t])
        return {k: float(v[0]) for k, v in columns.items()}

    # ------------------------------------------------------------------ stepping

    def advance(self, t_end: float, dt: float | None = None) -> dict[str, FloatArray]:
        """Integrate from the current time to ``t_end`` [s] under the current config.

        Parameters
        ----------
        t_end : float
            End of the step [s], later than the current time.
        dt : float, optional
            Sampling interval of the returned columns [s]: samples at t + dt, t + 2 dt,
            ... and ``t_end``; default one sample, at ``t_end``.

        Returns
        -------
        dict of str to ndarray
            Every column at the samples after the current time (fewer when the run
            stopped within the step; none once it has stopped).

        Raises
        ------
        SolverError
            The integration failed.
        """
        t0 = self.t
        if not t_end > t0:
            raise ValueError(f"t_end = {t_end!r} must be later than the current time {t0!r}")
        length = t_end - t0
        step = length if dt is None else min(float(dt), length)
        if self.stopped:
            return {}
        if self._air:
            return self._advance_air(t_end, step)
        return self._advance_rigid(t_end, step)

    def _rigid_run(self, length: float, dt: float | None) -> Any:
        from rotcyl.rigid.simulate import simulate_rigid

        cfg = self._config
        # the state and the step's time: valid by construction, so copied unvalidated
        seg_cfg = cfg.model_copy(
            update={
                "initial": cfg.initial.model_copy(
                    update={"phi_block": float(self.y[0]), "omega_block": float(self.y[1])}
                ),
                "simulation": cfg.simulation.model_copy(
                    update={"t_end": length, "output_dt": length if dt is None else dt}
                ),
            }
        )
        result = simulate_rigid(seg_cfg, model=self._rigid)
        return result

    def _advance_rigid(self, t_end: float, dt: float) -> dict[str, FloatArray]:
        t0 = self.t
        result = self._rigid_run(t_end - t0, dt)
        columns = _column_rows(result.columns, np.arange(1, result.t.size))
        columns["t"] = t0 + columns["t"]
        columns["t"][-1] = t_end
        columns["energy_dissipated"] = columns["energy_dissipated"] + self.y[2]
        columns["work_external"] = columns["work_external"] + self.y[3]
        self.y = np.array(
            [
                columns["phi_block"][-1],
                columns["omega_block"][-1],
                columns["energy_dissipated"][-1],
                columns["work_external"][-1],
            ]
        )
        self.t = t_end
        return columns

    def _advance_air(self, t_end: float, dt: float) -> dict[str, FloatArray]:
        from rotcyl.coupled.run import assemble_result

        eng = self._engine
        t0 = self.t
        n = max(1, int(math.floor((t_end - t0) / dt + 1e-9)))
        wanted = t0 + dt * np.arange(1, n + 1)
        if t_end - wanted[-1] > 1e-9 * dt:
            wanted = np.append(wanted, t_end)
        wanted[-1] = t_end
        method, rtol, atol = self._settings
        events_tank = ("depleted",) if (eng.tank is not None and self.on_stall == "stop") else ()
        segments = []
        t = t0
        switches = 0
        while t < t_end and not self.stopped:
            events = ("release",) if self.mode == "held" else ("stall",)
            if switches >= MAX_SWITCHES:
                events = ()  # the shaft chatters at the edge of starting: held for the rest
            t_eval = np.concatenate([[t], wanted[wanted > t]])
            seg, event, t_stop = eng.integrate(
                self.y.copy(),
                (t, t_end),
                t_eval,
                self.mode,  # type: ignore[arg-type]
                method=method,
                rtol=rtol,
                atol=atol,
                events=(*events, *events_tank),
            )
            segments.append(seg)
            self.y = seg.y[:, -1].copy()
            t = t_stop if event is not None else t_end
            if event == "release":
                self.y[eng.omega_index] = 0.0
                self.mode = "free"
                self.events.append((t, "release"))
                switches += 1
            elif event == "stall":
                self.events.append((t, "stall"))
                switches += 1
                if self.on_stall == "stop":
                    self.stopped, self.stop_reason = True, "stall"
                else:
                    self.y[eng.omega_index] = 0.0
                    self.mode = "held"
            elif event == "depleted":
                self.stopped, self.stop_reason = True, "depleted"
        self.t = t if self.stopped else t_end
        result = assemble_result(eng, segments, {})
        keep = np.isin(result.t, wanted) | ((result.t == self.t) & self.stopped & (result.t > t0))
        return _column_rows(result.columns, np.flatnonzero(keep))
