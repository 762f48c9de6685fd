"""One shop-air chamber in rotcyl and in PDSim, the same model in both (bench section ``peer``).

The chamber is chamber 1 of the ``shop-air`` preset with :data:`OVERRIDES`: adiabatic
(``wall_heat_coefficient = 0``), CoolProp's air (``gas = "coolprop"``, the HEOS equation
of Lemmon et al. 2000 in both programs) and single-acting (``active_chambers = 1``: the
other chamber vented, so rotcyl's indicated work is this chamber's alone); no plate
leakage and no lines (the preset has none). Held at a prescribed speed, the chamber's
volume law, its two ISO 6358 ports with their timing and the supply and exhaust states
are those of :mod:`rotcyl.air.chamber`, :mod:`rotcyl.air.valve` and :mod:`rotcyl.air.flow`::

    V(θ) = V_dead + 2 r A (1 - cos θ),   dV/dθ = 2 r A sin θ
    ṁ    = f(θ) C ρ0 p_up sqrt(T0 / T_up) ψ(p_down / p_up; b)

PDSim (Bell et al., ``github.com/ibell/pdsim``) builds it as a ``PDSimCore`` with one
control volume whose volume function returns that V and dV/dθ, an inlet tube fixed at
the supply state and an outlet tube fixed at the ambient state, and two flow paths whose
user flow function is the ISO 6358 law above (:func:`iso6358_flow`, checked against
:func:`rotcyl.air.flow.mass_flow` by the tests). Its tubes are adiabatic and keep their
states, so air drawn back through the exhaust enters at the ambient state, as in
rotcyl. Both integrate the same energy balance of the chamber (PDSim's in T and m with
T (∂p/∂T)_v, rotcyl's in T and m with (∂u/∂ρ)_T: the same equation, since
ρ² (∂u/∂ρ)_T = p - T (∂p/∂T)_ρ).

Convergence: both stop when the indicated work and the supply air of a revolution change
by at most ``tol`` from the revolution before (rotcyl's own :func:`steady_cycle` rule;
in PDSim an ``endcycle_callback`` returning that change as the cycle error). PDSim's
outer loops for a lumped mass and a discharge plenum have nothing to solve here (no
lump, a fixed exhaust state): the lump residual is a constant far below its tolerance and
the discharge criterion is set to the largest PDSim accepts, 100 kW.

The one numerical difference: PDSim reports the indicated work as the trapezoidal
quadrature of p dV/dθ over its adaptive steps (``Wdot_pv``), second order in the step,
while rotcyl integrates the work as a state of the ODE. :func:`solve_pdsim` gives both
PDSim's own figure and a cubic-spline quadrature of PDSim's samples.

PDSim is no dependency of rotcyl; :func:`pdsim_missing` says why it cannot be imported.
"""

from __future__ import annotations

import contextlib
import functools
import io
import math
from dataclasses import dataclass
from typing import Any

import numpy as np

#: The shop-air chamber of the comparison (see the module docstring).
OVERRIDES = (
    'pneumatics.gas="coolprop"',
    "pneumatics.wall_heat_coefficient=0.0",
    "pneumatics.active_chambers=1",
)
#: Prescribed block speed [rad/s].
SPEED = 100.0
#: Cycle-to-cycle tolerance on indicated work and supply air, both programs [-].
TOL = 1e-4
#: PDSim's discharge-state and lump tolerance [kW]: the largest its progress bar takes.
NO_ENERGY_LOOPS = 100.0


def chamber_config(overrides: tuple[str, ...] = ()) -> Any:
    """The comparison's rotcyl config: shop-air with :data:`OVERRIDES` (and ``overrides``)."""
    import rotcyl

    return rotcyl.preset("shop-air", [*OVERRIDES, *overrides])


def pdsim_missing() -> str:
    """'' when PDSim can be imported, else one line saying why not."""
    try:
        from PDSim.core.core import PDSimCore  # noqa: F401
    except ImportError as exc:
        return f"PDSim not installed ({exc}); docs/performance.md says how to build it"
    return ""


@dataclass(frozen=True)
class Chamber:
    """The chamber and its ports in SI units, read from a rotcyl config.

    Attributes
    ----------
    dead_volume, stroke_volume_rate : float
        V_dead [m^3] and 2 r A [m^3/rad].
    swept_volume : float
        4 r A [m^3].
    supply, exhaust : tuple of float
        Each port: (start, end, ramp) [rad], C [m^3/(s Pa)], b [-] and the laminar
        coefficients (a, c, y_l) of :func:`rotcyl.air.flow.laminar_coefficients`.
    supply_state, ambient_state : tuple of float
        (p [Pa], T [K]) of the supply and of the ambient (the exhaust's sink).
    """

    dead_volume: float
    stroke_volume_rate: float
    swept_volume: float
    supply: tuple[float, ...]
    exhaust: tuple[float, ...]
    supply_state: tuple[float, float]
    ambient_state: tuple[float, float]

    @classmethod
    def from_config(cls, config: Any) -> Chamber:
        """Chamber 1 of ``config`` (its ``[geometry]`` and ``[pneumatics]``)."""
        from rotcyl.air.chamber import ChamberGeometry
        from rotcyl.air.flow import laminar_coefficients

        pn, g = config.pneumatics, config.geometry
        geometry = ChamberGeometry(g.bore, g.crank_radius, pn.dead_volume)

        def port(start: float, end: float, cond: float, b: float) -> tuple[float, ...]:
            a, c, y_l = (float(v) for v in laminar_coefficients(b))
            return (start, end, pn.port_ramp, cond, b, a, c, y_l)

        return cls(
            dead_volume=pn.dead_volume,
            stroke_volume_rate=2.0 * g.crank_radius * geometry.piston_area,
            swept_volume=geometry.swept_volume,
            supply=port(pn.admission_start, pn.admission_end, pn.supply_conductance,
                        pn.supply_critical_ratio),
            exhaust=port(pn.exhaust_start, pn.exhaust_end, pn.exhaust_conductance,
                         pn.exhaust_critical_ratio),
            supply_state=(pn.supply_pressure, pn.supply_temperature),
            ambient_state=(pn.ambient_pressure, pn.ambient_temperature),
        )

    def volume(self, theta: float) -> tuple[float, float]:
        """V [m^3] and dV/dθ [m^3/rad] at the angle θ from the chamber's TDC [rad]."""
        k = self.stroke_volume_rate
        return self.dead_volume + k * (1.0 - math.cos(theta)), k * math.sin(theta)


def iso6358_flow(p_up: float, t_up: float, p_down: float, port: tuple[float, ...],
                 theta: float) -> float:
    """ISO 6358 mass flow [kg/s] >= 0 from the upstream side through ``port`` at θ.

    The law of :func:`rotcyl.air.flow.mass_flow` (C¹ laminar cubic above r = 0.999) with
    the open fraction of :func:`rotcyl.air.valve.window_fraction_scalar`, for one scalar
    state (a PDSim flow function is called once per path and derivative).

    Parameters
    ----------
    p_up, t_up : float
        Upstream pressure [Pa] and temperature [K].
    p_down : float
        Downstream pressure [Pa], <= p_up.
    port : tuple of float
        As :attr:`Chamber.supply`.
    theta : float
        Angle from the chamber's TDC [rad].
    """
    from rotcyl.air.flow import RHO_REF, T_REF
    from rotcyl.air.valve import window_fraction_scalar

    start, end, ramp, cond, b, a, c, y_l = port
    fraction = window_fraction_scalar(theta, start, end, ramp)
    if fraction == 0.0 or p_up <= 0.0:
        return 0.0
    y = min(max((1.0 - p_down / p_up) / (1.0 - b), 0.0), 1.0)
    psi = (a + c * y * y) * y if y < y_l else math.sqrt(y * (2.0 - y))
    return fraction * cond * RHO_REF * p_up * math.sqrt(T_REF / t_up) * psi


@dataclass(frozen=True)
class PeerCycle:
    """PDSim's converged cycle of the chamber.

    Attributes
    ----------
    work : float
        Indicated work of the last revolution, PDSim's own (trapezoidal ``Wdot_pv``) [J].
    work_spline : float
        The same from a cubic-spline quadrature of PDSim's samples of p dV/dθ [J].
    air_mass : float
        Supply air of the last revolution (PDSim's trapezoidal mean flow) [kg].
    cycles : int
        Revolutions integrated.
    steps : int
        Steps of the last revolution.
    change : float
        Relative change of the converged quantity over the last revolution [-].
    eps : float
        PDSim's RK45 error allowed per step (absolute, on the state T [K], m [kg]).
    """

    work: float
    work_spline: float
    air_mass: float
    cycles: int
    steps: int
    change: float
    eps: float


def _spline_work(sim: Any) -> float:
    """∮ p dV of the last revolution from PDSim's samples by a cubic spline [J]."""
    from scipy.interpolate import CubicSpline

    n = sim.Ntheta
    theta = np.asarray(sim.t[:n], dtype=float)
    y = np.asarray(sim.p[0, :n] * sim.dV[0, :n], dtype=float) * 1e3  # kPa m^3/rad -> J/rad
    return float(CubicSpline(theta, y).integrate(theta[0], theta[-1]))


@functools.cache
def _pdsim_class() -> type:
    """The PDSimCore subclass of the chamber (PDSim imported here, on first use)."""
    from PDSim.core.core import PDSimCore
    from PDSim.misc.datatypes import arraym

    class ChamberSim(PDSimCore):  # type: ignore[misc,valid-type]
        """The chamber as a PDSim model; PDSim's units are kPa, kJ/kg, kW."""

        def __init__(self, chamber: Chamber, omega: float, quadrature: str) -> None:
            PDSimCore.__init__(self)  # state variables T [K] and m [kg]
            self.chamber, self.omega, self.quadrature = chamber, omega, quadrature
            self.Vdisp = chamber.swept_volume
            self.theta = 0.0
            self.history: list[tuple[float, float]] = []
            self.change = math.inf

        def V_dV(self, theta: float) -> tuple[float, float]:  # noqa: N802 - PDSim's name
            # PDSim calls the volume function first in every derivative: keep θ for the ports
            self.theta = theta
            return self.chamber.volume(theta)

        def _flow(self, path: Any, port: tuple[float, ...]) -> float:
            up, down = path.State_up, path.State_down
            return iso6358_flow(up.get_p() * 1e3, up.get_T(), down.get_p() * 1e3, port,
                                self.theta)

        def supply_flow(self, path: Any) -> float:
            return self._flow(path, self.chamber.supply)

        def exhaust_flow(self, path: Any) -> float:
            return self._flow(path, self.chamber.exhaust)

        def tube(self, tube: Any) -> None:
            tube.Q = 0.0  # adiabatic tubes whose states stay the supply and ambient states

        def no_heat(self, theta: float) -> Any:
            return arraym([0.0])  # adiabatic chamber

        def no_lump(self) -> Any:
            # no lumped mass here; PDSim takes the residual's log, so never exactly 0
            return arraym([1e-12])

        def endcycle(self) -> tuple[Any, Any]:
            errors, x_next = PDSimCore.endcycle_callback(self)
            period = 2.0 * math.pi / self.omega
            work = -self.Wdot_pv * 1e3 * period if self.quadrature == "trapezoid" else (
                _spline_work(self))
            mass = self.FlowsProcessed.integrated_mdot["inlet.1"] * period
            if self.history:
                w0, m0 = self.history[-1]
                self.change = max(abs(work - w0) / abs(work), abs(mass - m0) / abs(mass))
            self.history.append((work, mass))
            return arraym([min(self.change, 1.0)]), x_next

    return ChamberSim


def build_pdsim(chamber: Chamber, omega: float, eps: float, quadrature: str = "trapezoid") -> Any:
    """The chamber as a PDSim model, ready for ``solve`` (see :func:`solve_pdsim`)."""
    from CoolProp.State import State
    from PDSim.core.containers import ControlVolume, Tube
    from PDSim.flow.flow import FlowPath

    sim = _pdsim_class()(chamber, omega, quadrature)
    sim.RK45_eps = eps
    (p_s, t_s), (p_a, t_a) = chamber.supply_state, chamber.ambient_state
    supply = State("Air", {"T": t_s, "P": p_s / 1e3})
    ambient = State("Air", {"T": t_a, "P": p_a / 1e3})
    # the chamber starts at the ambient state, as rotcyl's
    sim.add_CV(ControlVolume(key="A", initialState=ambient.copy(), VdVFcn=sim.V_dV, becomes="A"))
    guess = 1e-3  # [kg/s] PDSim's tube flow guess; the tubes do nothing with it
    sim.add_tube(Tube(key1="inlet.1", key2="inlet.2", L=0.03, ID=0.01, mdot=guess,
                      State1=supply.copy(), fixed=1, TubeFcn=sim.tube))
    sim.add_tube(Tube(key1="outlet.1", key2="outlet.2", L=0.03, ID=0.01, mdot=guess,
                      State2=ambient.copy(), fixed=2, TubeFcn=sim.tube))
    sim.add_flow(FlowPath(key1="inlet.2", key2="A", MdotFcn=sim.supply_flow))
    sim.add_flow(FlowPath(key1="outlet.1", key2="A", MdotFcn=sim.exhaust_flow))
    sim.connect_callbacks(endcycle_callback=sim.endcycle, heat_transfer_callback=sim.no_heat,
                          lumps_energy_balance_callback=sim.no_lump)
    return sim


def solve_pdsim(chamber: Chamber, omega: float = SPEED, *, eps: float = 1e-8, tol: float = TOL,
                quadrature: str = "trapezoid") -> PeerCycle:
    """PDSim's ``solve`` of the chamber to a converged cycle (RK45, its own integrator).

    Parameters
    ----------
    chamber : Chamber
        The chamber.
    omega : float
        Speed [rad/s].
    eps : float
        PDSim's ``RK45_eps``: the error allowed per step (absolute, on T [K] and m [kg]).
    tol : float
        Cycle-to-cycle tolerance on indicated work and supply air [-].
    quadrature : {"trapezoid", "spline"}
        The indicated work the convergence test reads: PDSim's own, or the spline one.

    Returns
    -------
    PeerCycle
    """
    if quadrature not in ("trapezoid", "spline"):
        raise ValueError(f"quadrature = {quadrature!r} is invalid: allowed are 'trapezoid', 'spline'")
    sim = build_pdsim(chamber, omega, eps, quadrature)
    # PDSim prints every cycle; the dummy lump's secant divides 0 by 0 (its T is unused)
    with contextlib.redirect_stdout(io.StringIO()), np.errstate(all="ignore"):
        sim.solve(key_inlet="inlet.1", key_outlet="outlet.2", solver_method="RK45",
                  eps_cycle=tol, eps_energy_balance=NO_ENERGY_LOOPS, UseNR=False, OneCycle=False)
    if not sim.change < tol:
        raise RuntimeError(f"PDSim stopped at a cycle change {sim.change:.1e} above {tol:g}")
    period = 2.0 * math.pi / omega
    return PeerCycle(
        work=-sim.Wdot_pv * 1e3 * period,
        work_spline=_spline_work(sim),
        air_mass=float(sim.history[-1][1]),
        cycles=len(sim.history),
        steps=int(sim.Ntheta - 1),
        change=float(sim.change),
        eps=eps,
    )


def solve_rotcyl(config: Any, engine: Any = None, **options: Any) -> Any:
    """rotcyl's :func:`~rotcyl.coupled.cycle.steady_cycle` of ``config`` at :data:`SPEED`."""
    from rotcyl.coupled.cycle import steady_cycle

    return steady_cycle(config, SPEED, tol=options.pop("tol", TOL), engine=engine, **options)
