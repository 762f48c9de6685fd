"""The elastic derivation against hand derivations, the rigid model, a second coordinate
set (Lagrange's equations are covariant) and the structure of M, B and K."""

from __future__ import annotations

import numpy as np
import pytest
import sympy as sp

from rotcyl.config.parameters import SPRINGS, preset_config
from rotcyl.elastic.derive import derive_deflection, derive_elastic
from rotcyl.elastic.numeric import ElasticModel, load_deflection, load_derivation
from rotcyl.rigid.numeric import RigidModel

ALL = SPRINGS
RNG = np.random.default_rng(7)


@pytest.fixture(scope="module")
def full():
    return derive_elastic(ALL)


def par(model, name):
    return next(p for p in model.params if p.name == name)


def coord(model, name, kind=""):
    i = model.names.index(name)
    return {"": model.q, "d": model.qd, "dd": model.qdd}[kind][i]


def test_piston_unit_on_its_rod_spring_by_hand(full):
    """Hand derivation, piston unit only: centre at (x + e) u, so
    T = 1/2 m_p (x'^2 + (x + e)^2 phi'^2), V = m_p g (x + e) sin phi + 1/2 k1 (x - 2r cos phi)^2,
    and the x equation is m_p x'' - m_p (x + e) phi'^2 + m_p g sin phi + k1 (x - 2r cos phi) = 0."""
    keep = {"m_p", "e", "g", "k_1", "r"}
    zero = {p: 0 for p in full.params if p.name not in keep | {"i_g"}}
    m_p, e, g, k1, r = (par(full, n) for n in ("m_p", "e", "g", "k_1", "r"))
    phi, x = coord(full, "phi"), coord(full, "x")
    phid, xd, xdd = coord(full, "phi", "d"), coord(full, "x", "d"), coord(full, "x", "dd")
    T = m_p * (xd**2 + (x + e) ** 2 * phid**2) / 2
    assert sp.expand(full.kinetic.subs(zero) - T) == 0
    eq_x = (
        m_p * xdd - m_p * (x + e) * phid**2 + m_p * g * sp.sin(phi) + k1 * (x - 2 * r * sp.cos(phi))
    )
    i = full.names.index("x")
    assert sp.expand(full.lagrange_lhs[i].subs(zero) - eq_x) == 0


def test_output_shafts_by_hand(full):
    """Output 1: I_o1 theta1'' + b_o theta1' + b_s1 (theta1' - i_g phi') + k2 (theta1 - i_g phi) = -T_1;
    the block sees i_g times the spring torque of output 1 and the full torque of output 2."""
    I1, I2, ig, k2, k3, bo, b1, T1, T2 = (
        par(full, n) for n in ("I_o1", "I_o2", "i_g", "k_2", "k_3", "b_o", "b_s1", "T_1", "T_2")
    )
    phi, th1, th2 = (coord(full, n) for n in ("phi", "theta1", "theta2"))
    phid, th1d = coord(full, "phi", "d"), coord(full, "theta1", "d")
    th1dd = coord(full, "theta1", "dd")
    eq1 = I1 * th1dd + bo * th1d + b1 * (th1d - ig * phid) + k2 * (th1 - ig * phi) + T1
    assert sp.expand(full.lagrange_lhs[1] - eq1) == 0
    # spring part of the block equation: -i_g k2 (theta1 - i_g phi) - k3 (theta2 - phi)
    springs_only = {p: 0 for p in full.params if p.name not in {"k_2", "k_3", "i_g", "r"}}
    block = full.lagrange_lhs[0].subs(springs_only)
    assert sp.expand(block + ig * k2 * (th1 - ig * phi) + k3 * (th2 - phi)) == 0
    assert I2 in full.mass_matrix.free_symbols and T2 in full.generalized_force.free_symbols


def test_all_rigid_is_the_rigid_model():
    """Every spring inf: one coordinate, and the rigid model of symbolic.py / numeric.py:
    E = J alpha + 1/2 J' omega^2 + V' + c omega - Q at random states and parameters."""
    c = _random_params([f"stiffness.{s}=inf" for s in SPRINGS] + ["load.output1_torque=0.7"])
    el = ElasticModel(c)
    rig = RigidModel(c)
    assert el.names == ("phi",)
    phi, w, a = RNG.uniform(-4, 4, 30), RNG.normal(size=30) * 20, RNG.normal(size=30) * 30
    t = rig.terms(phi)
    expected = t.J * a + 0.5 * t.dJ * w**2 + t.dV + t.c * w - t.Q
    got = np.array([el.lagrange([p], [v], [x])[0] for p, v, x in zip(phi, w, a, strict=True)])
    np.testing.assert_allclose(got, expected, rtol=1e-12, atol=1e-12 * np.abs(expected).max())
    mass = np.array([el.matrices([p])["M"][0, 0] for p in phi])
    np.testing.assert_allclose(mass, t.J, rtol=1e-14)


def test_standard_form_is_the_lagrange_expression(full):
    """M q'' + C + B q' + K dq + G - F equals the Lagrange expression, C is quadratic in q'."""
    q, qd, qdd = sp.Matrix(full.q), sp.Matrix(full.qd), sp.Matrix(full.qdd)
    form = (
        full.mass_matrix * qdd
        + full.coriolis
        + full.damping_matrix * qd
        + full.stiffness_matrix * full.deflection
        + full.gravity_force
        - full.generalized_force
    )
    assert all(sp.simplify(v) == 0 for v in form - full.lagrange_lhs)
    assert not any(v.has(*full.qdd) for v in full.coriolis)
    # the elastic force is exactly K dq: the gradient of V_elastic
    grad = sp.Matrix([sp.diff(full.potential_elastic, a) for a in q])
    assert all(sp.expand(v) == 0 for v in grad - full.stiffness_matrix * full.deflection)


def _random_params(config_overrides=()):
    c = preset_config(
        "paper",
        [
            "stiffness.rod=3e6",
            "stiffness.output1_shaft=2e3",
            "stiffness.output2_shaft=5e3",
            "geometry.piston_com_offset=0.02",
            "mass.piston_mass=2.5",
            "mass.aux_stone_mass=0.4",
            "transmission.gear_ratio=0.37",
            "damping.rod=7",
            "damping.output1_shaft=0.3",
            "damping.output2_shaft=0.2",
            "damping.piston=2",
            "damping.block=0.1",
            "damping.crank=0.05",
            "damping.output=0.02",
            *config_overrides,
        ],
    )
    return c


@pytest.mark.parametrize(
    "variant", [ALL, ("rod",), ("output1_shaft",), ("output1_shaft", "output2_shaft")]
)
def test_mass_matrix_spd_stiffness_and_damping_symmetric(variant):
    """At sampled configurations: M symmetric positive definite (both coordinate sets),
    K and B symmetric positive semi-definite, and K's null space holds the rigid motion."""
    inf = {s: "inf" for s in SPRINGS if s not in variant}
    c = _random_params([f"stiffness.{s}={v}" for s, v in inf.items()])
    model = ElasticModel(c)
    r, ig = c.geometry.crank_radius, c.transmission.gear_ratio
    for _ in range(25):
        q = RNG.uniform(-3, 3, model.n)
        if "x" in model.names:
            q[model.names.index("x")] = RNG.uniform(-0.05, 0.05)
        qd = RNG.normal(size=model.n)
        mats = model.matrices(q, qd)
        for name in ("M", "B", "K"):
            np.testing.assert_array_equal(mats[name], mats[name].T)
        assert np.linalg.eigvalsh(mats["M"]).min() > 0
        assert np.linalg.eigvalsh(mats["B"]).min() >= -1e-12 * np.abs(mats["B"]).max()
        assert np.linalg.eigvalsh(mats["K"]).min() >= -1e-9 * np.abs(mats["K"]).max()
        rigid = {"phi": 1.0, "theta1": ig, "theta2": 1.0, "x": -2 * r * np.sin(q[0])}
        null = np.array([rigid[n] for n in model.names])
        np.testing.assert_allclose(mats["K"] @ null, 0.0, atol=1e-9 * np.abs(mats["K"]).max())
        p = q.copy()
        p[1:] = RNG.normal(scale=1e-3, size=model.n - 1)
        m_p = model.deflection_mass_matrix(p)
        np.testing.assert_allclose(m_p, m_p.T, rtol=0, atol=1e-15 * np.abs(m_p).max())
        assert np.linalg.eigvalsh(m_p).min() > 0


def test_absolute_mass_matrix_is_diagonal_as_derived(full):
    """Orthogonality that the numeric layer relies on: T has no phi'-x' or output cross terms."""
    M = full.mass_matrix
    assert all(M[i, j] == 0 for i in range(4) for j in range(4) if i != j)


def test_two_formulations_are_covariant():
    """The deflection coordinates are a point transformation q = h(p); Lagrange's equations
    transform covariantly, E_p = H^T E_q, with H = dq/dp. Both are derived independently from
    the body positions and compared at random states."""
    c = _random_params()
    model = ElasticModel(c)
    r, ig = c.geometry.crank_radius, c.transmission.gear_ratio
    for _ in range(20):
        p = np.r_[RNG.uniform(-3, 3), RNG.normal(scale=1e-2, size=3)]
        pd, pdd = RNG.normal(size=4), RNG.normal(size=4)
        q, qd, qdd = (a[:, 0] for a in model.to_absolute(p[:, None], pd[:, None], pdd[:, None]))
        H = np.array([[1, 0, 0, 0], [ig, 1, 0, 0], [1, 0, 1, 0], [-2 * r * np.sin(p[0]), 0, 0, 1]])
        e_q = model.lagrange(q, qd, qdd)
        e_p = model.deflection_lagrange(p, pd, pdd)
        scale = np.abs(H.T) @ np.abs(e_q) + 1.0
        np.testing.assert_allclose(e_p, H.T @ e_q, atol=1e-12 * scale.max())


@pytest.mark.slow
def test_numeric_layer_matches_sympy(full):
    """The generated accelerations solve the sympy Lagrange expression."""
    c = _random_params()
    model = ElasticModel(c)
    values = dict(zip(full.params, model.params, strict=True))
    for _ in range(5):
        q = np.r_[RNG.uniform(-3, 3), RNG.normal(scale=0.1, size=2), RNG.uniform(-0.04, 0.04)]
        qd = RNG.normal(size=4)
        qdd = model.accelerations(q, qd)
        sub = values | dict(zip(full.q, q, strict=True)) | dict(zip(full.qd, qd, strict=True))
        sub |= dict(zip(full.qdd, qdd, strict=True))
        residual = np.array([float(v.subs(sub)) for v in full.lagrange_lhs])
        np.testing.assert_allclose(residual, 0.0, atol=1e-8)


def test_rigid_reactions_are_newton_euler():
    """All springs rigid: the spring loads are the constraint reactions, by hand:
    torque on output 1 = I_o1 i_g alpha + b_o i_g omega + T_1; rod tension =
    -m_p (s'' - (s + e) omega^2) - b_p s' - m_p g sin phi with s = 2 r cos phi."""
    c = _random_params(
        [f"stiffness.{s}=inf" for s in SPRINGS]
        + ["load.output1_torque=1.3", "load.output2_torque=0.4"]
    )
    model = ElasticModel(c)
    m, r, e, g = c.mass, c.geometry.crank_radius, c.geometry.piston_com_offset, 9.81
    ig, bo, bp = c.transmission.gear_ratio, c.damping.output, c.damping.piston
    phi, w, a = RNG.uniform(-3, 3, 7), RNG.normal(size=7) * 20, RNG.normal(size=7) * 50
    obs = model.observables(phi[None], w[None], a[None])
    np.testing.assert_allclose(
        obs["torque_out1_shaft"], m.output1_inertia * ig * a + bo * ig * w + 1.3, rtol=1e-13
    )
    np.testing.assert_allclose(
        obs["torque_out2_shaft"], m.output2_inertia * a + bo * w + 0.4, rtol=1e-13
    )
    s = 2 * r * np.cos(phi)
    sd = -2 * r * np.sin(phi) * w
    sdd = -2 * r * (np.sin(phi) * a + np.cos(phi) * w**2)
    tension = -m.piston_mass * (sdd - (s + e) * w**2) - bp * sd - m.piston_mass * g * np.sin(phi)
    np.testing.assert_allclose(obs["rod_force"], tension, rtol=1e-12, atol=1e-12)


@pytest.mark.slow
def test_cache_per_variant_and_warm_start_without_sympy(tmp_path, monkeypatch):
    import json
    import os
    import subprocess
    import sys

    from rotcyl.elastic.numeric import cache_dir, derivation_key

    load_derivation(("rod",))
    load_deflection(("rod",))
    names = {p.name for p in cache_dir().iterdir()}
    assert f"elastic-rod-{derivation_key()}.json" in names
    assert f"deflection-rod-{derivation_key()}.json" in names
    data = json.loads((cache_dir() / f"elastic-rod-{derivation_key()}.json").read_text())
    assert data["names"] == ["phi", "x"] and data["variant"] == ["rod"]
    code = (
        "import sys\n"
        "from rotcyl.config.parameters import preset_config\n"
        "from rotcyl.elastic.simulate import simulate_elastic\n"
        "simulate_elastic(preset_config('paper', ['stiffness.rod=1e6', 'simulation.t_end=0.05']))\n"
        "assert 'sympy' not in sys.modules, 'sympy was imported on a warm start'\n"
    )
    env = dict(os.environ, ROTCYL_CACHE_DIR=str(cache_dir()))
    subprocess.run([sys.executable, "-c", code], check=True, env=env)
    # a damaged entry is rebuilt
    monkeypatch.setenv("ROTCYL_CACHE_DIR", str(tmp_path))
    (tmp_path / f"elastic-rod-{derivation_key()}.json").write_text("{broken")
    assert load_derivation(("rod",))["names"] == ["phi", "x"]


def test_deflection_linearisation_structure():
    """Symbolic linearisation: centrifugal softening k1 - m_p Omega^2 on the rod deflection,
    the shaft springs on their twists, and nothing elastic on the block angle."""
    d = derive_deflection(ALL)
    k1, k2, k3, m_p = (
        next(s for s in d.mass.free_symbols | d.stiffness.free_symbols if s.name == n)
        for n in ("k_1", "k_2", "k_3", "m_p")
    )
    i_r = d.names.index("dr")
    assert sp.expand(d.stiffness[i_r, i_r] - (k1 - m_p * d.speed**2)) == 0
    assert d.stiffness[1, 1] == k2 and d.stiffness[2, 2] == k3
    assert not d.stiffness.col(0).has(k1, k2, k3)
