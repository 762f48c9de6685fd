"""The numba-compiled rigid terms against the numpy reference (RigidModel.terms)."""

from __future__ import annotations

import numpy as np
import pytest

from rotcyl import preset
from rotcyl.config.parameters import SYMBOL_TABLE
from rotcyl.rigid.compiled_terms import compiled_terms, parameters, unbalance_vector
from rotcyl.rigid.numeric import RigidModel


@pytest.fixture(scope="module")
def compiled():
    return compiled_terms()


def _model(rng: np.random.Generator, unbalance: bool) -> tuple[RigidModel, np.ndarray, np.ndarray]:
    """A model with every parameter of the table drawn at random (and the unbalances)."""
    cfg = preset("paper")
    if unbalance:
        cfg = cfg.with_values(
            {
                "geometry.stroke": rng.uniform(0.02, 0.4),
                "environment.gravity": rng.uniform(0.0, 9.81),
                "mass.crank_unbalance": rng.uniform(-0.05, 0.05),
                "mass.block_unbalance": rng.uniform(-0.05, 0.05),
            }
        )
    model = RigidModel(cfg)
    p = parameters(cfg) * rng.uniform(0.2, 3.0, len(SYMBOL_TABLE)) + rng.uniform(
        -1, 1, len(SYMBOL_TABLE)
    )
    names = [row[0] for row in SYMBOL_TABLE]
    for fixed in ("r", "g"):  # the unbalance gravity reads them from the config
        p[names.index(fixed)] = parameters(cfg)[names.index(fixed)]
    model.params = tuple(float(x) for x in p)
    return model, p, unbalance_vector(cfg)


@pytest.mark.parametrize("unbalance", [False, True])
@pytest.mark.slow
def test_compiled_terms_equal_the_numpy_reference(compiled, unbalance: bool) -> None:
    """Same expressions, so the same numbers to rounding: <= 1e-12 of each term's scale."""
    rng = np.random.default_rng(7 + unbalance)
    for _ in range(20):
        model, p, u = _model(rng, unbalance)
        assert p.size == len(SYMBOL_TABLE)
        assert u[4] == (1.0 if unbalance else 0.0)
        phi = rng.uniform(-20.0, 20.0, 50)
        ref = model.terms(phi)
        got = np.array([compiled.terms(float(x), p, u) for x in phi]).T
        for row, name in zip(got, ("J", "dJ", "V", "dV", "c", "Q"), strict=True):
            want = getattr(ref, name)
            scale = max(float(np.max(np.abs(want))), 1e-300)
            np.testing.assert_allclose(row, want, rtol=0.0, atol=1e-12 * scale, err_msg=name)


def test_module_is_private_and_reused(compiled) -> None:
    """The generated module is written once (mode 0600) and found again, not rewritten."""
    mode = compiled.path.stat().st_mode & 0o777
    assert mode & 0o077 == 0
    before = compiled.path.stat().st_mtime_ns
    again = compiled_terms()
    assert again.path == compiled.path
    assert compiled.path.stat().st_mtime_ns == before
