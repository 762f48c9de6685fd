"""The result types: one run's samples, how it ended, and what every result object shares.

:class:`SimulationResult` is what every model returns; :class:`Run` wraps it with its
``summary.json`` document and :class:`Outcome` (what :func:`rotcyl.simulate` returns);
:class:`Saveable` is the ``save(folder)`` every study result shares. The files of a run are
written by :mod:`rotcyl.summary` and :mod:`rotcyl.output.writers`, its figures drawn by :mod:`rotcyl.output.plotting`.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.columns import unit_of
from rotcyl.config.parameters import EngineConfig
from rotcyl.lazy_columns import LazyColumns, column_blocks
from rotcyl.output.writers import write_json, write_timeseries

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

    from rotcyl.output.animation_plan import Animation


#: Columns every timeseries.csv starts with, in this order (docs/conventions.md, section 7).
BASE_COLUMNS: tuple[str, ...] = (
    "t", "phi_block", "omega_block", "alpha_block", "phi_crank", "omega_crank", "omega_out1",
    "omega_out2", "piston_s", "piston_x", "piston_z", "piston_vx", "piston_vz",
    "energy_kinetic", "energy_potential", "energy_dissipated", "work_external",
)  # fmt: skip


@dataclass(frozen=True)
class SimulationResult:
    """One simulation run, sampled on a uniform time grid.

    Attributes
    ----------
    model : str
        ``"rigid"`` or ``"mbs"``.
    config : EngineConfig
        The resolved configuration that produced it.
    t : ndarray
        Sample times [s].
    columns : dict of str to ndarray, or LazyColumns
        Every :data:`BASE_COLUMNS` entry (SI units, radians), then any extra columns; a
        rigid run's is a :class:`~rotcyl.lazy_columns.LazyColumns` (the derived columns
        computed when read, bit for bit those of the eager code).
    solver : dict
        Solver facts: method, tolerances, number of evaluations or steps, wall time [s].
    constraint_residual : float or None
        Largest position-level constraint violation [m] of models that carry constraints.
    """

    model: str
    config: EngineConfig
    t: FloatArray
    columns: Mapping[str, FloatArray]
    solver: dict[str, Any] = field(default_factory=dict)
    constraint_residual: float | None = None

    def __post_init__(self) -> None:
        missing = [c for c in BASE_COLUMNS if c not in self.columns]
        if missing:
            raise ValueError(f"result is missing columns {missing}")
        n = len(self.t)
        if isinstance(self.columns, LazyColumns):  # one length by construction
            bad = [] if self.columns.n == n else list(self.columns)
        else:
            bad = [k for k, v in self.columns.items() if np.shape(v) != (n,)]
        if bad:
            raise ValueError(f"columns {bad} do not match the time grid of {n} samples")

    def __getitem__(self, name: str) -> FloatArray:
        return self.columns[name]

    @property
    def column_names(self) -> list[str]:
        """Base columns first, then the model's extra columns."""
        extra = [c for c in self.columns if c not in BASE_COLUMNS]
        return [*BASE_COLUMNS, *extra]

    def _gravity_scale(self) -> float:
        return _gravity_energy(self.config)

    def energy_balance_residual(self) -> float:
        """max |E_kin + E_pot + E_diss - W_ext - E0| over the run, relative.

        E0 is the initial mechanical energy. The scale is the largest of |E0|, the
        kinetic energy, the dissipated energy and |W_ext| over the run, so a start
        from rest (E0 = 0) is still measured relative to the energies that flowed, and
        at least the gravity energy of the sliders over a stroke, g (m_p + m_s)(2r + |e|),
        so that a run in which nearly nothing moves is not measured against round-off.
        """
        names = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")
        # sample by sample, then maxima (NaN propagates as np.max's): equal in blocks (lazy
        # columns) or over whole columns
        e0 = None
        peaks: list[list[float]] = [[], [], [], []]  # |total - e0|, E_kin, E_diss, W_ext
        for c in column_blocks(self.columns, names):
            total = (
                c["energy_kinetic"]
                + c["energy_potential"]
                + c["energy_dissipated"]
                - c["work_external"]
            )
            if e0 is None:
                e0 = total[0]
            for held, values in zip(
                peaks,
                (total - e0, *(c[k] for k in names if k != "energy_potential")),
                strict=True,
            ):
                held.append(float(np.max(np.abs(values))))
        worst, peak_k, peak_d, peak_w = (float(np.max(v)) for v in peaks)
        scale = max(abs(e0), peak_k, peak_d, peak_w, self._gravity_scale(), 1e-300)
        return float(worst / scale)


def _gravity_energy(config: EngineConfig | None) -> float:
    """g (m_p + m_s)(2r + |e|) [J]: the gravity energy the sliders exchange over a stroke."""
    if config is None:
        return 0.0
    g, m, geo = config.environment, config.mass, config.geometry
    reach = 2.0 * geo.crank_radius + abs(geo.piston_com_offset)
    return abs(g.gravity) * (m.piston_mass + m.aux_stone_mass) * reach


def sample_times(t_end: float, output_dt: float) -> FloatArray:
    """Uniform sample grid 0, dt, 2 dt, ... up to and including ``t_end`` [s].

    The last sample is ``t_end`` exactly: a multiple of dt within 1e-9 dt of it (t_end / dt
    is seldom exact in binary) is moved onto it, a shorter last interval is kept.
    """
    n = int(np.floor(t_end / output_dt + 1e-9))
    t = output_dt * np.arange(n + 1)
    if t_end - t[-1] > 1e-9 * output_dt:
        t = np.append(t, t_end)
    t[-1] = t_end
    return t


class Saveable:
    """What every result object shares: ``save(folder)`` under the output-folder rules.

    A subclass has a ``config`` (the resolved :class:`EngineConfig`) and a
    ``write_into(folder)`` that writes its files into an existing folder without
    computing anything again.
    """

    config: EngineConfig

    def write_into(self, folder: Path, figures: bool = True) -> None:  # pragma: no cover
        """Write the result's files into the existing ``folder`` (``figures`` False: no
        ``.png``, every other file the same)."""
        raise NotImplementedError

    def save(
        self,
        folder: str | os.PathLike[str],
        overwrite: bool = False,
        figures: bool = True,
        **options: Any,
    ) -> Path:
        """Write the files the command line writes for this result into ``folder``.

        The folder must be new or empty, or an earlier rotcyl output with ``overwrite``
        (the rules of :mod:`rotcyl.output.folder`); it also gets ``rotcyl.json`` and the resolved
        ``config.toml``. ``figures=False`` (``--no-figures``) draws no figure: no ``.png``
        is written, every CSV and JSON file is the same, and report.html says so.
        ``options`` go to the result's ``write_into`` (a run's ``format``).

        Returns
        -------
        Path
            The folder, absolute.

        Raises
        ------
        OutputError
            A folder rotcyl may not write (one line).
        """
        from rotcyl.output.folder import output_folder, plan_output, write_config_toml

        plan = plan_output(
            folder,
            overwrite=overwrite,
            option="folder",
            argv=("rotcyl.api", type(self).__name__),
            figures=figures,
        )
        with output_folder(plan) as tmp:
            self.write_into(tmp, figures=figures, **options)
            write_config_toml(tmp, self.config)
        return plan.target


@dataclass(frozen=True)
class Outcome:
    """How a run ended.

    Attributes
    ----------
    stalled : bool
        The engine stopped (or never started) under its load.
    stall_time : float or None
        When it stalled [s].
    stall_reason : str or None
        Why, in one line.
    depleted : bool
        The tank ran down to the regulator pressure (runs with ``[tank]``).
    """

    stalled: bool = False
    stall_time: float | None = None
    stall_reason: str | None = None
    depleted: bool = False


@dataclass(frozen=True)
class Run(Saveable):
    """One simulation run.

    Attributes
    ----------
    result : SimulationResult
        The sampled columns and solver facts.
    summary_source : dict or callable
        The ``summary.json`` document, or a picklable callable without arguments that
        computes it (:attr:`summary` calls it on first access and keeps the document).
    outcome : Outcome
        Stall and depletion.
    """

    result: SimulationResult
    summary_source: Mapping[str, Any] | Callable[[], Mapping[str, Any]] = field(
        repr=False, compare=False
    )
    outcome: Outcome = Outcome()

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document: computed on first access, then kept."""
        held = self.__dict__.get("_summary")
        if held is None:
            source = self.summary_source
            held = dict(source() if callable(source) else source)
            object.__setattr__(self, "_summary", held)  # a cache: the run stays frozen
        return held

    # ------------------------------------------------------------------ the data

    @property
    def model(self) -> str:
        """``rigid``, ``mbs``, ``elastic``, ``rigid-pneumatic`` or ``elastic-pneumatic``."""
        return self.result.model

    @property
    def config(self) -> EngineConfig:
        """The resolved configuration of the run."""
        return self.result.config

    @property
    def t(self) -> FloatArray:
        """Sample times [s]."""
        return self.result.t

    @property
    def column_names(self) -> list[str]:
        """The columns, in ``timeseries.csv`` order."""
        return self.result.column_names

    @property
    def units(self) -> dict[str, str]:
        """The SI unit of every column (``"-"`` for a fraction)."""
        return {name: unit_of(name) for name in self.column_names}

    def __getitem__(self, name: str) -> FloatArray:
        try:
            return self.result.columns[name]
        except KeyError:
            raise KeyError(
                f"column {name!r} is not in this {self.model} run: allowed are "
                + ", ".join(self.column_names)
            ) from None

    def energy_balance_residual(self) -> float:
        """See :meth:`SimulationResult.energy_balance_residual`."""
        return self.result.energy_balance_residual()

    @property
    def message(self) -> str:
        """What ``rotcyl simulate`` prints, without the folder: the run, and with the air
        drive its outcome (a stall, the last revolution's metrics) on further lines."""
        return self.describe()

    def describe(self, where: str = "") -> str:
        """:attr:`message` with ``where`` (e.g. ``" written to DIR"``) after the run's length."""
        lines = [
            f"{self.model} run of {float(self.t[-1]):g} s{where} "
            f"(energy balance residual {self.energy_balance_residual():.2e})"
        ]
        if self.config.pneumatics is not None:
            from rotcyl.summary import outcome_lines

            lines += outcome_lines(self.summary, self.outcome)
        return "\n".join(lines)

    def to_pandas(self) -> pandas.DataFrame:
        """The columns as a DataFrame indexed by ``t`` [s] (units in :attr:`units`)."""
        import pandas as pd

        columns = self.result.columns
        names = [n for n in self.column_names if n != "t"]
        # lazy columns: one pass per group, not kept (the frame holds its own copy)
        got = columns.compute(names) if isinstance(columns, LazyColumns) else columns
        data = {n: np.asarray(got[n]) for n in names}
        frame = pd.DataFrame(data, index=pd.Index(np.asarray(self.t), name="t"))
        frame.attrs["units"] = self.units
        frame.attrs["model"] = self.model
        return frame

    # ------------------------------------------------------------------ the views

    def plot(self, *columns: str) -> Figure:
        """A figure of ``columns`` against time (default: the block speed); no pyplot state."""
        from rotcyl.output.plotting import plot_columns

        names = list(columns) or ["omega_block"]
        for name in names:
            self[name]  # noqa: B018 - a clear KeyError for an unknown column
        return plot_columns(self.result, names)

    def animate(
        self,
        speed: float = 1.0,
        fps: int = 25,
        start: float | None = None,
        end: float | None = None,
    ) -> Animation:
        """The mechanism moving through this run: an ``Animation`` (see
        :func:`rotcyl.animate`); a notebook shows it inline, ``.save("run.gif")`` writes it.

        ``speed`` is the real-time factor (simulated seconds per animation second [-]),
        ``fps`` the frame rate [1/s], ``start`` and ``end`` the window [s].
        """
        from rotcyl.output.animation_plan import run_animation

        return run_animation(self.result, speed=speed, fps=fps, start=start, end=end)

    def export(
        self, path: str | os.PathLike[str], format: str | None = None, overwrite: bool = False
    ) -> Path:
        """Write the time series to one file: csv, parquet, netcdf (.nc) or mat (MATLAB).

        ``format`` defaults to the one ``path``'s suffix names; an existing file is replaced
        only with ``overwrite`` (:mod:`rotcyl.output.formats`: units and the config in it).
        """
        from rotcyl.output.formats import export_run

        return export_run(self.result, path, format, overwrite)

    def write_into(self, folder: Path, figures: bool = True, format: str = "csv") -> None:
        """Write ``timeseries.csv``, ``summary.json`` and ``figures/`` (the files of
        ``rotcyl simulate``) into an existing folder (``figures`` False: no ``figures/``).

        ``format`` (``csv``, ``parquet``, ``netcdf``, ``mat``) writes the time series as
        ``timeseries.csv`` (the default), ``.parquet``, ``.nc`` or ``.mat`` instead.
        """
        if format != "csv":
            from rotcyl.output.formats import timeseries_name, write_timeseries_as

            write_timeseries_as(folder / timeseries_name(format), self.result, format)
        else:
            write_timeseries(folder / "timeseries.csv", self.result)
        write_json(folder / "summary.json", self.summary)
        if not figures:
            return
        from rotcyl.output import air_figures, plotting

        plotting.write_run_figures(self.result, folder / "figures")
        if self.config.pneumatics is not None:
            air_figures.write_pneumatic_figures(self.result, folder / "figures")
