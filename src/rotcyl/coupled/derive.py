"""The compressed-air equations with sympy: chamber volumes and torque from the rod position,
the chamber temperature from the open-system energy balance.

Volumes. The piston unit's stroke coordinate is the rod pin's position along the
cylinder axis u, s = 2 r cos φ, taken from the checked Tusi loop closure
(:func:`rotcyl.rigid.derive.tusi_loop`), not typed. Cylinder 1 is on the +u side with its
head at s = 2 r (plus the clearance), cylinder 2 on the -u side::

    V1 = V_d + A (2 r - s),   V2 = V_d + A (2 r + s)

Torque by virtual work. The gas pushes the piston unit with the force
F_u = -(p1 - p_a) A + (p2 - p_a) A along u (the piston backs are at ambient), so on a
virtual rotation δφ it does F_u δs; the generalised force is Q_pneu = F_u ds/dφ. The
derivation checks symbolically that this equals Σ (p_i - p_a) dV_i/dφ.

Temperature. With U = m c_v T, p = m R T / V (ideal gas) and the first law of the open
chamber dU/dt = ṁ_s h_s* - ṁ_e h_e* + Q̇_wall - p dV/dt, sympy solves
d(m c_v T)/dt for dT/dt; the real-gas form adds (∂u/∂ρ)_T dρ/dt (see ``chamber.py``).

The flow (ISO 6358), the valve windows and the wall heat are constitutive laws, printed
as stated in ``flow.py`` and ``valve.py``. Nothing here runs during a simulation: the
numeric code in ``chamber.py`` is checked against these expressions by the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from rotcyl.rigid.derive import tusi_loop

#: Symbols of the pneumatic equations: name, config key, unit, meaning.
PNEUMATIC_SYMBOLS: tuple[tuple[str, str, str, str], ...] = (
    ("r", "geometry.stroke / 4", "m", "crank radius (piston stroke 4 r)"),
    ("A", "pi * geometry.bore**2 / 4", "m^2", "piston area"),
    ("V_d", "pneumatics.dead_volume", "m^3", "clearance volume per chamber"),
    ("p_a", "pneumatics.ambient_pressure", "Pa", "ambient pressure (piston backs, exhaust)"),
    ("p_s", "pneumatics.supply_pressure", "Pa", "supply pressure (or min(regulator, tank))"),
    ("T_s", "pneumatics.supply_temperature", "K", "supply temperature"),
    ("C_s, C_e", "pneumatics.supply_/exhaust_conductance", "m^3/(s Pa)", "ISO 6358 C"),
    ("b_s, b_e", "pneumatics.supply_/exhaust_critical_ratio", "-", "ISO 6358 b"),
    ("h_w", "pneumatics.wall_heat_coefficient", "W/(m^2 K)", "wall heat transfer"),
    ("T_w", "pneumatics.wall_temperature", "K", "wall temperature"),
    ("R, c_v", "(air)", "J/(kg K)", "gas constant and isochoric heat capacity"),
)

#: The constitutive laws, as stated (see ``flow.py``, ``valve.py``, ``chamber.py``).
CONSTITUTIVE: tuple[tuple[str, str], ...] = (
    (
        "ISO 6358 mass flow (upstream u, downstream d, r = p_d/p_u)",
        "mdot = C rho0 p_u sqrt(T0/T_u) psi(r); psi = 1 (r <= b), "
        "sqrt(1 - ((r - b)/(1 - b))**2) (b < r <= 0.999), a y + c y**3 with "
        "y = (1 - r)/(1 - b) above (C1 laminar blend); rho0 = 1.185 kg/m^3, T0 = 293.15 K; "
        "reverse flow swaps u and d",
    ),
    (
        "Rotary valve",
        "C_eff = C f(theta), theta = phi - phi_TDC,i (phi_TDC = 0, pi); f = 1 inside "
        "[start, end] of the window, (1 - cos(pi x / port_ramp))/2 ramps just inside both "
        "edges (x = distance from the edge), 0 outside",
    ),
    ("Wall heat", "Qdot_wall = h_w A_wall (T_w - T), A_wall = 2 A + pi bore V / A"),
    (
        "Enthalpy of the flows",
        "h_s* = h(p_s, T_s) if mdot_s > 0 else h; h_e* = h if mdot_e > 0 else h(p_a, T_a)",
    ),
)


@dataclass(frozen=True)
class PneumaticDerivation:
    """The derived pneumatic expressions (sympy), in the block angle ``phi``.

    Attributes
    ----------
    phi : sympy.Symbol
        Block angle [rad].
    symbols : dict of str to sympy.Symbol
        The symbols used, by name.
    stroke : sympy.Expr
        s(φ), the rod pin along u [m].
    volumes : tuple of sympy.Expr
        V1(φ), V2(φ) [m^3].
    volume_derivatives : tuple of sympy.Expr
        dV1/dφ, dV2/dφ [m^3/rad].
    torque : sympy.Expr
        Q_pneu(φ, p1, p2) from virtual work [N m].
    mass_rate : sympy.Expr
        dm/dt [kg/s].
    temperature_rate : sympy.Expr
        dT/dt of the ideal-gas chamber 1 [K/s], with V = V1(φ) and dV/dt = dV1/dφ ω.
    temperature_rate_short : sympy.Expr
        The same in the symbols V and Vdot = dV/dt (for printing).
    """

    phi: sp.Symbol
    symbols: dict[str, sp.Symbol]
    stroke: sp.Expr
    volumes: tuple[sp.Expr, sp.Expr]
    volume_derivatives: tuple[sp.Expr, sp.Expr]
    torque: sp.Expr
    mass_rate: sp.Expr
    temperature_rate: sp.Expr
    temperature_rate_short: sp.Expr


def derive_pneumatic() -> PneumaticDerivation:
    """Derive the chamber volumes, the pneumatic torque and the chamber temperature rate.

    Raises
    ------
    AssertionError
        If the virtual-work torque differs from Σ (p_i - p_a) dV_i/dφ, or the solved
        temperature rate does not satisfy the first law.
    """
    phi = sp.Symbol("phi", real=True)
    names = "r A V_d p_a p1 p2 omega m T R c_v mdot_s mdot_e h_s h_e Qdot"
    r, area, v_dead, p_a, p1, p2, omega, m, temp, gas_r, c_v, mdot_s, mdot_e, h_s, h_e, heat = (
        sp.symbols(names, real=True)
    )
    sym = dict(zip(names.split(), (r, area, v_dead, p_a, p1, p2, omega, m, temp), strict=False))
    sym.update(R=gas_r, c_v=c_v, mdot_s=mdot_s, mdot_e=mdot_e, h_s=h_s, h_e=h_e, Qdot=heat)

    u, _w, _axis, pin_a, _pin_b = tusi_loop(phi, r)
    stroke = sp.simplify(pin_a[0] * u[0] + pin_a[1] * u[1])  # pin A projected on u
    v1 = v_dead + area * (2 * r - stroke)
    v2 = v_dead + area * (2 * r + stroke)
    dv1, dv2 = sp.simplify(sp.diff(v1, phi)), sp.simplify(sp.diff(v2, phi))

    force_u = -(p1 - p_a) * area + (p2 - p_a) * area
    torque = sp.simplify(force_u * sp.diff(stroke, phi))
    if sp.simplify(torque - ((p1 - p_a) * dv1 + (p2 - p_a) * dv2)) != 0:
        raise AssertionError("virtual-work torque differs from sum (p_i - p_a) dV_i/dphi")

    # First law of one chamber (chamber 1; chamber 2 alike with V2): U = m c_v T.
    t = sp.Symbol("t", real=True)
    mf, tf, vf = (sp.Function(n, real=True)(t) for n in ("m", "T", "V"))
    dm_dt = mdot_s - mdot_e
    pressure = mf * gas_r * tf / vf
    first_law = sp.Eq(
        sp.diff(mf * c_v * tf, t), mdot_s * h_s - mdot_e * h_e + heat - pressure * vf.diff(t)
    )
    solved = sp.solve(first_law.subs(mf.diff(t), dm_dt), tf.diff(t))[0]
    v_sym, v_dot = sp.symbols("V Vdot", real=True)
    short = sp.collect(
        sp.expand(solved.subs(vf.diff(t), v_dot).subs({mf: m, tf: temp}).subs(vf, v_sym)),
        [c_v],
    )
    v_rate = dv1 * omega
    temperature_rate = sp.simplify(
        solved.subs(vf.diff(t), v_rate).subs({mf: m, tf: temp}).subs(vf, v1)
    )
    check = c_v * (dm_dt * temp + m * temperature_rate) - (
        mdot_s * h_s - mdot_e * h_e + heat - m * gas_r * temp / v1 * v_rate
    )
    if sp.simplify(check) != 0:
        raise AssertionError("temperature rate does not satisfy the first law")
    return PneumaticDerivation(
        phi=phi,
        symbols=sym,
        stroke=stroke,
        volumes=(v1, v2),
        volume_derivatives=(dv1, dv2),
        torque=torque,
        mass_rate=dm_dt,
        temperature_rate=temperature_rate,
        temperature_rate_short=sp.factor_terms(short),
    )


def pneumatic_text(derivation: PneumaticDerivation, latex: bool = False) -> dict[str, str]:
    """Printable forms of the derived expressions, keyed by name (text or LaTeX)."""
    show = sp.latex if latex else sp.sstr
    d = derivation
    return {
        "s (rod pin along u)": show(d.stroke),
        "V1": show(d.volumes[0]),
        "V2": show(d.volumes[1]),
        "dV1/dphi": show(d.volume_derivatives[0]),
        "dV2/dphi": show(d.volume_derivatives[1]),
        "Q_pneu": show(d.torque),
        "dm/dt": show(d.mass_rate),
        "dT/dt": show(d.temperature_rate_short),
        "Vdot": "dV1/dphi * omega for chamber 1, dV2/dphi * omega for chamber 2",
        "p": "m R T / V (ideal gas); p(rho = m/V, T) from CoolProp for gas = coolprop",
    }
