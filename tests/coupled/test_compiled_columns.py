"""Result columns from the compiled kernel's diagnostics against the numpy ``evaluate``'s.

A compiled run's sampled columns come from :meth:`rotcyl.coupled.air_pack.CompiledAir.diagnostics`
(all samples in one call); the oracle is the numpy reference: ``evaluate(strict=True)`` at
each of the same states, stacked (:class:`rotcyl.coupled.samples.StackedDiagnostics`),
through the same column code. The two evaluate the same expressions in the same order, so
they agree to rounding: 1e-12 of each column's scale (its largest magnitude), as the
right-hand side in ``tests/coupled/test_compiled_air.py``.
"""

from __future__ import annotations

import numpy as np
import pytest

import rotcyl
from air_cases import CASES, _states
from rotcyl.coupled.engine import PneumaticEngine
from rotcyl.coupled.run import assemble_result, pneumatic_columns
from rotcyl.coupled.samples import StackedDiagnostics

TOL = 1e-12


def _pair(case: str) -> tuple[PneumaticEngine, PneumaticEngine]:
    name, overrides = CASES[case]
    return tuple(  # type: ignore[return-value]
        PneumaticEngine(rotcyl.preset(name, [*overrides, f"simulation.kernel='{k}'"]))
        for k in ("compiled", "numpy")
    )


def _assert_columns_equal(got: dict[str, np.ndarray], ref: dict[str, np.ndarray]) -> None:
    assert set(got) == set(ref)
    for key, want in ref.items():
        have = np.asarray(got[key], dtype=float)
        want = np.asarray(want, dtype=float)
        assert have.shape == want.shape, key
        scale = max(float(np.max(np.abs(want))), 1e-300) if want.size else 1.0
        err = float(np.max(np.abs(have - want))) / scale if want.size else 0.0
        assert err <= TOL, f"{key}: {err:.2e}"


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.slow
def test_compiled_diagnostics_equal_numpy_on_random_states(case: str) -> None:
    """Every diagnostic key and every column, all modes, on random states of the whole range."""
    comp, ref_eng = _pair(case)
    states = _states(comp, np.random.default_rng(7), 120)
    y = np.column_stack(states)
    t = np.arange(y.shape[1], dtype=float)
    for mode in ("free", "held", "prescribed"):
        got = comp.sampled_diagnostics(y, mode)
        assert ref_eng.sampled_diagnostics(y, mode) is None  # the numpy engine has none
        ref = StackedDiagnostics(
            [ref_eng.evaluate(y[:, k], mode, strict=True)[1] for k in range(t.size)]
        )
        assert set(got) == set(ref), set(got) ^ set(ref)
        _assert_columns_equal(dict(got), {key: ref[key] for key in ref})
        cols_got = {**comp.mechanical_columns(t, y, got), **pneumatic_columns(comp, y, got)}
        cols_ref = {**ref_eng.mechanical_columns(t, y, ref), **pneumatic_columns(ref_eng, y, ref)}
        _assert_columns_equal(cols_got, cols_ref)


@pytest.mark.parametrize("case", ["shop-air", "tank", "every-loss-tank"])
def test_compiled_run_columns_equal_numpy_on_the_same_states(case: str) -> None:
    """A held, a free and a prescribed segment integrated by the compiled kernel, assembled
    from its diagnostics and from the numpy ``evaluate`` at the same samples."""
    comp, ref_eng = _pair(case)
    y0 = comp.initial_state(0.4, 0.0)
    seg_h, _, _ = comp.integrate(y0, (0.0, 0.004), np.linspace(0.0, 0.004, 41), "held")
    y1 = seg_h.y[:, -1].copy()
    y1[1] = 60.0
    seg_f, _, _ = comp.integrate(y1, (0.004, 0.02), np.linspace(0.004, 0.02, 161), "free")
    seg_p, _, _ = comp.integrate(
        seg_f.y[:, -1].copy(), (0.02, 0.03), np.linspace(0.02, 0.03, 101), "prescribed"
    )
    for segments in ([seg_h, seg_f], [seg_p]):
        got = assemble_result(comp, segments, {})
        ref = assemble_result(ref_eng, segments, {})
        np.testing.assert_array_equal(got.t, ref.t)
        _assert_columns_equal(got.columns, ref.columns)
