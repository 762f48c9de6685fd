"""The rigid pneumatic engine packed into flat arrays for the compiled kernel.

:func:`choose_kernel` reads ``simulation.kernel`` ("auto", "compiled", "numpy") and says
which right-hand side a run of the rigid pneumatic engine uses: the numba kernel of
:mod:`rotcyl.coupled.compiled_air` (the ideal gas, or CoolProp's real-gas equation for
air evaluated in numba by :mod:`rotcyl.air.helmholtz`) or the numpy reference
(:meth:`rotcyl.coupled.engine.PneumaticEngine.evaluate`). Friction from the loads
(``[friction]``), a vented chamber and an imposed exhaust pressure have no compiled path:
"compiled" refuses them, "auto" runs numpy.

:func:`pack` turns an engine's drive (valves, flows, tank, air path) into the arrays the
kernel reads (their layout: the ``F_*``/``I_*`` indices of :mod:`rotcyl.coupled.compiled_air`),
once per engine; :class:`CompiledAir` calls the kernel from the solver, through the
generated module of :mod:`rotcyl.coupled.air_module`, which evaluates the rigid terms inside
compiled code.

Longer than 400 lines: the packing and the one object that calls every compiled entry point
(the solver's, LSODA's flat-buffer and the stepper's) belong together; split, each half
would import the other's layout.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from rotcyl.air.gas import GAMMA_AIR, CoolPropAir
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError

MODES = {"free": 0, "held": 1, "prescribed": 2}


def compiled_obstacle(config: EngineConfig) -> str:
    """Why the rigid pneumatic engine of ``config`` has no compiled path ("" when it has)."""
    pn = config.pneumatics
    if config.friction.any:
        return (
            "[friction] (the friction fixed point of rotcyl.loads.friction stays on the numpy path)"
        )
    if pn is not None and pn.active_chambers != 2:
        return "pneumatics.active_chambers = 1 (the vented chamber stays on the numpy path)"
    if pn is not None and pn.exhaust_pressure is not None:
        return "pneumatics.exhaust_pressure (an imposed back-pressure stays on the numpy path)"
    return ""


def choose_kernel(config: EngineConfig) -> str:
    """The kernel a rigid pneumatic run of ``config`` uses: "compiled" or "numpy".

    Raises
    ------
    ConfigError
        ``simulation.kernel = "compiled"`` with a model part that has no compiled path.
    """
    wanted = config.simulation.kernel
    if wanted == "numpy":
        return "numpy"
    why = compiled_obstacle(config)
    if why and wanted == "compiled":
        raise ConfigError(
            f'simulation.kernel = "compiled" is invalid with {why}: allowed are "auto" or "numpy"'
        )
    return "numpy" if why else "compiled"


@dataclass(frozen=True)
class Packed:
    """The kernel's inputs (see :mod:`rotcyl.coupled.compiled_air`)."""

    fp: FloatArray
    ip: np.ndarray
    elem: FloatArray
    enodes: np.ndarray
    gapf: FloatArray
    gapi: np.ndarray
    gp: FloatArray

    def args(self) -> tuple[Any, ...]:
        """``(fp, ip, elem, enodes, gapf, gapi, gp)``: the kernel's trailing arguments."""
        return (self.fp, self.ip, self.elem, self.enodes, self.gapf, self.gapi, self.gp)


def pack(engine: Any) -> Packed:
    """Pack a :class:`~rotcyl.coupled.engine.PneumaticEngine` into flat arrays.

    The gas: ``fp``'s R, c_v, c_p for the ideal gas (``gp`` empty), or the coefficients of
    CoolProp's Helmholtz equation for air in ``gp`` (:func:`rotcyl.air.helmholtz.coefficients`)
    for ``pneumatics.gas = "coolprop"``.
    """
    from rotcyl.coupled import compiled_air as ca

    d, pn, lay = engine.drive, engine.pn, engine.layout
    geo = d.geometry
    gas = d.gas
    fp = np.zeros(ca.N_FP)
    ip = np.full(ca.N_IP, -1, dtype=np.int64)
    if isinstance(gas, CoolPropAir):  # CoolProp's Helmholtz equation, evaluated in numba
        from rotcyl.air.helmholtz import coefficients

        gp = coefficients("Air")
        # the fallback of a state outside the equation (CoolPropAir.state, strict=False)
        fp[ca.F_R], fp[ca.F_CV] = gas.gas_constant, gas.gas_constant / (GAMMA_AIR - 1.0)
        fp[ca.F_CP], fp[ca.F_TMIN] = fp[ca.F_CV] + gas.gas_constant, gas.t_min
    else:
        gp = np.zeros(0)
        fp[ca.F_R], fp[ca.F_CV], fp[ca.F_CP] = gas.gas_constant, gas.cv, gas.cp
    fp[ca.F_K] = 2.0 * geo.crank_radius * geo.piston_area
    fp[ca.F_V0], fp[ca.F_AREA], fp[ca.F_BORE] = geo.dead_volume, geo.piston_area, geo.bore
    fp[ca.F_CRANK] = geo.crank_radius
    fp[ca.F_PAMB], fp[ca.F_TAMB], fp[ca.F_HAMB] = d.p_amb, pn.ambient_temperature, d.h_amb
    fp[ca.F_PS], fp[ca.F_TS], fp[ca.F_HS] = pn.supply_pressure, pn.supply_temperature, d.h_supply
    fp[ca.F_ADM0], fp[ca.F_ADM1] = pn.admission_start, pn.admission_end
    fp[ca.F_EXH0], fp[ca.F_EXH1], fp[ca.F_RAMP] = pn.exhaust_start, pn.exhaust_end, pn.port_ramp
    fp[ca.F_CS], fp[ca.F_CE] = pn.supply_conductance, pn.exhaust_conductance
    fp[ca.F_HW], fp[ca.F_TW] = pn.wall_heat_coefficient, pn.wall_temperature
    fp[ca.F_MFLOOR] = 1e-12 * d.m_ref
    ip[ca.I_OFFSET] = lay.offset
    ip[ca.I_TANK] = 0 if d.tank is None else 1
    if d.tank is not None:
        fp[ca.F_TANK_V], fp[ca.F_TANK_REG] = d.tank.volume, d.tank.regulator_pressure
        fp[ca.F_TANK_G] = d.tank.heat_conductance
    a, c, y_l = d.flow_coefficients
    valve = np.vstack([np.zeros(4), d.critical_ratios, a, c, y_l])
    path = d.path
    ip[ca.I_PATH], ip[ca.I_NGAP], ip[ca.I_ANNAND], ip[ca.I_NEXTRA] = 0, 0, 0, 0
    gapf, gapi = np.zeros((3, 0)), np.zeros((1, 0), dtype=np.int64)
    if path is None:
        return Packed(fp, ip, valve, np.zeros((2, 4), dtype=np.int64), gapf, gapi, gp)
    ln, hp = path.lines, path.heat
    ip[ca.I_PATH], ip[ca.I_NEXTRA] = 1, path.n_extra
    for key, index in ((ca.I_EXH, path.exhaust_index), (ca.I_SUP, path.supply_index)):
        ip[key] = -1 if index is None else index
    ip[ca.I_WALL] = -1 if path.wall_index is None else path.wall_index
    ip[ca.I_ANNAND] = 1 if hp.model == "annand" else 0
    if ln.has_exhaust:
        fp[ca.F_VE] = ln.exhaust_volume
    if ln.has_supply:
        fp[ca.F_VSL], fp[ca.F_DROOP] = ln.supply_volume, ln.regulator_droop
        fp[ca.F_CL], fp[ca.F_BL] = float(ln.supply_line_conductance), ln.supply_line_critical_ratio
        la, lc, lyl = (float(np.asarray(v)) for v in path.line_coefficients)
        fp[ca.F_LA], fp[ca.F_LC], fp[ca.F_LYL] = la, lc, lyl
    fp[ca.F_ANN_A], fp[ca.F_ANN_B] = hp.annand_a, hp.annand_b
    if path.wall_index is not None:
        fp[ca.F_CW], fp[ca.F_GW] = float(hp.wall_heat_capacity), hp.wall_conductance
    static = np.vstack(
        [path.static_conductance, path.static_ratio, *path.static_coefficients]
    ).reshape(5, -1)
    elem = np.hstack([valve, static])
    enodes = np.vstack(
        [
            np.concatenate([path.valve_from, path.static_from]),
            np.concatenate([path.valve_to, path.static_to]),
        ]
    ).astype(np.int64)
    if path.gaps is not None:
        ip[ca.I_NGAP] = path.gaps.height.size
        gapf = np.vstack([path.gaps.height, path.gaps.width, path.gaps.length])
        gapi = path.gap_piston.reshape(1, -1).astype(np.int64)
    return Packed(
        fp, ip, np.ascontiguousarray(elem), np.ascontiguousarray(enodes), gapf, gapi, gp
    )


class CompiledAir:
    """The compiled right-hand side and Jacobian of one rigid pneumatic engine.

    Parameters
    ----------
    engine : PneumaticEngine
        An engine without friction (:func:`choose_kernel` said "compiled").

    Attributes
    ----------
    compile_seconds : float
        Time spent loading (or compiling) the numba functions in this constructor [s].
    """

    def __init__(self, engine: Any) -> None:
        start = time.perf_counter()
        from rotcyl.coupled import compiled_air as ca
        from rotcyl.coupled.air_module import air_module
        from rotcyl.rigid.cache_lock import cache_lock
        from rotcyl.rigid.numeric import load_derivation

        self._ca = ca
        data = getattr(engine.rigid, "_data", None)
        with cache_lock("air-kernel"):  # one process compiles; another waits, then loads
            self._load(engine, air_module(data if data is not None else load_derivation()))
        self.compile_seconds = time.perf_counter() - start

    def _load(self, engine: Any, module: Any) -> None:
        """Bind the generated module's kernels to ``engine`` and call each once (compile
        or load them now, not inside a solve)."""
        from rotcyl.rigid.compiled_terms import parameters, unbalance_vector
        from rotcyl.rigid.kernel_cache import seal

        self._module = module
        self._rhs, self._aux, self._jac = module.rhs, module.aux, module.jac
        self._rhs_t, self._jac_t = module.rhs_t, module.jac_t
        self._diagnostics = module.diagnostics
        self.p, self.u = parameters(engine.config), unbalance_vector(engine.config)
        self.packed = pack(engine)
        self.scale = np.ascontiguousarray(engine.scale, dtype=float)
        self._args = self.packed.args()
        # the kernels' trailing arguments, bound once: p, u, then the packed arrays
        self._tail = (self.p, self.u, *self._args)
        z = engine.initial_state(0.3, 1.0) / self.scale
        self._warm_state = z
        # loaded in this process already (by another engine, or before this one forked)
        self._stepper_loaded = bool(module.bdf_advance.signatures)
        entries = (self._rhs, self._jac, self._aux, self._rhs_t, self._jac_t, self._diagnostics)
        if all(entry.signatures for entry in entries):
            # loaded in this process already (another engine of a map or a sweep): the
            # calls below would change nothing, and the seal was done then
            return
        every = np.arange(z.size, dtype=np.int64)
        for mode in range(3):  # compile (or load) now, not inside a solve
            self.rhs(z, mode)
            self.jac(z, mode, every)
            self.aux(z, mode)
            flat = self.flat_arguments(mode, every)
            self._rhs_t(0.0, z, *flat)
            self._jac_t(0.0, z, *flat)
        self._diagnostics(np.ascontiguousarray(z[None, :] * self.scale), 0, *self._tail)
        seal(Path(str(module.__file__)))  # the machine code numba just wrote: 0600

    def solver_functions(self, mode: int, dynamic: np.ndarray) -> tuple[Any, Any]:
        """``fun(t, z)`` and ``jac(t, z)`` in ``mode`` for scipy's solvers.

        The same values as :meth:`rhs` and :meth:`jac`, with one Python call fewer per
        evaluation (each calls the compiled entry point directly).
        """
        f_rhs, f_jac, scale, tail = self._rhs, self._jac, self.scale, self._tail

        def fun(t: float, z: FloatArray) -> FloatArray:
            return f_rhs(z, scale, mode, *tail)

        def jac(t: float, z: FloatArray) -> FloatArray:
            return f_jac(z, scale, mode, dynamic, *tail)

        return fun, jac

    def stepper(
        self,
        mode: int,
        dynamic: np.ndarray,
        events: tuple[str, ...],
        limits: tuple[float, float],
        extra: tuple[float, ...] = (),
    ) -> tuple[Any, tuple[Any, ...], FloatArray]:
        """The compiled BDF stepper's module, its hooks' arguments and the events' directions.

        Parameters
        ----------
        mode : int
            0 free, 1 held, 2 prescribed.
        dynamic : ndarray
            The Jacobian's non-zero columns.
        events : tuple of str
            Names of :meth:`event_table`, in order.
        limits : (float, float)
            Release threshold [N m] and minimum tank pressure [Pa].
        extra : tuple of float
            Further limits after the condensing temperature (a system's speed error:
            :data:`rotcyl.coupled.system_engine.STEPPER_HOOKS`).

        The first call in a process loads (or compiles) the stepper, timed into
        :attr:`compile_seconds`.

        Raises
        ------
        ValueError
            An event the hooks do not know, named with those they know.
        """
        from rotcyl.air.helmholtz import max_condensing_temperature

        table, signs = self.event_table()
        unknown = [name for name in events if name not in table]
        if unknown:
            raise ValueError(
                f"event {unknown[0]!r} is invalid on this engine's compiled stepper: allowed "
                f"are {', '.join(table)}"
            )
        t_gas = max_condensing_temperature("Air") if self.packed.gp.size else np.inf
        codes = np.array([table[name] for name in events], dtype=np.int64)
        args = (
            self.scale,
            int(mode),
            np.ascontiguousarray(dynamic, dtype=np.int64),
            codes,
            np.array([*limits, t_gas, *extra], dtype=float),
            *self._tail,
            *self.stepper_scratch(),
        )
        directions = np.array([signs[name] for name in events], dtype=float)
        if not self._stepper_loaded:
            start = time.perf_counter()
            self._warm_stepper(args)
            self.compile_seconds += time.perf_counter() - start
            self._stepper_loaded = True
        return self._module, args, directions

    def load_stepper(self) -> None:
        """Load (or compile) the compiled BDF stepper in this process now, as its first
        :meth:`stepper` would (processes forked from this one then have it loaded)."""
        self.stepper(0, np.arange(self.scale.size, dtype=np.int64), (), (0.0, 0.0))

    def event_table(self) -> tuple[dict[str, int], dict[str, float]]:
        """The events the stepper's hooks evaluate: their codes and directions by name
        (:data:`rotcyl.coupled.air_module.EVENT_CODES`)."""
        from rotcyl.coupled.air_module import EVENT_CODES, EVENT_DIRECTIONS

        return EVENT_CODES, EVENT_DIRECTIONS

    def stepper_scratch(self) -> tuple[FloatArray, ...]:
        """The hooks' scratch after the kernel's arguments (:data:`~rotcyl.coupled.air_module.STEPPER_HOOKS`)."""
        n = self.scale.size
        return (
            np.zeros(n),
            np.zeros(n),
            np.zeros(self._ca.D_LEAK + int(self.packed.ip[self._ca.I_NGAP])),
            np.zeros(4),
            np.full(n, np.nan),  # no right-hand side yet
            np.zeros(2),  # no regulator flash yet
        )

    def _warm_stepper(self, args: tuple[Any, ...]) -> None:
        """Compile (or load) the stepper's functions with a two-step run from the start state."""
        from rotcyl.coupled.bdf_solve import solve_bdf

        z = self._warm_state
        # every event code, and scratch of its own (the run's starts afresh)
        scratch = self.stepper_scratch()
        full = (*args[:3], np.arange(4, dtype=np.int64), *args[4 : -len(scratch)], *scratch)
        with np.errstate(all="ignore"):
            try:
                solve_bdf(self._module, z, (0.0, 1e-6), np.array([1e-6]), full,
                          np.array([-1.0, 1.0, -1.0, -1.0]), 1e-3, 1e-6,
                          slow_event=lambda k, t, y: 1.0, dynamic=args[2])  # fmt: skip
            except RuntimeError:
                pass  # a state the model cannot take: compiled all the same

    def lsoda_functions(self, mode: int, dynamic: np.ndarray) -> tuple[Any, Any, tuple[Any, ...]]:
        """``(fun, jac, args)`` in ``mode`` for ``odeint(fun, ..., args=args, Dfun=jac,
        tfirst=True)``: the compiled entry points themselves, called from LSODA's loop with
        no Python function between (:mod:`rotcyl.coupled.lsoda_loop`); the same values as
        :meth:`solver_functions` (both take the same arguments, ``dynamic`` among them)."""
        return self._rhs_t, self._jac_t, self.flat_arguments(mode, dynamic)

    def flat_arguments(self, mode: int, dynamic: np.ndarray) -> tuple[FloatArray, np.ndarray]:
        """The arguments of the generated ``rhs_t`` and ``jac_t`` in ``mode``, in two flat
        buffers (:func:`rotcyl.coupled.air_module.flat_arguments`)."""
        from rotcyl.coupled.air_module import flat_arguments

        return flat_arguments(mode, dynamic, self.scale, self.p, self.u, self._args)

    def rhs(self, z: FloatArray, mode: int) -> FloatArray:
        """dz/dt of the scaled state ``z`` in ``mode`` (0 free, 1 held, 2 prescribed)."""
        return self._rhs(z, self.scale, mode, *self._tail)

    def aux(self, z: FloatArray, mode: int, t: float = 0.0) -> FloatArray:
        """Net torque at rest [N m] and tank pressure [Pa] at the scaled state ``z``.

        ``t`` [s] is not used (no time-dependent loads: :mod:`rotcyl.coupled.system_engine`
        has them).
        """
        return self._aux(z, self.scale, mode, *self._tail)

    def diagnostics(
        self, y: FloatArray, mode: int, gap_names: tuple[str, ...]
    ) -> dict[str, FloatArray]:
        """The numpy ``evaluate``'s diagnostics at many unscaled states, stacked by key.

        Parameters
        ----------
        y : ndarray
            Unscaled states, shape (n_states, samples).
        mode : int
            0 free, 1 held, 2 prescribed.
        gap_names : tuple of str
            Names of the air path's gaps, in the kernel's order (``mdot_leak_<name>``).

        Returns
        -------
        dict of str to ndarray
            Every key of :meth:`rotcyl.coupled.engine.PneumaticEngine.evaluate`'s diagnostics
            that the config has (the friction state aside: no compiled friction), each
            with the samples along axis 0: shape (samples,) or (samples, 2).
        """
        ys = np.ascontiguousarray(y.T, dtype=float)
        return self.fields_of(self._diagnostics(ys, mode, *self._tail), gap_names)

    def fields_of(self, table: FloatArray, gap_names: tuple[str, ...]) -> dict[str, FloatArray]:
        """The diagnostics table of the kernel (a row per sample) by key (:meth:`diagnostics`)."""
        ca = self._ca
        ip = self.packed.ip
        fields = list(ca.DIAGNOSTICS)
        if ip[ca.I_TANK] != 0:
            fields += ca.TANK_DIAGNOSTICS
        if ip[ca.I_PATH] != 0:
            fields += ca.PATH_DIAGNOSTICS
            if ip[ca.I_EXH] >= 0:
                fields += ca.EXHAUST_LINE_DIAGNOSTICS
            if ip[ca.I_SUP] >= 0:
                fields += ca.SUPPLY_LINE_DIAGNOSTICS
            fields += [(f"mdot_leak_{name}", ca.D_LEAK + g, 1) for g, name in enumerate(gap_names)]
        return {
            key: table[:, first] if size == 1 else table[:, first : first + size]
            for key, first, size in fields
        }

    def jac(self, z: FloatArray, mode: int, dynamic: np.ndarray) -> FloatArray:
        """Forward-difference Jacobian of :meth:`rhs` over the ``dynamic`` columns."""
        return self._jac(z, self.scale, mode, dynamic, *self._tail)
