"""Drive the compiled Runge-Kutta pairs of :mod:`rotcyl.rigid.explicit_rk` (``simulation.kernel``).

A model's compiled module (e.g. :func:`rotcyl.rigid.compiled_rhs.compiled_rigid`) holds the
stepper's functions and the model's ``rhs``; :func:`integrate_compiled` allocates the work
arrays, hands the stepper scipy's tableau of the method, and turns its status codes into the
one-line :class:`~rotcyl.errors.SolverError` messages of the scipy path. Progress
is reported between pieces of the run: the stepper pauses after the first step past each
``t_end / PROGRESS_PIECES`` and resumes with the same step, so the steps do not depend on
whether progress is shown.

:func:`load_module` writes a generated module beside the derivation cache (private folder,
atomic write, rewritten only when its text differs, like
:mod:`rotcyl.rigid.compiled_terms`) and imports it under a name numba's cache finds again.
"""

from __future__ import annotations

import importlib.util
import inspect
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.progress import ProgressFn
from rotcyl.rigid import explicit_rk as rk
from rotcyl.rigid.messages import budget_message, step_message
from rotcyl.rigid.numeric import _prepare_folder, _write_atomic, cache_dir

#: The methods the compiled stepper runs (scipy's explicit pairs).
COMPILED_METHODS = ("RK23", "RK45", "DOP853")
#: Pieces of a run between progress reports [-].
PROGRESS_PIECES = 50
#: The smallest rtol scipy accepts (``validate_tol``: 100 machine epsilons) [-].
RTOL_FLOOR = 100.0 * float(np.finfo(float).eps)


@dataclass(frozen=True)
class CompiledSolution:
    """A compiled run at its sample times.

    Attributes
    ----------
    y : ndarray
        States at ``t_eval``, shape (n, m).
    nfev : int
        Right-hand-side evaluations [-] (as scipy counts them: the dense output's too).
    nsteps, nrejected : int
        Accepted and rejected steps [-].
    wall : float
        Wall time of the stepping [s].
    """

    y: FloatArray
    nfev: int
    nsteps: int
    nrejected: int
    wall: float


@dataclass(frozen=True)
class Tableau:
    """scipy's coefficients of one explicit pair, laid out for :func:`explicit_rk.rk_advance`."""

    kind: int
    A: FloatArray
    B: FloatArray
    C: FloatArray
    E: FloatArray
    E3: FloatArray
    P: FloatArray
    n_stages: int
    stage_rows: int
    error_order: int


def tableau(method: str) -> Tableau:
    """The tableau of ``method`` (one of :data:`COMPILED_METHODS`), from scipy's classes."""
    from scipy.integrate import DOP853, RK23, RK45

    if method == "DOP853":
        ns = DOP853.n_stages
        rows = ns + 1 + DOP853.A_EXTRA.shape[0]
        a = np.zeros((rows, rows))
        a[:ns, :ns] = DOP853.A
        a[ns + 1 :] = DOP853.A_EXTRA
        c = np.zeros(rows)
        c[:ns] = DOP853.C
        c[ns + 1 :] = DOP853.C_EXTRA
        return Tableau(
            rk.KIND_DOP853,
            a,
            DOP853.B.copy(),
            c,
            DOP853.E5.copy(),
            DOP853.E3.copy(),
            DOP853.D.copy(),
            ns,
            rows,
            DOP853.error_estimator_order,
        )
    cls = {"RK23": RK23, "RK45": RK45}[method]
    ns = cls.n_stages
    return Tableau(
        rk.KIND_RK,
        np.array(cls.A, float),
        np.array(cls.B, float),
        np.array(cls.C, float),
        np.array(cls.E, float),
        np.zeros(1),
        np.array(cls.P, float),
        ns,
        ns + 1,
        cls.error_estimator_order,
    )


def kernel_source() -> str:
    """The stepper's source (:mod:`rotcyl.rigid.explicit_rk`), for a model's module."""
    return inspect.getsource(rk)


def njit_lines(names: tuple[str, ...]) -> str:
    """Lines that compile each of ``names`` with ``numba.njit(cache=True)`` in place."""
    return "\n".join(
        f'{name} = numba.njit(cache=True, error_model="numpy")({name})' for name in names
    )


def load_module(file_name: str, text: str) -> tuple[ModuleType, Path]:
    """Write ``text`` as ``file_name`` in the cache folder (or a private temp folder) and import it.

    Returns
    -------
    module, path
        The imported module (registered in ``sys.modules`` under a name derived from the
        file, so that numba's cache finds it again) and its file.
    """
    folder = cache_dir()
    path: Path | None = None
    if _prepare_folder(folder):
        candidate = folder / file_name
        try:
            current = candidate.read_text(encoding="utf-8") if candidate.exists() else None
            if current != text:
                _write_atomic(candidate, text)
            path = candidate
        except OSError:
            path = None  # a read-only cache folder: compile without caching
    if path is None:
        path = Path(tempfile.mkdtemp(prefix="rotcyl-jit-")) / file_name
        _write_atomic(path, text)
    name = f"rotcyl_jit_{path.stem}"
    module = sys.modules.get(name)
    if module is None or getattr(module, "__file__", None) != str(path):
        spec = importlib.util.spec_from_file_location(name, path)
        assert spec is not None and spec.loader is not None
        module = importlib.util.module_from_spec(spec)
        sys.modules[name] = module
        spec.loader.exec_module(module)
    return module, path


def warm_up(module: ModuleType, n: int, args: FloatArray) -> float:
    """Compile (or load from the cache) the stepper of ``module`` for every method [s].

    A two-sample run of each method on the state zeros(n) with ``args`` (its result is not
    used): after it, a solve pays no compilation.
    """
    start = time.perf_counter()
    t_eval = np.array([0.0, 1e-3])
    with np.errstate(all="ignore"):
        for method in COMPILED_METHODS:
            try:
                integrate_compiled(module, np.zeros(n), t_eval, method, 1e-3, 1e-6, args, 50)
            except RuntimeError:
                pass  # a state the model cannot take: compiled all the same
    return time.perf_counter() - start


def _state(y: FloatArray) -> str:
    return "[" + ", ".join(f"{float(v):.6g}" for v in y) + "]"


def integrate_compiled(
    module: ModuleType,
    y0: FloatArray,
    t_eval: FloatArray,
    method: str,
    rtol: float,
    atol: float,
    args: FloatArray,
    max_rhs_calls: int,
    *,
    progress: ProgressFn | None = None,
    max_step: float = np.inf,
    first_step: float | None = None,
) -> CompiledSolution:
    """Integrate ``module.rhs`` from 0 to ``t_eval[-1]`` with the compiled ``method``.

    Parameters
    ----------
    module : module
        A compiled model module (the names of :data:`explicit_rk.KERNEL` and ``rhs``).
    y0 : ndarray
        Initial state.
    t_eval : ndarray
        Sample times [s], increasing from 0.
    method : str
        One of :data:`COMPILED_METHODS`.
    rtol, atol : float
        Tolerances [-, state units] (scalar, as ``simulation.rtol``/``atol``).
    args : ndarray
        The model's parameters, passed to ``rhs`` as they are.
    max_rhs_calls : int
        Budget of ``rhs`` evaluations [-].
    progress : callable, optional
        Handed the simulated fraction [-] after each piece, and 1 at the end.
    max_step, first_step : float, optional
        As ``solve_ivp``'s [s].

    Returns
    -------
    CompiledSolution

    Raises
    ------
    SolverError
        The messages of :func:`rotcyl.rigid.solve.integrate`: budget spent, a non-finite
        derivative (with time and state), a step below double precision's spacing, a
        non-finite initial state or solution.
    """
    from rotcyl.errors import SolverError

    tab = tableau(method)
    y0 = np.array(y0, dtype=float)
    t_eval = np.ascontiguousarray(t_eval, dtype=float)
    if not np.all(np.isfinite(y0)):
        raise SolverError(f"solve_ivp failed: non-finite initial state {_state(y0)}")
    if not max_step > 0.0:
        raise ValueError("`max_step` must be positive.")
    t_end = float(t_eval[-1])
    if first_step is not None and not 0.0 < first_step <= t_end:
        raise ValueError("`first_step` must be positive and not exceed the interval.")
    n, m = y0.size, t_eval.size
    y, f = np.zeros(n), np.zeros(n)
    K = np.zeros((tab.stage_rows, n))
    info = np.zeros(rk.INFO_SIZE)
    bad = np.zeros(n + 1)
    out = np.full((n, m), np.nan)
    args = np.ascontiguousarray(args, dtype=float)
    rtol = max(float(rtol), RTOL_FLOOR)
    start = time.perf_counter()
    status = module.rk_start(
        y0,
        t_end,
        args,
        rtol,
        float(atol),
        float(max_step),
        0.0 if first_step is None else float(first_step),
        tab.error_order,
        y,
        f,
        info,
        float(max_rhs_calls),
        bad,
    )
    exponent = -1.0 / (tab.error_order + 1)
    pieces = 1 if progress is None else PROGRESS_PIECES
    piece = 1
    while status == rk.RUNNING:
        t_pause = t_end if piece >= pieces else t_end * piece / pieces
        status = module.rk_advance(
            tab.kind,
            tab.A,
            tab.B,
            tab.C,
            tab.E,
            tab.E3,
            tab.P,
            tab.n_stages,
            exponent,
            y,
            f,
            K,
            t_end,
            t_pause,
            rtol,
            float(atol),
            float(max_step),
            args,
            t_eval,
            out,
            info,
            float(max_rhs_calls),
            bad,
        )
        if progress is not None and status == rk.RUNNING:
            progress(min(info[rk.T] / t_end, 1.0))
            piece = max(piece + 1, int(info[rk.T] / t_end * pieces) + 1)
    wall = time.perf_counter() - start
    if status == rk.BUDGET_SPENT:
        raise SolverError(budget_message(max_rhs_calls, float(bad[0]), t_end, method))
    if status == rk.NON_FINITE:
        raise SolverError(
            f"solve_ivp failed: non-finite acceleration at t = {bad[0]:g} s, state "
            f"{_state(bad[1:])}"
        )
    if status == rk.STEP_TOO_SMALL:
        raise SolverError(step_message(method, float(info[rk.T])))
    if int(info[rk.I_OUT]) != m or not np.all(np.isfinite(out)):
        raise SolverError(f"solve_ivp failed: non-finite or incomplete solution (method {method})")
    if progress is not None:
        progress(1.0)
    return CompiledSolution(
        y=out,
        nfev=int(info[rk.NFEV]),
        nsteps=int(info[rk.N_STEPS]),
        nrejected=int(info[rk.N_REJECTED]),
        wall=wall,
    )


def python_rhs(module: ModuleType, args: FloatArray) -> Any:
    """``fun(t, y)`` for ``solve_ivp`` (implicit methods) from a compiled module's ``rhs``."""
    args = np.ascontiguousarray(args, dtype=float)
    rhs = module.rhs

    def fun(t: float, y: FloatArray) -> FloatArray:
        out = np.empty(y.shape[0])
        rhs(float(t), np.ascontiguousarray(y, dtype=float), args, out)
        return out

    return fun
