"""Numeric functions of the derived rigid model, generated once and cached on disk.

The derivation (``rigid/derive.py``) is turned into plain numpy source code with
``sympy.lambdify(..., cse=True)``. That source, with the printed equations, is stored
in a JSON file whose name carries a hash of the derivation's source code, the package
version and the sympy version. A warm start reads the JSON and compiles the source;
it never imports sympy.

Cache folder: ``$ROTCYL_CACHE_DIR``, else ``$XDG_CACHE_HOME/rotcyl``, else
``~/.cache/rotcyl``. An entry is one JSON object: the payload (``code``, ``text``, ...)
and the fields of :data:`ENVELOPE`, the layout version :data:`CACHE_FORMAT`, the model
(``rigid``, ``elastic-<variant>``, ...) and derivation key it was made for, and the sha256
of the canonical JSON of the payload (the entry without those four fields). An entry is
validated when read (envelope, checksum, the fields its consumer needs, its code compiles
and defines the functions); a damaged one is rebuilt with one warning line on stderr and
rewritten atomically.

The cached source is executed, so whoever can write the cache folder runs code as the
user. The folder is created with mode 0700; a folder owned by another user (root
excepted) or writable by its group or by others is refused with a
:class:`~rotcyl.errors.ConfigError`, as ssh refuses such key folders.

Longer than 400 lines: the rigid derivation's cache entry format, its validation and the
compiled model are one contract; splitting them would scatter the checks of one file format
(the elastic model reuses the same entry checks from here).
"""

from __future__ import annotations

import copy
import functools
import hashlib
import json
import os
import shlex
import stat
import sys
import tempfile
import types
from collections.abc import Callable
from dataclasses import dataclass
from importlib import metadata, resources
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import SYMBOL_TABLE, EngineConfig, parameter_vector
from rotcyl.errors import CacheEntryError, ConfigError

#: Names of the generated functions and their outputs.
TERMS = ("J", "dJ", "V", "dV", "c", "Q")

#: Layout version of a cache entry; an entry of another version is rebuilt.
CACHE_FORMAT = 2

#: Fields a cache entry holds besides its payload (the checksum covers the rest).
ENVELOPE = ("format", "model", "key", "checksum")

#: Printed equations the consumers of a rigid derivation show (``rotcyl derive``, report).
RIGID_TEXT = ("T", "V", "D", "Q", "J", "dJ/dphi", "dV/dphi", "c", "equation of motion")


def cache_dir() -> Path:
    """Folder of the derivation cache (see module docstring)."""
    env = os.environ.get("ROTCYL_CACHE_DIR")
    if env:
        return Path(env)
    base = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(base) / "rotcyl"


@functools.lru_cache(maxsize=1)
def derivation_key() -> str:
    """Hash of everything the cached derivation depends on.

    Memoised per process (every run builds models, a map point each): the hashed files are
    this package's own sources, which a running process has already imported, and sympy's
    version and Python's do not change under it either.
    """
    digest = hashlib.sha256()
    for package, module in (
        ("rotcyl.rigid", "derive.py"),
        ("rotcyl.rigid", "numeric.py"),
        ("rotcyl.config", "parameters.py"),  # SYMBOL_TABLE: the order of the parameters
    ):
        digest.update((resources.files(package) / module).read_bytes())
    digest.update(metadata.version("sympy").encode())
    digest.update(f"{sys.version_info.major}.{sys.version_info.minor}".encode())
    return digest.hexdigest()[:20]


# ---------------------------------------------------------------------- the cache itself


def payload_checksum(payload: object) -> str:
    """sha256 (hex) of the canonical JSON of ``payload`` (sorted keys, no spaces, ASCII)."""
    text = json.dumps(payload, sort_keys=True, separators=(",", ":"), ensure_ascii=True)
    return hashlib.sha256(text.encode("ascii")).hexdigest()


def _json_type(value: object) -> str:
    """The JSON name of a parsed value's type (for messages)."""
    if value is None:
        return "null"
    for kind, name in (
        (bool, "boolean"),
        (dict, "object"),
        (list, "array"),
        (str, "string"),
        ((int, float), "number"),
    ):
        if isinstance(value, kind):
            return name
    return type(value).__name__


def _clip(text: str, limit: int = 60) -> str:
    """``text`` on one line, at most ``limit`` characters (for messages)."""
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def _short(value: object) -> str:
    return _clip(repr(value), 40)


def entry_field(mapping: object, name: str, kind: type | tuple[type, ...], where: str) -> Any:
    """``mapping[name]`` checked to be a ``kind``; :class:`CacheEntryError` otherwise.

    Parameters
    ----------
    mapping : object
        A parsed JSON object (anything else is a defect).
    name : str
        Field wanted.
    kind : type or tuple of type
        Python type(s) the field must have (``dict``, ``list``, ``str``).
    where : str
        Dotted location of ``mapping`` in the payload, for the message.
    """
    if not isinstance(mapping, dict):
        raise CacheEntryError(f"{where} is a JSON {_json_type(mapping)}, not an object")
    if name not in mapping:
        raise CacheEntryError(f"{where} has no field {name!r}")
    value = mapping[name]
    if not isinstance(value, kind):
        raise CacheEntryError(f"{where}.{name} is a JSON {_json_type(value)}")
    return value


def require_text(payload: dict[str, object], keys: tuple[str, ...]) -> None:
    """Check that ``payload`` has ``text`` and ``latex`` objects of strings with ``keys``."""
    for field in ("text", "latex"):
        shown = entry_field(payload, field, dict, "entry")
        for key in keys:
            entry_field(shown, key, str, field)


def compile_code(
    entry: object,
    names_field: str,
    bind: Callable[[str], object | None],
    filename: str,
    where: str,
    arity: int | None = None,
) -> Callable[..., Any]:
    """Compile one generated function of a cache entry.

    Parameters
    ----------
    entry : object
        ``{"source": str, names_field: [str, ...], "function": str}``.
    names_field : str
        Field listing the global names the source uses.
    bind : callable
        Value of one global name in the function's namespace, or None to leave it out.
    filename : str
        File name shown in tracebacks of the generated code.
    where : str
        Location of ``entry`` in the payload, for messages.
    arity : int, optional
        Number of positional arguments the function must take.

    Returns
    -------
    callable
        The generated function.

    Raises
    ------
    CacheEntryError
        If a field is missing or of the wrong type, the source does not compile or run,
        or it does not define the named function with ``arity`` arguments.
    """
    source = entry_field(entry, "source", str, where)
    names = entry_field(entry, names_field, list, where)
    function = entry_field(entry, "function", str, where)
    namespace: dict[str, object] = {}
    for name in names:
        if not isinstance(name, str):
            raise CacheEntryError(f"{where}.{names_field} holds a JSON {_json_type(name)}")
        value = bind(name)
        if value is not None:
            namespace[name] = value
    try:
        exec(_code_object(source, filename), namespace)  # noqa: S102
    except Exception as exc:  # any defect of the cached source is a damaged entry
        raise CacheEntryError(
            f"{where} does not compile ({type(exc).__name__}: {_clip(str(exc))})"
        ) from exc
    fn = namespace.get(function)
    code = getattr(fn, "__code__", None)
    if not callable(fn) or not isinstance(code, types.CodeType):
        raise CacheEntryError(f"{where} does not define {function}()")
    if arity is not None and code.co_argcount != arity:
        raise CacheEntryError(
            f"{where}: {function}() takes {code.co_argcount} arguments, not {arity}"
        )
    return fn  # type: ignore[return-value]


@functools.lru_cache(maxsize=64)
def _code_object(source: str, filename: str) -> types.CodeType:
    """``compile(source, filename, "exec")``, memoised per process: a code object is
    immutable and a function of its text, and every run compiles the same few sources
    (the model's terms, acceleration and unbalance: ~0.5 ms each). A source that does not
    compile raises each time (an exception is not memoised)."""
    return compile(source, filename, "exec")


def _prepare_folder(folder: Path) -> bool:
    """Create the cache folder (mode 0700) if missing and refuse an unsafe one.

    Returns
    -------
    bool
        False if the folder cannot be created (the derivation then runs uncached).

    Raises
    ------
    ConfigError
        If the folder is not a folder, is owned by another user (root excepted) or is
        writable by its group or by others.
    """
    try:
        folder.mkdir(mode=0o700, parents=True)
    except FileExistsError:
        pass
    except OSError:
        return False  # e.g. a read-only home: costs speed, not correctness
    else:
        try:
            os.chmod(folder, 0o700)  # whatever the umask
        except OSError:
            pass
    try:
        st = os.stat(folder)
    except OSError:
        return False
    fix = "set ROTCYL_CACHE_DIR to a private folder of your own"
    if not stat.S_ISDIR(st.st_mode):
        raise ConfigError(f"derivation cache folder {folder} is not a folder; remove it or {fix}")
    if not hasattr(os, "getuid"):  # no POSIX owners and modes (Windows)
        return True
    uid = os.getuid()
    if st.st_uid not in (uid, 0):
        raise ConfigError(
            f"derivation cache folder {folder} is owned by uid {st.st_uid}, not by you "
            f"(uid {uid}), and its entries are executed as code; {fix}"
        )
    if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        group, others = bool(st.st_mode & stat.S_IWGRP), bool(st.st_mode & stat.S_IWOTH)
        who = "its group and by others" if group and others else "its group" if group else "others"
        raise ConfigError(
            f"derivation cache folder {folder} is writable by {who} "
            f"(mode {stat.S_IMODE(st.st_mode):04o}) and its entries are executed as code; "
            f"run 'chmod 700 {shlex.quote(str(folder))}' or {fix}"
        )
    return True


def _read_entry(
    path: Path, model: str, key: str, validate: Callable[[dict[str, object]], None]
) -> dict[str, object]:
    """The validated payload of the cache entry at ``path``.

    Raises
    ------
    FileNotFoundError
        If there is no entry (a plain miss).
    OSError
        If it cannot be read.
    CacheEntryError
        If it is damaged: not private, not UTF-8 JSON, a wrong envelope, made for another
        model or key, a wrong checksum, or a payload its consumer cannot use.
    """
    with open(path, "rb") as fh:
        st = os.fstat(fh.fileno())
        raw = fh.read()
    if hasattr(os, "getuid"):
        if st.st_uid not in (os.getuid(), 0):
            raise CacheEntryError(f"owned by uid {st.st_uid}")
        if st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            raise CacheEntryError(
                f"writable by its group or others, mode {stat.S_IMODE(st.st_mode):04o}"
            )
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise CacheEntryError(f"not UTF-8 at byte {exc.start}") from exc
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise CacheEntryError(f"not JSON: {exc.msg} at character {exc.pos}") from exc
    except (ValueError, RecursionError) as exc:  # e.g. an integer too long to convert
        raise CacheEntryError(f"not JSON: {type(exc).__name__}") from exc
    if not isinstance(doc, dict):
        raise CacheEntryError(f"a JSON {_json_type(doc)}, not an entry object")
    missing = [name for name in ENVELOPE if name not in doc]
    if missing:
        raise CacheEntryError(f"no field {', '.join(missing)}")
    if doc["format"] != CACHE_FORMAT:
        raise CacheEntryError(f"format {_short(doc['format'])}, expected {CACHE_FORMAT}")
    if doc["model"] != model:
        raise CacheEntryError(f"made for model {_short(doc['model'])}, not {model!r}")
    if doc["key"] != key:
        raise CacheEntryError(f"made for key {_short(doc['key'])}, not {key!r}")
    payload = {name: value for name, value in doc.items() if name not in ENVELOPE}
    if doc["checksum"] != payload_checksum(payload):
        raise CacheEntryError("checksum mismatch")
    validate(payload)
    return payload


def _write_atomic(path: Path, text: str) -> None:
    """Write ``text`` to ``path`` atomically: a private temp file in the same folder, then
    ``os.replace`` (readers see the old entry or the new one, never a partial file)."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write(text)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def cached_json(
    path: Path,
    generate: Callable[[], dict[str, object]],
    refresh: bool = False,
    *,
    model: str,
    key: str,
    validate: Callable[[dict[str, object]], None],
) -> dict[str, object]:
    """The payload of the cache entry at ``path``, or ``generate()`` written there.

    Parameters
    ----------
    path : Path
        Entry file; its folder is created (mode 0700) and checked first.
    generate : callable
        Builds the payload on a miss (a JSON-serialisable dict).
    refresh : bool
        Rebuild even if a valid entry exists.
    model : str
        Model (and variant) the entry is for, e.g. ``"rigid"`` or ``"elastic-rod"``.
    key : str
        Derivation key the entry is for.
    validate : callable
        Raises :class:`CacheEntryError` if a payload is unusable (missing fields, code
        that does not compile, ...).

    Returns
    -------
    dict
        The validated payload.

    Raises
    ------
    ConfigError
        If the cache folder is unsafe (see :func:`_prepare_folder`).
    RuntimeError
        If a freshly generated payload does not validate.

    Notes
    -----
    A damaged entry is rebuilt with one warning line on stderr. A cache folder that
    cannot be created or written costs speed, not correctness.
    """
    usable = _prepare_folder(path.parent)
    if usable and not refresh:
        why = ""
        try:
            return _read_entry(path, model, key, validate)
        except FileNotFoundError:
            pass  # a plain miss
        except CacheEntryError as exc:
            why = str(exc)
        except OSError as exc:
            why = f"cannot be read: {exc.strerror or exc}"
        if why:
            print(
                f"rotcyl: warning: derivation cache entry {path} is damaged ({why}); rebuilding",
                file=sys.stderr,
            )
    from rotcyl.rigid.cache_lock import cache_lock

    with cache_lock(path.name):  # one process derives; another waits and reads it
        if usable and not refresh:
            try:
                return _read_entry(path, model, key, validate)
            except (OSError, CacheEntryError):
                pass  # still missing (or damaged, said above): derive it here
        return _generate_entry(path, generate, usable, model=model, key=key, validate=validate)


def _generate_entry(
    path: Path,
    generate: Callable[[], dict[str, object]],
    usable: bool,
    *,
    model: str,
    key: str,
    validate: Callable[[dict[str, object]], None],
) -> dict[str, object]:
    """The rest of :func:`cached_json` on a miss: derive, validate and write the entry."""
    payload = generate()
    try:
        clash = [name for name in ENVELOPE if name in payload]
        if clash:
            raise CacheEntryError(f"it has the reserved field {', '.join(clash)}")
        validate(payload)
    except CacheEntryError as exc:
        raise RuntimeError(f"freshly derived {model} cache entry is broken ({exc})") from exc
    if usable:
        entry = {
            "format": CACHE_FORMAT,
            "model": model,
            "key": key,
            "checksum": payload_checksum(payload),
            **payload,
        }
        try:
            _write_atomic(path, json.dumps(entry))
        except OSError:
            pass  # a read-only cache folder: the next run derives again
    return payload


# ---------------------------------------------------------------------- the rigid model


def _generate() -> dict[str, object]:
    """Run the sympy derivation and turn it into cacheable source code and text."""
    import inspect

    import sympy as sp

    from rotcyl.rigid.derive import derive_rigid, equation_text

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
        "unbalance": sp.lambdify(
            (
                model.phi,
                model.params[0],
                model.crank_unbalance,
                model.block_unbalance,
                _gravity_symbol(model),
            ),
            (
                model.unbalance_potential,
                model.unbalance_potential_derivative,
                sp.diff(model.unbalance_potential_derivative, model.phi),
            ),
            modules="numpy",
            cse=True,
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


def _gravity_symbol(model: Any) -> Any:
    """The symbol of ``environment.gravity`` among the model parameters."""
    names = [row[0] for row in SYMBOL_TABLE]
    return model.params[names.index("g")]


def _compile(entry: object, where: str = "code", arity: int | None = None) -> Callable[..., Any]:
    """One generated function of a rigid derivation (see :func:`compile_code`)."""
    return compile_code(entry, "numpy_names", _numpy_name, "<rotcyl-derived>", where, arity)


def _numpy_name(name: str) -> object:
    if not hasattr(np, name):
        raise CacheEntryError(f"uses {name!r}, which numpy does not have")
    return getattr(np, name)


def validate_rigid(payload: dict[str, object]) -> None:
    """Check that ``payload`` is a usable rigid derivation.

    Raises
    ------
    CacheEntryError
        If a field its consumers need is missing or of the wrong type, the parameter list
        differs from :data:`~rotcyl.config.parameters.SYMBOL_TABLE`, or the code of ``terms``
        (phi, parameters), ``acceleration`` (phi, omega, parameters) or ``unbalance``
        (phi, r, U, U_b, g) does not compile.
    """
    names = [row[0] for row in SYMBOL_TABLE]
    if entry_field(payload, "parameters", list, "entry") != names:
        raise CacheEntryError("parameters differ from the parameter table")
    require_text(payload, RIGID_TEXT)
    code = entry_field(payload, "code", dict, "entry")
    for name, arity in (
        ("terms", 1 + len(names)),
        ("acceleration", 2 + len(names)),
        ("unbalance", 5),
    ):
        _compile(entry_field(code, name, dict, "code"), f"code.{name}", arity)


def load_derivation(refresh: bool = False) -> dict[str, object]:
    """The cached derivation (code and printed equations), deriving it on a miss."""
    key = derivation_key()
    path = cache_dir() / f"rigid-{key}.json"
    return cached_json(path, _generate, refresh, model="rigid", key=key, validate=validate_rigid)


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


def unbalance_function(
    config: EngineConfig, derivation: dict[str, object] | None = None
) -> tuple[Callable[..., Any], tuple[float, ...]] | None:
    """The gravity of the counterweights, V_U(phi), V_U' and V_U'' [J, N m, N m/rad].

    Parameters
    ----------
    config : EngineConfig
        ``mass.crank_unbalance``, ``mass.block_unbalance``, r and g.
    derivation : dict, optional
        A loaded rigid derivation (:func:`load_derivation`); loaded if omitted.

    Returns
    -------
    tuple or None
        ``(fn, args)`` with ``fn(phi, *args) -> (V_U, V_U', V_U'')``; None when both
        unbalances are zero (nothing to add).
    """
    crank, block = float(config.mass.crank_unbalance), float(config.mass.block_unbalance)
    if crank == 0.0 and block == 0.0:
        return None
    data = derivation if derivation is not None else load_derivation()
    code = data["code"]  # type: ignore[index]
    return (
        _compile(code["unbalance"]),  # type: ignore[index]
        (config.geometry.crank_radius, crank, block, config.environment.gravity),
    )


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
        # the crank's static moment about E and the block's about O (mass.crank_unbalance,
        # mass.block_unbalance) add their gravity V_U to V; with both 0 nothing is
        # evaluated, so such runs are those of the plain derivation
        self._unbalance = unbalance_function(config, data)
        self._data = data
        self._unbalance_many: Callable[..., Any] | None = None

    def _with_unbalance(self, phi: Any, v: Any, dv: Any) -> tuple[Any, Any]:
        """V and V' with the unbalances' gravity V_U, V_U' added (when one is not 0)."""
        if self._unbalance is None:
            return v, dv
        fn, args = self._unbalance
        v_u, dv_u, _ = fn(phi, *args)
        return v + v_u, dv + dv_u

    def terms(self, phi: ArrayLike) -> RigidTerms:
        """J, J', V, V', c and Q at the block angles ``phi`` [rad]."""
        phi = np.asarray(phi, dtype=float)
        j, dj, v, dv, c, q = self._terms(phi, *self.params)
        v, dv = self._with_unbalance(phi, v, dv)
        return RigidTerms(
            *(
                np.broadcast_to(np.asarray(x, dtype=float), phi.shape).copy()
                for x in (j, dj, v, dv, c, q)
            )
        )

    def bound_to(self, config: EngineConfig) -> RigidModel:
        """This model's compiled functions with the parameters of ``config`` (no recompiling)."""
        other = copy.copy(self)
        other.params = parameter_vector(config)
        other._unbalance = unbalance_function(config, self._data)
        return other

    def terms_with(
        self, phi: FloatArray, params: FloatArray, unbalance: FloatArray | None = None
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """J, J', V, V', c and Q of many designs at once.

        Parameters
        ----------
        phi : ndarray
            Block angle of each design [rad], shape (n,).
        params : ndarray
            Parameter vectors in :data:`~rotcyl.config.parameters.SYMBOL_TABLE` order, shape (P, n).
        unbalance : ndarray, optional
            Rows r [m], mass.crank_unbalance, mass.block_unbalance [kg m] and g [m/s^2] of
            each design, shape (4, n): their gravity is added to V and V' (as in
            :meth:`terms`); None when every design has both unbalances 0.

        Returns
        -------
        tuple of ndarray
            Each of shape (n,), in the units of :class:`RigidTerms`.
        """
        j, dj, v, dv, c, q = (
            np.broadcast_to(np.asarray(x, dtype=float), phi.shape) for x in self._terms(phi, *params)
        )
        if unbalance is not None:
            if self._unbalance_many is None:  # compiled once, on the first call that needs it
                self._unbalance_many = _compile(self._data["code"]["unbalance"])  # type: ignore[index]
            v_u, dv_u, _ = self._unbalance_many(phi, *unbalance)
            v, dv = v + v_u, dv + dv_u
        return j, dj, v, dv, c, q

    def terms_at(self, phi: float) -> tuple[float, float, float, float, float, float]:
        """J, J', V, V', c and Q at one block angle ``phi`` [rad], as floats.

        The scalar path of :meth:`terms` for right-hand sides called once per step:
        the same compiled function, without broadcasting and copying six arrays.
        """
        j, dj, v, dv, c, q = self._terms(float(phi), *self.params)
        v, dv = self._with_unbalance(float(phi), v, dv)
        return float(j), float(dj), float(v), float(dv), float(c), float(q)

    def acceleration(self, phi: ArrayLike, omega: ArrayLike) -> FloatArray:
        """Block angular acceleration from the equation of motion [rad/s^2]."""
        phi, omega = np.broadcast_arrays(np.asarray(phi, float), np.asarray(omega, float))
        alpha = np.broadcast_to(
            np.asarray(self._accel(phi, omega, *self.params), float), phi.shape
        ).copy()
        if self._unbalance is not None:
            fn, args = self._unbalance
            j = np.broadcast_to(np.asarray(self._terms(phi, *self.params)[0], float), phi.shape)
            alpha = alpha - np.asarray(fn(phi, *args)[1], float) / j
        return alpha

    def rhs(self, t: float, y: FloatArray) -> list[float]:
        """Right-hand side of the state [phi, omega, E_diss, W_ext] for ``solve_ivp``.

        The energy integrals ride along: dE_diss/dt = c omega^2, dW_ext/dt = Q omega.
        """
        phi, omega = y[0], y[1]
        j, dj, _v, dv, c, q = self._terms(phi, *self.params)
        if self._unbalance is not None:
            dv = dv + self._unbalance[0](phi, *self._unbalance[1])[1]
        alpha = (q - 0.5 * dj * omega * omega - dv - c * omega) / j
        return [omega, alpha, c * omega * omega, q * omega]
