"""``rotcyl paper``: the paper case end to end, written as ``report.md`` + ``summary.json``.

Steps: load the (cached) derivation, run the rigid model on the ``paper`` preset, put
our numbers beside the paper's Section-5 table in the paper's own sense of each row,
size the asymmetries that would produce the block-speed swing the paper reports and
re-run the model with one of them, and tabulate the paper's efficiency estimate.

Longer than 400 lines: ``_markdown`` (~190 lines) writes ``report.md`` from the fields of
:class:`PaperCase` row by row, in the paper's own sense of each row that
``_comparison_rows`` defines; the report and the numbers it explains change together.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.parameters import EngineConfig, preset_config, replace
from rotcyl.errors import ConfigError
from rotcyl.models import simulator
from rotcyl.output.writers import write_json, write_text_atomic
from rotcyl.progress import ProgressFn, part
from rotcyl.results import Saveable, SimulationResult
from rotcyl.rigid.numeric import RigidModel, RigidTerms, load_derivation
from rotcyl.studies.losses.efficiency import PAPER_MATERIALS, mechanism_efficiency
from rotcyl.studies.paper.data import (
    PAPER_PEAK_SPEED,
    PAPER_ROWS,
    PAPER_SPEED_AMPLITUDE,
    SENSES,
    SpeedSwingSource,
    energy_swing,
    paper_value,
    piston_velocity_bound,
    size_speed_swing_sources,
    torque_ripple_for_swing,
)
from rotcyl.summary import summary

if TYPE_CHECKING:  # pragma: no cover
    import pandas
    from matplotlib.figure import Figure


def _fmt(x: float | None, digits: int = 4) -> str:
    if x is None or not np.isfinite(x):
        return "—"
    return f"{x:.{digits}f}"


def _comparison_rows(results: dict[str, SimulationResult]) -> list[dict[str, Any]]:
    rows = []
    for row in PAPER_ROWS:
        entry: dict[str, Any] = {
            "quantity": row.quantity,
            "column": row.column,
            "sense": SENSES[row.sense][0],
            "paper_matlab": row.matlab,
            "paper_simpack": row.simpack,
            "paper_deviation": row.simpack - row.matlab,
        }
        for name, res in results.items():
            entry[f"rotcyl_{name}"] = row.measure(res)
        rows.append(entry)
    return rows


def _table(rows: list[dict[str, Any]], models: list[str]) -> str:
    head = ["quantity", "paper's sense", "MATLAB", "Simpack", *[f"rotcyl {m}" for m in models]]
    head += [f"{models[0]} − MATLAB", f"{models[0]} − Simpack", "Simpack − MATLAB (paper)"]
    if "multibody" in models and "Lagrange" in models:
        head.append("Lagrange − multibody (rotcyl)")
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        ours = r[f"rotcyl_{models[0]}"]
        cells = [r["quantity"], r["sense"], _fmt(r["paper_matlab"]), _fmt(r["paper_simpack"])]
        cells += [_fmt(r[f"rotcyl_{m}"]) for m in models]
        cells += [
            f"{ours - r['paper_matlab']:+.4f}",
            f"{ours - r['paper_simpack']:+.4f}",
            f"{r['paper_deviation']:+.4f}",
        ]
        if "multibody" in models and "Lagrange" in models:
            cells.append(f"{r['rotcyl_Lagrange'] - r['rotcyl_multibody']:+.2e}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


@dataclass(frozen=True)
class PaperCase(Saveable):
    """Everything ``rotcyl paper`` computes, before anything is written.

    :meth:`write_into` (or ``save``) writes the files of ``rotcyl paper``: ``report.md``,
    ``summary.json`` and ``figures/``.

    Attributes
    ----------
    config : EngineConfig
        The ``paper`` preset.
    derivation : dict
        The cached derivation (code and printed equations).
    results : dict of str to SimulationResult
        The paper case by model label: ``Lagrange`` and, if run, ``multibody``.
    terms : RigidTerms
        J, V, ... of the paper case over one revolution.
    sources : list of SpeedSwingSource
        The asymmetries sized to give the paper's block-speed swing.
    swing : float
        Kinetic-energy swing behind the paper's speed swing [J].
    ripple : dict of int to float
        Torque-ripple amplitude giving that swing, by order per revolution [N m].
    oscillating : EngineConfig or None
        The imbalanced set-up that gives the paper's swing.
    osc_results : dict of str to SimulationResult
        That set-up by model label.
    efficiency : list of dict
        The paper's friction-couple efficiency per material set.
    """

    config: EngineConfig
    derivation: dict[str, Any]
    results: dict[str, SimulationResult]
    terms: RigidTerms
    sources: list[SpeedSwingSource]
    swing: float
    ripple: dict[int, float]
    oscillating: EngineConfig | None
    osc_results: dict[str, SimulationResult]
    efficiency: list[dict[str, Any]]

    @property
    def result(self) -> SimulationResult:
        """The Lagrange run of the paper case."""
        return self.results["Lagrange"]

    @property
    def rows(self) -> list[dict[str, Any]]:
        """The Section-5 table of the paper case."""
        return _comparison_rows(self.results)

    @property
    def osc_rows(self) -> list[dict[str, Any]]:
        """The Section-5 table of the imbalanced set-up (empty if there is none)."""
        return _comparison_rows(self.osc_results) if self.osc_results else []

    @property
    def paper_peak_speed(self) -> float:
        """The largest block speed the paper reports (its peak row, either model) [rad/s]."""
        return paper_value("omega_block", "peak")

    @property
    def piston_bound(self) -> float:
        """The largest piston velocity component any set-up can give [m/s].

        With the preset's stroke and a symmetric piston unit, the piston centre's speed is
        2 r phi' at every instant, so no run whose block speed stays at or below the
        paper's peak block speed has a larger x- (or z-) peak; see
        :func:`rotcyl.studies.paper.data.piston_velocity_bound`.
        """
        return piston_velocity_bound(self.config.geometry.crank_radius, self.paper_peak_speed)

    # ------------------------------------------------------------------ the views

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document: the Lagrange run's summary and the paper analysis."""
        return summary(
            self.result,
            {
                "paper_comparison": self.rows,
                "reduced_inertia": {
                    "mean": float(np.mean(self.terms.J)),
                    "min": float(np.min(self.terms.J)),
                    "max": float(np.max(self.terms.J)),
                },
                "speed_swing": {
                    "paper_peak": PAPER_PEAK_SPEED,
                    "paper_amplitude": PAPER_SPEED_AMPLITUDE,
                    "energy_swing_J": self.swing,
                    "torque_ripple_amplitude_Nm": {f"order_{k}": v for k, v in self.ripple.items()},
                    "sources": [asdict(s) for s in self.sources],
                    "oscillating_setup": self.oscillating.to_dict() if self.oscillating else None,
                    "oscillating_comparison": self.osc_rows,
                },
                "consistency": {
                    "piston_velocity_by_construction": 2.0
                    * self.config.geometry.crank_radius
                    * self.config.initial.omega_block,
                    "paper_peak_block_speed": self.paper_peak_speed,
                    "piston_velocity_bound": self.piston_bound,
                },
                "efficiency": self.efficiency,
            },
        )

    @property
    def message(self) -> str:
        """One line: the models run, the block speed against the paper's, the energy balance."""
        w = self.result["omega_block"]
        text = (
            f"paper report: {' and '.join(self.results)} run; block speed mean "
            f"{float(np.mean(w)):.4f} rad/s (paper {paper_value('omega_block', 'mean'):.2f}), "
            f"half peak-to-peak {0.5 * float(np.ptp(w)):.1e} rad/s "
            f"(paper {PAPER_SPEED_AMPLITUDE:.2f}); energy balance residual "
            f"{self.result.energy_balance_residual():.1e}"
        )
        if "multibody" in self.results:
            mbs = self.results["multibody"]["omega_block"]
            worst = float(np.max(np.abs(mbs - w)) / np.max(np.abs(w)))
            text += f"; Lagrange vs multibody block speed {worst:.1e}"
        return text

    def to_pandas(self) -> pandas.DataFrame:
        """The Section-5 table: one row per quantity, the paper's and rotcyl's values.

        Index ``quantity``; columns ``column`` (the timeseries column measured), ``sense``
        (how the paper takes its number), ``paper_matlab``, ``paper_simpack``,
        ``paper_deviation`` (Simpack - MATLAB) and ``rotcyl_Lagrange`` (and
        ``rotcyl_multibody`` when run). ``attrs["units"]``: the unit of each row.
        """
        import pandas as pd

        frame = pd.DataFrame(self.rows).set_index("quantity")
        frame.attrs["units"] = {q: _row_unit(q) for q in frame.index}
        return frame

    def plot(self) -> Figure:
        """The block speed of the paper case, each model drawn over the others."""
        from rotcyl.output.plotting import plot_block_speed

        return plot_block_speed(list(self.results.values()), labels=list(self.results))

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``report.md``, ``summary.json`` and ``figures/`` into the existing ``folder``
        (``figures`` False: no ``figures/``)."""
        folder = Path(folder)
        if figures:
            self._write_figures(folder / "figures")
        write_json(folder / "summary.json", self.summary)
        text = _markdown(self)
        write_text_atomic(folder / "report.md", _in_figure_format(text) if figures else text)

    def _write_figures(self, figures: Path) -> None:
        """The report's figures into ``figures``."""
        from rotcyl.output import plotting

        result = self.result
        plotting.write_run_figures(result, figures)
        if self.osc_results:
            fig = plotting.plot_block_speed(
                [result, self.osc_results["Lagrange"]],
                labels=[
                    "paper set-up (m_p = m_s, Lagrange)",
                    "imbalanced set-up, started at its speed peak",
                ],
            )
            plotting.save(fig, figures / "block_speed_setups.png")
        for name, res in self.results.items():
            if name != "Lagrange":
                fig = plotting.plot_block_speed([result, res])
                plotting.save(fig, figures / f"block_speed_vs_{name}.png")


def _row_unit(quantity: str) -> str:
    """The unit in a Section-5 row's name (``... [rad/s]`` gives ``rad/s``)."""
    found = re.search(r"\[([^\]]*)\]\s*$", quantity)
    return found.group(1) if found else "-"


#: Share of a pair of runs' progress given to the Lagrange run (the multibody one is slower).
LAGRANGE_SHARE = 0.1


def _run_models(
    config: EngineConfig,
    derivation: dict[str, Any],
    with_multibody: bool,
    progress: ProgressFn | None = None,
) -> dict[str, SimulationResult]:
    share = LAGRANGE_SHARE if with_multibody else 1.0
    runs = {
        "Lagrange": simulator("rigid")(
            config, model=RigidModel(config, derivation), progress=part(progress, 0.0, share)
        )
    }
    if with_multibody:
        runs["multibody"] = simulator("mbs")(config, progress=part(progress, share, 1.0))
    return runs


def compute_paper_case(
    with_multibody: bool = True, progress: ProgressFn | None = None
) -> PaperCase:
    """Run the paper case and its analysis (no files).

    Parameters
    ----------
    with_multibody : bool
        Also run the independent Exudyn multibody model beside the Lagrange model.
    progress : callable, optional
        Handed the fraction done [-] (:mod:`rotcyl.progress`): the paper runs to one
        half, the runs of the oscillating setup the other (all of it without them).
    """
    config = preset_config("paper")
    derivation = load_derivation()
    results = _run_models(config, derivation, with_multibody, part(progress, 0.0, 0.5))
    terms = RigidModel(config, derivation).terms(np.linspace(0.0, 2.0 * np.pi, 721))
    j_mean = float(np.mean(terms.J))
    sources = size_speed_swing_sources(config, derivation)
    oscillating = _oscillating_setup(config, sources)
    return PaperCase(
        config=config,
        derivation=derivation,
        results=results,
        terms=terms,
        sources=sources,
        swing=energy_swing(j_mean, PAPER_PEAK_SPEED, PAPER_SPEED_AMPLITUDE),
        ripple={k: torque_ripple_for_swing(j_mean, k) for k in (1, 2)},
        oscillating=oscillating,
        osc_results=(
            _run_models(oscillating, derivation, with_multibody, part(progress, 0.5, 1.0))
            if oscillating
            else {}
        ),
        efficiency=[
            {**asdict(m), "efficiency": mechanism_efficiency(m), **_simulated(preset)}
            for m, preset in zip(PAPER_MATERIALS, SIMULATED_SETS, strict=True)
        ],
    )


#: The loss-study preset of each of the paper's material sets (same coefficients).
SIMULATED_SETS: tuple[str, ...] = ("tribo-prototype", "tribo-steel")


def _simulated(preset: str) -> dict[str, Any]:
    """The simulated mechanical efficiency of a material set (``rotcyl losses PRESET``)."""
    from rotcyl.config.parameters import preset_config
    from rotcyl.studies.losses.study import losses

    res = losses(preset_config(preset))
    return {
        "simulated_preset": preset,
        "simulated_efficiency": res.efficiency,
        "simulated_speed": res.speed,
        "simulated_largest_loss": max(res.energy, key=lambda k: res.energy[k]),
        "simulated_losses_per_revolution_j": res.energy,
    }


def paper(with_multibody: bool = True, progress: ProgressFn | None = None) -> PaperCase:
    """The paper case and its analysis, computed (no files): what ``rotcyl paper`` writes.

    The configuration is the ``paper`` preset (:attr:`PaperCase.config`).

    Parameters
    ----------
    with_multibody : bool
        Also run the independent Exudyn multibody model beside the Lagrange model.
    progress : callable, optional
        Handed the fraction done [-] (see :func:`compute_paper_case`).

    Returns
    -------
    PaperCase
        The runs, the Section-5 table, the sized asymmetries and the efficiency estimate;
        ``write_into`` / ``save`` write report.md, summary.json and figures/.

    Raises
    ------
    ConfigError
        When ``with_multibody`` is not a bool.
    """
    if not isinstance(with_multibody, bool):
        raise ConfigError(
            f"with_multibody = {with_multibody!r} is invalid: allowed is True or False"
        )
    case = compute_paper_case(with_multibody, progress)
    if progress is not None:
        progress(1.0)
    return case


def run_paper(folder: Path, with_multibody: bool = True) -> dict[str, Any]:
    """Run the paper case and write report.md, summary.json and figures/ into ``folder``.

    A thin wrapper of :func:`paper` and :meth:`PaperCase.write_into`.

    Parameters
    ----------
    folder : Path
        An existing, empty folder (the CLI passes its atomic temporary folder).
    with_multibody : bool
        Also run the independent Exudyn multibody model and show it beside the Lagrange
        model, with the Lagrange-vs-multibody deviation.

    Returns
    -------
    dict
        The summary document written to summary.json, with the one-line report as
        ``message``.
    """
    case = paper(with_multibody)
    case.write_into(Path(folder))
    return {**case.summary, "message": case.message}


def _model_agreement(rigid: SimulationResult, mbs: SimulationResult) -> str:
    """Paragraph on the two independent rotcyl models, over the whole waveforms."""
    cols = ("omega_block", "omega_out1", "omega_out2", "piston_vx", "piston_vz")
    worst = {c: float(np.max(np.abs(mbs[c] - rigid[c])) / np.max(np.abs(rigid[c]))) for c in cols}
    listed = ", ".join(f"{c} {v:.1e}" for c, v in worst.items())
    step = mbs.solver.get("step")
    paper_dev = [
        abs(r.simpack - r.matlab) / abs(r.matlab) * 100 for r in PAPER_ROWS if r.simpack != r.matlab
    ]
    lo, hi = min(paper_dev), max(paper_dev)
    return (
        f"**Model against model.** The paper's MATLAB and Simpack models differ by {lo:.2f} % to {hi:.1f} % "
        "on the rows where they differ at all. rotcyl's two models are independent formulations — the sympy-Lagrange equation integrated by "
        "solve_ivp, and an Exudyn multibody model assembled from bodies and joints (index-3 DAE, fixed "
        f"step {step:g} s) that never sees the equation — and they agree over the whole waveforms to "
        f"(max |difference| / max |signal|): {listed}. Energy balance residuals: Lagrange "
        f"{rigid.energy_balance_residual():.1e}, multibody {mbs.energy_balance_residual():.1e}; "
        f"multibody constraint residual {mbs.constraint_residual or 0.0:.1e} m.\n"
    )


def _oscillating_setup(
    config: EngineConfig, sources: list[SpeedSwingSource]
) -> EngineConfig | None:
    for src in sources:
        if src.key.startswith("mass.piston_mass") and src.value is not None:
            return replace(
                config,
                {
                    "mass.piston_mass": config.mass.aux_stone_mass + src.value,
                    "initial.phi_block": src.phi0,
                },
            )
    return None


def _in_figure_format(text: str) -> str:
    """``report.md`` with its ``figures/*.png`` links in the format the figures are saved in."""
    from rotcyl.output.figure_options import saved_format

    fmt, _ = saved_format()
    return text if fmt == "png" else re.sub(r"(figures/[\w.-]+)\.png\b", rf"\1.{fmt}", text)


def _markdown(case: PaperCase) -> str:
    """The report.md text of a computed paper case."""
    config, result, results, rows = case.config, case.result, case.results, case.rows
    j_terms, sources, swing, ripple = case.terms, case.sources, case.swing, case.ripple
    osc_rows, osc_models, efficiency = case.osc_rows, list(case.osc_results), case.efficiency
    derivation = case.derivation
    text, latex = derivation["text"], derivation["latex"]
    g = config.geometry
    r = g.crank_radius
    w = result["omega_block"]
    models = list(results)
    out: list[str] = []
    add = out.append
    add("# rotcyl: the paper case\n")
    add(
        "Dižo, Blatnický, Sága, Šťastniak, *A Numerical Study of a Compressed Air Engine with "
        "Rotating Cylinders*, Applied Sciences 11:7504 (2021), reproduced with the `paper` preset: "
        f"stroke {g.stroke * 1e3:.1f} mm (r = {r * 1e3:.2f} mm), unit masses and inertias, gear ratio "
        f"{config.transmission.gear_ratio}, gravity {config.environment.gravity} m/s², no damping, no load, "
        f"φ(0) = {config.initial.phi_block} rad, φ̇(0) = {config.initial.omega_block} rad/s, "
        f"{config.simulation.t_end} s with {result.solver['method']} (rtol {config.simulation.rtol:g}).\n"
    )
    add("## 1. Derived equation of motion\n")
    add(
        "Lagrange's equation of the second kind for the rigid 1-DOF mechanism, derived with sympy from the "
        "centre-of-mass positions and angles of the six bodies (block, piston unit, auxiliary stone, "
        "crankshaft, two outputs); nothing is typed in reduced form:\n"
    )
    add("$$" + latex["equation of motion"] + "$$\n")
    add("Reduced moment of inertia and its parts:\n")
    add("$$J(\\varphi) = " + latex["J"] + "$$\n")
    add(
        "$$V(\\varphi) = "
        + latex["V"]
        + ", \\qquad c(\\varphi) = "
        + latex["c"]
        + ", \\qquad Q = "
        + latex["Q"]
        + "$$\n"
    )
    add("The same in plain text:\n")
    add(
        "```text\n"
        + text["equation of motion"]
        + "\n\nJ(phi) = "
        + text["J"]
        + "\nV(phi) = "
        + text["V"]
        + "\nc(phi) = "
        + text["c"]
        + "\nQ      = "
        + text["Q"]
        + "\n```\n"
    )
    add(
        f"With the paper's values J = {np.mean(j_terms.J):.7f} kg·m² at every angle "
        f"(min {np.min(j_terms.J):.7f}, max {np.max(j_terms.J):.7f}): "
        "I_b + I_p + I_s + 4 I_c + i_g² I_o1 + I_o2 + 4 r² (m_p + m_s). The crank turns at 2φ̇ and so "
        "counts four times; both pins run on the crank circle at speed 2 r φ̇, so a symmetric piston "
        "unit and stone add a constant 4 r² m each. The paper's reduced inertia is therefore constant, "
        "and V = (m_p − m_s) g r sin 2φ vanishes for equal masses.\n"
    )
    add("## 2. Waveforms\n")
    add("| block speed (Fig. 9) | piston velocity (Figs. 10–11) |\n|---|---|")
    add("| ![](figures/block_speed.png) | ![](figures/piston_velocity.png) |")
    add("| **outputs (Fig. 12)** | **switchboard (Fig. 13)** |")
    add("| ![](figures/output_speeds.png) | ![](figures/switchboard.png) |\n")
    add(
        f"Energy balance residual of the run: {result.energy_balance_residual():.2e} (relative); "
        "see `figures/energy.png`.\n"
    )
    add("## 3. Section 5, side by side\n")
    add(
        "Each of our values is taken in the sense the paper uses for that row (second column). "
        "Differences are ours minus the paper's.\n"
    )
    add(_table(rows, models) + "\n")
    if "multibody" in results:
        add(_model_agreement(result, results["multibody"]))
    add("### What a consistent model can and cannot reproduce\n")
    ig, w0 = config.transmission.gear_ratio, config.initial.omega_block
    paper = {(row.column, row.sense): row for row in PAPER_ROWS}
    px, pz = paper[("piston_vx", "peak_abs")], paper[("piston_vz", "peak_abs")]
    po1, po2 = paper[("omega_out1", "mean")], paper[("omega_out2", "mean")]
    add(
        "* **The piston z-peak and the output rows are matched by construction, not by the dynamics.** "
        f"The paper gives no stroke; the `paper` preset chooses S = {g.stroke * 1e3:.1f} mm so that the "
        f"piston speed 2 r φ̇(0) = {2 * r * w0:.4f} m/s is the paper's 0.75 m/s at {w0:g} rad/s, so the "
        f"z-peak row (paper {pz.matlab:.4f} / {pz.simpack:.4f}) is matched by construction. The output "
        f"speeds are kinematic identities of the gear train, ω_out1 = i_g φ̇ = {ig:g} φ̇ and ω_out2 = φ̇ "
        f"at every instant: ours, {np.mean(result['omega_out1']):.4f} and "
        f"{np.mean(result['omega_out2']):.4f} rad/s, follow from the block speed and check only the gear "
        "ratio. The piston unit's centre runs on the crank circle (radius r about E) at 2φ̇, so both "
        "velocity components are harmonic with the same peak 2 r φ̇. The paper's x/z difference "
        f"({px.matlab:.4f} vs {pz.matlab:.4f} m/s in MATLAB) cannot arise at constant speed: the two "
        "components of a circular motion have equal peaks. It needs the speed to differ between the "
        "x-peaks and the z-peaks, which the imbalanced set-up below shows"
        + (
            f" (x {osc_rows[2]['rotcyl_Lagrange']:.4f}, z {osc_rows[3]['rotcyl_Lagrange']:.4f} m/s).\n"
            if osc_rows
            else ".\n"
        )
    )
    add(
        f"* **The block-speed oscillation is not reproduced, and cannot be with the paper's data.** Our block "
        f"speed stays at {np.mean(w):.6f} rad/s (half peak-to-peak {0.5 * np.ptp(w):.2e} rad/s): with e = 0 "
        "J is constant, with m_p = m_s V is constant, and no torque acts, so ½ J φ̇² is conserved. "
        "The paper's centroid argument (Section 4) does not hold for this mechanism: the piston unit's "
        "centroid moves, but at constant speed on a circle, which leaves J unchanged.\n"
    )
    add(
        f"* **What would make it oscillate as reported** (peak {PAPER_PEAK_SPEED} rad/s at the start, "
        f"amplitude {PAPER_SPEED_AMPLITUDE} rad/s, so 19.2…20.0 rad/s with a mean near 19.6): the kinetic "
        f"energy must swing by ½ J (20.0² − 19.2²) = {swing:.1f} J each cycle. Sized from the model:\n"
    )
    for s in sources:
        if s.value is not None:
            add(
                f"  * {s.name}: `{s.key}` = {s.value:.2f} {s.unit}, starting at φ(0) = {s.phi0:.4f} rad "
                f"(the potential-energy minimum, where the speed peaks); {s.note}."
            )
        else:
            add(f"  * {s.name}: {s.note}.")
    add(
        f"  * a torque ripple on the block, T_a cos(kφ): T_a = {ripple[2]:.1f} N·m at k = 2 (two strokes per "
        f"revolution) or {ripple[1]:.1f} N·m at k = 1. The paper applies no air force or drive.\n"
    )
    add(
        "  The numbers are large because the unit inertias make J ≈ 8.25 kg·m² while the mass terms scale "
        "with r² ≈ 3.5·10⁻⁴ m². The energy swing, and with it the imbalance or torque ripple needed, "
        "scales in proportion to J: real, lighter parts need proportionally less.\n"
    )
    if osc_rows:
        osc = {
            (row.column, row.sense): entry for row, entry in zip(PAPER_ROWS, osc_rows, strict=True)
        }
        pmean = paper[("omega_block", "mean")].matlab
        o1, o2 = (
            osc[("omega_out1", "mean")]["rotcyl_Lagrange"],
            osc[("omega_out2", "mean")]["rotcyl_Lagrange"],
        )
        peak, bound = case.paper_peak_speed, case.piston_bound
        add(
            "The imbalanced set-up, run through both models, reproduces the paper's block-speed rows: "
            f"started at its speed peak of {PAPER_PEAK_SPEED} rad/s, with the imbalance sized for the "
            f"paper's amplitude {PAPER_SPEED_AMPLITUDE} rad/s, it has the peak and the amplitude by "
            f"construction, and its time-mean {osc[('omega_block', 'mean')]['rotcyl_Lagrange']:.4f} rad/s "
            f"— not imposed — lands on the paper's {pmean:.2f}. It does not reproduce the other rows, and "
            "no set-up can:\n"
        )
        add(
            f"* **Outputs.** ω_out1 = i_g φ̇ and ω_out2 = φ̇ at every instant, so the set-up's outputs are "
            f"{o1:.4f} / {o2:.4f} rad/s against the paper's {po1.matlab:.2f} / {po2.matlab:.2f}: the "
            f"paper's own mean block speed {pmean:.2f} rad/s implies {ig * pmean:.2f} / {pmean:.2f}, and "
            f"its output rows need a mean block speed of {po2.matlab:.2f} rad/s. (Simpack's output 2, "
            f"{po2.simpack:.2f} rad/s, even exceeds the largest block speed the paper reports, {peak:.2f}.)"
        )
        add(
            f"* **Piston x-peak.** The set-up gives x {osc[('piston_vx', 'peak_abs')]['rotcyl_Lagrange']:.4f} "
            f"and z {osc[('piston_vz', 'peak_abs')]['rotcyl_Lagrange']:.4f} m/s against the paper's "
            f"{px.matlab:.4f} / {pz.matlab:.4f} (MATLAB). With the chosen stroke and the paper's symmetric "
            "piston unit the piston centre's speed is 2 r φ̇ at every instant, so no run whose block speed stays at or below the paper's peak "
            f"{peak:.2f} rad/s has an x-peak above 2 r · {peak:.2f} = {bound:.4f} m/s; the paper's "
            f"{px.matlab:.4f} (MATLAB) and {px.simpack:.4f} (Simpack) exceed it ({px.matlab:.4f} m/s would "
            f"need φ̇ = {px.matlab / (2 * r):.2f} rad/s).\n"
        )
        add(
            "**No single set-up fits all of the paper's Section-5 numbers**: its block-speed rows, its "
            "output rows and its x-peak contradict one another through the kinematic identities above. "
            "The imbalanced set-up reproduces the block-speed rows, nothing more:\n"
        )
        add(_table(osc_rows, osc_models) + "\n")
        add("![](figures/block_speed_setups.png)\n")
    add("## 4. Mechanical efficiency (paper, Section 5)\n")
    add(
        "The paper's estimate: six friction couples in series, each passing 1 − f: "
        "η = (1 − f_A)² (1 − f_B)² (1 − f_C)² (pistons in cylinders, stones in the plate, rolling bearings).\n"
    )
    add(
        "| material set | f_A | f_B | f_C | η | simulated η (`rotcyl losses`) |\n"
        "|---|---|---|---|---|---|"
    )
    for e in efficiency:
        sim = e.get("simulated_efficiency")
        sim_text = (
            f"{100 * sim:.1f} % ({e['simulated_preset']}, {e['simulated_speed']:g} rad/s, "
            f"largest loss: {e['simulated_largest_loss']})"
            if sim is not None
            else "-"
        )
        add(
            f"| {e['name']} | {e['piston_cylinder']:.2f} | {e['stone_plate']:.2f} | {e['bearing']:.2f} | "
            f"{100 * e['efficiency']:.2f} % | {sim_text} |"
        )
    add(
        "\nThe steel value matches the paper's 75 %; the prototype's plastics give the 'very small' "
        "efficiency the paper mentions without a number. The estimate ignores the normal forces that "
        "actually set each couple's loss. The simulated η comes from those forces: the same "
        "coefficients on the reactions of the shop-air mechanism turning at the stated speed against "
        "2 N m (the tribo-* presets; f_A = friction.guide, f_B = friction.pin, f_C = the bearings).\n"
    )
    return "\n".join(out) + "\n"
