"""Lagrange derivation of the slider-crank engine with sympy, from body positions.

Three bodies, each given by its centre of mass and angle in the ground frame as functions
of the crank angle theta(t) (the exact loop closure of :mod:`rotcyl.conventional.kinematics`,
beta = asin(lambda sin theta), no series):

* crank with its flywheel: inertia I_k about O, angle theta;
* connecting rod: mass m_r, inertia I_r about its centre of mass G = C + a e_rod,
  angle -beta;
* piston: mass m_p at P = (R cos theta + l cos beta, 0), no rotation.

sympy differentiates the positions, sums T and V (gravity g along -z) and forms
Lagrange's equation::

    d/dt (dL/dtheta') - dL/dtheta = F x'(theta) + T_s,      L = T - V

with the gas force F on the piston along +x and the torque T_s on the crank from its
shaft. It is returned in the form J(theta) theta'' + 1/2 J'(theta) theta'^2 + V'(theta) =
F x'(theta) + T_s, J = d^2 T / d theta'^2, checked symbolically against the Lagrange
expression.
"""

from __future__ import annotations

from dataclasses import dataclass

import sympy as sp

from rotcyl.conventional.numeric import PARAMETERS


@dataclass(frozen=True)
class SliderCrankDerivation:
    """The derived slider-crank model (plain symbols theta, omega, alpha; ``params``).

    Attributes
    ----------
    theta, omega, alpha, force, shaft_torque : sympy.Symbol
        Crank angle [rad], speed, acceleration; gas force on the piston along +x [N];
        torque on the crank from its shaft [N m].
    params : tuple of sympy.Symbol
        :data:`PARAMETERS`.
    kinetic, potential : sympy.Expr
        T [J], V [J].
    reduced_inertia, reduced_inertia_derivative : sympy.Expr
        J(theta) [kg m^2], dJ/dtheta.
    potential_derivative : sympy.Expr
        dV/dtheta [N m].
    piston_lever : sympy.Expr
        dx/dtheta [m/rad], the gas force's lever on theta.
    acceleration : sympy.Expr
        theta'' from the equation of motion [rad/s^2].
    """

    theta: sp.Symbol
    omega: sp.Symbol
    alpha: sp.Symbol
    force: sp.Symbol
    shaft_torque: sp.Symbol
    params: tuple[sp.Symbol, ...]
    kinetic: sp.Expr
    potential: sp.Expr
    reduced_inertia: sp.Expr
    reduced_inertia_derivative: sp.Expr
    potential_derivative: sp.Expr
    piston_lever: sp.Expr
    acceleration: sp.Expr


def _vanishes(expr: sp.Expr, symbols: tuple[sp.Symbol, ...]) -> bool:
    """True when ``expr`` is zero at three random points of ``symbols`` (30 digits).

    ``sp.simplify`` of these square-root expressions takes minutes; an identity that holds
    at three random points to 1e-20 holds (a non-zero analytic residual vanishes there
    with probability zero). ``l`` is drawn above ``R`` so that the square roots are real.
    """
    import random

    rng = random.Random(20240611)
    for _ in range(3):
        values = {s: sp.Float(rng.uniform(0.5, 2.0), 30) for s in symbols}
        by_name = {s.name: s for s in symbols}
        if "l" in by_name:
            values[by_name["l"]] = values[by_name["R"]] * sp.Float(rng.uniform(2.0, 5.0), 30)
        if abs(sp.N(expr.subs(values), 30)) > 1e-20:
            return False
    return True


def derive_slider_crank() -> SliderCrankDerivation:
    """Derive T, V, J(theta) and the equation of motion of the slider-crank."""
    t = sp.Symbol("t", real=True)
    q = sp.Function("theta", real=True)(t)
    p = {name: sp.Symbol(name, positive=True) for name in ("R", "l")}
    p.update({name: sp.Symbol(name, nonnegative=True) for name in PARAMETERS[2:]})
    big_r, ll, a, g = p["R"], p["l"], p["a"], p["g"]
    beta = sp.asin(big_r / ll * sp.sin(q))
    crank_pin = (big_r * sp.cos(q), big_r * sp.sin(q))
    rod_com = (crank_pin[0] + a * sp.cos(beta), crank_pin[1] - a * sp.sin(beta))
    piston = (big_r * sp.cos(q) + ll * sp.cos(beta), sp.Integer(0))
    gap = crank_pin[1] - ll * sp.sin(beta) - piston[1]
    if not _vanishes(gap, (q, *p.values())):
        raise AssertionError(f"loop closure violated: {gap}")
    zero = sp.Integer(0)
    bodies = (
        (zero, p["I_k"], (zero, zero), q),
        (p["m_r"], p["I_r"], rod_com, -beta),
        (p["m_p"], zero, piston, zero),
    )
    kinetic_t = zero
    potential_t = zero
    for mass, inertia, (x, z), angle in bodies:
        kinetic_t += mass * (x.diff(t) ** 2 + z.diff(t) ** 2) / 2 + inertia * angle.diff(t) ** 2 / 2
        potential_t += mass * g * z

    theta, omega, alpha = sp.symbols("theta omega alpha", real=True)
    force, shaft = sp.symbols("F T_s", real=True)
    qd, qdd = q.diff(t), q.diff(t, 2)

    def plain(expr: sp.Expr) -> sp.Expr:
        return expr.subs({qdd: alpha}).subs({qd: omega}).subs({q: theta})

    lever_t = piston[0].diff(q)
    lagrangian = kinetic_t - potential_t
    lhs = plain(
        sp.diff(sp.diff(lagrangian, qd), t) - sp.diff(lagrangian, q) - force * lever_t - shaft
    )
    kinetic = plain(kinetic_t)
    potential = plain(potential_t)
    inertia = sp.diff(kinetic, omega, 2)
    if not _vanishes(kinetic - inertia * omega**2 / 2, (theta, omega, *p.values())):
        raise AssertionError("kinetic energy is not quadratic in the crank speed")
    d_inertia = sp.diff(inertia, theta)
    d_potential = sp.diff(potential, theta)
    lever = plain(lever_t)
    standard = inertia * alpha + d_inertia * omega**2 / 2 + d_potential - force * lever - shaft
    if not _vanishes(lhs - standard, (theta, omega, alpha, force, shaft, *p.values())):
        raise AssertionError("Lagrange equation does not reduce to the standard 1-DOF form")
    acceleration = (force * lever + shaft - d_inertia * omega**2 / 2 - d_potential) / inertia
    return SliderCrankDerivation(
        theta=theta,
        omega=omega,
        alpha=alpha,
        force=force,
        shaft_torque=shaft,
        params=tuple(p[name] for name in PARAMETERS),
        kinetic=kinetic,
        potential=potential,
        reduced_inertia=inertia,
        reduced_inertia_derivative=d_inertia,
        potential_derivative=d_potential,
        piston_lever=lever,
        acceleration=acceleration,
    )


def equation_text(model: SliderCrankDerivation, latex: bool = False) -> dict[str, str]:
    """Printable J, dJ/dtheta, V, dV/dtheta, dx/dtheta and the equation of motion."""
    show = sp.latex if latex else sp.sstr
    out = {
        "J": show(model.reduced_inertia),
        "dJ/dtheta": show(model.reduced_inertia_derivative),
        "V": show(model.potential),
        "dV/dtheta": show(model.potential_derivative),
        "dx/dtheta": show(model.piston_lever),
    }
    out["equation of motion"] = (
        "J*theta'' + 1/2*dJ/dtheta*theta'**2 + dV/dtheta = F*dx/dtheta + T_s"
        if not latex
        else r"J \ddot{\theta} + \frac{1}{2} J' \dot{\theta}^{2} + V' = F x' + T_s"
    )
    return out
