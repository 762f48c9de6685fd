"""The elastic model's right-hand side and Jacobian, compiled with numba (``simulation.kernel``).

One generated module per elastic variant and derivation, written beside the cached
derivation (``elastic_<variant>_<key>_rk.py``, private folder, atomic write, numba
``cache=True``: :func:`rotcyl.rigid.compiled_solve.load_module`). It holds

* the deflection-coordinate ``dynamics`` and ``jacobian`` of the cached derivation
  (:func:`rotcyl.elastic.numeric.load_deflection`), the lambdified source with each
  ``array([[...]])`` rewritten to a tuple of floats (numba types a nested list of mixed
  int and float literals as nothing; the expressions themselves are untouched);
* the rigid derivation's counterweight gravity V_U (:func:`rotcyl.rigid.compiled_terms.module_text`);
* the stepper of :mod:`rotcyl.rigid.explicit_rk`, and

``rhs(t, y, args, out)``
    [p', p'', E_diss', W_ext'] with M_p(p) p'' = f_p(p, p') solved numerically, as
    :meth:`rotcyl.elastic.numeric.ElasticModel.rhs_deflection`;
``jacobian(t, y, args, out)``
    d rhs / d y = M_p^-1 (df/dy - d(M_p a)/dp), as
    :meth:`~rotcyl.elastic.numeric.ElasticModel.jacobian_deflection`, in one call.

``args`` is the elastic parameter vector (:func:`rotcyl.config.parameters.elastic_parameter_vector`)
followed by the unbalance vector (r, U_c, U_b, g, on) of
:func:`rotcyl.rigid.compiled_terms.unbalance_vector`: with ``on`` not 0, V_U' is taken
off f_p[0] and V_U'' off df_p[0]/dp[0], as :func:`rotcyl.elastic.unbalance.wrap_deflection`
does. tests/elastic/test_compiled.py compares both functions with the numpy reference.
"""

from __future__ import annotations

import ast
import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import ELASTIC_SYMBOL_TABLE, SYMBOL_TABLE
from rotcyl.elastic.numeric import ElasticModel, derivation_key, load_deflection
from rotcyl.rigid import explicit_rk
from rotcyl.rigid.cache_lock import cache_lock
from rotcyl.rigid.compiled_solve import kernel_source, load_module, njit_lines, warm_up
from rotcyl.rigid.compiled_terms import module_text as rigid_terms_text
from rotcyl.rigid.compiled_terms import unbalance_vector
from rotcyl.rigid.numeric import entry_field
from rotcyl.rigid.numeric import load_derivation as load_rigid_derivation

#: Names the generated deflection functions may use (the module imports them from numpy).
ALLOWED_NAMES = frozenset({"array", "cos", "sin", "sqrt", "pi"})
#: Parameters of both symbol tables, the length of ``args`` before the unbalance vector.
N_PARAMETERS = len(SYMBOL_TABLE) + len(ELASTIC_SYMBOL_TABLE)

#: The right-hand side and its Jacobian in the stepper's convention (``{n}``, ``{p}``:
#: coordinates and parameters; ``{state}``, ``{acc}``, ``{par}``: argument lists).
RHS_SOURCE = """
N_COORDINATES = {n}
N_ELASTIC_PARAMETERS = {p}


def _dynamics(y, args):
    m, f, p_diss, p_ext = _dynamics_raw({state}, {par})
    f = f[:, 0].copy()
    if args[N_ELASTIC_PARAMETERS + 4] != 0.0:
        f[0] -= unbalance(y[0], args[N_ELASTIC_PARAMETERS:])[1]
    return m, f, float(p_diss), float(p_ext)


def rhs(t, y, args, out):
    n = N_COORDINATES
    m, f, p_diss, p_ext = _dynamics(y, args)
    acc = np.linalg.solve(m, f)
    for i in range(n):
        out[i] = y[n + i]
        out[n + i] = acc[i]
    out[2 * n] = p_diss
    out[2 * n + 1] = p_ext


def jacobian(t, y, args, out):
    n = N_COORDINATES
    m, f, p_diss, p_ext = _dynamics(y, args)
    acc = np.linalg.solve(m, f)
    jf, jm, jp = _jacobian_raw({state}, {acc}, {par})
    lower = jf.copy()
    if args[N_ELASTIC_PARAMETERS + 4] != 0.0:
        lower[0, 0] -= unbalance(y[0], args[N_ELASTIC_PARAMETERS:])[2]
    lower[:, :n] -= jm
    out[:, :] = 0.0
    for i in range(n):
        out[i, n + i] = 1.0
    out[n : 2 * n, : 2 * n] = np.linalg.solve(m, lower)
    out[2 * n :, : 2 * n] = jp
"""


class _FloatTuples(ast.NodeTransformer):
    """``array([[a, 0], ...])`` -> ``array(((float(a), float(0)), ...))`` (numba-typable)."""

    def visit_Call(self, node: ast.Call) -> ast.AST:
        self.generic_visit(node)
        if isinstance(node.func, ast.Name) and node.func.id == "array" and node.args:
            node.args[0] = self._tuple(node.args[0])
        return node

    def _tuple(self, node: ast.expr) -> ast.expr:
        if isinstance(node, (ast.List, ast.Tuple)):
            return ast.Tuple(elts=[self._tuple(e) for e in node.elts], ctx=ast.Load())
        return ast.Call(func=ast.Name(id="float", ctx=ast.Load()), args=[node], keywords=[])


def numba_source(entry: object, new_name: str, where: str) -> str:
    """A generated function's source, renamed to ``new_name``, with numba-typable arrays.

    Raises
    ------
    CacheEntryError
        When the entry lacks its fields (:func:`rotcyl.rigid.numeric.entry_field`).
    ValueError
        When it uses a name outside :data:`ALLOWED_NAMES`.
    """
    source = entry_field(entry, "source", str, where)
    function = entry_field(entry, "function", str, where)
    names = set(entry_field(entry, "names", list, where))
    if not names <= ALLOWED_NAMES:
        raise ValueError(f"{where} uses {sorted(names - ALLOWED_NAMES)}: not compiled")
    tree = ast.parse(source)
    tree = ast.fix_missing_locations(_FloatTuples().visit(tree))
    func = tree.body[0]
    if not isinstance(func, ast.FunctionDef) or func.name != function:
        raise ValueError(f"{where} is not the function {function!r}")
    func.name = new_name
    return ast.unparse(tree)


def elastic_module_text(deflection: dict[str, object], rigid: dict[str, object], n: int) -> str:
    """The source of the compiled elastic module (module docstring), ``n`` coordinates."""
    code = entry_field(deflection, "code", dict, "entry")
    state = ", ".join(f"y[{k}]" for k in range(2 * n))
    par = ", ".join(f"args[{k}]" for k in range(N_PARAMETERS))
    acc = ", ".join(f"acc[{k}]" for k in range(n))
    return "\n".join(
        [
            rigid_terms_text(rigid),
            "import numpy as np",
            "from numpy import array",
            "",
            numba_source(code["dynamics"], "_dynamics_raw", "code.dynamics"),
            "",
            numba_source(code["jacobian"], "_jacobian_raw", "code.jacobian"),
            "",
            kernel_source(),
            RHS_SOURCE.format(n=n, p=N_PARAMETERS, state=state, par=par, acc=acc),
            njit_lines(("_dynamics_raw", "_jacobian_raw", "_dynamics", "rhs", "jacobian")),
            njit_lines(explicit_rk.KERNEL),
            "",
        ]
    )


@dataclass(frozen=True)
class CompiledElastic:
    """The compiled elastic module of one variant.

    Attributes
    ----------
    module : module
        ``rhs(t, y, args, out)``, ``jacobian(t, y, args, out)`` and the stepper.
    path : Path
        The generated source file.
    compile_seconds : float
        Time this process spent importing, loading or compiling it [s] (0 when it was
        already loaded and warm).
    """

    module: ModuleType
    path: Path
    compile_seconds: float


def elastic_args(model: ElasticModel) -> FloatArray:
    """``args`` of the compiled functions for a bound model: its parameters, then V_U's inputs."""
    p = np.asarray(model.params, dtype=float)
    if p.size != N_PARAMETERS:  # pragma: no cover - the model is built from the tables
        raise ValueError("elastic parameter vector of the wrong length")
    return np.concatenate([p, unbalance_vector(model.config)])


def compiled_elastic(
    variant: Sequence[str], args: FloatArray, stepper: bool = True
) -> CompiledElastic:
    """Load (compiling on the first use of a variant) the compiled elastic module.

    Parameters
    ----------
    variant : sequence of str
        The finite springs (``config.stiffness.finite()``).
    args : ndarray
        A valid ``args`` (:func:`elastic_args`), for the warm-up calls that compile the
        functions for float64 (their results are not used).
    stepper : bool
        Compile (or load) the explicit stepper too; without it only ``rhs`` and
        ``jacobian`` are (what an implicit run uses; the stepper compiles on first use).

    Returns
    -------
    CompiledElastic
        ``compile_seconds``: what that cost in this process (~20 s cold, ~1-2 s from
        numba's cache).
    """
    from rotcyl.elastic.coordinates import variant_name

    start = time.perf_counter()
    deflection = load_deflection(variant)
    n = len(entry_field(deflection, "names", list, "entry"))
    text = elastic_module_text(deflection, load_rigid_derivation(), n)
    file_name = f"elastic_{variant_name(tuple(variant)).replace('-', '_')}_{derivation_key()}_rk.py"
    with cache_lock(file_name):  # one process compiles; another waits, then loads
        module, path = load_module(file_name, text)
        size = 2 * n + 2
        warm = False
        if not getattr(module, "_rotcyl_warm", False):
            y = np.zeros(size)
            module.rhs(0.0, y, args, np.zeros(size))
            module.jacobian(0.0, y, args, np.zeros((size, size)))
            module._rotcyl_warm = warm = True  # type: ignore[attr-defined]
        if stepper and not getattr(module, "_rotcyl_warm_stepper", False):
            warm_up(module, size, args)
            module._rotcyl_warm_stepper = warm = True  # type: ignore[attr-defined]
    seconds = time.perf_counter() - start if warm else 0.0
    return CompiledElastic(module=module, path=path, compile_seconds=seconds)


def python_jacobian(module: ModuleType, args: FloatArray, size: int) -> Any:
    """``jac(t, y)`` for ``solve_ivp`` (Radau, BDF, LSODA) from the compiled ``jacobian``."""
    args = np.ascontiguousarray(args, dtype=float)
    jacobian = module.jacobian

    def jac(t: float, y: FloatArray) -> FloatArray:
        out = np.empty((size, size))
        jacobian(float(t), np.ascontiguousarray(y, dtype=float), args, out)
        return out

    return jac
