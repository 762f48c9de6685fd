"""Many rigid designs integrated together: one ``solve_ivp`` over a stacked state.

N designs (parameter sets of one config) share the sample times and the solver settings;
their states ``[phi, omega, E_diss, W_ext]`` are stacked into one vector of 4N components
and the derived right-hand side is evaluated for all of them in one vectorised call (the
compiled numpy functions of :mod:`rotcyl.rigid.numeric` broadcast over parameter arrays).

Error control. ``solve_ivp`` accepts a step when the root-mean-square of the scaled local
error over all components is at most 1, so one component of a 4N-vector may carry up to
sqrt(4N) times its tolerance, against sqrt(4) in a single run. The stacked solve therefore
runs at ``rtol / sqrt(N)`` and ``atol / sqrt(N)``: every design's local error is bounded at
least as tightly as in its own run, and the batch is never the less accurate side. Designs
are integrated in chunks of at most :data:`CHUNK` so that the tightened ``rtol`` stays
above ``solve_ivp``'s floor (:data:`~rotcyl.config.sections.RTOL_MIN`).

Each design's result is built on demand (:meth:`RigidBatch.__getitem__`), columns as a run's.
"""

from __future__ import annotations

import math
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike
from pydantic import ValidationError

from rotcyl.arrays import FloatArray
from rotcyl.config.numbers import number_array
from rotcyl.config.parameters import parameter_vector
from rotcyl.config.sections import RTOL_MIN, EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.loads.system import refuse
from rotcyl.progress import ProgressFn
from rotcyl.results import Outcome, Run, Saveable, SimulationResult, sample_times
from rotcyl.rigid.columns import rigid_columns
from rotcyl.rigid.numeric import RigidModel
from rotcyl.rigid.solve import MAX_RHS_CALLS, check_revolutions, integrate
from rotcyl.summary import summary

if TYPE_CHECKING:  # pragma: no cover - pandas is imported when a table is asked for
    import pandas

#: Most designs integrated in one stacked solve [-]: 1024 designs tighten rtol by 32, which
#: keeps the default rtol 1e-10 at 3e-12, well above solve_ivp's floor of 2.2e-14.
CHUNK = 1024

#: Sections whose keys a batch may vary: they change the parameters or the initial state of
#: the rigid equation of motion, not how it is integrated (``[simulation]``), which model
#: runs (``[stiffness]``, ``[pneumatics]``, ``[tank]``) or which forces act (``[friction]``).
VARIABLE_SECTIONS = ("geometry", "mass", "transmission", "damping", "environment", "load")
VARIABLE_INITIAL = ("initial.phi_block", "initial.omega_block")


def _check_base(config: EngineConfig) -> None:
    """Refuse a config the batched rigid kernel cannot honour (one line each)."""
    if config.pneumatics is not None:
        raise ConfigError(
            "simulate_many integrates the rigid mechanism only: allowed is a config without "
            "[pneumatics] (compressed-air runs: rotcyl.simulate one at a time)"
        )
    if config.simulation.model != "rigid":
        raise ConfigError(
            f"simulation.model = {config.simulation.model!r} is invalid for simulate_many: "
            "allowed is 'rigid'"
        )
    if config.stiffness.finite():
        raise ConfigError(
            "simulate_many integrates the rigid mechanism: allowed are rigid springs "
            f"(stiffness.{config.stiffness.finite()[0]} = inf)"
        )
    if config.friction.any:
        raise ConfigError(
            "simulate_many does not model [friction]: allowed is a config without friction"
        )
    if config.simulation.kernel == "compiled":
        raise ConfigError(
            "simulation.kernel = 'compiled' is invalid for simulate_many: its batched kernel "
            "is vectorised numpy over the designs; allowed are 'auto' and 'numpy'"
        )


def _check_keys(values: Mapping[str, ArrayLike]) -> tuple[dict[str, FloatArray], int]:
    """The varied values as 1-D float arrays of one length, or a ConfigError."""
    if not values:
        raise ConfigError("simulate_many needs values: allowed is a mapping of keys to arrays")
    arrays: dict[str, FloatArray] = {}
    for key, raw in values.items():
        section = key.partition(".")[0]
        if section not in VARIABLE_SECTIONS and key not in VARIABLE_INITIAL:
            raise ConfigError(
                f"values key {key!r} cannot vary in simulate_many: allowed are the keys of "
                f"[{'], ['.join(VARIABLE_SECTIONS)}] and {', '.join(VARIABLE_INITIAL)}"
            )
        # a NaN is refused below, naming its design
        array = number_array(f"values[{key!r}]", raw, "an array of numbers", finite=False)
        if array.ndim != 1 or array.size == 0:
            raise ConfigError(
                f"values[{key!r}] has shape {array.shape}: allowed is a non-empty 1-D array"
            )
        arrays[key] = array
    sizes = {a.size for a in arrays.values()}
    if len(sizes) != 1:
        raise ConfigError(
            "simulate_many values have lengths "
            + ", ".join(f"{k}: {a.size}" for k, a in arrays.items())
            + ": allowed are arrays of one length (one entry per design)"
        )
    return arrays, sizes.pop()


def design_configs(config: EngineConfig, values: Mapping[str, ArrayLike]) -> list[EngineConfig]:
    """One validated config per design: ``config`` with the i-th entry of each array set.

    The first design is built by :meth:`EngineConfig.with_values` (the loader's checks and
    wording); the others by validating only the changed sections again and then the
    config's cross-section checks, and any design that fails that is rebuilt by
    ``with_values`` so that its message is the loader's, prefixed with its index.

    Raises
    ------
    ConfigError
        A key that cannot vary, arrays of unequal length, or a design out of range.
    """
    _check_base(config)
    arrays, n = _check_keys(values)
    first = _design(config, arrays, 0)
    data: dict[str, Any] = {name: getattr(config, name) for name in type(config).model_fields}
    by_section: dict[str, list[str]] = {}
    for key in arrays:
        section, _, name = key.partition(".")
        by_section.setdefault(section, []).append(name)
    dumps = {s: getattr(config, s).model_dump() for s in by_section}
    models = {s: type(getattr(config, s)) for s in by_section}
    configs = [first]
    for i in range(1, n):
        try:
            sections = {
                s: models[s](**{**dumps[s], **{k: float(arrays[f"{s}.{k}"][i]) for k in keys}})
                for s, keys in by_section.items()
            }
            configs.append(type(config).model_validate({**data, **sections}))
        except (ValidationError, ValueError):
            configs.append(_design(config, arrays, i))  # raises with the loader's message
    return configs


def _design(config: EngineConfig, arrays: Mapping[str, FloatArray], i: int) -> EngineConfig:
    try:
        return config.with_values({k: float(a[i]) for k, a in arrays.items()})
    except ConfigError as exc:
        raise ConfigError(f"simulate_many design {i}: {exc}") from None


@dataclass(frozen=True)
class RigidBatch(Saveable):
    """Rigid runs of N designs that share sample times and solver settings.

    ``batch[i]`` is the i-th design's :class:`~rotcyl.results.Run`, with the columns and
    methods of a single rigid run (``rotcyl.simulate``); ``len(batch)`` is N. Like every
    result it has ``to_pandas()`` (one row per design), ``plot()``, ``summary``,
    ``message`` and ``save(folder)`` (``batch.csv``, ``summary.json``, the figure).

    Attributes
    ----------
    configs : list of EngineConfig
        The designs' resolved configs.
    values : dict of str to ndarray
        The varied keys and their values, one entry per design.
    t : ndarray
        Sample times [s].
    states : ndarray
        Shape (N, 4, samples): phi [rad], omega [rad/s], E_diss [J], W_ext [J].
    solver : dict
        Method, the tolerances asked and applied, evaluations and wall time [s].
    base : EngineConfig, optional
        The config the designs vary (``config.toml`` of a saved batch); the first design's
        when not given.
    """

    configs: list[EngineConfig]
    values: dict[str, FloatArray]
    t: FloatArray
    states: FloatArray
    solver: dict[str, Any] = field(default_factory=dict)
    model: RigidModel | None = field(default=None, repr=False, compare=False)
    base: EngineConfig | None = field(default=None, repr=False, compare=False)

    @property
    def config(self) -> EngineConfig:
        """The config the designs vary."""
        return self.base if self.base is not None else self.configs[0]

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document: the designs, the varied keys' ranges, the solver."""
        keys = {k: {"min": float(np.min(v)), "max": float(np.max(v))} for k, v in self.values.items()}
        doc = {"designs": len(self), "keys": keys, "t_end": float(self.t[-1])}
        return {**doc, "samples": int(self.t.size), "solver": dict(self.solver), "message": self.message}

    @property
    def message(self) -> str:
        """One line: the designs, their length and the solve."""
        n, wall = len(self), self.solver.get("wall_time_s")
        return (
            f"{n} rigid design{'s' if n != 1 else ''} of {float(self.t[-1]):g} s "
            f"({', '.join(self.values)}) integrated together by "
            f"{self.solver.get('method', 'solve_ivp')}" + (f" in {wall:.3g} s" if wall else "")
        )

    def plot(self, column: str = "omega_block") -> Any:
        """``column`` (omega_block or phi_block) of every design against time (a Figure)."""
        from rotcyl.rigid.batch_figures import plot_batch

        return plot_batch(self, column)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """``batch.csv`` (:meth:`to_pandas`), ``summary.json`` and ``figures/batch.png``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        write_text_atomic(folder / "batch.csv", self.to_pandas().to_csv())
        write_json(folder / "summary.json", self.summary)
        if figures:
            from rotcyl.output.plotting import save

            save(self.plot(), folder / "figures" / "batch.png")

    def __len__(self) -> int:
        return len(self.configs)

    def __iter__(self) -> Iterator[Run]:
        return (self[i] for i in range(len(self)))

    def __getitem__(self, i: int) -> Run:
        """The i-th design's run: the columns, summary and methods of ``rotcyl.simulate``."""
        result = self.result(i)
        return Run(result, lambda: summary(result), Outcome())  # the summary when read

    def result(self, i: int) -> SimulationResult:
        """The i-th design's sampled columns (what :meth:`__getitem__` wraps)."""
        n = len(self)
        if not -n <= i < n:
            raise IndexError(f"design {i} out of range: the batch has {n} designs")
        i %= n
        config = self.configs[i]
        model = (self.model or RigidModel(config)).bound_to(config)
        phi, omega, e_diss, w_ext = self.states[i]
        columns = rigid_columns(config, model, self.t, phi, omega, e_diss, w_ext)
        return SimulationResult(
            model="rigid", config=config, t=self.t, columns=columns, solver=dict(self.solver)
        )

    def to_pandas(self) -> pandas.DataFrame:
        """One row per design: the varied keys, then the block speed's final, mean, min and
        max [rad/s] and the final angle [rad] (``omega_block.final`` ...), index ``design``.
        """
        import pandas as pd

        phi, omega = self.states[:, 0, :], self.states[:, 1, :]
        table = {key: array for key, array in self.values.items()}
        table.update(
            {
                "phi_block.final": phi[:, -1],
                "omega_block.final": omega[:, -1],
                "omega_block.mean": omega.mean(axis=1),
                "omega_block.min": omega.min(axis=1),
                "omega_block.max": omega.max(axis=1),
            }
        )
        frame = pd.DataFrame(table)
        frame.index.name = "design"
        return frame


def simulate_batch(
    config: EngineConfig,
    values: Mapping[str, ArrayLike],
    *,
    method: str | None = None,
    chunk: int = CHUNK,
    progress: ProgressFn | None = None,
) -> RigidBatch:
    """Integrate the rigid engine for every design of ``values`` on ``config``.

    Parameters
    ----------
    config : EngineConfig
        The base config: rigid model, no ``[pneumatics]``, rigid springs, no friction.
    values : mapping of str to array_like
        Dotted keys (``"mass.piston_mass"``) to 1-D arrays of one length N: design i is
        ``config`` with the i-th entry of each array.
    method : str, optional
        ``solve_ivp`` method; default ``simulation.method``.
    chunk : int
        Most designs per stacked solve [-] (see the module docstring).
    progress : callable, optional
        Handed the fraction of designs done [-].

    Returns
    -------
    RigidBatch

    Raises
    ------
    ConfigError
        A config or values the kernel cannot honour.
    SolverError
        A design whose integration fails (its index named).
    """
    refuse(config, "rigid", "in simulate_many()", "one rotcyl.simulate() per design")
    configs = design_configs(config, values)
    arrays, n = _check_keys(values)
    sim = config.simulation
    method = method or sim.method
    t_eval = sample_times(sim.t_end, sim.output_dt)
    model = RigidModel(config)
    chunk = max(1, min(int(chunk), int((sim.rtol / (10.0 * RTOL_MIN)) ** 2)))
    states = np.empty((n, 4, t_eval.size))
    nfev = 0
    start = time.perf_counter()
    for lo in range(0, n, chunk):
        part = configs[lo : lo + chunk]
        for j, c in enumerate(part):
            check_revolutions(
                c.initial.omega_block, sim.t_end, MAX_RHS_CALLS, f"simulate_many design {lo + j}"
            )
        y, calls = _solve_chunk(model, part, t_eval, method, sim.rtol, sim.atol)
        states[lo : lo + len(part)] = y
        nfev += calls
        if progress is not None:
            progress(min(1.0, (lo + len(part)) / n))
    wall = time.perf_counter() - start
    scale = 1.0 / math.sqrt(min(chunk, n))
    return RigidBatch(
        configs=configs,
        values=arrays,
        t=t_eval,
        states=states,
        solver={
            "method": method,
            "rtol": sim.rtol,
            "atol": sim.atol,
            "applied_rtol": sim.rtol * scale,
            "applied_atol": sim.atol * scale,
            "designs_per_solve": min(chunk, n),
            "nfev": nfev,
            "wall_time_s": wall,
        },
        model=model,
        base=config,
    )


def _solve_chunk(
    model: RigidModel,
    configs: Sequence[EngineConfig],
    t_eval: FloatArray,
    method: str,
    rtol: float,
    atol: float,
) -> tuple[FloatArray, int]:
    """States of one chunk of designs, shape (n, 4, samples), and the evaluations spent."""
    n = len(configs)
    params = np.array([parameter_vector(c) for c in configs]).T  # (P, n)
    unbalance = None
    if any(c.mass.crank_unbalance or c.mass.block_unbalance for c in configs):
        unbalance = np.array(
            [
                [
                    c.geometry.crank_radius,
                    c.mass.crank_unbalance,
                    c.mass.block_unbalance,
                    c.environment.gravity,
                ]
                for c in configs
            ]
        ).T
    y0 = np.concatenate(
        [
            [c.initial.phi_block for c in configs],
            [c.initial.omega_block for c in configs],
            np.zeros(n),
            np.zeros(n),
        ]
    )

    def rhs(_t: float, y: FloatArray) -> FloatArray:
        phi, omega = y[:n], y[n : 2 * n]
        j, dj, _v, dv, c, q = model.terms_with(phi, params, unbalance)
        alpha = (q - 0.5 * dj * omega * omega - dv - c * omega) / j
        return np.concatenate([omega, alpha, c * omega * omega, q * omega])

    scale = 1.0 / math.sqrt(n)
    sol, _wall = integrate(rhs, y0, t_eval, method, rtol * scale, atol * scale)
    return sol.y.reshape(4, n, t_eval.size).transpose(1, 0, 2), int(sol.nfev)
