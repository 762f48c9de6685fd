"""Model against model: the Lagrange model and the multibody model on one configuration.

:func:`compare_results` measures how far a *candidate* run lies from a *reference* run on
the same time grid, signal by signal; :func:`run_compare` runs both rotcyl models (the
candidate ``"mbs"`` against the reference ``"rigid"``) and writes the comparison.

The relative difference of a signal ``k`` is

    max_t |a_k - b_k| / scale_k,          scale_k = max_t |b_k|

with ``a`` the candidate and ``b`` the reference. A reference that is zero everywhere
within round-off (``max_t |b_k| <= ZERO_FRACTION * Q_k``; e.g. the potential energy with
equal piston and stone masses and a centred piston, or the block acceleration of the
symmetric paper case) has no scale of its own; ``scale_k`` is then the scale ``Q_k`` of
its physical quantity in the reference run:

* the largest ``max_t |b_j|`` over the shared signals ``j`` of the same quantity (all
  energies share one scale, the largest energy of the run; the speeds share one, ...);
* for the angular acceleration, at least (largest reference angular speed)^2 [rad/s^2]:
  the acceleration that changes that speed by its own size within one radian of turn.

If even ``Q_k`` is zero (a signal of unknown kind that is zero everywhere), ``scale_k`` is
``TINY``, so two zero signals differ by 0. Each signal records its ``relative_scale`` and
whether it came from the signal itself (``"reference"``) or from its quantity
(``"quantity"``).

Output of :func:`run_compare`::

    folder/comparison.json       the dict of compare_results + total wall times, files
    folder/comparison.md         the same as a readable report
    folder/timeseries_rigid.csv  folder/timeseries_mbs.csv
    folder/figures/*.png         overlays (rigid and mbs) and differences (mbs - rigid)

Longer than 400 lines: the relative-difference rule above (a zero reference measured on its
quantity's scale) is applied by :func:`compare_results` and explained row by row in the
footnotes of :func:`comparison_markdown`, so the two change together.
"""

from __future__ import annotations

import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.parameters import EngineConfig, replace
from rotcyl.errors import ConfigError
from rotcyl.output.writers import version, write_json, write_text_atomic
from rotcyl.progress import ProgressFn, part
from rotcyl.results import Saveable, SimulationResult
from rotcyl.signals import signal_metrics

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure

#: A reference below this fraction of its quantity's scale counts as zero everywhere [-].
ZERO_FRACTION = 1e-9
#: Last-resort scale of a signal whose quantity is zero everywhere too.
TINY = 1e-300

#: Physical quantity and unit of the known columns. Signals of one quantity share the
#: fallback scale of a reference that is zero everywhere; other columns stand alone.
SIGNAL_QUANTITIES: Mapping[str, tuple[str, str]] = MappingProxyType(
    {
        "phi_block": ("angle", "rad"),
        "phi_crank": ("angle", "rad"),
        "omega_block": ("angular velocity", "rad/s"),
        "omega_crank": ("angular velocity", "rad/s"),
        "omega_out1": ("angular velocity", "rad/s"),
        "omega_out2": ("angular velocity", "rad/s"),
        "alpha_block": ("angular acceleration", "rad/s^2"),
        "piston_s": ("position", "m"),
        "piston_x": ("position", "m"),
        "piston_z": ("position", "m"),
        "piston_vx": ("velocity", "m/s"),
        "piston_vz": ("velocity", "m/s"),
        "piston_sdot": ("velocity", "m/s"),
        "energy_kinetic": ("energy", "J"),
        "energy_potential": ("energy", "J"),
        "energy_dissipated": ("energy", "J"),
        "work_external": ("energy", "J"),
        "reduced_inertia": ("inertia", "kg m^2"),
    }
)

#: One-line description of each model, for comparison.md.
MODEL_DESCRIPTIONS: Mapping[str, str] = MappingProxyType(
    {
        "rigid": "rotcyl Lagrange model: the derived 1-DOF equation of motion, solve_ivp",
        "mbs": "rotcyl multibody model: Exudyn bodies and joints, index-3 DAE, fixed step",
    }
)

#: Definition of the relative difference, as written into comparison.json.
RELATIVE_DEFINITION = (
    "max_t |a - b| / scale, a = candidate, b = reference; scale = max_t |b|, or, when "
    f"max_t |b| <= {ZERO_FRACTION:g} * Q (reference zero within round-off), Q = the largest "
    "max_t |b| over the shared signals of the same quantity (angular acceleration: at "
    "least (largest reference angular speed)^2); TINY = 1e-300 if Q is 0 too"
)


def _quantity(name: str) -> tuple[str, str]:
    """(quantity, unit) of a column; an unknown column is its own quantity, unit ''."""
    return SIGNAL_QUANTITIES.get(name, (name, ""))


def common_signals(a: SimulationResult, b: SimulationResult) -> list[str]:
    """The columns both results carry, except ``t``, in ``b``'s column order."""
    return [c for c in b.column_names if c != "t" and c in a.columns]


def _quantity_scales(reference: SimulationResult, names: list[str]) -> dict[str, float]:
    """Scale Q of each quantity among ``names`` in the reference run (module docstring)."""
    scales: dict[str, float] = {}
    for name in names:
        quantity = _quantity(name)[0]
        peak = float(np.max(np.abs(reference[name])))
        scales[quantity] = max(scales.get(quantity, 0.0), peak)
    if "angular acceleration" in scales:
        scales["angular acceleration"] = max(
            scales["angular acceleration"], scales.get("angular velocity", 0.0) ** 2
        )
    return scales


def _wall_time(result: SimulationResult) -> float | None:
    wall = result.solver.get("wall_time_s")
    return float(wall) if wall is not None else None


def _parameter_differences(a: SimulationResult, b: SimulationResult) -> dict[str, dict[str, Any]]:
    """``{"section.key": {a.model: value, b.model: value}}`` except ``simulation.model``."""
    da, db = a.config.to_dict(), b.config.to_dict()
    out: dict[str, dict[str, Any]] = {}
    for section, values in db.items():
        if not isinstance(values, Mapping):
            if da.get(section) != values:
                out[section] = {a.model: da.get(section), b.model: values}
            continue
        for key, value in values.items():
            other = da.get(section, {}).get(key)
            if f"{section}.{key}" != "simulation.model" and other != value:
                out[f"{section}.{key}"] = {a.model: other, b.model: value}
    return out


def compare_results(a: SimulationResult, b: SimulationResult) -> dict[str, Any]:
    """Signal-by-signal differences of a candidate run ``a`` from a reference run ``b``.

    Pure: no files, no solver. The two runs must share the time grid and have different
    model names (the names key the side-by-side values).

    Parameters
    ----------
    a : SimulationResult
        Candidate run (in :func:`run_compare`: the multibody model).
    b : SimulationResult
        Reference run, on the same time grid (in :func:`run_compare`: the rigid model).

    Returns
    -------
    dict
        JSON-ready comparison:

        * ``rotcyl_version``; ``models``: ``{"candidate": a.model, "reference": b.model}``;
          ``difference``: ``"<a> - <b>"``; ``relative_difference``: its definition;
          ``zero_fraction``; ``n_samples``; ``t_end`` [s];
        * ``signals``: per shared column (all except ``t``): ``quantity``, ``unit``,
          ``max_abs_difference`` [unit], ``t_at_max_abs_difference`` [s],
          ``max_relative_difference`` [-], ``relative_scale`` [unit],
          ``relative_scale_basis`` (``"reference"`` or ``"quantity"``), and ``mean`` and
          ``amplitude`` (half of peak-to-peak) [unit] as ``{a.model: .., b.model: ..}``;
        * ``energy_balance_residual`` [-], ``constraint_residual`` [m] (0 for a model
          without constraints), ``solver`` (each run's solver dict) and ``wall_time_s``
          [s] (the solvers' own wall times), each as ``{a.model: .., b.model: ..}``;
          ``wall_time_ratio``: candidate / reference [-] (None without both times);
        * ``parameters``: the reference's resolved config; ``parameter_differences``:
          ``{"section.key": {a.model: .., b.model: ..}}`` of the two configs, except
          ``simulation.model``.

    Raises
    ------
    ValueError
        When the time grids differ, the model names are equal, or no signal is shared.
    """
    if a.model == b.model:
        raise ValueError(f"both results are of model {a.model!r}: a comparison needs two models")
    if a.t.shape != b.t.shape or not np.allclose(a.t, b.t, rtol=0.0, atol=1e-9 * _grid_step(b.t)):
        raise ValueError(
            f"time grids differ: {a.model} has {a.t.size} samples to {a.t[-1]:g} s, "
            f"{b.model} {b.t.size} to {b.t[-1]:g} s"
        )
    names = common_signals(a, b)
    if not names:
        raise ValueError(f"{a.model} and {b.model} share no signal")

    quantity_scale = _quantity_scales(b, names)
    signals: dict[str, Any] = {}
    for name in names:
        quantity, unit = _quantity(name)
        diff = np.abs(a[name] - b[name])
        i_max = int(np.argmax(diff))
        peak = float(np.max(np.abs(b[name])))
        q_scale = quantity_scale[quantity]
        if peak > ZERO_FRACTION * q_scale:
            scale, basis = peak, "reference"
        else:
            scale, basis = max(q_scale, TINY), "quantity"
        ma, mb = signal_metrics(a.t, a[name]), signal_metrics(b.t, b[name])
        signals[name] = {
            "quantity": quantity,
            "unit": unit,
            "max_abs_difference": float(diff[i_max]),
            "t_at_max_abs_difference": float(b.t[i_max]),
            "max_relative_difference": float(diff[i_max]) / scale,
            "relative_scale": scale,
            "relative_scale_basis": basis,
            "mean": {a.model: ma["mean"], b.model: mb["mean"]},
            "amplitude": {a.model: ma["amplitude"], b.model: mb["amplitude"]},
        }

    wall_a, wall_b = _wall_time(a), _wall_time(b)
    return {
        "rotcyl_version": version(),
        "models": {"candidate": a.model, "reference": b.model},
        "difference": f"{a.model} - {b.model}",
        "relative_difference": RELATIVE_DEFINITION,
        "zero_fraction": ZERO_FRACTION,
        "n_samples": int(b.t.size),
        "t_end": float(b.t[-1]),
        "signals": signals,
        "energy_balance_residual": {
            a.model: a.energy_balance_residual(),
            b.model: b.energy_balance_residual(),
        },
        "constraint_residual": {
            a.model: float(a.constraint_residual or 0.0),
            b.model: float(b.constraint_residual or 0.0),
        },
        "solver": {a.model: dict(a.solver), b.model: dict(b.solver)},
        "wall_time_s": {a.model: wall_a, b.model: wall_b},
        "wall_time_ratio": (
            wall_a / wall_b if wall_a is not None and wall_b is not None and wall_b > 0 else None
        ),
        "parameters": b.config.to_dict(),
        "parameter_differences": _parameter_differences(a, b),
    }


def _grid_step(t: np.ndarray) -> float:
    return float(t[1] - t[0]) if t.size > 1 else 1.0


def _num(x: float | None, spec: str) -> str:
    return "–" if x is None else format(x, spec)


def comparison_markdown(comparison: Mapping[str, Any]) -> str:
    """comparison.md: the dict of :func:`compare_results` (or :func:`run_compare`) as text."""
    cand, ref = comparison["models"]["candidate"], comparison["models"]["reference"]
    models = (ref, cand)
    wall = comparison["wall_time_s"]
    total = comparison.get("total_wall_time_s")
    solver = comparison["solver"]
    lines = [
        f"# Model comparison: {cand} against {ref}",
        "",
        f"Candidate **{cand}** ({MODEL_DESCRIPTIONS.get(cand, cand)}) against reference "
        f"**{ref}** ({MODEL_DESCRIPTIONS.get(ref, ref)}), same configuration, "
        f"{comparison['n_samples']} samples from 0 to {comparison['t_end']:g} s. "
        f"Differences are {comparison['difference']}.",
        "",
        f"| | {ref} | {cand} |",
        "|---|---|---|",
        "| solver | " + " | ".join(str(solver[m].get("method", "–")) for m in models) + " |",
        "| solve wall time [s] | " + " | ".join(_num(wall[m], ".4g") for m in models) + " |",
    ]
    if total:
        lines.append(
            "| total wall time, incl. model set-up [s] | "
            + " | ".join(_num(total[m], ".4g") for m in models)
            + " |"
        )
    lines += [
        "| energy balance residual [-] | "
        + " | ".join(_num(comparison["energy_balance_residual"][m], ".2e") for m in models)
        + " |",
        "| constraint residual [m] | "
        + " | ".join(_num(comparison["constraint_residual"][m], ".2e") for m in models)
        + " |",
        "",
        f"Wall-time ratio {cand} / {ref}: {_num(comparison['wall_time_ratio'], '.3g')} (solve)"
        + (
            f", {_num(comparison['total_wall_time_ratio'], '.3g')} (total)."
            if comparison.get("total_wall_time_ratio") is not None
            else "."
        ),
        "",
        "Relative difference: " + comparison["relative_difference"] + ". "
        "Rows marked * have a reference that is zero within round-off and are measured "
        "against their quantity's scale.",
        "",
        f"| signal | unit | max abs diff | max rel diff | mean {ref} | mean {cand} "
        f"| amplitude {ref} | amplitude {cand} |",
        "|---|---|---:|---:|---:|---:|---:|---:|",
    ]
    for name, s in comparison["signals"].items():
        mark = "*" if s["relative_scale_basis"] == "quantity" else ""
        lines.append(
            f"| `{name}`{mark} | {s['unit']} | {s['max_abs_difference']:.3e} "
            f"| {s['max_relative_difference']:.3e} "
            f"| {s['mean'][ref]:.6g} | {s['mean'][cand]:.6g} "
            f"| {s['amplitude'][ref]:.6g} | {s['amplitude'][cand]:.6g} |"
        )
    if comparison.get("parameter_differences"):
        lines += ["", "Configurations differ in: " + ", ".join(comparison["parameter_differences"])]
    figures = comparison.get("files", {}).get("figures", [])
    if figures:
        lines += ["", "## Figures", ""]
        lines += [f"![{Path(f).stem}]({f})" for f in figures]
    return "\n".join(lines) + "\n"


#: The figures of a comparison, in the order they are written (paths under the folder).
COMPARISON_FIGURES: tuple[str, ...] = (
    "figures/overlay_block_speed.png",
    "figures/overlay_piston_velocity.png",
    "figures/overlay_output_speeds.png",
    "figures/overlay_energy.png",
    "figures/differences.png",
)

#: Columns of :meth:`Comparison.to_pandas` (the per-signal entries of comparison.json).
_TABLE_COLUMNS = (
    "quantity",
    "unit",
    "max_abs_difference",
    "t_at_max_abs_difference",
    "max_relative_difference",
    "relative_scale",
    "relative_scale_basis",
)


def _files(figures: Sequence[str]) -> dict[str, Any]:
    return {
        "comparison_json": "comparison.json",
        "comparison_md": "comparison.md",
        "timeseries": ["timeseries_rigid.csv", "timeseries_mbs.csv"],
        "figures": list(figures),
    }


@dataclass(frozen=True)
class Comparison(Saveable):
    """The rigid and the multibody model on one configuration, and how far apart they are.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration (its ``simulation.model`` is not used).
    rigid : SimulationResult
        The Lagrange model's run (the reference).
    mbs : SimulationResult
        The multibody model's run (the candidate).
    comparison : dict
        :func:`compare_results` of ``mbs`` against ``rigid``, with ``parameters`` =
        ``config.to_dict()``, ``total_wall_time_s`` [s] (each model's set-up and solve,
        measured when computed) and ``total_wall_time_ratio`` (mbs / rigid) [-].
    """

    config: EngineConfig
    rigid: SimulationResult
    mbs: SimulationResult
    comparison: dict[str, Any] = field(repr=False)

    @property
    def summary(self) -> dict[str, Any]:
        """The ``comparison.json`` document (``comparison`` with the ``files`` written)."""
        return {**self.comparison, "files": _files(COMPARISON_FIGURES)}

    @property
    def message(self) -> str:
        """The one-line report: the block speed's largest relative difference."""
        worst = self.comparison["signals"]["omega_block"]["max_relative_difference"]
        return f"rigid vs mbs (block speed max relative difference {worst:.1e})"

    def to_pandas(self) -> pandas.DataFrame:
        """One row per compared signal (index ``signal``), the columns of comparison.json.

        Columns: ``quantity``, ``unit``, ``max_abs_difference`` [unit],
        ``t_at_max_abs_difference`` [s], ``max_relative_difference`` [-],
        ``relative_scale`` [unit], ``relative_scale_basis``, then ``mean_rigid``,
        ``mean_mbs``, ``amplitude_rigid``, ``amplitude_mbs`` [unit]. ``attrs["units"]``
        gives each column's unit (``"signal"``: the row's own unit).
        """
        import pandas as pd

        models = ("rigid", "mbs")
        records = {}
        for name, entry in self.comparison["signals"].items():
            row = {k: entry[k] for k in _TABLE_COLUMNS}
            for kind in ("mean", "amplitude"):
                for model in models:
                    row[f"{kind}_{model}"] = entry[kind][model]
            records[name] = row
        frame = pd.DataFrame.from_dict(records, orient="index")
        frame.index.name = "signal"
        units = {c: "signal" for c in frame.columns}
        units.update(
            quantity="-",
            unit="-",
            t_at_max_abs_difference="s",
            max_relative_difference="-",
            relative_scale_basis="-",
        )
        frame.attrs["units"] = units
        return frame

    def plot(self) -> Figure:
        """The block speed of both models drawn over each other."""
        from rotcyl.studies.compare.figures import plot_overlay

        return plot_overlay([self.rigid, self.mbs], ["omega_block"], "Functional block")

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write the files of ``rotcyl compare`` (module docstring) into the existing ``folder``."""
        from rotcyl.output.writers import write_timeseries

        folder = Path(folder)
        for result in (self.rigid, self.mbs):
            write_timeseries(folder / f"timeseries_{result.model}.csv", result)
        drawn: list[Path] = []
        if figures:  # without them comparison.json lists no figure
            from rotcyl.studies.compare.figures import write_comparison_figures

            drawn = write_comparison_figures(self.mbs, self.rigid, folder / "figures")
        doc = {
            **self.comparison,
            "files": _files([p.relative_to(folder).as_posix() for p in drawn]),
        }
        write_text_atomic(folder / "comparison.md", comparison_markdown(doc))
        write_json(folder / "comparison.json", doc)


#: Share of :func:`compare`'s progress given to the rigid run (the multibody run has the rest).
RIGID_SHARE = 0.1


def compare(config: EngineConfig, progress: ProgressFn | None = None) -> Comparison:
    """Run the rigid and the multibody model on ``config`` and compare them (no files).

    ``simulation.model`` of ``config`` is ignored: both models run, each with its own
    name in ``simulation.model``.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration (no ``[pneumatics]``: the multibody model has no air drive).
    progress : callable, optional
        Handed the fraction done [-] (:mod:`rotcyl.progress`): the rigid run to
        :data:`RIGID_SHARE`, the multibody run (the slow one) the rest.

    Returns
    -------
    Comparison
        Both runs and :func:`compare_results` of the multibody run against the rigid one.

    Raises
    ------
    ConfigError
        When ``config`` has ``[pneumatics]``.
    rotcyl.errors.SolverError, RuntimeError
        When either model fails to integrate.
    """
    from rotcyl.models import simulator

    if config.pneumatics is not None:
        raise ConfigError(
            "config has [pneumatics], which compare cannot run: the multibody model has no "
            "compressed-air drive; allowed is a configuration without [pneumatics]"
        )
    start = time.perf_counter()
    # both runs in the multibody model's split (E carries no radial load, the split the
    # multibody model has by construction), so that the reactions compare like with like
    rigid = simulator("rigid")(
        replace(config, {"simulation.model": "rigid", "bearings.crank_radial_stiffness": 0.0}),
        progress=part(progress, 0.0, RIGID_SHARE),
    )
    wall_rigid = time.perf_counter() - start
    start = time.perf_counter()
    mbs = simulator("mbs")(
        replace(config, {"simulation.model": "mbs", "bearings.crank_radial_stiffness": 0.0}),
        progress=part(progress, RIGID_SHARE, 1.0),
    )
    wall_mbs = time.perf_counter() - start

    comparison = compare_results(mbs, rigid)
    comparison["parameters"] = config.to_dict()
    comparison["total_wall_time_s"] = {"mbs": wall_mbs, "rigid": wall_rigid}
    comparison["total_wall_time_ratio"] = wall_mbs / wall_rigid if wall_rigid > 0 else None
    return Comparison(config=config, rigid=rigid, mbs=mbs, comparison=comparison)


def run_compare(config: EngineConfig, folder: Path) -> dict[str, Any]:
    """Run the rigid and the multibody model on ``config`` and write their comparison.

    A thin wrapper of :func:`compare` and :meth:`Comparison.write_into`.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration.
    folder : Path
        Existing (empty) folder that receives the files listed in the module docstring.

    Returns
    -------
    dict
        The comparison.json document (:attr:`Comparison.summary`): :func:`compare_results`
        of the multibody run (candidate) against the rigid run (reference), with
        ``parameters`` = ``config.to_dict()``, ``total_wall_time_s`` [s],
        ``total_wall_time_ratio`` (mbs / rigid) and ``files`` (paths relative to
        ``folder``), plus the one-line report as ``message``.

    Raises
    ------
    rotcyl.errors.SolverError, RuntimeError
        When either model fails to integrate (no comparison is written).
    """
    result = compare(config)
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    result.write_into(folder)
    return {**result.summary, "message": result.message}
