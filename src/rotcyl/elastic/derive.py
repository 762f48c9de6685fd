"""Lagrange derivation of the elastic engine with sympy, from body positions.

Longer than 400 lines: the absolute and the deflection-coordinate derivations are built from
the same body positions (``_mechanism``) and spring loads and check each other, and the
elastic derivation cache key hashes this one file.

Generalised coordinates (``docs/conventions.md``; one per finite spring, plus the
block angle)::

    q = [phi, theta1, theta2, x]

    phi     block angle                                   (paper phi1)        [rad]
    theta1  output-1 shaft angle, behind the gearbox and  (paper phi2, k2)    [rad]
            the torsion spring k2; gearbox output at i_g phi
    theta2  output-2 shaft angle, behind the torsion      (paper phi3, k3)    [rad]
            spring k3 on the block shaft
    x       stroke coordinate of the piston unit along u, (paper x1, k1)      [m]
            tied to the rod stone at s(phi) = 2 r cos(phi) by the rod spring k1

A spring of stiffness ``inf`` is rigid: its coordinate is removed and replaced by its
constraint (theta1 = i_g phi, theta2 = phi, x = 2 r cos phi), so with every spring rigid
the model is the rigid 1-DOF engine of :mod:`rotcyl.rigid.derive`. The crank stays rigidly
at 2 phi and the stones on the Tusi loop (paper phi4 = 2 phi1 through the kinematics).

Nothing is typed in reduced form. Each body's centre of mass and angle is written in the
ground frame as a function of the coordinates; sympy builds

    T = sum 1/2 m |v|^2 + 1/2 I w^2,   V = V_gravity + V_elastic,   D (Rayleigh),

    V_elastic = 1/2 k1 (x - 2 r cos phi)^2 + 1/2 k2 (theta1 - i_g phi)^2 + 1/2 k3 (theta2 - phi)^2

and forms Lagrange's equations of the second kind, returned (and checked) in the form::

    M(q) q'' + C(q, q') + B(q) q' + K(phi) dq + G(q) = F

    M  = d^2 T / dq' dq'        mass matrix (symmetric positive definite)
    C  Coriolis and centrifugal terms, quadratic in q'
    B  = d^2 D / dq' dq'        damping matrix
    dq = q - q_rigid(phi)       deflection from the rigid configuration at the same phi:
                                (0, theta1 - i_g phi, theta2 - phi, x - 2 r cos phi)
    K  = J_d^T diag(k) J_d      stiffness matrix (symmetric), J_d = d(deflections)/dq;
                                K dq = dV_elastic/dq exactly (checked symbolically)
    G  = dV_gravity/dq          gravity
    F                           generalised loads and drive

This is the paper's M q'' + B q' + K q = F (its Eqs. 10-11) with the terms it leaves
implicit written out. K is constant for the shafts; for the rod it carries the Tusi
kinematics, J_d = (2 r sin phi, 0, 0, 1) on the rod row.

The same bodies are written a second time in deflection coordinates p = [phi, d1, d2, dr]
(theta1 = i_g phi + d1, theta2 = phi + d2, x = 2 r cos phi + dr), :func:`derive_deflection`:
the simulation integrates those (no cancellation in a stiff spring's force), the modal
analysis linearises them about steady rotation (:mod:`rotcyl.studies.modes.modal`), and the two
formulations are checked against each other (Lagrange's equations are covariant:
E_p = H^T E_q).

Only the numeric layer (:mod:`rotcyl.elastic.numeric`) calls :func:`derive_elastic`, and
only when its on-disk cache misses.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import sympy as sp

from rotcyl.config.parameters import ELASTIC_SYMBOL_TABLE, SPRINGS, SYMBOL_TABLE
from rotcyl.elastic.coordinates import variant_name  # noqa: F401  (re-exported)
from rotcyl.rigid.derive import BodyTerms, tusi_loop

#: The generalised coordinate each spring adds, and its name in outputs.
SPRING_COORDINATE: dict[str, str] = {
    "output1_shaft": "theta1",
    "output2_shaft": "theta2",
    "rod": "x",
}
#: Deflection coordinate of each spring in the modal formulation.
SPRING_DEFLECTION: dict[str, str] = {
    "output1_shaft": "d1",
    "output2_shaft": "d2",
    "rod": "dr",
}


@dataclass(frozen=True)
class ElasticSymbolic:
    """The derived elastic model of one variant (one set of finite springs).

    Attributes
    ----------
    variant : tuple of str
        The finite springs, in :data:`rotcyl.config.parameters.SPRINGS` order.
    names : tuple of str
        Coordinate names: ``phi``, then ``theta1``, ``theta2``, ``x`` as present.
    q, qd, qdd : tuple of sympy.Symbol
        Coordinates, their rates and accelerations (plain symbols).
    params : tuple of sympy.Symbol
        :data:`SYMBOL_TABLE` then :data:`ELASTIC_SYMBOL_TABLE` symbols.
    bodies : tuple of BodyTerms
        Per-body kinematics and energies.
    kinetic, potential_gravity, potential_elastic, dissipation : sympy.Expr
        T [J], V_gravity [J], V_elastic [J], Rayleigh D [W/2].
    mass_matrix, coriolis, damping_matrix, stiffness_matrix : sympy.Matrix
        M (n x n), C (n x 1), B (n x n), K (n x n).
    deflection, gravity_force, generalized_force : sympy.Matrix
        dq, G, F (n x 1).
    lagrange_lhs : sympy.Matrix
        d/dt dL/dq' - dL/dq + dD/dq' - F (n x 1); zero on a motion.
    springs : dict
        Per spring of :data:`SPRINGS`: ``deflection`` and ``rate`` (zero when rigid) and
        ``load``: rod tension [N] (``rod``) or torque BY the shaft spring ON its output
        [N m]; for a rigid spring the constraint reaction, from the equation of its removed
        coordinate evaluated on the constrained motion (it uses q'').
    piston : tuple of sympy.Expr
        Piston-unit centre of mass x, z [m] and its velocity vx, vz [m/s].
    outputs : dict
        ``theta1``, ``theta2``, ``omega1``, ``omega2``: output angles and speeds.
    """

    variant: tuple[str, ...]
    names: tuple[str, ...]
    q: tuple[sp.Symbol, ...]
    qd: tuple[sp.Symbol, ...]
    qdd: tuple[sp.Symbol, ...]
    params: tuple[sp.Symbol, ...]
    bodies: tuple[BodyTerms, ...]
    kinetic: sp.Expr
    potential_gravity: sp.Expr
    potential_elastic: sp.Expr
    dissipation: sp.Expr
    mass_matrix: sp.Matrix
    coriolis: sp.Matrix
    damping_matrix: sp.Matrix
    stiffness_matrix: sp.Matrix
    deflection: sp.Matrix
    gravity_force: sp.Matrix
    generalized_force: sp.Matrix
    lagrange_lhs: sp.Matrix
    springs: dict[str, dict[str, sp.Expr]]
    piston: tuple[sp.Expr, sp.Expr, sp.Expr, sp.Expr]
    outputs: dict[str, sp.Expr]


@dataclass(frozen=True)
class DeflectionSymbolic:
    """The same engine in deflection coordinates p = [phi, d1, d2, dr] (as present).

    theta1 = i_g phi + d1, theta2 = phi + d2, x = 2 r cos phi + dr: each spring's
    deflection is a coordinate of its own. The simulation integrates these (a stiff
    spring's force k d then carries no cancellation error), and the modal analysis
    linearises them about steady rotation: phi' = ``speed``, d = d' = 0, p'' = 0.

    Attributes
    ----------
    names : tuple of str
        ``phi`` then ``d1``, ``d2``, ``dr`` as present.
    p, pd, pdd : tuple of sympy.Symbol
        Plain symbols of the coordinates, their rates and accelerations.
    mass_matrix : sympy.Matrix
        M_p(p) = dE/dp'' (symmetric, not diagonal).
    force : sympy.Matrix
        f_p(p, p') = -E(p, p', 0), so that M_p p'' = f_p.
    power_dissipation, power_external : sympy.Expr
        p'^T B_p p' [W] and F_p^T p' [W].
    absolute : tuple of sympy.Matrix
        q, q', q'' of the absolute coordinates as functions of p, p', p''.
    lagrange_lhs : sympy.Matrix
        The full E(p, p', p'').
    phi, speed : sympy.Symbol
        Block angle [rad] and steady block speed [rad/s] of the linearisation.
    mass, damping, stiffness : sympy.Matrix
        dE/dp'', dE/dp', dE/dp at the reference motion, functions of phi and the speed.
    residual : sympy.Matrix
        E at the reference motion: the periodic excitation of the linearised equations.
    transform : sympy.Matrix
        H = dq/dp at the reference (increments of the absolute coordinates).
    """

    names: tuple[str, ...]
    p: tuple[sp.Symbol, ...]
    pd: tuple[sp.Symbol, ...]
    pdd: tuple[sp.Symbol, ...]
    mass_matrix: sp.Matrix
    force: sp.Matrix
    power_dissipation: sp.Expr
    power_external: sp.Expr
    absolute: tuple[sp.Matrix, sp.Matrix, sp.Matrix]
    lagrange_lhs: sp.Matrix
    phi: sp.Symbol
    speed: sp.Symbol
    mass: sp.Matrix
    damping: sp.Matrix
    stiffness: sp.Matrix
    residual: sp.Matrix
    transform: sp.Matrix


def parameter_symbols() -> dict[str, sp.Symbol]:
    """Every model parameter as a sympy symbol, by name (rigid table, then elastic)."""
    real = {"e", "T_1", "T_2", "T_d"}
    positive = {"r", "i_g", "k_1", "k_2", "k_3"}
    out: dict[str, sp.Symbol] = {}
    for name, *_ in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE):
        if name in positive:
            out[name] = sp.Symbol(name, positive=True)
        elif name in real:
            out[name] = sp.Symbol(name, real=True)
        else:
            out[name] = sp.Symbol(name, nonnegative=True)
    return out


def _check_variant(variant: Sequence[str]) -> tuple[str, ...]:
    unknown = [s for s in variant if s not in SPRINGS]
    if unknown:
        raise ValueError(f"unknown springs {unknown}: allowed are {', '.join(SPRINGS)}")
    return tuple(s for s in SPRINGS if s in variant)


class _Kinematics:
    """Time derivatives of expressions in plain coordinate symbols (chain rule)."""

    def __init__(
        self, q: Sequence[sp.Symbol], qd: Sequence[sp.Symbol], qdd: Sequence[sp.Symbol]
    ) -> None:
        self.q, self.qd, self.qdd = tuple(q), tuple(qd), tuple(qdd)

    def ddt(self, expr: sp.Expr) -> sp.Expr:
        out = sp.Integer(0)
        for a, ad, add in zip(self.q, self.qd, self.qdd, strict=True):
            out += sp.diff(expr, a) * ad + sp.diff(expr, ad) * add
        return out


def _tidy(expr: sp.Expr) -> sp.Expr:
    """Expanded, with common factors pulled out (no trigonometric search: cheap)."""
    return sp.factor_terms(sp.expand(expr))


def _trig_reduce(expr: sp.Expr, phi: sp.Expr) -> sp.Expr:
    """Canonical form modulo sin(phi)^2 + cos(phi)^2 = 1: at most linear in sin(phi).

    Exact polynomial division (a Groebner-style reduction), much cheaper than trigsimp.
    """
    if not isinstance(phi, sp.Symbol):
        return sp.expand(expr)
    s, c = sp.Dummy("s"), sp.Dummy("c")
    poly = sp.expand(expr.subs({sp.sin(phi): s, sp.cos(phi): c}))
    if not poly.has(s):
        return poly.subs(c, sp.cos(phi))
    rem = sp.rem(poly, s**2 + c**2 - 1, s)
    return sp.expand(rem).subs({s: sp.sin(phi), c: sp.cos(phi)})


def _mechanism(
    p: dict[str, sp.Symbol],
    phys: dict[str, sp.Expr],
    kin: _Kinematics,
    finite: Sequence[str],
) -> dict[str, object]:
    """Bodies, energies, dissipation and loads for physical coordinates ``phys``.

    ``phys`` gives the block angle ``phi``, the output angles ``theta1``, ``theta2`` and the
    piston unit's stroke coordinate ``x`` as expressions of the generalised coordinates.
    """
    r, e = p["r"], p["e"]
    phi, th1, th2, x = phys["phi"], phys["theta1"], phys["theta2"], phys["x"]
    u, w, crank_axis, _pin_a, pin_b = tusi_loop(phi, r)  # loop closure, checked not assumed
    s_stone = 2 * r * sp.cos(phi)  # rod stone (pin A) on u

    zero = sp.Integer(0)
    spec = (
        ("block", zero, p["I_b"], (zero, zero), phi),
        ("piston", p["m_p"], p["I_p"], ((x + e) * u[0], (x + e) * u[1]), phi),
        ("aux_stone", p["m_s"], p["I_s"], pin_b, phi),
        ("crank", zero, p["I_c"], crank_axis, 2 * phi),
        ("output1", zero, p["I_o1"], (zero, zero), th1),
        ("output2", zero, p["I_o2"], (zero, zero), th2),
    )
    bodies = []
    kinetic = zero
    gravity = zero
    for name, mass, inertia, (bx, bz), angle in spec:
        vx, vz = kin.ddt(bx), kin.ddt(bz)
        # sin^2 + cos^2 = 1 applied once per body; everything derived from T afterwards
        # is polynomial in sin and cos and needs only expand
        ke = _trig_reduce(mass * (vx**2 + vz**2) / 2 + inertia * kin.ddt(angle) ** 2 / 2, phi)
        pe = mass * p["g"] * bz
        kinetic += ke
        gravity += pe
        bodies.append((name, (bx, bz), angle, ke, pe))

    deflections = {
        "rod": x - s_stone,
        "output1_shaft": th1 - p["i_g"] * phi,
        "output2_shaft": th2 - phi,
    }
    stiff = {"rod": p["k_1"], "output1_shaft": p["k_2"], "output2_shaft": p["k_3"]}
    damp = {"rod": p["b_r"], "output1_shaft": p["b_s1"], "output2_shaft": p["b_s2"]}
    elastic = sum((stiff[s] * deflections[s] ** 2 / 2 for s in finite), zero)
    spring_damping = sum((damp[s] * kin.ddt(deflections[s]) ** 2 / 2 for s in finite), zero)
    # Rayleigh function: each damper on its own rate. The piston damper acts on the sliding
    # of the piston unit in the block, x'; the output dampers on the output speeds.
    dissipation = (
        p["b_p"] * kin.ddt(x) ** 2
        + p["b_b"] * kin.ddt(phi) ** 2
        + p["b_c"] * kin.ddt(2 * phi) ** 2
        + p["b_o"] * kin.ddt(th1) ** 2
        + p["b_o"] * kin.ddt(th2) ** 2
    ) / 2 + spring_damping
    # virtual work of the constant torques on the angles they act on
    work = p["T_d"] * phi - p["T_2"] * th2 - p["T_1"] * th1
    piston_x, piston_z = (x + e) * u[0], (x + e) * u[1]
    return {
        "bodies": bodies,
        "kinetic": kinetic,
        "gravity": gravity,
        "elastic": elastic,
        "dissipation": dissipation,
        "work": work,
        "deflections": deflections,
        "stiff": stiff,
        "damp": damp,
        "piston": (piston_x, piston_z, kin.ddt(piston_x), kin.ddt(piston_z)),
        "stone": s_stone,
    }


def _lagrange(
    kin: _Kinematics, kinetic: sp.Expr, potential: sp.Expr, dissipation: sp.Expr, work: sp.Expr
) -> list[sp.Expr]:
    """d/dt dL/dq' - dL/dq + dD/dq' - Q for every coordinate of ``kin``."""
    lagrangian = kinetic - potential
    out = []
    for a, ad in zip(kin.q, kin.qd, strict=True):
        expr = (
            kin.ddt(sp.diff(lagrangian, ad))
            - sp.diff(lagrangian, a)
            + sp.diff(dissipation, ad)
            - sp.diff(work, a)
        )
        out.append(sp.expand(expr))
    return out


def _coordinates(names: Sequence[str]) -> tuple[tuple[sp.Symbol, ...], ...]:
    q = tuple(sp.Symbol(n, real=True) for n in names)
    qd = tuple(sp.Symbol(f"{n}_d", real=True) for n in names)
    qdd = tuple(sp.Symbol(f"{n}_dd", real=True) for n in names)
    return q, qd, qdd


def _rigid_physical(p: dict[str, sp.Symbol], phi: sp.Expr) -> dict[str, sp.Expr]:
    """The constraint of each rigid spring: where its coordinate sits on the rigid engine."""
    return {"theta1": p["i_g"] * phi, "theta2": phi, "x": 2 * p["r"] * sp.cos(phi)}


def derive_elastic(variant: Sequence[str] = SPRINGS) -> ElasticSymbolic:
    """Derive the elastic engine with the springs ``variant`` finite (the rest rigid).

    Parameters
    ----------
    variant : sequence of str
        Finite springs, any of :data:`rotcyl.config.parameters.SPRINGS`; default all three.

    Returns
    -------
    ElasticSymbolic
        Energies, the matrices of the standard form and the output expressions; every
        identity stated in the module docstring is checked symbolically.
    """
    finite = _check_variant(variant)
    p = parameter_symbols()
    names = ("phi", *(SPRING_COORDINATE[s] for s in finite))
    q, qd, qdd = _coordinates(names)
    kin = _Kinematics(q, qd, qdd)
    sym = dict(zip(names, q, strict=True))
    phi = sym["phi"]
    rigid = _rigid_physical(p, phi)
    phys = {"phi": phi, **{k: sym.get(k, rigid[k]) for k in ("theta1", "theta2", "x")}}
    mech = _mechanism(p, phys, kin, finite)

    kinetic = mech["kinetic"]
    gravity = mech["gravity"]
    elastic = mech["elastic"]
    dissipation = mech["dissipation"]
    work = mech["work"]
    eqs = _lagrange(kin, kinetic, gravity + elastic, dissipation, work)  # type: ignore[arg-type]
    E = sp.Matrix(eqs)
    qd_v, qdd_v = sp.Matrix(qd), sp.Matrix(qdd)

    M = sp.hessian(kinetic, qd).applyfunc(_tidy)
    B = sp.hessian(dissipation, qd).applyfunc(_tidy)
    G = sp.Matrix([sp.diff(gravity, a) for a in q]).applyfunc(lambda v: _tidy(_trig_reduce(v, phi)))
    F = sp.Matrix([sp.diff(work, a) for a in q])
    f_el = sp.Matrix([sp.diff(elastic, a) for a in q])
    deflections = mech["deflections"]
    stiff = mech["stiff"]
    dq = sp.Matrix([sp.Integer(0)] + [deflections[s] for s in finite])
    if finite:
        J = sp.Matrix([[sp.diff(deflections[s], a) for a in q] for s in finite])
        K = (J.T * sp.diag(*[stiff[s] for s in finite]) * J).applyfunc(_tidy)
    else:
        K = sp.zeros(1, 1)
    C = (E - M * qdd_v - B * qd_v - K * dq - G + F).applyfunc(lambda v: _tidy(_trig_reduce(v, phi)))

    # checks of the stated form
    if any(sp.expand(v) != 0 for v in (f_el - K * dq)):
        raise AssertionError("elastic force is not K dq")
    if any(v.has(*qdd) for v in C):
        raise AssertionError("C depends on the accelerations")
    lam = sp.Symbol("lam", positive=True)
    scaled = C.subs({a: lam * a for a in qd}, simultaneous=True)
    if any(sp.expand(a - lam**2 * b) != 0 for a, b in zip(scaled, C, strict=True)):
        raise AssertionError("C is not quadratic in the rates")
    if M != M.T or K != K.T or B != B.T:
        raise AssertionError("M, K or B is not symmetric")

    # spring loads: spring law when finite, constraint reaction when rigid
    springs = _spring_loads(p, finite, mech, kin, q, qd, qdd)

    bodies = tuple(
        BodyTerms(name, pos, angle, _tidy(ke), _tidy(pe))  # type: ignore[arg-type]
        for name, pos, angle, ke, pe in mech["bodies"]  # type: ignore[attr-defined]
    )
    piston = tuple(_tidy(v) for v in mech["piston"])  # type: ignore[attr-defined]
    outputs = {
        "theta1": phys["theta1"],
        "theta2": phys["theta2"],
        "omega1": kin.ddt(phys["theta1"]),
        "omega2": kin.ddt(phys["theta2"]),
        "x": phys["x"],
        "x_d": kin.ddt(phys["x"]),
        "stone": mech["stone"],
    }
    return ElasticSymbolic(
        variant=finite,
        names=names,
        q=q,
        qd=qd,
        qdd=qdd,
        params=tuple(p[name] for name, *_ in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE)),
        bodies=bodies,
        kinetic=_tidy(kinetic),
        potential_gravity=_tidy(gravity),
        potential_elastic=elastic,  # type: ignore[arg-type]
        dissipation=_tidy(dissipation),
        mass_matrix=M,
        coriolis=C,
        damping_matrix=B,
        stiffness_matrix=K,
        deflection=dq,
        gravity_force=G,
        generalized_force=F,
        lagrange_lhs=E,
        springs=springs,
        piston=piston,  # type: ignore[arg-type]
        outputs=outputs,
    )


def _spring_loads(
    p: dict[str, sp.Symbol],
    finite: tuple[str, ...],
    mech: dict[str, object],
    kin: _Kinematics,
    q: tuple[sp.Symbol, ...],
    qd: tuple[sp.Symbol, ...],
    qdd: tuple[sp.Symbol, ...],
) -> dict[str, dict[str, sp.Expr]]:
    """Deflection, its rate and the load of every spring (see :class:`ElasticSymbolic`).

    For a rigid spring the load is its constraint reaction: the engine is written once more
    with that spring's coordinate free (and without the spring), the Lagrange expression of
    that coordinate is taken, and the constraint and its derivatives are substituted. That
    expression is the generalised force the connection must supply.
    """
    deflections = mech["deflections"]
    stiff, damp = mech["stiff"], mech["damp"]
    out: dict[str, dict[str, sp.Expr]] = {}
    names = [a.name for a in q]
    for spring in SPRINGS:
        coord = SPRING_COORDINATE[spring]
        if spring in finite:
            d = deflections[spring]  # type: ignore[index]
            rate = kin.ddt(d)
            law = stiff[spring] * d + damp[spring] * rate  # type: ignore[index]
            # rod: tension (+ when stretched, x > s); shafts: torque BY the spring ON the output
            load = law if spring == "rod" else -law
            out[spring] = {"deflection": d, "rate": rate, "load": _tidy(load)}
            continue
        # free the coordinate, derive its equation without this spring, then constrain it
        c, cd, cdd = sp.symbols(f"{coord}_free {coord}_free_d {coord}_free_dd", real=True)
        kin_f = _Kinematics((*q, c), (*qd, cd), (*qdd, cdd))
        sym = dict(zip(names, q, strict=True))
        phi = sym["phi"]
        rigid = _rigid_physical(p, phi)
        phys = {"phi": phi, **{k: sym.get(k, rigid[k]) for k in ("theta1", "theta2", "x")}}
        phys[coord] = c
        mech_f = _mechanism(p, phys, kin_f, finite)
        lag = mech_f["kinetic"] - mech_f["gravity"] - mech_f["elastic"]  # type: ignore[operator]
        eq = (
            kin_f.ddt(sp.diff(lag, cd))
            - sp.diff(lag, c)
            + sp.diff(mech_f["dissipation"], cd)  # type: ignore[arg-type]
            - sp.diff(mech_f["work"], c)  # type: ignore[arg-type]
        )
        value = rigid[coord]
        rate = kin.ddt(value)
        acc = kin.ddt(rate)
        eq = eq.subs({cdd: acc, cd: rate}).subs({c: value})
        # rod: equation = -(tension); shaft: equation = torque on the output
        load = -eq if spring == "rod" else eq
        out[spring] = {
            "deflection": sp.Integer(0),
            "rate": sp.Integer(0),
            "load": _tidy(load),
        }
    return out


def derive_deflection(variant: Sequence[str] = SPRINGS) -> DeflectionSymbolic:
    """The engine in deflection coordinates, and its linearisation about steady rotation.

    The bodies are those of :func:`derive_elastic`, written with theta1 = i_g phi + d1,
    theta2 = phi + d2, x = 2 r cos phi + dr; sympy forms Lagrange's equations in these
    coordinates. The Lagrange expression E(p, p', p'') is also differentiated with respect
    to p'', p' and p and evaluated on the reference motion phi' = Omega, d = d' = 0,
    p'' = 0, at the block angle phi.
    """
    finite = _check_variant(variant)
    p = parameter_symbols()
    names = ("phi", *(SPRING_DEFLECTION[s] for s in finite))
    pq, pd, pdd = _coordinates(names)
    kin = _Kinematics(pq, pd, pdd)
    sym = dict(zip(names, pq, strict=True))
    phi = sym["phi"]
    rigid = _rigid_physical(p, phi)
    phys: dict[str, sp.Expr] = {"phi": phi}
    for spring, coord in SPRING_COORDINATE.items():
        d = SPRING_DEFLECTION[spring]
        phys[coord] = rigid[coord] + sym[d] if d in sym else rigid[coord]
    mech = _mechanism(p, phys, kin, finite)
    eqs = _lagrange(
        kin,
        mech["kinetic"],  # type: ignore[arg-type]
        mech["gravity"] + mech["elastic"],  # type: ignore[operator]
        mech["dissipation"],  # type: ignore[arg-type]
        mech["work"],  # type: ignore[arg-type]
    )
    E = sp.Matrix(eqs)
    mass_matrix = E.jacobian(pdd).applyfunc(_tidy)
    if mass_matrix != mass_matrix.T:
        raise AssertionError("deflection-coordinate mass matrix is not symmetric")
    force = (-E.subs({a: 0 for a in pdd})).applyfunc(_tidy)
    pd_v = sp.Matrix(pd)
    b_p = sp.hessian(mech["dissipation"], pd)  # type: ignore[arg-type]
    power_dissipation = _tidy((pd_v.T * b_p * pd_v)[0, 0])
    power_external = _tidy(sum(sp.diff(mech["work"], a) * ad for a, ad in zip(pq, pd, strict=True)))  # type: ignore[arg-type]
    absolute_names = ("phi", *(SPRING_COORDINATE[s] for s in finite))
    q_abs = sp.Matrix([phys[n] for n in absolute_names])
    qd_abs = q_abs.applyfunc(kin.ddt)
    qdd_abs = qd_abs.applyfunc(kin.ddt)

    speed = sp.Symbol("Omega", real=True)
    ref = {a: 0 for a in pq[1:]} | {a: 0 for a in pd[1:]} | {a: 0 for a in pdd}
    ref[pd[0]] = speed

    def at_ref(m: sp.Matrix) -> sp.Matrix:
        return m.subs(ref).applyfunc(_tidy)

    return DeflectionSymbolic(
        names=names,
        p=pq,
        pd=pd,
        pdd=pdd,
        mass_matrix=mass_matrix,
        force=force,
        power_dissipation=power_dissipation,
        power_external=power_external,
        absolute=(q_abs, qd_abs, qdd_abs),
        lagrange_lhs=E,
        phi=phi,
        speed=speed,
        mass=at_ref(E.jacobian(pdd)),
        damping=at_ref(E.jacobian(pd)),
        stiffness=at_ref(E.jacobian(pq)),
        residual=at_ref(E),
        transform=q_abs.jacobian(pq).subs(ref),
    )


def equation_text(model: ElasticSymbolic, latex: bool = False) -> dict[str, str]:
    """Printable forms of the derived quantities, keyed by name (text or LaTeX)."""

    def show(expr: sp.Basic) -> str:
        if latex:
            return sp.latex(expr)
        if isinstance(expr, sp.MatrixBase) and expr.shape[0] > 1:
            return "\n".join(
                "  [" + ", ".join(sp.sstr(v) for v in expr.row(i)) + "]"
                for i in range(expr.shape[0])
            )
        return sp.sstr(expr)

    out: dict[str, str] = {}
    for body in model.bodies:
        out[f"T_{body.name}"] = show(body.kinetic)
    out["q"] = sp.latex(sp.Matrix(model.q).T) if latex else sp.sstr(list(model.q))
    for key, expr in (
        ("T", model.kinetic),
        ("V_gravity", model.potential_gravity),
        ("V_elastic", model.potential_elastic),
        ("D", model.dissipation),
        ("M", model.mass_matrix),
        ("C", model.coriolis),
        ("B", model.damping_matrix),
        ("K", model.stiffness_matrix),
        ("dq", model.deflection),
        ("G", model.gravity_force),
        ("F", model.generalized_force),
    ):
        out[key] = show(expr)
    out["equation of motion"] = (
        r"M \ddot{q} + C + B \dot{q} + K \, \Delta q + G = F"
        if latex
        else "M q'' + C + B q' + K dq + G = F"
    )
    return out
