"""Generated numeric functions against direct sympy evaluation, and the derivation cache."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from rotcyl.config.parameters import SYMBOL_TABLE, preset_config
from rotcyl.rigid.numeric import RigidModel, cache_dir, derivation_key, load_derivation


@pytest.mark.slow
def test_numeric_terms_match_sympy_at_random_parameters():
    from rotcyl.rigid.derive import derive_rigid

    model = derive_rigid()
    rng = np.random.default_rng(7)
    config = preset_config("paper")
    rigid = RigidModel(config)
    for _ in range(5):
        values = rng.uniform(0.1, 3.0, len(SYMBOL_TABLE))
        rigid.params = tuple(values)
        subs = dict(zip(model.params, values, strict=True))
        for phi in (0.0, 0.7, 2.9, -1.3):
            terms = rigid.terms(phi)
            expect = [
                model.reduced_inertia,
                model.reduced_inertia_derivative,
                model.potential,
                model.potential_derivative,
                model.damping_coefficient,
                model.generalized_force,
            ]
            for got, expr in zip(
                (terms.J, terms.dJ, terms.V, terms.dV, terms.c, terms.Q), expect, strict=True
            ):
                want = float(expr.subs(subs).subs(model.phi, phi))
                assert float(got) == pytest.approx(want, rel=1e-12, abs=1e-12)


def test_solved_acceleration_equals_standard_form():
    config = preset_config(
        "paper",
        [
            "geometry.piston_com_offset=0.01",
            "mass.piston_mass=2.5",
            "damping.piston=3.0",
            "damping.block=0.2",
            "load.output1_torque=1.5",
            "load.block_drive_torque=4.0",
        ],
    )
    rigid = RigidModel(config)
    phi = np.linspace(0, 2 * np.pi, 50)
    omega = np.linspace(-30, 30, 50)
    t = rigid.terms(phi)
    form = (t.Q - 0.5 * t.dJ * omega**2 - t.dV - t.c * omega) / t.J
    np.testing.assert_allclose(rigid.acceleration(phi, omega), form, rtol=1e-12, atol=1e-12)
    rhs = np.array(
        [rigid.rhs(0.0, np.array([p, w, 0.0, 0.0])) for p, w in zip(phi, omega, strict=True)]
    )
    np.testing.assert_allclose(rhs[:, 1], form, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(rhs[:, 2], t.c * omega**2, rtol=1e-12)
    np.testing.assert_allclose(rhs[:, 3], t.Q * omega, rtol=1e-12)


def test_cache_file_is_keyed_and_reused():
    load_derivation()
    path = cache_dir() / f"rigid-{derivation_key()}.json"
    assert path.is_file()
    data = json.loads(path.read_text())
    assert set(data["code"]) == {"terms", "acceleration", "unbalance"}
    assert data["parameters"] == [row[0] for row in SYMBOL_TABLE]


@pytest.mark.slow
def test_warm_start_does_not_import_sympy():
    load_derivation()  # make sure the cache is warm
    code = (
        "import sys\n"
        "from rotcyl.config.parameters import preset_config\n"
        "from rotcyl.rigid.simulate import simulate_rigid\n"
        "simulate_rigid(preset_config('paper'))\n"
        "assert 'sympy' not in sys.modules, 'sympy was imported on a warm start'\n"
    )
    env = dict(os.environ, ROTCYL_CACHE_DIR=str(cache_dir()))
    subprocess.run([sys.executable, "-c", code], check=True, env=env)


@pytest.mark.slow
def test_damaged_cache_is_rebuilt(tmp_path, monkeypatch):
    monkeypatch.setenv("ROTCYL_CACHE_DIR", str(tmp_path))
    (tmp_path / f"rigid-{derivation_key()}.json").write_text("{not json")
    data = load_derivation()
    assert "terms" in data["code"]
    assert json.loads((tmp_path / f"rigid-{derivation_key()}.json").read_text())["code"]
