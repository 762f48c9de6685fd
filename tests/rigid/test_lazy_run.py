"""A rigid run's columns computed when read: bit for bit those of the eager code.

Oracle: :func:`rotcyl.rigid.columns.rigid_columns` (every column over the run at once, in
blocks, as before the columns became lazy) on the same integrated states, and the summary,
energy balance, CSV and DataFrame built from those eager columns. The spectrum's pieces
(window, folded FFT parts, refinement in place) are checked against numpy's window, the
one padded FFT and the whole-array refinement.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import rotcyl
from rotcyl import signals
from rotcyl.config.parameters import preset_config
from rotcyl.errors import SolverError
from rotcyl.lazy_columns import LazyColumns, column_part
from rotcyl.output.writers import timeseries_csv
from rotcyl.results import SimulationResult
from rotcyl.rigid.columns import rigid_columns
from rotcyl.rigid.friction_run import FrictionRigid
from rotcyl.rigid.lazy_run import lazy_rigid_columns, require_finite_blocks
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.simulate import simulate_rigid
from rotcyl.rigid.solve import require_finite
from rotcyl.summary import summary

OFFSET_GRAVITY = [
    "simulation.t_end=1.5",
    "geometry.piston_com_offset=0.05",
    "mass.piston_mass=30",
    "environment.gravity=9.81",
]


def _eager(run: SimulationResult) -> SimulationResult:
    """The same run with the eager columns of its integrated states."""
    c = run.columns
    config = run.config
    model = RigidModel(config)
    states = (run.t, c["phi_block"], c["omega_block"], c["energy_dissipated"], c["work_external"])
    if config.friction.any:
        st = FrictionRigid(config, model).state(states[1], states[2])
        columns = rigid_columns(config, model, *states, alpha=c["alpha_block"],
                                reactions=st.reactions)
        columns.update({k: c[k] for k in c if k.startswith("power_loss_")})
    else:
        columns = rigid_columns(config, model, *states)
    return SimulationResult(model=run.model, config=config, t=run.t, columns=columns,
                            solver=run.solver)


@pytest.mark.parametrize(
    "preset, overrides",
    [
        ("paper", OFFSET_GRAVITY),
        ("paper", [*OFFSET_GRAVITY, 'simulation.kernel="numpy"']),
        ("tribo-steel", ["simulation.t_end=0.3"]),  # phi'' and reactions stored
    ],
)
def test_lazy_columns_equal_the_eager_columns(preset, overrides):
    run = simulate_rigid(preset_config(preset, overrides))
    assert isinstance(run.columns, LazyColumns)
    eager = _eager(run)
    assert list(run.columns) == list(eager.columns) == run.column_names
    for name, values in eager.columns.items():
        assert run.columns[name].dtype == values.dtype
        assert np.array_equal(run.columns[name], values), name  # bit for bit
    assert summary(run) | {"rotcyl_version": 0} == summary(eager) | {"rotcyl_version": 0}
    assert run.energy_balance_residual() == eager.energy_balance_residual()


def test_reading_keeps_one_column_and_the_summary_and_csv_keep_none():
    config = preset_config("paper", OFFSET_GRAVITY)
    run = rotcyl.simulate(config)  # summary and shaking orders computed
    columns = run.result.columns
    assert isinstance(columns, LazyColumns)
    stored = ["t", "phi_block", "omega_block", "energy_dissipated", "work_external"]
    assert [n for n in columns if columns.held(n) is not None] == stored
    eager = _eager(run.result)
    assert timeseries_csv(run.result) == timeseries_csv(eager)
    assert [n for n in columns if columns.held(n) is not None] == stored
    x = run["piston_x"]
    assert run["piston_x"] is x and columns.held("piston_x") is x  # computed once, kept
    assert columns.held("piston_z") is None  # its group-mates are not
    part = column_part(columns, "force_O_x", 100, 200)
    assert np.array_equal(part, eager.columns["force_O_x"][100:200])
    assert columns.held("force_O_x") is None
    frame = run.to_pandas()
    assert columns.held("force_O_x") is None
    for name in run.column_names[1:]:
        assert np.array_equal(frame[name].to_numpy(), eager.columns[name]), name
    assert dict(columns.items()).keys() == eager.columns.keys()  # items(): every column, kept
    assert all(columns.held(n) is not None for n in columns)


def test_a_non_finite_column_is_refused_with_the_eager_message():
    """The check in blocks names the column and time that the whole-run check names."""
    config = preset_config("paper", ["simulation.t_end=0.2", "geometry.piston_com_offset=0.05"])
    run = simulate_rigid(config)
    t, c = run.t, run.columns
    omega = np.array(c["omega_block"])
    omega[150:] = 1e200  # the kinetic energy overflows from sample 150
    lazy = lazy_rigid_columns(
        config, RigidModel(config), t, c["phi_block"], omega,
        c["energy_dissipated"], c["work_external"],
    )
    with np.errstate(all="ignore"), pytest.raises(SolverError) as eager_error:
        require_finite(dict(lazy.items()), "rigid")
    lazy = lazy_rigid_columns(
        config, RigidModel(config), t, c["phi_block"], omega,
        c["energy_dissipated"], c["work_external"],
    )
    with pytest.raises(SolverError) as lazy_error:
        require_finite_blocks(lazy, "rigid")
    assert str(lazy_error.value) == str(eager_error.value)
    assert f"from t = {t[150]:g} s" in str(lazy_error.value)


def test_window_in_blocks_is_numpys_hanning():
    for n in (1, 2, 3, 4, 257, 1000, 70_001):
        y = np.linspace(-1.0, 2.0, n)
        expect = y * np.hanning(n)
        signals._hann_in_place(y)
        assert np.array_equal(y, expect), n


def test_refinement_in_place_is_the_whole_array_refinement():
    rng = np.random.default_rng(11)
    for n in (16, 999, 40_000, 70_001):
        dt = rng.uniform(1e-4, 1e-2)
        yw = rng.normal(size=n) * np.hanning(n)
        nfft = 1 << math.ceil(math.log2(8 * n))
        df = 1.0 / (nfft * dt)
        lo = rng.uniform(df, 0.4 / dt)
        whole = signals._windowed_magnitude(yw, np.arange(n) * dt, lo - df, lo + df)
        blocks = signals._windowed_magnitude_in_place(yw.copy(), dt, lo - df, lo + df)
        for f in np.linspace(lo - df, lo + df, 7):
            assert blocks(f) == whole(f)  # bit for bit


@pytest.mark.parametrize("n", [300_001, 131_073])
def test_folded_spectrum_parts_find_the_bin_of_the_one_padded_fft(monkeypatch, n):
    """Past SPECTRUM_BUFFER (2^17) values a part is folded: the same bin as 8 parts of
    2^ceil(log2 n) values (unfolded: SPECTRUM_BUFFER raised), and as the padded rfft."""
    from scipy import fft

    rng = np.random.default_rng(n)
    t = np.arange(n) * 1e-3
    for _ in range(3):
        x = np.sin(2 * np.pi * rng.uniform(0.5, 450.0) * t) + 0.7 * np.cos(
            2 * np.pi * rng.uniform(0.5, 450.0) * t) + 0.05 * rng.normal(size=n)
        yw = (x - x.mean()) * np.hanning(n)
        nfft = 1 << math.ceil(math.log2(8 * n))
        folded = signals._padded_spectrum_peak(yw, nfft)
        spectrum = np.abs(fft.rfft(yw, nfft))
        assert folded == 1 + int(np.argmax(spectrum[1 : nfft // 2 + 1]))
        with monkeypatch.context() as m:
            m.setattr(signals, "SPECTRUM_BUFFER", nfft)
            assert signals._padded_spectrum_peak(yw, nfft) == folded


def test_saving_a_run_with_figures_keeps_no_derived_column(tmp_path):
    run = rotcyl.simulate(preset_config("paper", OFFSET_GRAVITY))
    x = run["piston_x"]  # read before: stays held
    folder = run.save(tmp_path / "out")
    assert (folder / "figures" / "piston_velocity.png").is_file()
    columns = run.result.columns
    held = [n for n in columns if columns.held(n) is not None]
    assert held == ["t", "phi_block", "omega_block", "piston_x", "energy_dissipated",
                    "work_external"]
    assert run["piston_x"] is x
    with columns.transient():
        z = run["piston_z"]
        assert run["piston_z"] is z  # kept inside the block
    assert columns.held("piston_z") is None


def test_a_pickled_run_holds_its_columns_eagerly():
    import pickle

    run = rotcyl.simulate(preset_config("paper", ["simulation.t_end=0.2"]))
    back = pickle.loads(pickle.dumps(run))
    assert isinstance(back.result.columns, dict)
    assert list(back.result.columns) == run.column_names
    for name in run.column_names:
        assert np.array_equal(back[name], run[name]), name
    assert back.summary == run.summary
