"""Numeric functions of the derived rigid model, generated once and cached on disk.

The derivation (``symbolic.py``) is turned into plain numpy source code with
``sympy.lambdify(..., cse=True)``. That source, with the printed equations, is stored
in a JSON file whose name carries a hash of the derivation's source code, the package
version and the sympy version. A warm start reads the JSON and compiles the source;
it never imports sympy.

Cache folder: ``$ROTCYL_CACHE_DIR``, else ``$XDG_CACHE_HOME/rotcyl``, else
``~/.cache/rotcyl``.
"""

from __future__ import annotations

import hashlib
import json
import os
import sys
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata, resources
from pathlib import Path

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rotcyl.parameters import SYMBOL_TABLE, EngineConfig, parameter_vector

FloatArray = NDArray[np.float64]

#: Names of the generated functions and their outputs.
TERMS = ("J", "dJ", "V", "dV", "c", "Q")


def cache_dir() -> Path:
    """Folder of the derivation cache (see module docstring)."""
    env = os.environ.get("ROTCYL_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "rotcyl"


def derivation_key() -> str:
    """Hash of everything the cached derivation depends on."""
    digest = hashlib.sha256()
    for module in ("symbolic.py", "numeric.py", "parameters.py"):
        digest.update((resources.files("rotcyl") / module).read_bytes())
    digest.update(metadata.version("sympy").encode())
    digest.update(f"{sys.version_info.major}.{sys.version_info.minor}".encode())
    return digest.hexdigest()[:20]


def _generate() -> dict[str, object]:
    """Run the sympy derivation and turn it into cacheable source code and text."""
    import inspect

    import sympy as sp

    from rotcyl.symbolic import derive_rigid, equation_text

    model = derive_rigid()
    args = (model.phi, *model.params)
    exprs = (
        model.reduced_inertia,
        model.reduced_inertia_derivative,
        model.potential,
        model.potential_derivative,
        model.damping_coefficient,
        model.generalized_force,
    )
    functions = {
        "terms": sp.lambdify(args, exprs, modules="numpy", cse=True),
        "acceleration": sp.lambdify(
            (model.phi, model.omega, *model.params), model.acceleration, modules="numpy", cse=True
        ),
    }
    code = {}
    for name, fn in functions.items():
        source = inspect.getsource(fn)
        names = sorted(n for n in fn.__code__.co_names if hasattr(np, n))
        code[name] = {"source": source, "numpy_names": names, "function": fn.__name__}
    return {
        "code": code,
        "text": equation_text(model, latex=False),
        "latex": equation_text(model, latex=True),
        "parameters": [row[0] for row in SYMBOL_TABLE],
    }


def _compile(entry: dict[str, object]) -> Callable[..., object]:
    namespace: dict[str, object] = {n: getattr(np, n) for n in entry["numpy_names"]}  # type: ignore[union-attr]
    exec(compile(str(entry["source"]), "<rotcyl-derived>", "exec"), namespace)  # noqa: S102
    return namespace[str(entry["function"])]  # type: ignore[return-value]


def _write_atomic(path: Path, text: str) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=path.name, suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cached_json(
    path: Path, generate: Callable[[], dict[str, object]], refresh: bool = False
) -> dict[str, object]:
    """The JSON document at ``path``, or ``generate()`` written there on a miss.

    A damaged entry is rebuilt; a read-only cache folder costs speed, not correctness.
    """
    if not refresh and path.is_file():
        try:
            return json.loads(path.read_text(encoding="utf-8"))
        except (OSError, json.JSONDecodeError):
            pass  # a damaged cache entry is rebuilt below
    data = generate()
    try:
        _write_atomic(path, json.dumps(data))
    except OSError:
        pass
    return data


def load_derivation(refresh: bool = False) -> dict[str, object]:
    """The cached derivation (code and printed equations), deriving it on a miss."""
    return cached_json(cache_dir() / f"rigid-{derivation_key()}.json", _generate, refresh)


@dataclass(frozen=True)
class RigidTerms:
    """The reduced 1-DOF model evaluated at block angles.

    Attributes
    ----------
    J : ndarray
        Reduced moment of inertia about the block axis [kg m^2].
    dJ : ndarray
        dJ/dphi [kg m^2/rad].
    V : ndarray
        Potential energy of gravity, zero at z = 0 [J].
    dV : ndarray
        dV/dphi [N m].
    c : ndarray
        Reduced viscous coefficient, dD/domega = c omega [N m s/rad].
    Q : ndarray
        Generalised force of loads and drive [N m].
    """

    J: FloatArray
    dJ: FloatArray
    V: FloatArray
    dV: FloatArray
    c: FloatArray
    Q: FloatArray


class RigidModel:
    """Numeric rigid model for one parameter set.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration; its parameters are bound once.
    derivation : dict, optional
        A loaded derivation (from :func:`load_derivation`); loaded from the cache if omitted.
    """

    def __init__(self, config: EngineConfig, derivation: dict[str, object] | None = None) -> None:
        data = derivation if derivation is not None else load_derivation()
        code = data["code"]  # type: ignore[index]
        self._terms = _compile(code["terms"])  # type: ignore[index]
        self._accel = _compile(code["acceleration"])  # type: ignore[index]
        self.params = parameter_vector(config)
        self.text: dict[str, str] = data["text"]  # type: ignore[assignment]
        self.latex: dict[str, str] = data["latex"]  # type: ignore[assignment]

    def terms(self, phi: ArrayLike) -> RigidTerms:
        """J, J', V, V', c and Q at the block angles ``phi`` [rad]."""
        phi = np.asarray(phi, dtype=float)
        values = self._terms(phi, *self.params)
        return RigidTerms(
            *(np.broadcast_to(np.asarray(v, dtype=float), phi.shape).copy() for v in values)
        )

    def terms_at(self, phi: float) -> tuple[float, float, float, float, float, float]:
        """J, J', V, V', c and Q at one block angle ``phi`` [rad], as floats.

        The scalar path of :meth:`terms` for right-hand sides called once per step:
        the same compiled function, without broadcasting and copying six arrays.
        """
        j, dj, v, dv, c, q = self._terms(float(phi), *self.params)
        return float(j), float(dj), float(v), float(dv), float(c), float(q)

    def acceleration(self, phi: ArrayLike, omega: ArrayLike) -> FloatArray:
        """Block angular acceleration from the equation of motion [rad/s^2]."""
        phi, omega = np.broadcast_arrays(np.asarray(phi, float), np.asarray(omega, float))
        return np.broadcast_to(
            np.asarray(self._accel(phi, omega, *self.params), float), phi.shape
        ).copy()

    def rhs(self, t: float, y: FloatArray) -> list[float]:
        """Right-hand side of the state [phi, omega, E_diss, W_ext] for ``solve_ivp``.

        The energy integrals ride along: dE_diss/dt = c omega^2, dW_ext/dt = Q omega.
        """
        phi, omega = y[0], y[1]
        j, dj, _v, dv, c, q = self._terms(phi, *self.params)
        alpha = (q - 0.5 * dj * omega * omega - dv - c * omega) / j
        return [omega, alpha, c * omega * omega, q * omega]
