"""Numeric functions of the derived slider-crank, generated once and cached on disk.

The sympy derivation (:mod:`rotcyl.conventional.derive`, about 4 s of CPU) is turned into
numpy source with ``sympy.lambdify(..., cse=True)`` and stored as a cache entry of the
rigid model's format (:func:`rotcyl.rigid.numeric.cached_json`: checked envelope and
checksum, private folder, atomic writes), named ``slider-crank-<key>.json``; the key
hashes this package's derivation sources and the sympy and Python versions. A warm start
compiles the stored source and never imports sympy.
"""

from __future__ import annotations

import hashlib
import sys
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata, resources
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.errors import CacheEntryError
from rotcyl.rigid.numeric import cache_dir, cached_json, compile_code, entry_field, require_text

#: The model parameters, in the order of every generated function's arguments (the
#: symbols of :mod:`rotcyl.conventional.derive`; here so that a warm start needs no sympy).
PARAMETERS: tuple[str, ...] = ("R", "l", "a", "m_r", "I_r", "m_p", "I_k", "g")
#: Printed equations a cache entry holds.
TEXT: tuple[str, ...] = ("J", "dJ/dtheta", "V", "dV/dtheta", "dx/dtheta", "equation of motion")

#: The generated functions and their number of arguments besides the parameters.
FUNCTIONS: dict[str, int] = {"terms": 1, "acceleration": 4}


def derivation_key() -> str:
    """Hash of everything the cached slider-crank derivation depends on."""
    digest = hashlib.sha256()
    for module in ("derive.py", "numeric.py"):
        digest.update((resources.files("rotcyl.conventional") / module).read_bytes())
    digest.update(metadata.version("sympy").encode())
    digest.update(f"{sys.version_info.major}.{sys.version_info.minor}".encode())
    return digest.hexdigest()[:20]


def _generate() -> dict[str, object]:
    import inspect

    import sympy as sp

    from rotcyl.conventional.derive import derive_slider_crank, equation_text

    model = derive_slider_crank()
    terms = (
        model.reduced_inertia,
        model.reduced_inertia_derivative,
        model.potential,
        model.potential_derivative,
        model.piston_lever,
    )
    functions = {
        "terms": sp.lambdify((model.theta, *model.params), terms, modules="numpy", cse=True),
        "acceleration": sp.lambdify(
            (model.theta, model.omega, model.force, model.shaft_torque, *model.params),
            model.acceleration,
            modules="numpy",
            cse=True,
        ),
    }
    code = {}
    for name, fn in functions.items():
        names = sorted(n for n in fn.__code__.co_names if hasattr(np, n))
        code[name] = {
            "source": inspect.getsource(fn),
            "numpy_names": names,
            "function": fn.__name__,
        }
    return {
        "code": code,
        "text": equation_text(model, latex=False),
        "latex": equation_text(model, latex=True),
        "parameters": list(PARAMETERS),
    }


def _numpy_name(name: str) -> object:
    if not hasattr(np, name):
        raise CacheEntryError(f"uses {name!r}, which numpy does not have")
    return getattr(np, name)


def _compile(entry: object, where: str, arity: int | None = None) -> Callable[..., Any]:
    return compile_code(entry, "numpy_names", _numpy_name, "<rotcyl-slider-crank>", where, arity)


def validate(payload: dict[str, object]) -> None:
    """Check that ``payload`` is a usable slider-crank derivation.

    Raises
    ------
    CacheEntryError
        A missing field, other parameters, or code that does not compile or takes the
        wrong number of arguments.
    """
    if entry_field(payload, "parameters", list, "entry") != list(PARAMETERS):
        raise CacheEntryError("parameters differ from the slider-crank parameter list")
    require_text(payload, TEXT)
    code = entry_field(payload, "code", dict, "entry")
    for name, extra in FUNCTIONS.items():
        _compile(entry_field(code, name, dict, "code"), f"code.{name}", extra + len(PARAMETERS))


def load_derivation(refresh: bool = False) -> dict[str, object]:
    """The cached derivation (code and printed equations), derived on a miss."""
    key = derivation_key()
    path = cache_dir() / f"slider-crank-{key}.json"
    return cached_json(path, _generate, refresh, model="slider-crank", key=key, validate=validate)


@dataclass(frozen=True)
class SliderCrankParameters:
    """One slider-crank engine (SI units).

    Attributes
    ----------
    crank_radius : float
        R, half the stroke [m].
    rod_length : float
        l, crank pin to piston pin [m], > R.
    rod_com : float
        a, the rod's centre of mass from the crank pin along the rod [m].
    rod_mass : float
        m_r [kg].
    rod_inertia : float
        I_r, about the rod's centre of mass [kg m^2].
    piston_mass : float
        m_p, the reciprocating piston [kg].
    crank_inertia : float
        I_k, crank and flywheel about O [kg m^2].
    gravity : float
        g along -z (the cylinder axis is horizontal, along x) [m/s^2].
    """

    crank_radius: float
    rod_length: float
    rod_com: float
    rod_mass: float
    rod_inertia: float
    piston_mass: float
    crank_inertia: float
    gravity: float

    @property
    def rod_ratio(self) -> float:
        """lambda = R / l [-]."""
        return self.crank_radius / self.rod_length

    def vector(self) -> tuple[float, ...]:
        """The values in :data:`~rotcyl.conventional.derive.PARAMETERS` order."""
        return (
            self.crank_radius,
            self.rod_length,
            self.rod_com,
            self.rod_mass,
            self.rod_inertia,
            self.piston_mass,
            self.crank_inertia,
            self.gravity,
        )


@dataclass(frozen=True)
class SliderCrankTerms:
    """The reduced 1-DOF slider-crank at crank angles.

    Attributes
    ----------
    J, dJ : ndarray
        Reduced moment of inertia about O [kg m^2] and dJ/dtheta [kg m^2/rad].
    V, dV : ndarray
        Potential energy of gravity [J] and dV/dtheta [N m].
    lever : ndarray
        dx/dtheta, the gas force's lever [m/rad].
    """

    J: FloatArray
    dJ: FloatArray
    V: FloatArray
    dV: FloatArray
    lever: FloatArray


class SliderCrankModel:
    """The compiled slider-crank for one parameter set.

    Parameters
    ----------
    parameters : SliderCrankParameters
    derivation : dict, optional
        A loaded derivation (:func:`load_derivation`); loaded from the cache if omitted.
    """

    def __init__(
        self, parameters: SliderCrankParameters, derivation: dict[str, object] | None = None
    ) -> None:
        data = derivation if derivation is not None else load_derivation()
        code = data["code"]  # type: ignore[index]
        self._terms = _compile(code["terms"], "code.terms")  # type: ignore[index]
        self._accel = _compile(code["acceleration"], "code.acceleration")  # type: ignore[index]
        self.parameters = parameters
        self.text: dict[str, str] = data["text"]  # type: ignore[assignment]

    def terms(self, theta: ArrayLike) -> SliderCrankTerms:
        """J, J', V, V' and dx/dtheta at the crank angles ``theta`` [rad]."""
        th = np.asarray(theta, dtype=float)
        values = self._terms(th, *self.parameters.vector())
        return SliderCrankTerms(
            *(np.broadcast_to(np.asarray(v, dtype=float), th.shape).copy() for v in values)
        )

    def acceleration(
        self, theta: ArrayLike, omega: ArrayLike, force: ArrayLike = 0.0, shaft: ArrayLike = 0.0
    ) -> FloatArray:
        """Crank acceleration from the equation of motion [rad/s^2].

        Parameters
        ----------
        theta, omega : array_like
            Crank angle [rad] and speed [rad/s].
        force : array_like
            Gas force on the piston along +x [N].
        shaft : array_like
            Torque on the crank from its shaft [N m].
        """
        arrays = np.broadcast_arrays(*(np.asarray(v, float) for v in (theta, omega, force, shaft)))
        out = self._accel(*arrays, *self.parameters.vector())
        return np.broadcast_to(np.asarray(out, float), arrays[0].shape).copy()

    def shaft_torque(
        self, theta: ArrayLike, omega: ArrayLike, alpha: ArrayLike, force: ArrayLike
    ) -> FloatArray:
        """Inverse dynamics: the torque on the crank from its shaft for the motion [N m].

        T_s = J theta'' + 1/2 J' theta'^2 + V' - F dx/dtheta.
        """
        om, al, f = (np.asarray(v, float) for v in (omega, alpha, force))
        tm = self.terms(theta)
        return tm.J * al + 0.5 * tm.dJ * om**2 + tm.dV - f * tm.lever
