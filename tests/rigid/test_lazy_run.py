"""A rigid run's columns computed when read: bit for bit those of the eager code.

Oracle: :func:`rotcyl.rigid.columns.rigid_columns` (every column over the run at once, in
blocks, as before the columns became lazy) on the same integrated states, and the summary,
energy balance, CSV and DataFrame built from those eager columns; the summary's window in
blocks against numpy's window. A short run keeps every column once computed; the rest
holds for a long one.
"""

from __future__ import annotations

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
@pytest.mark.slow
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


@pytest.fixture()
def long_run(monkeypatch):
    """Every run counts as long (SHORT_RUN_VALUES 0): columns computed when read only."""
    from rotcyl.rigid import lazy_run

    monkeypatch.setattr(lazy_run, "SHORT_RUN_VALUES", 0)


def test_a_short_run_computes_its_columns_once_and_keeps_them():
    config = preset_config("paper", OFFSET_GRAVITY)
    run = rotcyl.simulate(config)
    columns = run.result.columns
    assert isinstance(columns, LazyColumns) and columns.short
    # the finiteness check computed every column, together, and kept them
    assert all(columns.held(n) is not None for n in columns)
    x = run["piston_x"]
    assert run["piston_x"] is x
    eager = _eager(run.result)
    for name, values in eager.columns.items():
        assert np.array_equal(columns[name], values), name  # bit for bit
    assert timeseries_csv(run.result) == timeseries_csv(eager)
    assert summary(run.result) | {"rotcyl_version": 0} == summary(eager) | {"rotcyl_version": 0}
    assert run["piston_x"] is x  # nothing recomputed


def test_reading_keeps_one_column_and_the_summary_and_csv_keep_none(long_run):
    config = preset_config("paper", OFFSET_GRAVITY)
    run = rotcyl.simulate(config)
    run.summary  # noqa: B018 - summary and shaking orders computed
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


@pytest.mark.slow
def test_saving_a_run_with_figures_keeps_no_derived_column(tmp_path, long_run):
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
