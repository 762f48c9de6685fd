"""The coupled engine: rigid mechanism + two pneumatic chambers (+ an optional tank).

Equation of motion (``rotcyl.numeric.RigidModel`` supplies J, J', V', c, Q_mech)::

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
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Literal

import numpy as np
from numpy.typing import ArrayLike
from scipy.integrate import solve_ivp

from rotcyl.numeric import FloatArray, RigidModel
from rotcyl.parameters import EngineConfig
from rotcyl.pneumatics import chamber, flow, valve
from rotcyl.pneumatics.config import Pneumatics, Tank, check_tank
from rotcyl.pneumatics.gas import make_gas
from rotcyl.simulate import SolverError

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


class PneumaticEngine:
    """Right-hand side and bookkeeping of the coupled engine.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, loads and simulation settings.
    pneumatics : Pneumatics
        The drive.
    tank : Tank, optional
        A finite tank behind a regulator; constant supply if omitted.
    rigid : RigidModel, optional
        The compiled rigid model of ``config`` (compiled here if omitted).
    start_chambers : (array_like, array_like), optional
        Air mass [kg] and temperature [K] of both chambers at the start of a run
        (default: ambient air at the start angle's volumes), e.g. a cyclic state.
    """

    def __init__(
        self,
        config: EngineConfig,
        pneumatics: Pneumatics,
        tank: Tank | None = None,
        rigid: RigidModel | None = None,
        start_chambers: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        if tank is not None:
            check_tank(pneumatics, tank)
        self.config = config
        self.pn = pneumatics
        self.tank = tank
        self.rigid = rigid if rigid is not None else RigidModel(config)
        self.start_chambers = (
            None
            if start_chambers is None
            else tuple(np.array(v, dtype=float).reshape(2) for v in start_chambers)
        )
        self.gas = make_gas(pneumatics.gas)
        self.geometry = chamber.ChamberGeometry(
            bore=config.geometry.bore,
            crank_radius=config.geometry.crank_radius,
            dead_volume=pneumatics.dead_volume,
        )
        pn = pneumatics
        self.p_amb = pn.ambient_pressure
        self.h_amb = float(self.gas.enthalpy(pn.ambient_pressure, pn.ambient_temperature))
        p_s = tank.regulator_pressure if tank is not None else pn.supply_pressure
        t_s = tank.initial_temperature if tank is not None else pn.supply_temperature
        self.p_supply_nominal = p_s
        self.h_supply = float(self.gas.enthalpy(pn.supply_pressure, pn.supply_temperature))
        v_max = self.geometry.swept_volume + pn.dead_volume
        m_ref = float(self.gas.density(p_s, t_s)) * v_max
        e_ref = p_s * self.geometry.swept_volume
        n = 20 if tank is not None else 18
        scale = np.ones(n)
        scale[MASS] = scale[M_SUPPLY] = scale[M_EXHAUST] = m_ref
        scale[TEMP] = t_s
        scale[ENTHALPY] = scale[HEAT] = scale[WORK] = e_ref
        scale[E_DISS] = scale[W_EXT] = e_ref
        if tank is not None:
            self.tank_mass0 = float(
                self.gas.density(tank.initial_pressure, tank.initial_temperature)
            )
            self.tank_mass0 *= tank.volume
            scale[M_TANK] = self.tank_mass0
            scale[T_TANK] = tank.initial_temperature
        self.scale = scale
        self.n_states = n
        self.critical_ratios = np.array(
            [pn.supply_critical_ratio] * 2 + [pn.exhaust_critical_ratio] * 2
        )
        self.flow_coefficients = flow.laminar_coefficients(self.critical_ratios)
        self.release_threshold = 1e-9 * (p_s - self.p_amb) * 2.0 * self.geometry.crank_radius
        self.release_threshold *= self.geometry.piston_area

    # ------------------------------------------------------------------ states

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
        t_a = self.pn.ambient_temperature
        y[MASS] = self.gas.density(self.p_amb, t_a) * volume
        y[TEMP] = t_a
        if self.start_chambers is not None:
            y[MASS], y[TEMP] = self.start_chambers
        if self.tank is not None:
            y[M_TANK] = self.tank_mass0
            y[T_TANK] = self.tank.initial_temperature
        return y

    def evaluate(
        self, y: FloatArray, mode: Mode, strict: bool = False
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

        Returns
        -------
        dy : ndarray
            dy/dt, unscaled.
        diag : dict
            Pressures, temperatures, flows, torques at this state (SI).
        """
        pn, geo = self.pn, self.geometry
        phi = float(y[PHI])
        omega = 0.0 if mode == "held" else float(y[OMEGA])
        m_floor = 1e-12 * self.scale[2]
        mass = np.maximum(y[MASS], m_floor)
        temp = np.maximum(y[TEMP], 1.0)
        volume, dvolume = geo.volumes(phi)
        state = self.gas.state(mass / volume, temp, strict)

        dy = np.zeros_like(y)
        if self.tank is not None:
            m_t = max(float(y[M_TANK]), m_floor)
            t_t = max(float(y[T_TANK]), 1.0)
            tank_state = self.gas.state(m_t / self.tank.volume, t_t, strict)
            p_tank = float(tank_state.p)
            p_s = min(self.tank.regulator_pressure, p_tank)
            h_s = float(tank_state.h)
            try:
                t_s = float(self.gas.temperature_ph(p_s, h_s))
            except ValueError:
                if strict:
                    raise
                t_s = t_t  # a trial iterate outside the real-gas range (see gas.state)
        else:
            p_s, h_s, t_s = pn.supply_pressure, self.h_supply, pn.supply_temperature

        f_supply, f_exhaust = valve.open_fractions(phi, pn)
        mdot = flow.mass_flow(
            np.array([p_s, p_s, state.p[0], state.p[1]]),
            np.array([t_s, t_s, temp[0], temp[1]]),
            np.array([state.p[0], state.p[1], self.p_amb, self.p_amb]),
            np.array([temp[0], temp[1], pn.ambient_temperature, pn.ambient_temperature]),
            np.concatenate([pn.supply_conductance * f_supply, pn.exhaust_conductance * f_exhaust]),
            self.critical_ratios,
            coefficients=self.flow_coefficients,
        )
        mdot_s, mdot_e = mdot[:2], mdot[2:]
        volume_rate = dvolume * omega
        heat = pn.wall_heat_coefficient * geo.wall_area(volume) * (pn.wall_temperature - temp)
        rates = chamber.chamber_rates(
            mass, volume, volume_rate, state, mdot_s, h_s, mdot_e, self.h_amb, heat
        )
        q_pneu = float(chamber.pneumatic_torque(state.p, dvolume, self.p_amb))

        j, dj, v_pot, dv, c, q_mech = self.rigid.terms_at(phi)
        hold = 0.0
        if mode == "free":
            alpha = (q_mech + q_pneu - 0.5 * dj * omega**2 - dv - c * omega) / j
            dy[PHI], dy[OMEGA] = omega, alpha
        else:
            alpha = 0.0
            hold = 0.5 * dj * omega**2 + dv + c * omega - q_mech - q_pneu
            dy[PHI] = omega
        dy[MASS], dy[TEMP] = rates.dm, rates.dT
        dy[M_SUPPLY], dy[M_EXHAUST] = mdot_s, mdot_e
        dy[ENTHALPY], dy[HEAT] = rates.enthalpy_flow, rates.heat_flow
        dy[WORK] = (state.p - self.p_amb) * volume_rate
        dy[E_DISS] = c * omega**2
        dy[W_EXT] = (q_mech + q_pneu + hold) * omega
        if self.tank is not None:
            out = float(np.sum(mdot_s))
            h_out = float(np.sum(np.where(mdot_s > 0.0, h_s, state.h) * mdot_s))
            q_tank = self.tank.heat_conductance * (pn.ambient_temperature - t_t)
            du = -h_out + q_tank
            dm = -out
            drho = dm / self.tank.volume
            dy[M_TANK] = dm
            dy[T_TANK] = (du - dm * float(tank_state.u) - m_t * float(tank_state.dudrho) * drho) / (
                m_t * float(tank_state.cv)
            )
        diag = {
            "p": state.p,
            "T": temp,
            "m": mass,
            "u": state.u,
            "V": volume,
            "dV": dvolume,
            "f_supply": f_supply,
            "f_exhaust": f_exhaust,
            "mdot_supply": mdot_s,
            "mdot_exhaust": mdot_e,
            "torque_pneumatic": q_pneu,
            "torque_hold": hold,
            "net_torque_at_rest": q_mech + q_pneu - dv,
            "alpha": alpha,
            "J": j,
            "V_pot": v_pot,
            "p_supply": p_s,
            "T_supply": t_s,
        }
        if self.tank is not None:
            diag.update(p_tank=p_tank, T_tank=t_t, m_tank=m_t, u_tank=float(tank_state.u))
        return dy, diag

    # ------------------------------------------------------------------ integration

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
            Any of ``"stall"`` (ω falls through 0), ``"release"`` (the net torque on the
            held shaft exceeds the threshold), ``"depleted"`` (tank pressure reaches
            ``tank.minimum_pressure``).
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
            When ``solve_ivp`` fails or the solution is non-finite or unphysical.
        """
        scale = self.scale

        def rhs(t: float, z: FloatArray) -> FloatArray:
            dy, _ = self.evaluate(z * scale, mode)
            return dy / scale

        # The counters (mass, enthalpy, heat, work, energy integrals) never feed back, so
        # their Jacobian columns are exactly zero: difference only the dynamic states.
        dynamic = [PHI, OMEGA, 2, 3, 4, 5] + ([M_TANK, T_TANK] if self.tank is not None else [])
        if mode == "held":
            dynamic = dynamic[2:]

        def jac(t: float, z: FloatArray) -> FloatArray:
            f0 = rhs(t, z)
            out = np.zeros((z.size, z.size))
            for j in dynamic:
                step = 1.5e-8 * max(abs(z[j]), 1e-6)
                zj = z.copy()
                zj[j] += step
                out[:, j] = (rhs(t, zj) - f0) / step
            return out

        funcs = []
        for name in events:
            if name == "stall":

                def ev(t: float, z: FloatArray) -> float:
                    return float(z[OMEGA])

                ev.direction = -1.0  # type: ignore[attr-defined]
            elif name == "release":

                def ev(t: float, z: FloatArray) -> float:
                    _, d = self.evaluate(z * scale, "held")
                    return d["net_torque_at_rest"] - self.release_threshold

                ev.direction = 1.0  # type: ignore[attr-defined]
            elif name == "depleted":

                def ev(t: float, z: FloatArray) -> float:
                    _, d = self.evaluate(z * scale, mode)
                    return d["p_tank"] - self.tank.minimum_pressure  # type: ignore[union-attr]

                ev.direction = -1.0  # type: ignore[attr-defined]
            else:
                raise ValueError(f"unknown event {name!r}")
            ev.terminal = True  # type: ignore[attr-defined]
            funcs.append(ev)

        try:
            sol = solve_ivp(
                rhs,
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
        except (ValueError, ZeroDivisionError, FloatingPointError) as exc:
            raise SolverError(f"solve_ivp failed: {exc} (method {method})") from exc
        if sol.status == -1 or not sol.success:
            raise SolverError(f"solve_ivp failed: {sol.message} (method {method})")
        t, z = sol.t, sol.y
        event, t_stop = None, float(t_span[1])
        if sol.status == 1:
            for name, te, ye in zip(events, sol.t_events, sol.y_events, strict=True):
                if te.size:
                    event, t_stop = name, float(te[0])
                    if t.size == 0 or t[-1] < t_stop:
                        t = np.append(t, t_stop)
                        z = np.column_stack([z, ye[0]])
                    break
        y = z * scale[:, None]
        if not np.all(np.isfinite(y)):
            raise SolverError(f"solve_ivp failed: non-finite solution (method {method})")
        if t.size and (np.any(y[MASS] <= 0.0) or np.any(y[TEMP] <= 0.0)):
            raise SolverError(
                f"solve_ivp failed: non-physical chamber state (mass or temperature <= 0, method {method})"
            )
        return Segment(t=t, y=y, mode=mode), event, t_stop
