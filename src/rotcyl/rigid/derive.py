"""Lagrange derivation of the rigid 1-DOF engine with sympy, from body positions.

Nothing here is typed in reduced form. Each body is described by the position of its
centre of mass and its angle in the ground frame, as functions of the block angle
phi(t); sympy differentiates them, sums the energies and forms Lagrange's equation of
the second kind::

    d/dt (dL/dphi') - dL/dphi + dD/dphi' = Q,        L = T - V

for T (kinetic), V (gravity) and the Rayleigh function D. The result is returned in
the form::

    J(phi) phi'' + 1/2 J'(phi) phi'^2 + V'(phi) + c(phi) phi' = Q

with the reduced moment of inertia J(phi) = d^2 T / dphi'^2, the damping coefficient
c(phi) = d^2 D / dphi'^2 and the generalised force Q of loads and drive; the code
checks symbolically that this form equals the Lagrange expression.

Only the numeric layer (``numeric.py``) calls :func:`derive_rigid`, and only when its
on-disk cache misses.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from rotcyl.config.parameters import SYMBOL_TABLE


@dataclass(frozen=True)
class BodyTerms:
    """One body's contribution: centre-of-mass position (x, z), angle and energies."""

    name: str
    position: tuple[sp.Expr, sp.Expr]
    angle: sp.Expr
    kinetic: sp.Expr
    potential: sp.Expr


@dataclass(frozen=True)
class SymbolicModel:
    """The derived rigid model.

    Attributes
    ----------
    t, phi, omega, alpha : sympy symbols
        Time, block angle, speed and acceleration (plain symbols after substitution).
    params : tuple of sympy.Symbol
        Model parameters in :data:`rotcyl.config.parameters.SYMBOL_TABLE` order.
    bodies : tuple of BodyTerms
        Per-body kinematics and energies.
    kinetic, potential, dissipation : sympy.Expr
        T(phi, omega) [J], V(phi) [J], Rayleigh D(phi, omega) [W/2].
    generalized_force : sympy.Expr
        Q [N m], virtual work of loads and drive per unit block angle.
    reduced_inertia, reduced_inertia_derivative : sympy.Expr
        J(phi) [kg m^2] and dJ/dphi.
    potential_derivative : sympy.Expr
        dV/dphi [N m].
    damping_coefficient : sympy.Expr
        c(phi) [N m s/rad], with dD/domega = c omega.
    lagrange_lhs : sympy.Expr
        d/dt dL/domega - dL/dphi + dD/domega - Q, with phi'' written as ``alpha``.
    acceleration : sympy.Expr
        phi'' solved from the equation of motion [rad/s^2].
    crank_unbalance, block_unbalance : sympy.Symbol
        U [kg m], the crank's static moment about E toward pin A (``mass.crank_unbalance``),
        and U_b [kg m], the block's about O along +u (``mass.block_unbalance``).
    unbalance_potential, unbalance_potential_derivative : sympy.Expr
        V_U(phi) [J] and dV_U/dphi [N m]: the gravity of the crank's centre of mass off E
        and of the block's off O, added to V and V' when U or U_b != 0 (see
        :func:`unbalance_potential`).
    """

    t: sp.Symbol
    phi: sp.Symbol
    omega: sp.Symbol
    alpha: sp.Symbol
    params: tuple[sp.Symbol, ...]
    bodies: tuple[BodyTerms, ...]
    kinetic: sp.Expr
    potential: sp.Expr
    dissipation: sp.Expr
    generalized_force: sp.Expr
    reduced_inertia: sp.Expr
    reduced_inertia_derivative: sp.Expr
    potential_derivative: sp.Expr
    damping_coefficient: sp.Expr
    lagrange_lhs: sp.Expr
    acceleration: sp.Expr
    crank_unbalance: sp.Symbol
    block_unbalance: sp.Symbol
    unbalance_potential: sp.Expr
    unbalance_potential_derivative: sp.Expr


def parameter_symbols() -> dict[str, sp.Symbol]:
    """The model parameters as positive/real sympy symbols, by name."""
    nonneg = {
        "r",
        "m_p",
        "I_p",
        "m_s",
        "I_s",
        "I_b",
        "I_c",
        "I_o1",
        "I_o2",
        "g",
        "b_p",
        "b_b",
        "b_c",
        "b_o",
    }
    out: dict[str, sp.Symbol] = {}
    for name, *_ in SYMBOL_TABLE:
        if name == "r" or name == "i_g":
            out[name] = sp.Symbol(name, positive=True)
        elif name in nonneg:
            out[name] = sp.Symbol(name, nonnegative=True)
        else:
            out[name] = sp.Symbol(name, real=True)
    return out


def _rot(theta: sp.Expr) -> tuple[sp.Expr, sp.Expr]:
    """Unit vector at angle theta from +x toward +z."""
    return sp.cos(theta), sp.sin(theta)


def tusi_loop(
    phi: sp.Expr, r: sp.Expr
) -> tuple[
    tuple[sp.Expr, sp.Expr],
    tuple[sp.Expr, sp.Expr],
    tuple[sp.Expr, sp.Expr],
    tuple[sp.Expr, sp.Expr],
    tuple[sp.Expr, sp.Expr],
]:
    """Loop closure of the Tusi couple at block angle ``phi`` (docs/conventions.md), checked.

    Pin A (rod stone) at 2r cos(phi) along the cylinder axis u, pin B (auxiliary stone)
    at -2r sin(phi) along the groove axis w; both must sit on the crank at radius r on
    opposite sides of E at crank angle 2 phi, which is verified symbolically.

    Returns
    -------
    u, w, crank_axis, pin_a, pin_b : tuples of sympy expressions
        (x, z) components [-, -, m, m, m].
    """
    u = _rot(phi)
    w = (-u[1], u[0])
    crank_axis = (r, sp.Integer(0))
    s_rod, a_aux = 2 * r * sp.cos(phi), -2 * r * sp.sin(phi)
    pin_a = (s_rod * u[0], s_rod * u[1])
    pin_b = (a_aux * w[0], a_aux * w[1])
    crank_dir = _rot(2 * phi)
    for pin, sign in ((pin_a, 1), (pin_b, -1)):
        for k in range(2):
            gap = sp.simplify(sp.expand_trig(pin[k] - crank_axis[k] - sign * r * crank_dir[k]))
            if gap != 0:
                raise AssertionError(f"loop closure violated: {gap}")
    return u, w, crank_axis, pin_a, pin_b


def unbalance_potential(
    phi: sp.Expr, r: sp.Expr, crank: sp.Expr, block: sp.Expr, gravity: sp.Expr
) -> sp.Expr:
    """Gravity potential of the crank's and the block's static moments [J], from their
    centres of mass.

    A crank of mass m_c whose centre of mass sits at E + d (A - E)/r (on the line from E
    to pin A, d > 0 toward A) has the static moment U = m_c d about E; its potential is
    m_c g z_com = m_c g z_E + g U (A - E)_z / r, and z_E = 0. Likewise a block whose centre
    of mass sits at O + d_b u has U_b = m_b d_b and the potential g U_b u_z. The bodies' own
    masses are not parameters (a weight on a fixed axis is a constant load that does no
    work), so only the U terms enter. Their kinetic energies stay 1/2 I_c psi'^2 and
    1/2 I_b phi'^2, the inertias being about E and O.

    Parameters
    ----------
    phi : sympy.Expr
        Block angle [rad].
    r : sympy.Expr
        Crank radius [m].
    crank, block : sympy.Expr
        U and U_b [kg m].
    gravity : sympy.Expr
        g [m/s^2].
    """
    u, _w, crank_axis, pin_a, _pin_b = tusi_loop(phi, r)
    first_moment_z = crank * (pin_a[1] - crank_axis[1]) / r + block * u[1]
    return sp.simplify(gravity * first_moment_z)


def derive_rigid() -> SymbolicModel:
    """Derive T, V, D, J(phi) and the equation of motion of the rigid engine."""
    t = sp.Symbol("t", real=True)
    q = sp.Function("phi", real=True)(t)
    p = parameter_symbols()
    r, e = p["r"], p["e"]

    u, w, crank_axis, pin_a, pin_b = tusi_loop(q, r)
    psi = 2 * q
    s_rod = 2 * r * sp.cos(q)

    # Bodies: (name, mass, inertia about own centre of mass, centre of mass, angle).
    zero = sp.Integer(0)
    bodies_spec = (
        ("block", zero, p["I_b"], (zero, zero), q),
        ("piston", p["m_p"], p["I_p"], (pin_a[0] + e * u[0], pin_a[1] + e * u[1]), q),
        ("aux_stone", p["m_s"], p["I_s"], pin_b, q),
        ("crank", zero, p["I_c"], crank_axis, psi),
        ("output1", zero, p["I_o1"], (zero, zero), p["i_g"] * q),
        ("output2", zero, p["I_o2"], (zero, zero), q),
    )

    omega, alpha, phi = sp.symbols("omega alpha phi", real=True)
    qd, qdd = q.diff(t), q.diff(t, 2)

    def plain(expr: sp.Expr) -> sp.Expr:
        return expr.subs({qdd: alpha}).subs({qd: omega}).subs({q: phi})

    bodies: list[BodyTerms] = []
    kinetic_t = zero
    potential_t = zero
    for name, mass, inertia, (x, z), angle in bodies_spec:
        vx, vz = x.diff(t), z.diff(t)
        ke = mass * (vx**2 + vz**2) / 2 + inertia * angle.diff(t) ** 2 / 2
        pe = mass * p["g"] * z
        kinetic_t += ke
        potential_t += pe
        bodies.append(
            BodyTerms(
                name,
                (plain(x), plain(z)),
                plain(angle),
                sp.simplify(plain(ke)),
                sp.simplify(plain(pe)),
            )
        )

    # Rayleigh dissipation: each damper on its own relative rate.
    rel_slide = s_rod.diff(t)  # piston unit sliding along u in the block
    crank_rate = psi.diff(t)
    dissipation_t = (
        p["b_p"] * rel_slide**2
        + p["b_b"] * qd**2
        + p["b_c"] * crank_rate**2
        + p["b_o"] * (p["i_g"] * qd) ** 2
        + p["b_o"] * qd**2
    ) / 2

    # Generalised force: virtual work of each constant torque on its body's angle.
    torques = ((p["T_d"], q), (-p["T_2"], q), (-p["T_1"], p["i_g"] * q))
    generalized_force = sp.simplify(sum(tau * sp.diff(angle, q) for tau, angle in torques))

    lagrangian = kinetic_t - potential_t
    lhs_t = (
        sp.diff(sp.diff(lagrangian, qd), t)
        - sp.diff(lagrangian, q)
        + sp.diff(dissipation_t, qd)
        - generalized_force
    )
    lagrange_lhs = sp.expand(plain(lhs_t))

    kinetic = sp.simplify(plain(kinetic_t))
    potential = sp.simplify(plain(potential_t))
    dissipation = sp.simplify(plain(dissipation_t))
    reduced_inertia = sp.simplify(sp.diff(kinetic, omega, 2))
    if sp.simplify(kinetic - reduced_inertia * omega**2 / 2) != 0:
        raise AssertionError("kinetic energy is not quadratic in the block speed")
    d_inertia = sp.simplify(sp.diff(reduced_inertia, phi))
    d_potential = sp.simplify(sp.diff(potential, phi))
    damping = sp.simplify(sp.diff(dissipation, omega, 2))

    standard = (
        reduced_inertia * alpha
        + d_inertia * omega**2 / 2
        + d_potential
        + damping * omega
        - generalized_force
    )
    if sp.simplify(lagrange_lhs - sp.expand(standard)) != 0:
        raise AssertionError("Lagrange equation does not reduce to the standard 1-DOF form")
    acceleration = sp.solve(sp.Eq(lagrange_lhs, 0), alpha)[0]

    unbalance, block_unbalance = sp.Symbol("U_c", real=True), sp.Symbol("U_b", real=True)
    v_unbalance = unbalance_potential(phi, r, unbalance, block_unbalance, p["g"])

    return SymbolicModel(
        t=t,
        phi=phi,
        omega=omega,
        alpha=alpha,
        params=tuple(p[name] for name, *_ in SYMBOL_TABLE),
        bodies=tuple(bodies),
        kinetic=kinetic,
        potential=potential,
        dissipation=dissipation,
        generalized_force=generalized_force,
        reduced_inertia=reduced_inertia,
        reduced_inertia_derivative=d_inertia,
        potential_derivative=d_potential,
        damping_coefficient=damping,
        lagrange_lhs=lagrange_lhs,
        acceleration=sp.simplify(acceleration),
        crank_unbalance=unbalance,
        block_unbalance=block_unbalance,
        unbalance_potential=v_unbalance,
        unbalance_potential_derivative=sp.simplify(sp.diff(v_unbalance, phi)),
    )


def equation_text(model: SymbolicModel, latex: bool = False) -> dict[str, str]:
    """Printable forms of the derived quantities, keyed by name (one-line text or LaTeX)."""
    show = sp.latex if latex else sp.sstr
    out: dict[str, str] = {}
    for body in model.bodies:
        out[f"T_{body.name}"] = show(body.kinetic)
    for key, expr in (
        ("T", model.kinetic),
        ("V", model.potential),
        ("D", model.dissipation),
        ("Q", model.generalized_force),
        ("J", model.reduced_inertia),
        ("dJ/dphi", model.reduced_inertia_derivative),
        ("dV/dphi", model.potential_derivative),
        ("c", model.damping_coefficient),
        ("V_U", model.unbalance_potential),
    ):
        out[key] = show(expr)
    if latex:
        eq = (
            f"\\left({out['J']}\\right) \\ddot{{\\varphi}} "
            f"+ \\frac{{1}}{{2}} \\left({out['dJ/dphi']}\\right) \\dot{{\\varphi}}^{{2}} "
            f"+ \\left({out['dV/dphi']}\\right) + \\left({out['c']}\\right) \\dot{{\\varphi}} "
            f"= {out['Q']}"
        )
    else:
        eq = (
            f"({out['J']})*phi'' + 1/2*({out['dJ/dphi']})*phi'**2 + ({out['dV/dphi']}) "
            f"+ ({out['c']})*phi' = {out['Q']}"
        )
    out["equation of motion"] = eq
    return out
