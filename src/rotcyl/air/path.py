"""The air path as a network: chambers, lines, leakage gaps and wall heat, balanced together.

Nodes (index: what)::

    0, 1  chamber 1, 2                        states of the chamber balance
    2     exhaust: the exhaust line (state m_e, T_e) or, without one, the ambient
    3     valve inlet: the supply line (state m_s, T_s) or, without one, the supply
    4     ambient (p_a, T_a): piston backs, muffler outlet
    5     supply: the regulator's set point (or a tank's regulator outlet)

Without an exhaust line the elements that end at node 2 end at the ambient (node 4),
or, with ``pneumatics.exhaust_pressure``, at node 2 held at that imposed back-pressure
(a boundary: its inflow is counted with the flow to the ambient); without a supply
line those that start at node 3 start at the supply (node 5).

Elements, each a signed mass flow ṁ from one node to another::

    valve supply i      3 -> i     ISO 6358, C_s f_s(φ)          (rotcyl.air.valve)
    valve exhaust i     i -> 2     ISO 6358, C_e f_e(φ)
    leak piston i       i -> 4     gap, with the skirt's drag    (rotcyl.air.gap)
    leak chambers       0 -> 1     gap
    leak plate supply   3 -> 2     gap
    leak plate i        i -> 2     gap
    muffler             2 -> 4     ISO 6358 (with an exhaust line; rotcyl.air.lines)
    regulator           5 -> 3     drooping regulator (with a supply line)

Every element carries the specific enthalpy of its upstream node (h of the "from" node
when ṁ > 0, else of the "to" node), and is added to one node and taken from the other,
so the network conserves mass and enthalpy by construction. The boundary flows are
counted: from the supply (node 5), to the ambient (node 4), each with its enthalpy.

Heat: each chamber exchanges Q̇_i = h_i A_wall,i (T_w,i - T_i) with its wall
(:mod:`rotcyl.air.heat`: constant h or Annand's correlation; fixed or lumped wall).

Extra states after the drive's own block (:mod:`rotcyl.coupled.drive`), in this order::

    0  ∫ net leak mass out of the chambers            kg
    1  ∫ mass from the supply (node 5)                kg
    2  ∫ mass to the ambient (node 4)                 kg
    3  ∫ enthalpy from the supply                     J
    4  ∫ enthalpy to the ambient                      J
    5  ∫ heat from the ambient into the walls         J
    m_e, T_e    exhaust line       (with [lines] exhaust_volume)
    m_s, T_s    supply line        (with [lines] supply_volume)
    T_w1, T_w2  walls              (with [heat] wall = "lumped")

Longer than 400 lines: by some 50; the node table, the element lists built from it at
construction and the right-hand side that assembles them share these node indices and
the extra-state layout, defined once here.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from rotcyl.air import flow, heat, lines
from rotcyl.air.chamber import ChamberGeometry
from rotcyl.air.gap import GapSet
from rotcyl.air.gas import CoolPropAir, IdealGas
from rotcyl.arrays import FloatArray
from rotcyl.config.air import Pneumatics
from rotcyl.config.air_path import Heat, Leakage, Lines

CH1, CH2, EXH, INLET, AMB, SRC = range(6)
#: The counters that every air path carries (see the module docstring).
COUNTERS = (
    "mass_leak",
    "mass_from_supply",
    "mass_to_ambient",
    "enthalpy_from_supply",
    "enthalpy_to_ambient",
    "heat_wall_ambient",
)


@dataclass(frozen=True)
class PathRates:
    """What the air path gives the chamber balances and the drive.

    Attributes
    ----------
    mass_in, enthalpy_in, heat_in : ndarray
        Net mass [kg/s], enthalpy [W] and wall heat [W] into each chamber.
    valve_supply, valve_exhaust, leak_out : ndarray, ndarray, float
        Valve flows into and out of each chamber, net leak out of both [kg/s].
    source_mass, source_enthalpy : float
        Mass [kg/s] and enthalpy [W] drawn from the supply (node 5).
    extra, diag : ndarray, dict
        Rates of the extra states; the path's columns (flows, line pressures, walls, h).
    """

    mass_in: FloatArray
    enthalpy_in: FloatArray
    heat_in: FloatArray
    valve_supply: FloatArray
    valve_exhaust: FloatArray
    leak_out: float
    source_mass: float
    source_enthalpy: float
    extra: FloatArray
    diag: dict[str, Any]


class AirPath:
    """The air path of one config: which losses are on, and their right-hand side.

    Parameters
    ----------
    pneumatics : Pneumatics
        The drive.
    leakage, lines_, heat_ : Leakage, Lines, Heat or None
        The optional sections (None: that loss is off).
    geometry : ChamberGeometry
        The chambers.
    gas : IdealGas or CoolPropAir
        Equation of state of the air.
    """

    def __init__(
        self,
        pneumatics: Pneumatics,
        leakage: Leakage | None,
        lines_: Lines | None,
        heat_: Heat | None,
        geometry: ChamberGeometry,
        gas: IdealGas | CoolPropAir,
    ) -> None:
        self.pn, self.geometry, self.gas = pneumatics, geometry, gas
        self.lines = lines_ if lines_ is not None else Lines()
        self.heat = heat_ if heat_ is not None else Heat()
        self.p_amb, self.t_amb = pneumatics.ambient_pressure, pneumatics.ambient_temperature
        self.h_amb = float(gas.enthalpy(self.p_amb, self.t_amb))
        gaps = leakage.gaps() if leakage is not None else {}
        # the gap elements: (name, from node, to node, (h, w, L))
        elements: list[tuple[str, int, int, tuple[float, float, float]]] = []
        if "piston" in gaps:
            elements += [
                ("piston1", CH1, AMB, gaps["piston"]),
                ("piston2", CH2, AMB, gaps["piston"]),
            ]
        if "chambers" in gaps:
            elements.append(("chambers", CH1, CH2, gaps["chambers"]))
        if "plate_supply" in gaps:
            elements.append(("plate_supply", INLET, EXH, gaps["plate_supply"]))
        if "plate_chamber" in gaps:
            pc = gaps["plate_chamber"]
            elements += [("plate1", CH1, EXH, pc), ("plate2", CH2, EXH, pc)]
        ln = self.lines
        # without a line its node is the boundary behind it: the ambient, the supply
        self.exhaust_node = EXH if ln.has_exhaust else AMB
        # an imposed back-pressure (pneumatics.exhaust_pressure) is a boundary node of
        # its own at p_e: what flows into it leaves the engine, as into the ambient
        self.p_exh = pneumatics.exhaust_sink_pressure
        self.h_exh = float(gas.enthalpy(self.p_exh, self.t_amb))
        self.exhaust_boundary = pneumatics.exhaust_pressure is not None and not ln.has_exhaust
        if self.exhaust_boundary:
            self.exhaust_node = EXH
        self.inlet_node = INLET if ln.has_supply else SRC
        nodes = {EXH: self.exhaust_node, INLET: self.inlet_node}
        #: chamber (0, 1) whose piston skirt is the moving wall of each gap, -1 for none
        self.gap_piston = np.array(
            [{"piston1": 0, "piston2": 1}.get(e[0], -1) for e in elements], dtype=int
        )
        self.gap_names = [e[0] for e in elements]
        self.gap_from = np.array([nodes.get(e[1], e[1]) for e in elements], dtype=int)
        self.gap_to = np.array([nodes.get(e[2], e[2]) for e in elements], dtype=int)
        self.gaps = (
            GapSet(
                [e[3][0] for e in elements],
                [e[3][1] for e in elements],
                [e[3][2] for e in elements],
                leakage.discharge_coefficient,
                leakage.critical_ratio,
            )
            if elements and leakage is not None
            else None
        )
        # the ISO 6358 elements besides the valve ports: muffler, gap entrances
        self.valve_from = np.array([self.inlet_node, self.inlet_node, CH1, CH2])
        self.valve_to = np.array([CH1, CH2, self.exhaust_node, self.exhaust_node])
        static = (
            [(EXH, AMB, ln.muffler_conductance, ln.muffler_critical_ratio)]
            if ln.has_exhaust
            else []
        )
        if self.gaps is not None:
            static += [
                (int(f), int(t), float(c), float(b))
                for f, t, c, b in zip(
                    self.gap_from,
                    self.gap_to,
                    self.gaps.conductance,
                    self.gaps.critical_ratio,
                    strict=True,
                )
            ]
        self.static_from = np.array([e[0] for e in static], dtype=int)
        self.static_to = np.array([e[1] for e in static], dtype=int)
        self.static_conductance = np.array([e[2] for e in static], dtype=float)
        self.static_ratio = np.array([e[3] for e in static], dtype=float)
        self.static_coefficients = flow.laminar_coefficients(self.static_ratio)
        self.line_coefficients = flow.laminar_coefficients(ln.supply_line_critical_ratio)
        # extra state indices, relative to the start of the extra block
        k = len(COUNTERS)
        self.exhaust_index = self.supply_index = self.wall_index = None
        if ln.has_exhaust:
            self.exhaust_index, k = k, k + 2
        if ln.has_supply:
            self.supply_index, k = k, k + 2
        if self.heat.wall == "lumped":
            self.wall_index, k = k, k + 2
        self.n_extra = k

    def dynamic(self) -> list[int]:
        """Extra states that feed back into the right-hand side (relative indices)."""
        out: list[int] = []
        for index in (self.exhaust_index, self.supply_index, self.wall_index):
            if index is not None:
                out += [index, index + 1]
        return out

    def scale(self, m_ref: float, e_ref: float, t_ref: float) -> FloatArray:
        """Scale of each extra state (kg, J or K)."""
        s = np.array([m_ref, m_ref, m_ref, e_ref, e_ref, e_ref] + [1.0] * (self.n_extra - 6))
        ln = self.lines
        v_ref = self.geometry.swept_volume + self.pn.dead_volume
        for index, volume in (
            (self.exhaust_index, ln.exhaust_volume),
            (self.supply_index, ln.supply_volume),
        ):
            if index is not None:
                s[index] = m_ref * max(float(volume) / v_ref, 1e-3)
                s[index + 1] = t_ref
        if self.wall_index is not None:
            s[self.wall_index : self.wall_index + 2] = t_ref
        return s

    def initial(self, p_supply: float, t_supply: float) -> FloatArray:
        """Extra states at the start: counters 0, exhaust line at ambient, supply line at the set point, walls."""
        z = np.zeros(self.n_extra)
        ln = self.lines
        if self.exhaust_index is not None:
            z[self.exhaust_index] = (
                float(self.gas.density(self.p_amb, self.t_amb)) * ln.exhaust_volume
            )
            z[self.exhaust_index + 1] = self.t_amb
        if self.supply_index is not None:
            z[self.supply_index] = float(self.gas.density(p_supply, t_supply)) * ln.supply_volume
            z[self.supply_index + 1] = t_supply
        if self.wall_index is not None:
            t_w = self.heat.wall_initial_temperature
            z[self.wall_index : self.wall_index + 2] = (
                self.pn.wall_temperature if t_w is None else t_w
            )
        return z

    def _line(
        self, z: FloatArray, index: int, volume: float, floor: float, strict: bool
    ) -> tuple[float, float, Any]:
        m = max(float(z[index]), floor)
        t = max(float(z[index + 1]), 1.0)
        return m, t, self.gas.state(m / volume, t, strict)

    def rates(
        self,
        z: FloatArray,
        mass: FloatArray,
        volume: FloatArray,
        state: Any,
        temp: FloatArray,
        supply: tuple[float, float, float],
        conductance: FloatArray,
        critical_ratios: FloatArray,
        coefficients: tuple[FloatArray, FloatArray, FloatArray],
        omega: float,
        m_floor: float,
        strict: bool,
        volume_rate: FloatArray | None = None,
    ) -> PathRates:
        """Flows, heat and extra-state rates at one state.

        Parameters
        ----------
        z : ndarray
            The extra states (unscaled).
        mass, volume, temp : ndarray
            Chamber air mass [kg], volume [m^3], temperature [K].
        state : GasState
            Chamber air properties.
        supply : (float, float, float)
            Supply set point: pressure [Pa], temperature [K], enthalpy [J/kg].
        conductance, critical_ratios, coefficients
            ISO 6358 C of the four valve ports at this angle (supply 1, 2, exhaust 1, 2)
            [m^3/(s Pa)], their b and laminar coefficients.
        omega : float
            Block speed [rad/s] (Annand's mean piston speed).
        m_floor : float
            Smallest mass of a volume [kg] (guards solver trial iterates).
        strict : bool
            As :meth:`rotcyl.air.gas.CoolPropAir.state`.
        volume_rate : ndarray, optional
            dV_i/dt [m^3/s]: the piston speeds dV_i/dt / A of the Couette drag in the
            piston gaps (:mod:`rotcyl.air.gap`); None for pistons at rest.

        Returns
        -------
        PathRates
        """
        ln, p_amb, t_amb = self.lines, self.p_amb, self.t_amb
        p_set, t_set, h_set = supply
        dz = np.zeros(self.n_extra)
        pres = np.array([state.p[0], state.p[1], self.p_exh, p_set, p_amb, p_set])
        tmp = np.array([temp[0], temp[1], t_amb, t_set, t_amb, t_set])
        ent = np.array([state.h[0], state.h[1], self.h_exh, h_set, self.h_amb, h_set])
        diag: dict[str, Any] = {}
        if self.exhaust_index is not None:
            m_e, t_e, st_e = self._line(z, self.exhaust_index, ln.exhaust_volume, m_floor, strict)
            pres[EXH], tmp[EXH], ent[EXH] = float(st_e.p), t_e, float(st_e.h)
        if self.supply_index is not None:
            m_l, t_l, st_l = self._line(z, self.supply_index, ln.supply_volume, m_floor, strict)
            pres[INLET], tmp[INLET], ent[INLET] = float(st_l.p), t_l, float(st_l.h)
        # every ISO 6358 element in one call: valve ports (as the drive without a path),
        # the muffler, the gap entrances (rotcyl.air.gap)
        i_iso_from = np.concatenate([self.valve_from, self.static_from])
        i_iso_to = np.concatenate([self.valve_to, self.static_to])
        iso = flow.mass_flow(
            pres[i_iso_from],
            tmp[i_iso_from],
            pres[i_iso_to],
            tmp[i_iso_to],
            np.concatenate([conductance, self.static_conductance]),
            np.concatenate([critical_ratios, self.static_ratio]),
            coefficients=tuple(
                np.concatenate([np.broadcast_to(c, (4,)), s])
                for c, s in zip(coefficients, self.static_coefficients, strict=True)
            ),
        )
        mdot_valve = iso[:4]
        flows = [mdot_valve]
        frm_all, to_all = [self.valve_from], [self.valve_to]
        k_iso = 4
        if self.exhaust_index is not None:
            flows.append(iso[4:5])
            frm_all.append(np.array([EXH]))
            to_all.append(np.array([AMB]))
            diag["mdot_muffler"] = float(iso[4])
            k_iso = 5
        if self.gaps is not None:
            f, t = self.gap_from, self.gap_to
            lam = self.gaps.laminar(pres[f], tmp[f], pres[t], tmp[t])
            mdot_gap = self.gaps.series(pres[f], tmp[f], pres[t], tmp[t], lam, iso[k_iso:])
            moving = self.gap_piston >= 0
            if volume_rate is not None and np.any(moving):
                # the skirt moves away from the head (towards the back) while V_i grows
                speed = np.where(
                    moving, volume_rate[self.gap_piston] / self.geometry.piston_area, 0.0
                )
                mdot_gap = mdot_gap + self.gaps.couette(pres[f], tmp[f], pres[t], tmp[t], speed)
            flows.append(mdot_gap)
            frm_all.append(f)
            to_all.append(t)
            for name, value in zip(self.gap_names, mdot_gap, strict=True):
                diag[f"mdot_leak_{name}"] = float(value)
        if self.supply_index is not None:
            mdot_r, p_r = lines.regulator_flow(
                p_set,
                t_set,
                float(pres[INLET]),
                ln.regulator_droop,
                float(ln.supply_line_conductance),
                ln.supply_line_critical_ratio,
                self.line_coefficients,
            )
            flows.append(np.array([mdot_r]))
            frm_all.append(np.array([SRC]))
            to_all.append(np.array([INLET]))
            diag["mdot_regulator"], diag["p_regulator"] = mdot_r, p_r
        mdot = np.concatenate(flows)
        i_from, i_to = np.concatenate(frm_all), np.concatenate(to_all)
        h_elem = np.where(mdot > 0.0, ent[i_from], ent[i_to])
        energy = mdot * h_elem
        net_m = np.bincount(i_to, mdot, 6) - np.bincount(i_from, mdot, 6)
        net_h = np.bincount(i_to, energy, 6) - np.bincount(i_from, energy, 6)
        # wall heat
        hp = self.heat
        if hp.model == "annand":
            u_p = heat.mean_piston_speed(self.geometry.crank_radius, omega)
            h_coef = heat.annand_coefficient(
                mass / volume, temp, u_p, self.geometry.bore, hp.annand_a, hp.annand_b
            )
        else:
            h_coef = np.full(2, self.pn.wall_heat_coefficient)
        if self.wall_index is not None:
            t_wall = np.asarray(z[self.wall_index : self.wall_index + 2], dtype=float)
        else:
            t_wall = np.full(2, self.pn.wall_temperature)
        q_gas = h_coef * self.geometry.wall_area(volume) * (t_wall - temp)
        if self.wall_index is not None:
            dtw, q_amb = heat.wall_rate(
                q_gas, t_wall, t_amb, float(hp.wall_heat_capacity), hp.wall_conductance
            )
            dz[self.wall_index : self.wall_index + 2] = dtw
            dz[5] = float(np.sum(q_amb))
        # lines
        if self.exhaust_index is not None:
            dz[self.exhaust_index] = net_m[EXH]
            dz[self.exhaust_index + 1] = float(
                lines.volume_temperature_rate(
                    m_e, ln.exhaust_volume, 0.0, st_e, net_m[EXH], net_h[EXH], 0.0
                )
            )
            diag.update(m_exhaust_line=m_e, T_exhaust_line=t_e, u_exhaust_line=float(st_e.u))
        if self.supply_index is not None:
            dz[self.supply_index] = net_m[INLET]
            dz[self.supply_index + 1] = float(
                lines.volume_temperature_rate(
                    m_l, ln.supply_volume, 0.0, st_l, net_m[INLET], net_h[INLET], 0.0
                )
            )
            diag.update(m_supply_line=m_l, T_supply_line=t_l, u_supply_line=float(st_l.u))
        valve_in = mdot_valve[:2]
        valve_out = mdot_valve[2:]
        leak_out = -float(net_m[CH1] + net_m[CH2] - valve_in.sum() + valve_out.sum())
        dz[0] = leak_out
        dz[1], dz[2] = -net_m[SRC], net_m[AMB]
        dz[3], dz[4] = -net_h[SRC], net_h[AMB]
        if self.exhaust_boundary:
            dz[2] += net_m[EXH]
            dz[4] += net_h[EXH]
        diag.update(
            p_exhaust=float(pres[EXH]),
            p_valve_inlet=float(pres[INLET]),
            T_valve_inlet=float(tmp[INLET]),
            T_wall=t_wall,
            heat_coefficient=h_coef,
        )
        return PathRates(
            mass_in=net_m[:2],
            enthalpy_in=net_h[:2],
            heat_in=q_gas,
            valve_supply=valve_in,
            valve_exhaust=valve_out,
            leak_out=leak_out,
            source_mass=float(-net_m[SRC]),
            source_enthalpy=float(-net_h[SRC]),
            extra=dz,
            diag=diag,
        )
