"""The sympy derivation against hand derivations of reduced cases, and against a second,
independent formulation with sympy.physics.mechanics (frames, points, rigid bodies)."""

from __future__ import annotations

import pytest
import sympy as sp
from sympy.physics import mechanics as me

from rotcyl.rigid.derive import derive_rigid, equation_text

#: Module fixtures of whole runs (or derivations) that every test here shares: the
#: module runs in make test, not in make test-fast.
pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def model():
    return derive_rigid()


def _only(model, keep):
    """Substitution zeroing every mass, inertia, damper and load not in ``keep``."""
    zeroable = {
        "e",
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
        "T_1",
        "T_2",
        "T_d",
    }
    return {p: 0 for p in model.params if p.name in zeroable - set(keep)}


def sym(model, name):
    return next(p for p in model.params if p.name == name)


def test_only_the_block(model):
    sub = _only(model, {"I_b"})
    I_b = sym(model, "I_b")
    assert sp.simplify(model.reduced_inertia.subs(sub) - I_b) == 0
    assert sp.simplify(model.lagrange_lhs.subs(sub) - I_b * model.alpha) == 0


def test_only_the_piston_unit_symmetric(model):
    """Hand derivation: the centre runs on the crank circle at 2 r w, so T = 1/2 (I_p + 4 m_p r^2) w^2."""
    sub = _only(model, {"m_p", "I_p"})
    m_p, I_p, r = sym(model, "m_p"), sym(model, "I_p"), sym(model, "r")
    assert sp.simplify(model.reduced_inertia.subs(sub) - (I_p + 4 * m_p * r**2)) == 0
    assert sp.simplify(model.lagrange_lhs.subs(sub) - (I_p + 4 * m_p * r**2) * model.alpha) == 0


def test_piston_unit_with_offset(model):
    """Hand derivation: centre at (2r cos phi + e) u; |v|^2 = w^2 (4r^2 sin^2 + (2r cos + e)^2)."""
    sub = _only(model, {"m_p", "e", "g"})
    m_p, e, r, g = (sym(model, n) for n in ("m_p", "e", "r", "g"))
    phi, w, a = model.phi, model.omega, model.alpha
    J = m_p * (4 * r**2 + 4 * r * e * sp.cos(phi) + e**2)
    V = m_p * g * (2 * r * sp.cos(phi) + e) * sp.sin(phi)
    eom = J * a + sp.diff(J, phi) * w**2 / 2 + sp.diff(V, phi)
    assert sp.simplify(model.reduced_inertia.subs(sub) - J) == 0
    assert sp.simplify(model.potential.subs(sub) - V) == 0
    assert sp.simplify(model.lagrange_lhs.subs(sub) - eom) == 0
    # J' = -4 m_p r e sin(phi): the centrifugal term of the reduced equation
    assert (
        sp.simplify(model.reduced_inertia_derivative.subs(sub) + 4 * m_p * r * e * sp.sin(phi)) == 0
    )


def test_crank_outputs_and_loads(model):
    sub = _only(model, {"I_c", "I_o1", "I_o2", "T_1", "T_2", "T_d", "b_c", "b_o"})
    I_c, I_o1, I_o2, ig, T1, T2, Td, b_c, b_o = (
        sym(model, n) for n in ("I_c", "I_o1", "I_o2", "i_g", "T_1", "T_2", "T_d", "b_c", "b_o")
    )
    w, a = model.omega, model.alpha
    # crank at 2 phi: 1/2 I_c (2w)^2; output 1 at i_g w behind the gearbox
    J = 4 * I_c + ig**2 * I_o1 + I_o2
    c = 4 * b_c + b_o * (1 + ig**2)
    Q = Td - T2 - ig * T1
    assert sp.simplify(model.lagrange_lhs.subs(sub) - (J * a + c * w - Q)) == 0


def test_gravity_on_unequal_masses(model):
    """V = g (m_p z_A + m_s z_B) with z_A = r sin 2phi, z_B = -r sin 2phi."""
    sub = _only(model, {"m_p", "m_s", "g"})
    m_p, m_s, r, g = (sym(model, n) for n in ("m_p", "m_s", "r", "g"))
    V = g * (m_p - m_s) * r * sp.sin(2 * model.phi)
    assert sp.simplify(model.potential.subs(sub) - V) == 0


def test_piston_damper_acts_on_the_sliding_speed(model):
    sub = _only(model, {"b_p"})
    b_p, r = sym(model, "b_p"), sym(model, "r")
    # s' = -2 r sin(phi) w, D = 1/2 b_p s'^2
    assert (
        sp.simplify(
            model.dissipation.subs(sub) - b_p * (2 * r * sp.sin(model.phi) * model.omega) ** 2 / 2
        )
        == 0
    )


def test_agrees_with_sympy_mechanics_trammel_model(model):
    """Second formulation: frames and points of sympy.physics.mechanics, pins placed from the
    crank (A = E + r e(2 phi), B = E - r e(2 phi)) instead of from the block's slots."""
    p = {s.name: s for s in model.params}
    r, e = p["r"], p["e"]
    q = me.dynamicsymbols("q")
    qd = me.dynamicsymbols("q", 1)
    N = me.ReferenceFrame("N")  # x, y = out-of-plane axis, z
    O = me.Point("O")
    O.set_vel(N, 0)
    # rotation about -y takes +x toward +z (x cross z = -y)
    block = N.orientnew("B", "Axis", (q, -N.y))
    crank = N.orientnew("C", "Axis", (2 * q, -N.y))
    out1 = N.orientnew("O1", "Axis", (p["i_g"] * q, -N.y))
    E = O.locatenew("E", r * N.x)
    E.set_vel(N, 0)
    pin_a = E.locatenew("A", r * crank.x)
    pin_b = E.locatenew("Bp", -r * crank.x)
    piston_cm = pin_a.locatenew("P", e * block.x)
    for pt in (pin_a, pin_b, piston_cm):
        pt.set_vel(N, pt.pos_from(O).dt(N))
    bodies = [
        me.RigidBody("block", O, block, 0, (me.inertia(block, 0, p["I_b"], 0), O)),
        me.RigidBody(
            "piston", piston_cm, block, p["m_p"], (me.inertia(block, 0, p["I_p"], 0), piston_cm)
        ),
        me.RigidBody("stone", pin_b, block, p["m_s"], (me.inertia(block, 0, p["I_s"], 0), pin_b)),
        me.RigidBody("crank", E, crank, 0, (me.inertia(crank, 0, p["I_c"], 0), E)),
        me.RigidBody("out1", O, out1, 0, (me.inertia(out1, 0, p["I_o1"], 0), O)),
        me.RigidBody("out2", O, block, 0, (me.inertia(block, 0, p["I_o2"], 0), O)),
    ]
    for b in bodies:
        b.potential_energy = b.mass * p["g"] * b.masscenter.pos_from(O).dot(N.z)
    L = me.Lagrangian(N, *bodies)
    # loads as generalised forces from virtual power, dampers as their Rayleigh forces
    s_dot = pin_a.pos_from(O).dot(block.x).diff(me.dynamicsymbols._t)
    power = (
        (p["T_d"] - p["T_2"]) * qd
        - p["T_1"] * p["i_g"] * qd
        - p["b_b"] * qd**2
        - p["b_c"] * (2 * qd) ** 2
        - p["b_o"] * (qd**2 + (p["i_g"] * qd) ** 2)
        - p["b_p"] * s_dot**2
    )
    # the non-conservative generalised force is the virtual power per unit speed
    q_nc = sp.simplify(power / qd)
    lm = me.LagrangesMethod(L, [q], frame=N)
    lhs = lm.form_lagranges_equations()[0] - q_nc
    t = me.dynamicsymbols._t
    plain = lhs.subs(q.diff(t, 2), model.alpha).subs(qd, model.omega).subs(q, model.phi)
    assert sp.simplify(sp.expand_trig(plain - model.lagrange_lhs)) == 0


def test_printed_forms(model):
    text = equation_text(model)
    latex = equation_text(model, latex=True)
    assert set(text) == set(latex)
    for key in ("T", "V", "D", "Q", "J", "equation of motion"):
        assert text[key] and latex[key]
    assert "phi''" in text["equation of motion"]
    assert "\\ddot{\\varphi}" in latex["equation of motion"]
