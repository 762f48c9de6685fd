"""Numeric functions of the derived elastic model, generated per variant and cached on disk.

A *variant* is the set of finite springs (``config.stiffness.finite()``); each one has its
own coordinates and its own derivation. The derivation (:mod:`rotcyl.elastic.derive`) is
turned into numpy source code with ``sympy.lambdify(..., cse=True)`` and stored, with the
printed equations, in ``elastic-<variant>-<key>.json`` in the cache folder of
:func:`rotcyl.rigid.numeric.cache_dir`. The key hashes this package's derivation sources,
``config/parameters.py``, the sympy and the Python version. The deflection-coordinate
formulation (integrated by the simulation, linearised by the modal analysis) is cached as
``deflection-<variant>-<key>.json``. A warm start never imports sympy. Entries are
validated when read (:func:`validate_elastic`, :func:`validate_deflection`) and a damaged
one is rebuilt, as described in :mod:`rotcyl.rigid.numeric`.

The mass matrix is never inverted symbolically. In the absolute coordinates it comes out
diagonal (the piston unit's sliding and the block's rotation are orthogonal in T, every
output has its own angle); the derivation checks this and then generates the accelerations
as f_i / M_ii directly, with an analytic Jacobian for the implicit integrators. A
non-diagonal M (not produced by this model) would be solved numerically.

Longer than 400 lines: the generated code's format (``_generate``,
``_generate_deflection``), its validation when read (:func:`validate_elastic`,
:func:`validate_deflection`) and :class:`ElasticModel`, which calls the functions by the
names validated, are one cache contract, and the derivation key hashes this file.
"""

from __future__ import annotations

import hashlib
import math
import sys
from collections.abc import Callable, Sequence
from functools import partial
from importlib import metadata, resources
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import (
    ELASTIC_SYMBOL_TABLE,
    SPRINGS,
    SYMBOL_TABLE,
    EngineConfig,
    elastic_parameter_vector,
)
from rotcyl.elastic.unbalance import wrap_absolute, wrap_deflection
from rotcyl.errors import CacheEntryError
from rotcyl.rigid.numeric import (
    cache_dir,
    cached_json,
    compile_code,
    entry_field,
    require_text,
    unbalance_function,
)

#: Observables the generated ``observables`` function returns, in order (SI units, rad).
OBSERVABLES: tuple[str, ...] = (
    "piston_x",
    "piston_z",
    "piston_vx",
    "piston_vz",
    "theta_out1",
    "theta_out2",
    "omega_out1",
    "omega_out2",
    "piston_s",
    "piston_sdot",
    "stone_s",
    "rod_deflection",
    "rod_deflection_rate",
    "rod_force",
    "twist_out1_shaft",
    "twist_out1_rate",
    "torque_out1_shaft",
    "twist_out2_shaft",
    "twist_out2_rate",
    "torque_out2_shaft",
)

#: Energies and powers the generated ``energies`` function returns, in order.
ENERGIES: tuple[str, ...] = ("kinetic", "elastic", "gravity", "dissipation_power", "power_external")


def derivation_key() -> str:
    """Hash of everything a cached elastic derivation depends on."""
    digest = hashlib.sha256()
    for package, module in (
        ("rotcyl.elastic", "derive.py"),
        ("rotcyl.elastic", "numeric.py"),
        ("rotcyl.config", "parameters.py"),  # SYMBOL_TABLE: the order of the parameters
        ("rotcyl.config", "sections.py"),  # SPRINGS: the order of the coordinates
        ("rotcyl.rigid", "derive.py"),  # the elastic derivation uses its loop closure
    ):
        digest.update((resources.files(package) / module).read_bytes())
    digest.update(metadata.version("sympy").encode())
    digest.update(f"{sys.version_info.major}.{sys.version_info.minor}".encode())
    return digest.hexdigest()[:20]


def _variant(variant: Sequence[str]) -> tuple[str, ...]:
    return tuple(s for s in SPRINGS if s in variant)


def _code(fn: Callable[..., Any]) -> dict[str, object]:
    import inspect

    source = inspect.getsource(fn)
    return {"source": source, "names": sorted(fn.__code__.co_names), "function": fn.__name__}


def _generate(variant: tuple[str, ...]) -> dict[str, object]:
    """Run the sympy derivation of ``variant`` and turn it into source code and text."""
    import sympy as sp

    from rotcyl.elastic.derive import derive_elastic, equation_text

    model = derive_elastic(variant)
    q, qd, qdd, par = model.q, model.qd, model.qdd, model.params
    n = len(q)
    M = model.mass_matrix
    if any(M[i, j] != 0 for i in range(n) for j in range(n) if i != j):
        raise AssertionError("mass matrix of the absolute coordinates is not diagonal")
    force = (
        model.generalized_force
        - model.coriolis
        - model.damping_matrix * sp.Matrix(qd)
        - model.stiffness_matrix * model.deflection
        - model.gravity_force
    )
    qdd_expr = [force[i] / M[i, i] for i in range(n)]
    qd_v = sp.Matrix(qd)
    p_diss = (qd_v.T * model.damping_matrix * qd_v)[0, 0]
    p_ext = (model.generalized_force.T * qd_v)[0, 0]
    rates = sp.Matrix([*qdd_expr, p_diss, p_ext])
    jac = rates.jacobian([*q, *qd])
    s = model.springs
    obs = {
        "piston_x": model.piston[0],
        "piston_z": model.piston[1],
        "piston_vx": model.piston[2],
        "piston_vz": model.piston[3],
        "theta_out1": model.outputs["theta1"],
        "theta_out2": model.outputs["theta2"],
        "omega_out1": model.outputs["omega1"],
        "omega_out2": model.outputs["omega2"],
        "piston_s": model.outputs["x"],
        "piston_sdot": model.outputs["x_d"],
        "stone_s": model.outputs["stone"],
        "rod_deflection": s["rod"]["deflection"],
        "rod_deflection_rate": s["rod"]["rate"],
        "rod_force": s["rod"]["load"],
        "twist_out1_shaft": s["output1_shaft"]["deflection"],
        "twist_out1_rate": s["output1_shaft"]["rate"],
        "torque_out1_shaft": s["output1_shaft"]["load"],
        "twist_out2_shaft": s["output2_shaft"]["deflection"],
        "twist_out2_rate": s["output2_shaft"]["rate"],
        "torque_out2_shaft": s["output2_shaft"]["load"],
    }
    energies = (
        model.kinetic,
        model.potential_elastic,
        model.potential_gravity,
        p_diss,
        p_ext,
    )

    def lam(args: Sequence[sp.Symbol], expr: object) -> dict[str, object]:
        return _code(sp.lambdify(tuple(args), expr, modules="numpy", cse=True))

    code = {
        "rates": lam((*q, *qd, *par), tuple(rates)),
        "jacobian": lam((*q, *qd, *par), jac),
        "matrices": lam(
            (*q, *qd, *par), (M, model.damping_matrix, model.stiffness_matrix, model.deflection)
        ),
        "force": lam((*q, *qd, *par), force),
        "energies": lam((*q, *qd, *par), energies),
        "observables": lam((*q, *qd, *qdd, *par), tuple(obs[k] for k in OBSERVABLES)),
        "lagrange": lam((*q, *qd, *qdd, *par), model.lagrange_lhs),
    }
    return {
        "variant": list(variant),
        "names": list(model.names),
        "code": code,
        "text": equation_text(model, latex=False),
        "latex": equation_text(model, latex=True),
        "parameters": [row[0] for row in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE)],
    }


def _generate_deflection(variant: tuple[str, ...]) -> dict[str, object]:
    """The deflection-coordinate formulation of ``variant`` as source code."""
    import sympy as sp

    from rotcyl.elastic.derive import derive_deflection, parameter_symbols

    model = derive_deflection(variant)
    p = parameter_symbols()
    par = tuple(p[name] for name, *_ in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE))
    pq, pd, pdd = model.p, model.pd, model.pdd
    acc = sp.symbols(f"a0:{len(pq)}", real=True)
    powers = sp.Matrix([model.power_dissipation, model.power_external])
    states = [*pq, *pd]

    def lam(args: Sequence[sp.Symbol], expr: object) -> dict[str, object]:
        return _code(sp.lambdify(tuple(args), expr, modules="numpy", cse=True))

    code = {
        "dynamics": lam((*pq, *pd, *par), (model.mass_matrix, model.force, *powers)),
        "jacobian": lam(
            (*pq, *pd, *acc, *par),
            (
                model.force.jacobian(states),
                (model.mass_matrix * sp.Matrix(acc)).jacobian(pq),
                powers.jacobian(states),
            ),
        ),
        "absolute": lam((*pq, *pd, *pdd, *par), tuple(v for m in model.absolute for v in m)),
        "linear": lam(
            (model.phi, model.speed, *par),
            (model.mass, model.damping, model.stiffness, model.residual, model.transform),
        ),
        "lagrange": lam((*pq, *pd, *pdd, *par), model.lagrange_lhs),
    }
    return {"variant": list(variant), "names": list(model.names), "code": code}


#: Scalar fast path: the generated right-hand sides run on Python floats.
_MATH = {"sin": math.sin, "cos": math.cos, "sqrt": math.sqrt, "pi": math.pi}


def _compile(
    entry: object, scalar: bool = False, where: str = "code", arity: int | None = None
) -> Callable[..., Any]:
    """One generated function (see :func:`rotcyl.rigid.numeric.compile_code`).

    With ``scalar`` the generated code runs on the math module (Python floats).
    """

    def bind(name: str) -> object | None:
        if scalar and name in _MATH:
            return _MATH[name]
        return getattr(np, name) if hasattr(np, name) else None

    return compile_code(entry, "names", bind, "<rotcyl-elastic-derived>", where, arity)


#: Printed equations the consumers of an elastic derivation show (``rotcyl derive``).
ELASTIC_TEXT: tuple[str, ...] = (
    "q",
    "T",
    "V_gravity",
    "V_elastic",
    "D",
    "M",
    "C",
    "B",
    "K",
    "dq",
    "G",
    "F",
    "equation of motion",
)


def _check_code(
    payload: dict[str, object], variant: tuple[str, ...], arities: dict[str, tuple[int, int]]
) -> None:
    """Shared checks of an elastic or deflection payload: variant, coordinate names, code.

    ``arities`` maps each generated function to (a, b): it takes a n + b arguments for n
    coordinates; the parameters of both symbol tables count into b.
    """
    got = entry_field(payload, "variant", list, "entry")
    if got != list(variant):
        raise CacheEntryError(f"variant is {got}, not {list(variant)}")
    names = entry_field(payload, "names", list, "entry")
    if not names or not all(isinstance(n, str) for n in names) or len(names) != 1 + len(variant):
        raise CacheEntryError(f"names {names} do not fit the variant {list(variant)}")
    code = entry_field(payload, "code", dict, "entry")
    n = len(names)
    for name, (per_coordinate, extra) in arities.items():
        entry = entry_field(code, name, dict, "code")
        _compile(entry, where=f"code.{name}", arity=per_coordinate * n + extra)


def validate_elastic(variant: tuple[str, ...], payload: dict[str, object]) -> None:
    """Check that ``payload`` is a usable elastic derivation of ``variant``.

    Raises
    ------
    CacheEntryError
        If it is of another variant, lacks a field :class:`ElasticModel` or ``rotcyl
        derive`` needs, lists other parameters, or a generated function does not compile or
        takes the wrong number of arguments.
    """
    table = [row[0] for row in (*SYMBOL_TABLE, *ELASTIC_SYMBOL_TABLE)]
    if entry_field(payload, "parameters", list, "entry") != table:
        raise CacheEntryError("parameters differ from the parameter tables")
    require_text(payload, ELASTIC_TEXT)
    p = len(table)
    state, full = (2, p), (3, p)
    _check_code(
        payload,
        variant,
        {
            "rates": state,
            "jacobian": state,
            "matrices": state,
            "force": state,
            "energies": state,
            "observables": full,
            "lagrange": full,
        },
    )


def validate_deflection(variant: tuple[str, ...], payload: dict[str, object]) -> None:
    """Check that ``payload`` is a usable deflection-coordinate derivation of ``variant``.

    Raises
    ------
    CacheEntryError
        As :func:`validate_elastic`, for the functions ``dynamics``, ``jacobian``,
        ``absolute``, ``linear`` and ``lagrange``.
    """
    p = len(SYMBOL_TABLE) + len(ELASTIC_SYMBOL_TABLE)
    _check_code(
        payload,
        variant,
        {
            "dynamics": (2, p),
            "jacobian": (3, p),
            "absolute": (3, p),
            "linear": (0, 2 + p),
            "lagrange": (3, p),
        },
    )


def _load(kind: str, variant: tuple[str, ...], refresh: bool) -> dict[str, object]:
    from rotcyl.elastic.coordinates import variant_name

    key = derivation_key()
    model = f"{kind}-{variant_name(variant)}"
    path = cache_dir() / f"{model}-{key}.json"
    if kind == "elastic":
        generate, validate = _generate, validate_elastic
    else:
        generate, validate = _generate_deflection, validate_deflection
    return cached_json(
        path,
        partial(generate, variant),
        refresh,
        model=model,
        key=key,
        validate=partial(validate, variant),
    )


def load_derivation(variant: Sequence[str] = SPRINGS, refresh: bool = False) -> dict[str, object]:
    """The cached derivation of ``variant`` (code and printed equations), derived on a miss."""
    return _load("elastic", _variant(variant), refresh)


def load_deflection(variant: Sequence[str], refresh: bool = False) -> dict[str, object]:
    """The cached deflection-coordinate derivation of ``variant`` (simulation and modes)."""
    return _load("deflection", _variant(variant), refresh)


class ElasticModel:
    """Numeric elastic model for one parameter set.

    Parameters
    ----------
    config : EngineConfig
        Resolved configuration; its finite springs select the variant, its parameters are
        bound once.
    derivation : dict, optional
        A loaded derivation of that variant (from :func:`load_derivation`).

    Attributes
    ----------
    variant : tuple of str
        Finite springs.
    names : tuple of str
        Coordinates: ``phi``, then ``theta1``, ``theta2``, ``x`` as present.
    n : int
        Number of coordinates.
    """

    def __init__(self, config: EngineConfig, derivation: dict[str, object] | None = None) -> None:
        self.config = config
        self.variant = config.stiffness.finite()
        data = derivation if derivation is not None else load_derivation(self.variant)
        if tuple(data["variant"]) != self.variant:  # type: ignore[arg-type]
            raise ValueError(f"derivation of {data['variant']} does not match {self.variant}")
        code: dict[str, dict[str, object]] = data["code"]  # type: ignore[assignment]
        self.names: tuple[str, ...] = tuple(data["names"])  # type: ignore[arg-type]
        self.n = len(self.names)
        self._rates = _compile(code["rates"], scalar=True)
        self._jacobian = _compile(code["jacobian"], scalar=True)
        self._matrices = _compile(code["matrices"], scalar=True)
        self._force = _compile(code["force"], scalar=True)
        self._energies = _compile(code["energies"])
        self._observables = _compile(code["observables"])
        self._lagrange = _compile(code["lagrange"], scalar=True)
        self.text: dict[str, str] = data["text"]  # type: ignore[assignment]
        self.latex: dict[str, str] = data["latex"]  # type: ignore[assignment]
        self.params = elastic_parameter_vector(config)
        self._defl: dict[str, Callable[..., Any]] | None = None
        # the counterweights' gravity V_U(phi) (mass.crank_unbalance, mass.block_unbalance;
        # see rotcyl.elastic.unbalance); None when both are zero: nothing is wrapped
        self._unbalance = unbalance_function(config)
        if self._unbalance is not None:
            wrap_absolute(self, self._unbalance)

    # ------------------------------------------------------------------ time integration

    def rhs(self, t: float, y: FloatArray) -> FloatArray:
        """Right-hand side of the state [q, q', E_diss, W_ext] for ``solve_ivp``.

        dE_diss/dt = q'^T B q' and dW_ext/dt = F^T q' ride along with the motion.
        """
        n = self.n
        values = y.tolist()  # Python floats: the generated code runs on the math module
        out = self._rates(*values[: 2 * n], *self.params)
        return np.array(values[n : 2 * n] + list(out))

    def jacobian(self, t: float, y: FloatArray) -> FloatArray:
        """d(rhs)/dy, analytic (for Radau and BDF)."""
        n = self.n
        jac = np.zeros((2 * n + 2, 2 * n + 2))
        jac[:n, n : 2 * n] = np.eye(n)
        jac[n:, : 2 * n] = self._jacobian(*y[: 2 * n].tolist(), *self.params)
        return jac

    def accelerations(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """q'' from the equations of motion at one state."""
        out = self._rates(*np.asarray(q, float), *np.asarray(qd, float), *self.params)
        return np.asarray(out[: self.n], dtype=float)

    # ------------------------------------------------------------------ evaluation

    def matrices(self, q: ArrayLike, qd: ArrayLike | None = None) -> dict[str, FloatArray]:
        """M, B, K [SI] and the deflection dq at one state."""
        q = np.asarray(q, float)
        qd = np.zeros_like(q) if qd is None else np.asarray(qd, float)
        m, b, k, dq = self._matrices(*q, *qd, *self.params)
        return {
            "M": np.asarray(m, float),
            "B": np.asarray(b, float),
            "K": np.asarray(k, float),
            "dq": np.asarray(dq, float).ravel(),
        }

    def force(self, q: ArrayLike, qd: ArrayLike) -> FloatArray:
        """f = F - C - B q' - K dq - G at one state, so that M q'' = f."""
        out = self._force(*np.asarray(q, float), *np.asarray(qd, float), *self.params)
        return np.asarray(out, float).ravel()

    def lagrange(self, q: ArrayLike, qd: ArrayLike, qdd: ArrayLike) -> FloatArray:
        """The Lagrange expression d/dt dL/dq' - dL/dq + dD/dq' - F (zero on a motion)."""
        out = self._lagrange(
            *np.asarray(q, float), *np.asarray(qd, float), *np.asarray(qdd, float), *self.params
        )
        return np.asarray(out, float).ravel()

    def energies(self, q: FloatArray, qd: FloatArray) -> dict[str, FloatArray]:
        """Energies [J] and powers [W] along sampled states, q and q' of shape (n, samples)."""
        values = self._energies(*q, *qd, *self.params)
        shape = np.shape(q[0])
        return {
            k: np.broadcast_to(np.asarray(v, float), shape).copy()
            for k, v in zip(ENERGIES, values, strict=True)
        }

    def observables(self, q: FloatArray, qd: FloatArray, qdd: FloatArray) -> dict[str, FloatArray]:
        """:data:`OBSERVABLES` along sampled states (arrays of shape (n, samples))."""
        values = self._observables(*q, *qd, *qdd, *self.params)
        shape = np.shape(q[0])
        return {
            k: np.broadcast_to(np.asarray(v, float), shape).copy()
            for k, v in zip(OBSERVABLES, values, strict=True)
        }

    # ------------------------------------------------------------------ deflection coordinates

    def _deflection(self) -> dict[str, Callable[..., Any]]:
        if self._defl is None:
            data = load_deflection(self.variant)
            code: dict[str, dict[str, object]] = data["code"]  # type: ignore[assignment]
            self._defl = {
                name: _compile(entry, scalar=name != "absolute") for name, entry in code.items()
            }
            if self._unbalance is not None:
                self._defl = wrap_deflection(self._defl, self._unbalance)
            self.deflection_names: tuple[str, ...] = tuple(data["names"])  # type: ignore[arg-type]
        return self._defl

    def rhs_deflection(self, t: float, y: FloatArray) -> FloatArray:
        """Right-hand side of [p, p', E_diss, W_ext] in deflection coordinates.

        M_p(p) p'' = f_p(p, p') is solved numerically (M_p is small, dense, symmetric).
        """
        n = self.n
        values = y.tolist()
        m, f, p_diss, p_ext = self._deflection()["dynamics"](*values[: 2 * n], *self.params)
        acc = np.linalg.solve(m, f.ravel())
        out = np.empty(2 * n + 2)
        out[:n] = y[n : 2 * n]
        out[n : 2 * n] = acc
        out[2 * n] = p_diss
        out[2 * n + 1] = p_ext
        return out

    def deflection_mass_matrix(self, p: ArrayLike) -> FloatArray:
        """M_p(p), the mass matrix of the deflection coordinates (symmetric, dense)."""
        p = np.asarray(p, float)
        m, _, _, _ = self._deflection()["dynamics"](*p, *np.zeros_like(p), *self.params)
        return np.asarray(m, float)

    def jacobian_deflection(self, t: float, y: FloatArray) -> FloatArray:
        """d(rhs_deflection)/dy: M_p^-1 (df/dy - d(M_p a)/dp), analytic."""
        n = self.n
        fns = self._deflection()
        values = y[: 2 * n].tolist()
        m, f, _, _ = fns["dynamics"](*values, *self.params)
        acc = np.linalg.solve(m, f.ravel())
        jf, jm, jp = fns["jacobian"](*values, *acc.tolist(), *self.params)
        lower = np.array(jf, dtype=float)
        lower[:, :n] -= jm
        jac = np.zeros((2 * n + 2, 2 * n + 2))
        jac[:n, n : 2 * n] = np.eye(n)
        jac[n : 2 * n, : 2 * n] = np.linalg.solve(m, lower)
        jac[2 * n :, : 2 * n] = jp
        return jac

    def to_deflection(self, q: ArrayLike, qd: ArrayLike) -> tuple[FloatArray, FloatArray]:
        """Absolute coordinates and rates -> deflection coordinates and rates (one state)."""
        q = np.asarray(q, float)
        qd = np.asarray(qd, float)
        obs = self.observables(q[:, None], qd[:, None], np.zeros((self.n, 1)))
        key = {
            "theta1": ("twist_out1_shaft", "twist_out1_rate"),
            "theta2": ("twist_out2_shaft", "twist_out2_rate"),
            "x": ("rod_deflection", "rod_deflection_rate"),
        }
        p, pd = q.copy(), qd.copy()
        for i, name in enumerate(self.names[1:], start=1):
            p[i] = obs[key[name][0]][0]
            pd[i] = obs[key[name][1]][0]
        return p, pd

    def to_absolute(
        self, p: FloatArray, pd: FloatArray, pdd: FloatArray
    ) -> tuple[FloatArray, FloatArray, FloatArray]:
        """Deflection coordinates (n, samples) -> absolute q, q', q'' (n, samples)."""
        values = self._deflection()["absolute"](*p, *pd, *pdd, *self.params)
        shape = np.shape(p[0])
        rows = np.array([np.broadcast_to(np.asarray(v, float), shape) for v in values])
        n = self.n
        return rows[:n], rows[n : 2 * n], rows[2 * n :]

    def linear(self, phi: float, speed: float) -> dict[str, FloatArray]:
        """Linearisation in deflection coordinates about steady rotation at one angle.

        Returns ``mass``, ``damping``, ``stiffness`` (dE/dp'', dE/dp', dE/dp), the
        ``residual`` E of the reference motion and the ``transform`` H = dq/dp.
        """
        fn = self._deflection()["linear"]
        m, d, k, res, h = fn(float(phi), float(speed), *self.params)
        return {
            "mass": np.asarray(m, float),
            "damping": np.asarray(d, float),
            "stiffness": np.asarray(k, float),
            "residual": np.asarray(res, float).ravel(),
            "transform": np.asarray(h, float),
        }

    def deflection_lagrange(self, p: ArrayLike, pd: ArrayLike, pdd: ArrayLike) -> FloatArray:
        """The Lagrange expression in deflection coordinates (the second formulation)."""
        fn = self._deflection()["lagrange"]
        out = fn(
            *np.asarray(p, float), *np.asarray(pd, float), *np.asarray(pdd, float), *self.params
        )
        return np.asarray(out, float).ravel()
