"""The coupled engine: rigid mechanism + two pneumatic chambers (+ an optional tank).

Equation of motion (``rotcyl.rigid.numeric.RigidModel`` supplies J, J', V', c, Q_mech)::

    J φ'' + ½ J' φ'² + V' + c φ' = Q_mech + Q_pneu,   Q_pneu = Σ (p_i - p_a) dV_i/dφ

State vector (internally scaled so that one ``atol`` suits every entry)::

    index  entry                                    unit   scale
    0      φ  block angle                           rad    1
    1      ω  block speed                           rad/s  1
    2, 3   m_1, m_2  chamber air mass               kg     m_ref = ρ(p_s, T_s) (V_swept + V_dead)
    4, 5   T_1, T_2  chamber air temperature        K      T_s
    6, 7   ∫ṁ_s,i dt  mass in through supply paths  kg     m_ref
    8, 9   ∫ṁ_e,i dt  mass out through exhausts     kg     m_ref
    10, 11 ∫(ṁ_s h_s* - ṁ_e h_e*) dt  enthalpy in   J      E_ref = p_s V_swept
    12, 13 ∫Q̇_wall dt  heat into the gas           J      E_ref
    14, 15 ∫(p_i - p_a) dV_i  indicated work        J      E_ref
    16     E_diss = ∫c ω² dt                        J      E_ref
    17     W_ext = ∫(Q_mech + Q_pneu + T_hold) ω dt J      E_ref
    18, 19 m_tank, T_tank (with a tank only)        kg, K  initial values

Entries 2.. are the *air block* of :mod:`rotcyl.coupled.drive`, whose ``AirDrive``
(valves, flows, chamber balances, tank) is shared with the elastic engine
(:mod:`rotcyl.coupled.elastic_engine`, the same block after its 2n mechanical states).
:class:`CoupledEngine` integrates either engine; :class:`PneumaticEngine` is the rigid one.

Modes:

* ``"free"``: the engine runs under its loads (the rigid model's Q_mech).
* ``"held"``: φ and ω are held (ω = 0) while the chambers fill: the start from rest.
  The shaft is released once Q_mech + Q_pneu - V' exceeds a small threshold.
* ``"prescribed"``: φ = φ0 + ω t at constant ω, as on a speed-controlled dynamometer.
  The holding torque T_hold = ½ J' ω² + V' + c ω - Q_mech - Q_pneu enters W_ext, so the
  energy balance stays a real check.

The chambers make the system stiff: the valve's filling time constant
τ ≈ V / (R T ∂ṁ/∂p) falls to microseconds in the clearance volume or with a large
conductance, far below the cycle time. An implicit method is needed; LSODA (default)
switches between Adams and BDF by itself and is the fastest here; Radau and BDF also
work.

Longer than 400 lines: :class:`CoupledEngine` (the integrator of both engines, its modes and
release) and :class:`PneumaticEngine` (its rigid mechanism) share the scaled state layout
tabled above, which is defined once, here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from rotcyl.air import chamber
from rotcyl.air.gas import CoolPropAir
from rotcyl.config.air import Pneumatics, Tank
from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.air_pack import MODES, CompiledAir, choose_kernel
from rotcyl.coupled.drive import AirDrive, AirLayout
from rotcyl.coupled.events import NO_GRACE, SpeedGrace, event_function
from rotcyl.coupled.lsoda_loop import OPTIONS as LSODA_OPTIONS
from rotcyl.coupled.lsoda_loop import lsoda_segment, segment_while_positive
from rotcyl.coupled.samples import Diagnostics
from rotcyl.errors import ConfigError, SolverError
from rotcyl.loads import AppliedLoads, reaction_columns
from rotcyl.loads.friction import COUPLES, FrictionLaw, FrictionState, breakaway_torque
from rotcyl.loads.system import system_of
from rotcyl.loads.system_kernel import D_ALPHA, D_QREST, N_DIAG
from rotcyl.progress import ProgressFn, timed_rhs
from rotcyl.rigid.columns import mechanism_columns
from rotcyl.rigid.numeric import FloatArray, RigidModel
from rotcyl.rigid.shaking import shaking_columns
from rotcyl.rigid.solve import quiet_solver, warned

Mode = Literal["free", "held", "prescribed"]

PHI, OMEGA = 0, 1
MASS, TEMP = slice(2, 4), slice(4, 6)
M_SUPPLY, M_EXHAUST = slice(6, 8), slice(8, 10)
ENTHALPY, HEAT, WORK = slice(10, 12), slice(12, 14), slice(14, 16)
E_DISS, W_EXT = 16, 17
M_TANK, T_TANK = 18, 19
IMPLICIT_METHODS = ("LSODA", "Radau", "BDF")


@dataclass
class Segment:
    """One integrated piece of a run (internal): sample times and unscaled states."""

    t: FloatArray
    y: FloatArray
    mode: Mode


class CoupledEngine:
    """A mechanism driven by an :class:`AirDrive`: the integration shared by the engines.

    A subclass sets :attr:`model_name` and :attr:`omega_index` and provides ``evaluate``
    (the right-hand side and its diagnostics, which include ``net_torque_at_rest`` in
    held mode, ``p_tank`` with a tank), ``dynamic_indices`` and ``mechanical_columns``.
    """

    model_name = "coupled"
    omega_index = OMEGA

    def __init__(
        self,
        config: EngineConfig,
        layout: AirLayout,
        mechanical_scale: ArrayLike,
        start_chambers: tuple[ArrayLike, ArrayLike] | None,
    ) -> None:
        self.drive = AirDrive(config)  # refuses a config without [pneumatics]
        self.config, self.layout = config, layout
        self.pn: Pneumatics = self.drive.pn
        self.tank: Tank | None = config.tank
        self.start_chambers = (
            None
            if start_chambers is None
            else tuple(np.array(v, dtype=float).reshape(2) for v in start_chambers)
        )
        d = self.drive
        self.gas, self.geometry, self.p_amb, self.h_amb = d.gas, d.geometry, d.p_amb, d.h_amb
        self.p_supply_nominal, self.h_supply = d.p_supply_nominal, d.h_supply
        self.critical_ratios, self.flow_coefficients = d.critical_ratios, d.flow_coefficients
        self.release_threshold = d.release_threshold
        if self.tank is not None:
            self.tank_mass0 = d.tank_mass0
        self.scale = d.scale(layout, mechanical_scale)
        self.n_states = self.scale.size

    def evaluate(
        self, y: FloatArray, mode: Mode, strict: bool = False, t: float = 0.0
    ) -> tuple[FloatArray, dict[str, Any]]:
        """Time derivative of the unscaled state at time ``t`` [s] and the diagnostics."""
        raise NotImplementedError

    def dynamic_indices(self, mode: Mode) -> list[int]:
        """States whose Jacobian columns are not zero in ``mode`` (the rest never feed back)."""
        raise NotImplementedError

    def mechanical_columns(
        self, t: FloatArray, y: FloatArray, diags: Diagnostics
    ) -> dict[str, FloatArray]:
        """Result columns of the mechanism (base columns, energies) from sampled states."""
        raise NotImplementedError

    def sampled_diagnostics(
        self, y: FloatArray, mode: Mode, t: FloatArray | None = None
    ) -> Diagnostics | None:
        """The strict diagnostics of sampled states from a compiled kernel, stacked by key.

        ``y``: unscaled states, shape (n_states, samples), at times ``t`` [s] (the load laws
        and the controller's profile depend on them). None (here): no compiled path,
        the samples are evaluated one by one with the numpy ``evaluate`` (see
        :func:`rotcyl.coupled.run.sampled_states`).
        """
        return None

    def outside_gas(
        self, y: FloatArray, mode: Mode, t: float = 0.0
    ) -> tuple[str, float, float, str]:
        """The first chamber (or the tank) whose air is not a single-phase gas state.

        Parameters
        ----------
        y : ndarray
            Unscaled state.
        mode : {"free", "held", "prescribed"}
            Shaft mode (sets the volumes of the elastic engine's chambers).

        Returns
        -------
        where, p, T, reason : str, float, float, str
            ``"chamber 1"``, ``"chamber 2"``, ``"tank"`` or the supply line behind the
            tank's regulator, its pressure [Pa] and
            temperature [K], and why (see :meth:`rotcyl.air.gas.CoolPropAir.outside_gas`);
            ``("", nan, nan, "")`` when every state is a gas.
        """
        _, d = self.evaluate(y, mode, t=t)
        places = [
            (f"chamber {i + 1}", float(d["m"][i] / d["V"][i]), float(d["T"][i]), float(d["p"][i]))
            for i in (0, 1)
        ]
        if self.tank is not None:
            places.append(
                ("tank", d["m_tank"] / self.tank.volume, float(d["T_tank"]), float(d["p_tank"]))
            )
        for line, p_key in (("exhaust", "p_exhaust"), ("supply", "p_valve_inlet")):
            if f"m_{line}_line" in d:  # the air path's line volumes (rotcyl.air.path)
                volume = getattr(self.drive.path.lines, f"{line}_volume")
                rho = float(d[f"m_{line}_line"]) / volume
                places.append(
                    (f"the {line} line", rho, float(d[f"T_{line}_line"]), float(d[p_key]))
                )
        for where, rho, temp, p in places:
            reason = self.gas.outside_gas(rho, temp)
            if reason:
                return where, p, temp, reason
        if self.tank is not None:  # the air behind the regulator (isenthalpic throttling)
            p_s, t_s = float(d["p_supply"]), float(d["T_supply"])
            reason = self.gas.pt_outside_gas(p_s, t_s)
            if reason:
                return "the supply line behind the regulator", p_s, t_s, reason
        return "", float("nan"), float("nan"), ""

    def stall_speed(self, y: FloatArray) -> float:
        """The speed whose fall through 0 is a stall [rad/s]: the block's, ω."""
        return float(y[self.omega_index])

    def solver_facts(self) -> dict[str, Any]:
        """Facts about the mechanism for ``result.solver`` (none for the rigid engine)."""
        return {}

    def integrate(
        self,
        y0: FloatArray,
        t_span: tuple[float, float],
        t_eval: FloatArray,
        mode: Mode,
        *,
        method: str = "LSODA",
        rtol: float = 1e-8,
        atol: float = 1e-10,
        events: tuple[str, ...] = (),
        progress: ProgressFn | None = None,
        **options: Any,
    ) -> tuple[Segment, str | None, float]:
        """Integrate from an unscaled state; stop at the first terminal event.

        Parameters
        ----------
        y0 : ndarray
            Unscaled initial state.
        t_span : (float, float)
            Start and end time [s].
        t_eval : ndarray
            Sample times within ``t_span`` [s].
        mode : {"free", "held", "prescribed"}
            Shaft mode.
        method, rtol, atol
            ``solve_ivp`` settings; ``atol`` applies to the scaled state.
        events : tuple of str
            Any of ``"stall"`` (:meth:`stall_speed` falls through 0), ``"release"`` (the net torque on the
            held shaft exceeds the threshold), ``"depleted"`` (tank pressure reaches
            ``tank.minimum_pressure``). With CoolProp air a ``"gas_range"`` event is
            always added: a chamber or tank state leaving the single-phase gas region
            (two-phase, liquid, below the equation's lowest temperature, p <= 0) ends
            the run with a SolverError naming it, the time, p and T.
        progress : callable, optional
            Handed t / ``t_span[1]`` [-] as the solve goes (throttled,
            :func:`rotcyl.progress.timed_rhs`); it never changes the solve.
        **options
            Passed to ``solve_ivp`` (e.g. ``max_step``).

        Returns
        -------
        segment : Segment
            Samples (the event state appended when an event ended it).
        event : str or None
            The event that ended the segment.
        t_stop : float
            Time the segment ended [s].

        Raises
        ------
        SolverError
            When ``solve_ivp`` fails, the solution is non-finite or unphysical, or a
            CoolProp state leaves the gas region.
        """
        scale = self.scale
        # CoolProp air: stop where a state leaves the single-phase gas region (an event
        # checked at every accepted step; CoolProp would go on with two-phase states)
        names = (*events, "gas_range") if isinstance(self.gas, CoolPropAir) else events
        integrator = "solve_ivp"
        if method == "BDF" and self.compiled_stepper_ready(names):
            from rotcyl.coupled.bdf_solve import integrate_engine

            integrator = "the compiled BDF stepper"
            t, z, event, t_stop, z_event = integrate_engine(
                self, y0, t_span, t_eval, mode, names, rtol, atol, progress, options
            )
        else:
            t, z, event, t_stop, z_event = self._integrate_scipy(
                y0, t_span, t_eval, mode, names, method, rtol, atol, progress, options
            )
        if event is not None:
            if event == "gas_range":
                self._refuse_state(t_stop, z_event * scale, mode, z[:, -1] * scale)
            if t.size == 0 or t[-1] < t_stop:
                t = np.append(t, t_stop)
                z = np.column_stack([z, z_event])
        else:
            t_stop = float(t_span[1])
        y = z * scale[:, None]
        if not np.all(np.isfinite(y)):
            raise SolverError(f"{integrator} failed: non-finite solution (method {method})")
        lay = self.layout
        if t.size and (np.any(y[lay.mass] <= 0.0) or np.any(y[lay.temp] <= 0.0)):
            raise SolverError(
                f"{integrator} failed: non-physical chamber state (mass or temperature <= 0, "
                f"method {method})"
            )
        return Segment(t=t, y=y, mode=mode), event, t_stop

    def _integrate_scipy(
        self,
        y0: FloatArray,
        t_span: tuple[float, float],
        t_eval: FloatArray,
        mode: Mode,
        names: tuple[str, ...],
        method: str,
        rtol: float,
        atol: float,
        progress: ProgressFn | None,
        options: dict[str, Any],
    ) -> tuple[FloatArray, FloatArray, str | None, float, FloatArray | None]:
        """``solve_ivp``: samples, scaled states, the event, its time and state (or None)."""
        scale = self.scale
        kernel = self.compiled_kernel(mode)
        if kernel is not None:  # the numba right-hand side and Jacobian (simulation.kernel)
            rhs, jac, aux = kernel
        else:
            aux = None

            def rhs(t: float, z: FloatArray) -> FloatArray:
                dy, _ = self.evaluate(z * scale, mode, t=t)
                return dy / scale

            dynamic = self.dynamic_indices(mode)

            def jac(t: float, z: FloatArray) -> FloatArray:
                f0 = rhs(t, z)
                out = np.zeros((z.size, z.size))
                for j in dynamic:
                    step = 1.5e-8 * max(abs(z[j]), 1e-6)
                    zj = z.copy()
                    zj[j] += step
                    out[:, j] = (rhs(t, zj) - f0) / step
                return out

        funcs = [event_function(self, name, mode, aux) for name in names]
        loop = method == "LSODA" and set(options) <= LSODA_OPTIONS
        if loop and names in ((), ("stall",)):
            # LSODA's own step loop (rotcyl.coupled.lsoda_loop), calling the compiled
            # kernel itself where there is one; a stall to locate: only if none happens
            fun, dfun, args = self.lsoda_functions(mode) or (rhs, jac, ())
            fun = timed_rhs(fun, float(t_span[1]), progress)
            if not names:
                t, z = lsoda_segment(fun, dfun, t_span, y0 / scale, t_eval, rtol, atol, args,
                                     **options)
                return t, z, None, float(t_span[1]), None
            found = segment_while_positive(lambda z: self.stall_speed(z * scale), fun, dfun,
                                           t_span, y0 / scale, t_eval, rtol, atol, args,
                                           **options)
            if found is not None:
                return *found, None, float(t_span[1]), None
        # the solver's and numpy's warnings (LSODA's convergence failures, an overflow) are
        # not printed: a failure reports the first of them in its one line
        with quiet_solver() as caught:
            try:
                sol = solve_ivp(
                    timed_rhs(rhs, float(t_span[1]), progress),
                    t_span,
                    y0 / scale,
                    method=method,
                    t_eval=t_eval,
                    rtol=rtol,
                    atol=atol,
                    events=funcs or None,
                    jac=jac,
                    **options,
                )
            except (ValueError, ZeroDivisionError, FloatingPointError, np.linalg.LinAlgError) as exc:
                raise SolverError(f"solve_ivp failed: {exc} (method {method}){warned(caught)}") from exc
        if sol.status == -1 or not sol.success:
            raise SolverError(f"solve_ivp failed: {sol.message} (method {method}){warned(caught)}")
        if sol.status == 1:
            for name, te, ye in zip(names, sol.t_events, sol.y_events, strict=True):
                if te.size:
                    return sol.t, sol.y, name, float(te[0]), ye[0]
        return sol.t, sol.y, None, float(t_span[1]), None

    def compiled_stepper_ready(self, events: tuple[str, ...]) -> bool:
        """Whether ``method = "BDF"`` with ``events`` runs in the compiled stepper (False
        here: solve_ivp)."""
        return False

    def _refuse_state(self, t: float, y: FloatArray, mode: Mode, before: FloatArray) -> None:
        """Raise the one-line error of a state that left the gas region at time ``t`` [s].

        ``y`` is the event's root; ``before``, the last sample before it. The root lies
        within the root finder's tolerance of the boundary, on either side: when it is
        still a gas, the state a little further along (``y + f (y - before)``, f = 1e-9,
        1e-6, 1e-3) is named.
        """
        where, p, temp, reason = self.outside_gas(y, mode)
        for fraction in (1e-9, 1e-6, 1e-3):
            if where:
                break
            where, p, temp, reason = self.outside_gas(y + fraction * (y - before), mode)
        if not where:
            where, reason = "a chamber", "at the edge of the single-phase gas region"
        raise SolverError(
            f"the air in {where} left the single-phase gas region of CoolProp air at "
            f"t = {t:.6g} s: p = {p:.4g} Pa, T = {temp:.4g} K ({reason}); the model holds "
            "for gaseous air only"
        )

    def compiled_kernel(self, mode: Mode) -> tuple[Any, Any, Any] | None:
        """``(rhs, jac, aux)`` of the compiled kernel in ``mode``, or None for the numpy path.

        ``rhs(t, z)`` and ``jac(t, z)`` act on the scaled state as ``solve_ivp`` wants;
        ``aux(z, mode)`` gives the net torque at rest [N m] and the tank pressure [Pa]
        (the events). None here: the numpy ``evaluate`` (a subclass may compile).
        """
        return None

    def lsoda_functions(self, mode: Mode) -> tuple[Any, Any, tuple[Any, ...]] | None:
        """``(rhs, jac, args)`` of the compiled kernel for ``odeint``
        (:meth:`rotcyl.coupled.air_pack.CompiledAir.lsoda_functions`), or None: the
        functions of :meth:`integrate` (a subclass with a compiled kernel gives them)."""
        return None


class PneumaticEngine(CoupledEngine):
    """Right-hand side and bookkeeping of the coupled rigid engine.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads, simulation settings and the drive: ``[pneumatics]`` and,
        optionally, ``[tank]`` (a finite tank behind a regulator; constant supply
        without it). Another drive: :meth:`~rotcyl.config.parameters.EngineConfig.with_drive`.
    rigid : RigidModel, optional
        The compiled rigid model of ``config`` (compiled here if omitted).
    start_chambers : (array_like, array_like), optional
        Air mass [kg] and temperature [K] of both chambers at the start of a run
        (default: ambient air at the start angle's volumes), e.g. a cyclic state.
    """

    model_name = "rigid-pneumatic"
    omega_index = OMEGA

    def __init__(
        self,
        config: EngineConfig,
        *,
        rigid: RigidModel | None = None,
        start_chambers: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        super().__init__(config, AirLayout(2), [1.0, 1.0], start_chambers)
        self.rigid = rigid if rigid is not None else RigidModel(config)
        self.friction = FrictionLaw(config) if config.friction.any else None
        #: "compiled" or "numpy": the right-hand side integrate uses (simulation.kernel)
        self.kernel = choose_kernel(config)
        self._compiled: CompiledAir | None = None
        #: the compiled BDF stepper's counters over this engine's runs (rotcyl.coupled.bdf_solve)
        self.stepper_counts = {"steps": 0, "nfev": 0, "njev": 0, "nlu": 0}
        #: load laws, vehicle, controller (rotcyl.coupled.system_engine): their five states
        #: follow the engine's, from ``sys_base``
        self.system = system_of(config)
        self.sys_base = self.n_states
        #: the band [m/s or rad/s] and grace (when it is not judged) of the ``speed_error``
        #: event (a range run sets them; rotcyl.coupled.events.speed_error_event)
        self.speed_tolerance = float("inf")
        self.speed_grace: SpeedGrace = NO_GRACE
        if self.system is not None:
            from rotcyl.coupled.system_engine import system_scale

            if self.friction is not None:
                raise ConfigError(
                    "[friction] is invalid with load laws, [vehicle] or [control] on the "
                    "compressed-air engine: allowed is one of the two"
                )
            self.scale = np.concatenate([self.scale, system_scale(self)])
            self.n_states = self.scale.size

    def compiled_air(self) -> CompiledAir:
        """The numba right-hand side of this engine (built, or loaded from cache, once)."""
        if self._compiled is None:
            if self.system is not None:
                from rotcyl.coupled.system_engine import SystemAir

                self._compiled = SystemAir(self)
            else:
                self._compiled = CompiledAir(self)
        return self._compiled

    def compiled_kernel(self, mode: Mode) -> tuple[Any, Any, Any] | None:
        """The compiled ``(rhs, jac, aux)`` in ``mode`` when ``self.kernel`` is "compiled"."""
        if self.kernel != "compiled":
            return None
        air = self.compiled_air()
        code = MODES[mode]
        dynamic = np.array(self.dynamic_indices(mode), dtype=np.int64)
        rhs, jac = air.solver_functions(code, dynamic)

        last: list[Any] = [None, None]  # (mode, time and state bytes, aux) of the latest call

        def aux(z: FloatArray, which: Mode, t: float = 0.0) -> FloatArray:
            # the events of one step ask at the same state: evaluate the kernel once
            key = (which, t, z.tobytes())
            if key != last[0]:
                last[0], last[1] = key, air.aux(z, MODES[which], t)
            return last[1]

        return rhs, jac, aux

    def compiled_stepper_ready(self, events: tuple[str, ...]) -> bool:
        """Whether ``method = "BDF"`` with ``events`` runs in the compiled stepper: on the
        compiled kernel, whose hooks know every event
        (:meth:`rotcyl.coupled.air_pack.CompiledAir.event_table`; one they cannot evaluate
        is an error there, :func:`rotcyl.coupled.bdf_solve.integrate_engine`)."""
        return self.kernel == "compiled"

    def lsoda_functions(self, mode: Mode) -> tuple[Any, Any, tuple[Any, ...]] | None:
        """The compiled kernel's ``(rhs, jac, args)`` for ``odeint`` when ``self.kernel``
        is "compiled" and there is no system (:meth:`CoupledEngine.lsoda_functions`; a
        system's kernel takes the time and its Jacobian alone the dynamic columns, so its
        runs call it through :meth:`compiled_kernel`'s functions)."""
        if self.kernel != "compiled" or self.system is not None:
            return None
        dynamic = np.array(self.dynamic_indices(mode), dtype=np.int64)
        return self.compiled_air().lsoda_functions(MODES[mode], dynamic)

    def sampled_diagnostics(
        self, y: FloatArray, mode: Mode, t: FloatArray | None = None
    ) -> Diagnostics | None:
        """The compiled kernel's diagnostics of all samples in one call (None on numpy).

        The same keys and values (to rounding) as the numpy ``evaluate`` at each sample
        (``tests/coupled/test_compiled_columns.py``). Real-gas states are not checked here: the
        ``gas_range`` event of :meth:`integrate` has ended the run at any state outside
        the gas region.
        """
        if self.kernel != "compiled":
            return None
        names = tuple(self.drive.path.gap_names) if self.drive.path is not None else ()
        if self.system is not None:
            return self.compiled_air().diagnostics(y, MODES[mode], names, t)  # type: ignore[call-arg]
        return self.compiled_air().diagnostics(y, MODES[mode], names)

    def solver_facts(self) -> dict[str, Any]:
        """The kernel that ran ("compiled" or "numpy") and the compiled one's load time [s]."""
        facts: dict[str, Any] = {"kernel": self.kernel}
        if self._compiled is not None:
            facts["compile_seconds"] = self._compiled.compile_seconds
        if self.stepper_counts["steps"]:
            facts["integrator"] = "compiled BDF"
            facts.update({f"bdf_{k}": v for k, v in self.stepper_counts.items()})
        return facts

    def initial_state(self, phi0: float, omega0: float) -> FloatArray:
        """Unscaled initial state: chambers at ambient air (or ``start_chambers``).

        Parameters
        ----------
        phi0 : float
            Block angle [rad].
        omega0 : float
            Block speed [rad/s].
        """
        y = np.zeros(self.n_states)
        y[PHI], y[OMEGA] = phi0, omega0
        volume, _ = self.geometry.volumes(phi0)
        self.drive.initial_air(y, self.layout, volume, self.start_chambers)
        return y

    def dynamic_indices(self, mode: Mode) -> list[int]:
        """φ, ω (not when held), the chambers' m and T, and the tank's."""
        air = [2, 3, 4, 5] + ([M_TANK, T_TANK] if self.tank is not None else [])
        air += self.drive.extra_dynamic(self.layout)  # line volumes and walls, if any
        if self.system is not None and self.system.controlled:
            air.append(self.sys_base)  # the controller's integral feeds back
        return air if mode == "held" else [PHI, OMEGA, *air]

    def evaluate(
        self, y: FloatArray, mode: Mode, strict: bool = False, t: float = 0.0
    ) -> tuple[FloatArray, dict[str, Any]]:
        """Time derivative of the unscaled state and the diagnostic quantities.

        Parameters
        ----------
        y : ndarray
            Unscaled state (see the module docstring).
        mode : {"free", "held", "prescribed"}
            How the shaft moves.
        strict : bool
            Raise when a real-gas state lies outside the equation of state (always for
            sampled states); otherwise solver trial iterates get ideal-gas values.
        t : float
            Time [s], for the load laws and the controller's profile (:attr:`system`).

        Returns
        -------
        dy : ndarray
            dy/dt, unscaled.
        diag : dict
            Pressures, temperatures, flows, torques at this state (SI).
        """
        phi = float(y[PHI])
        omega = 0.0 if mode == "held" else float(y[OMEGA])
        volume, dvolume = self.geometry.volumes(phi)
        dy = np.zeros_like(y)
        sys_diag, actuator = None, {}
        if self.system is not None:  # the controller's actuator first: it sets the drive
            sys_diag = np.zeros(N_DIAG)
            u = self.system.actuator_at_into(t, omega, float(y[self.sys_base]), sys_diag)
            actuator = self.system.drive_settings(u)
        diag = self.drive.rates(
            y, dy, self.layout, phi, volume, dvolume * omega, strict, omega=omega, **actuator
        )
        q_pneu = float(chamber.pneumatic_torque(diag["p"], dvolume, self.p_amb))

        j, dj, v_pot, dv, c, q_mech = self.rigid.terms_at(phi)
        hold = 0.0
        q_f, static = 0.0, 0.0  # friction: generalised force [N m], breakaway torque at rest
        if self.friction is not None:
            alpha, q_f, static, diag["friction"] = self._friction(
                phi,
                omega,
                mode,
                diag["p"],
                q_mech + q_pneu - 0.5 * dj * omega**2 - dv - c * omega,
                j,
                strict,
            )
        q_sys = 0.0  # the system's generalised force on the block (vehicle, laws, drive)
        if sys_diag is not None:
            q_sys = self.system.shaft(  # type: ignore[union-attr]
                t, omega, q_mech + q_pneu - 0.5 * dj * omega**2 - dv - c * omega, j,
                mode == "free", y, dy, self.sys_base, sys_diag,
            )
            diag["system"] = sys_diag
        if mode == "free":
            alpha = (q_mech + q_pneu + q_f + q_sys - 0.5 * dj * omega**2 - dv - c * omega) / j
            if sys_diag is not None:
                alpha = float(sys_diag[D_ALPHA])  # the kernel's: the vehicle's own algebra
            dy[PHI], dy[OMEGA] = omega, alpha
        else:
            alpha = 0.0
            hold = 0.5 * dj * omega**2 + dv + c * omega - q_mech - q_pneu - q_f - q_sys
            dy[PHI] = omega
        dy[E_DISS] = c * omega**2 - q_f * omega
        dy[W_EXT] = (q_mech + q_pneu + q_sys + hold) * omega
        # at rest: the system's forces without the vehicle's inertia and drive losses
        net = q_mech + q_pneu - dv + (0.0 if sys_diag is None else float(sys_diag[D_QREST]))
        diag.update(
            dV=dvolume,
            torque_pneumatic=q_pneu,
            torque_hold=hold,
            net_torque_at_rest=net
            if static == 0.0
            else float(np.sign(net)) * max(abs(net) - static, 0.0),
            alpha=alpha,
            J=j,
            V_pot=v_pot,
        )
        return dy, diag

    def _friction(
        self,
        phi: float,
        omega: float,
        mode: Mode,
        pressure: FloatArray,
        q0: float,
        j: float,
        sampled: bool,
    ) -> tuple[float, float, float, FrictionState]:
        """Friction at one state (``rotcyl.loads.friction``): phi'', Q_f, breakaway torque.

        ``sampled``: a sampled state, whose reactions the columns need (a right-hand side
        skips them where phi'' does not depend on them).

        Free: phi'' and the loads consistent with each other. Held or prescribed: the loads
        at phi'' = 0 (the holding torque carries them). The breakaway torque is the static
        friction at rest (coefficients times ``friction.breakaway``), by which the net torque
        at rest must exceed zero before a held shaft is released.
        """
        law = self.friction
        gauge = (pressure[0] - self.p_amb, pressure[1] - self.p_amb)
        gas = AppliedLoads(axial_piston=-(pressure[0] - pressure[1]) * self.geometry.piston_area)
        p, w = np.asarray(phi), np.asarray(omega)
        if mode == "free":
            st = law.solve(
                p, w, lambda _p, _w: (np.asarray(q0), np.asarray(j)), gas, gauge, sampled
            )
        else:
            st = law.solve(
                p, w, lambda _p, _w: (np.asarray(0.0), np.asarray(np.inf)), gas, gauge, sampled
            )
        static = 0.0
        if mode == "held":
            static = float(breakaway_torque(law, p, gas, gauge))
        return float(st.alpha), float(st.generalized_force), static, st

    def mechanical_columns(
        self, t: FloatArray, y: FloatArray, diags: Diagnostics
    ) -> dict[str, FloatArray]:
        """The rigid mechanism's columns: kinematics, energies and ``reduced_inertia``.

        Parameters
        ----------
        t : ndarray
            Sample times [s].
        y : ndarray
            Unscaled states, shape (n_states, samples).
        diags : mapping
            ``evaluate`` diagnostics of the samples, stacked by key
            (:mod:`rotcyl.coupled.samples`).
        """
        alpha = np.array(diags["alpha"], dtype=float)
        j = np.array(diags["J"], dtype=float)
        phi, omega = y[PHI], y[OMEGA]
        columns = mechanism_columns(self.config, t, phi, omega, alpha)
        columns.update(
            energy_kinetic=0.5 * j * omega**2,
            energy_potential=np.array(diags["V_pot"], dtype=float),
            energy_dissipated=y[E_DISS],
            work_external=y[W_EXT],
            reduced_inertia=j,
        )
        columns.update(shaking_columns(self.config, phi, omega, alpha))
        # the joint reactions, the gas force -(p1 - p2) A on the piston unit and a holding
        # torque (shaft held or prescribed) on the block included (rotcyl.loads)
        pressure = np.array(diags["p"], dtype=float).T
        hold = np.array(diags["torque_hold"], dtype=float)
        table = None
        if self.system is not None:  # the laws', the vehicle's and a drive's torques
            table = np.asarray(diags["system"], dtype=float)
            hold = hold + self.system.applied(table)["torque_O"]
            z = y[self.sys_base : self.sys_base + self.system.n_states]
            columns.update(self.system.columns(table, z, phi))
        applied = AppliedLoads(
            axial_piston=-(pressure[0] - pressure[1]) * self.geometry.piston_area,
            torque_O=hold,
        )
        if self.friction is None:
            reactions = reaction_columns(self.config, phi, omega, alpha, applied)
            if self.system is not None and table is not None:
                reactions = self.system.with_shaft_torques(reactions, table)
            columns.update(reactions)
            return columns
        # with friction: each sample's consistent reactions and the couples' losses
        states = list(diags["friction"])
        for k in states[0].reactions:
            columns[k] = np.array([float(st.reactions[k]) for st in states])
        for couple in COUPLES:
            columns[f"power_loss_{couple}"] = np.array([float(st.losses[couple]) for st in states])
        return columns
