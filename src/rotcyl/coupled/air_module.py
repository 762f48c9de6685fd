"""The compiled air kernel joined with the rigid derivation's terms in one generated module.

The air kernel (:mod:`rotcyl.coupled.compiled_air`) needs the rigid mechanism's J, J', V,
V', c and Q at the block angle in every right-hand-side call. Fetching them from Python
(:func:`rotcyl.rigid.compiled_terms.compiled_terms`) costs more than the kernel itself, so
this module writes one module per rigid derivation (and air kernel), beside the derivation cache (as
:func:`rotcyl.rigid.compiled_solve.load_module` does for the rigid stepper), holding

* the derived terms' source (:func:`rotcyl.rigid.compiled_terms.module_text`),
* entry points that evaluate those terms inside compiled code and call the air kernel's
  :func:`~rotcyl.coupled.compiled_air.scaled_rhs`, ``aux_at``, ``scaled_jac`` and
  ``diagnostics_table`` (see :data:`ENTRY_SOURCE`),

* the compiled BDF stepper (:mod:`rotcyl.coupled.implicit_bdf`, its source) and the three
  hooks it calls, on the air kernel (:data:`STEPPER_HOOKS`): the whole step loop of a run
  in machine code (:mod:`rotcyl.coupled.bdf_solve` drives it),

all compiled by numba with ``cache=True``, so a new process loads machine code instead of
compiling.

Stale machine code: numba's cache checks only the source file of a cached function (its
modification time and size), not the files of the functions it calls. The derivation's
source is in the generated file, and so are the stepper's source and the sha256 of
``compiled_air.py`` and ``implicit_bdf.py`` (a comment line, :func:`kernel_digest`): a
changed derivation, air kernel or stepper gives a different text, the file is rewritten
and numba compiles again
(``tests/coupled/test_compiled_air.py``).
"""

from __future__ import annotations

import functools
import hashlib
import inspect
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

from rotcyl.coupled import implicit_bdf
from rotcyl.rigid.compiled_solve import load_module, njit_lines
from rotcyl.rigid.compiled_terms import module_text
from rotcyl.rigid.numeric import derivation_key

#: The entry points, in the air kernel's argument order with ``p``, ``u`` (parameter and
#: unbalance vectors of :mod:`rotcyl.rigid.compiled_terms`) before its packed arrays.
ENTRY_SOURCE = '''
import numpy as np
from rotcyl.coupled.compiled_air import aux_at as _aux_at
from rotcyl.coupled.compiled_air import diagnostics_table as _diagnostics_table
from rotcyl.coupled.compiled_air import scaled_jac as _scaled_jac
from rotcyl.coupled.compiled_air import scaled_rhs as _scaled_rhs
from rotcyl.coupled.compiled_air import tank_pressure as _tank_pressure


@numba.njit(cache=True)
def rig(phi, p, u):
    """J, J', V, V', c, Q at the block angle phi [rad], as an array."""
    out = np.empty(6)
    out[0], out[1], out[2], out[3], out[4], out[5] = terms(phi, p, u)
    return out


@numba.njit(cache=True)
def rhs(z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """dz/dt of the scaled state z."""
    r = rig(z[0] * scale[0], p, u)
    return _scaled_rhs(z, scale, mode, r, fp, ip, elem, enodes, gapf, gapi, gp)


@numba.njit(cache=True)
def unpack(fb, ib):
    """The kernel's arguments from the two flat buffers of rhs_t and jac_t, as views
    (rotcyl.coupled.air_module.flat_arguments lays them out)."""
    scale = fb[ib[1]:ib[2]]
    p = fb[ib[2]:ib[3]]
    u = fb[ib[3]:ib[4]]
    fp = fb[ib[4]:ib[5]]
    elem = fb[ib[5]:ib[6]].reshape((ib[9], ib[10]))
    gapf = fb[ib[6]:ib[7]].reshape((ib[11], ib[12]))
    gp = fb[ib[7]:ib[8]]
    dynamic = ib[ib[13]:ib[14]]
    ip = ib[ib[14]:ib[15]]
    enodes = ib[ib[15]:ib[16]].reshape((ib[18], ib[19]))
    gapi = ib[ib[16]:ib[17]].reshape((ib[20], ib[21]))
    return scale, ib[0], dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp


@numba.njit(cache=True)
def rhs_t(t, z, fb, ib):
    """rhs with the time first and its arguments in two flat buffers (odeint's call: a
    Python call unboxes each array argument, so two cost less than twelve)."""
    scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp = unpack(fb, ib)
    return rhs(z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp)


@numba.njit(cache=True)
def aux(z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """Net torque at rest [N m] and tank pressure [Pa] at the scaled state z."""
    r = rig(z[0] * scale[0], p, u)
    return _aux_at(z, scale, mode, r, fp, ip, elem, enodes, gapf, gapi, gp)


@numba.njit(cache=True)
def jac(z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """Forward-difference Jacobian over the dynamic columns (the numpy path's steps)."""
    step = 1.5e-8 * max(abs(z[0]), 1e-6)
    r = rig(z[0] * scale[0], p, u)
    r_phi = rig((z[0] + step) * scale[0], p, u)
    return _scaled_jac(z, scale, mode, r, r_phi, dynamic, fp, ip, elem, enodes, gapf, gapi, gp)


@numba.njit(cache=True)
def jac_t(t, z, fb, ib):
    """jac with the time first and the flat buffers of rhs_t (odeint's call)."""
    scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp = unpack(fb, ib)
    return jac(z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp)


@numba.njit(cache=True)
def diagnostics(ys, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """The diagnostics table at many unscaled states ys, shape (samples, n_states)."""
    n = ys.shape[0]
    rigs = np.empty((n, 6))
    for k in range(n):
        rigs[k] = rig(ys[k, 0], p, u)
    return _diagnostics_table(ys, mode, rigs, fp, ip, elem, enodes, gapf, gapi, gp)
'''

#: Numbers before the arrays in the integer buffer of :func:`flat_arguments` [-].
FLAT_HEADER = 22

#: The stepper's hooks (:mod:`rotcyl.coupled.implicit_bdf`) on the air kernel, after the
#: stepper's source (they replace its placeholders). ``args`` is the tuple ``(scale, mode,
#: dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp, y, dy, diag,
#: last_aux, last_z, memo)``: ``codes`` the events (:data:`EVENT_CODES`), ``limits`` the release
#: threshold [N m], the minimum tank pressure [Pa] and the highest condensing temperature
#: of the air [K]; then the right-hand side's scratch (unscaled state and rate, the
#: diagnostics), what it leaves for the gas-range check (the event quantities and the
#: scaled state of its latest call) and the regulator flash's start (``memo``, see
#: :func:`rotcyl.coupled.compiled_air.gas_temperature_ph`).
STEPPER_HOOKS = '''
import math

from rotcyl.coupled.compiled_air import engine_rhs as _engine_rhs

#: Relative distance [-] within which the state of the latest right-hand side stands for
#: the state of an event check, and the margin [-] by which its coldest air must then be
#: warmer than the condensing limit (the two are 1e-6 apart: far beyond the sensitivity
#: of any temperature of the air to the state).
NEAR_STATE = 1e-6
GAS_MARGIN = 1e-3


@numba.njit(cache=True)
def ode_rhs(t, z, args, out):
    \"\"\"dz/dt of the scaled state z into out; its state and event quantities kept in args.\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    y, dy, diag, last_aux, last_z, memo = args[14:]
    r = rig(z[0] * scale[0], p, u)
    for i in range(z.size):
        y[i] = z[i] * scale[i]
    # few allocations; each regulator flash starts from the last (memo)
    _engine_rhs(y, mode, r, fp, ip, elem, enodes, gapf, gapi, gp, dy, last_aux, diag, memo)
    for i in range(z.size):
        out[i] = dy[i] / scale[i]
        last_z[i] = z[i]


@numba.njit(cache=True)
def ode_jac(t, z, args, out):
    \"\"\"The forward-difference Jacobian of ode_rhs into out.\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    j = jac(z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp)
    for i in range(out.shape[0]):
        for k in range(out.shape[1]):
            out[i, k] = j[i, k]


@numba.njit(cache=True)
def _near_last(z, dynamic, last_z):
    \"\"\"Whether the latest right-hand side's state is within NEAR_STATE of z.\"\"\"
    for j in dynamic:
        if not abs(last_z[j] - z[j]) <= NEAR_STATE * max(abs(z[j]), 1.0):
            return False
    return True


@numba.njit(cache=True)
def ode_events(t, z, args, g):
    \"\"\"The events at z into g: 0 stall (the block speed), 1 release (net torque at rest
    above the threshold, held), 2 depleted (tank pressure above its minimum), 3 gas range
    (1 where all air is warmer than the condensing limit at p > 0, else NaN: CoolProp's
    phase test, in Python). The gas range reads the latest right-hand side where its state
    is near z (the stepper's last Newton iterate) and its air warmer by GAS_MARGIN.\"\"\"
    scale, mode, dynamic, codes, limits, p, u, fp, ip, elem, enodes, gapf, gapi, gp = args[:14]
    last_aux, last_z = args[17], args[18]
    for k in range(codes.size):
        code = codes[k]
        if code == 0:
            g[k] = z[1] * scale[1]
        elif code == 1:
            g[k] = aux(z, scale, 1, p, u, fp, ip, elem, enodes, gapf, gapi, gp)[0] - limits[0]
        elif code == 2:
            # the latest right-hand side's tank pressure where its sign is certain (only
            # the sign counts between steps), else the pressure at z
            near = _near_last(z, dynamic, last_z)
            if near and abs(last_aux[1] - limits[1]) > GAS_MARGIN * limits[1]:
                g[k] = last_aux[1] - limits[1]
            else:
                g[k] = _tank_pressure(z, scale, fp, ip, gp) - limits[1]
        else:
            if (
                _near_last(z, dynamic, last_z)
                and last_aux[2] > limits[2] * (1.0 + GAS_MARGIN)
                and last_aux[3] > 0.0
            ):
                g[k] = 1.0
                continue
            a = aux(z, scale, mode, p, u, fp, ip, elem, enodes, gapf, gapi, gp)
            g[k] = 1.0 if (a[2] > limits[2] and a[3] > 0.0) else math.nan
'''

#: The events the stepper's hooks know, by name: their codes in ``args`` and directions.
EVENT_CODES = {"stall": 0, "release": 1, "depleted": 2, "gas_range": 3}
EVENT_DIRECTIONS = {"stall": -1.0, "release": 1.0, "depleted": -1.0, "gas_range": -1.0}


@functools.lru_cache(maxsize=1)
def kernel_digest() -> str:
    """sha256 (hex) of the air kernel's and the stepper's source files.

    :mod:`rotcyl.coupled.compiled_air`, then :mod:`rotcyl.coupled.implicit_bdf`. Memoised
    per process: a running process has imported (and compiled) those files once, so a
    later edit of them does not change the kernel this process runs.
    """
    from rotcyl.coupled import compiled_air

    digest = hashlib.sha256(Path(compiled_air.__file__).read_bytes())
    digest.update(Path(implicit_bdf.__file__).read_bytes())
    return digest.hexdigest()


@functools.lru_cache(maxsize=1)
def module_digest() -> str:
    """sha256 (hex) of :func:`kernel_digest` with this module's entry points and hooks
    (:data:`ENTRY_SOURCE`, :data:`STEPPER_HOOKS`): the generated file's name."""
    text = "\n".join([kernel_digest(), ENTRY_SOURCE, STEPPER_HOOKS])
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


@functools.lru_cache(maxsize=1)
def stepper_source() -> str:
    """The text of :mod:`rotcyl.coupled.implicit_bdf`, memoised per process as
    :func:`kernel_digest` (an operating map builds an engine, and reads it, per point)."""
    return inspect.getsource(implicit_bdf)


def air_module_text(
    derivation: dict[str, object], digest: str | None = None, hooks: str = STEPPER_HOOKS
) -> str:
    """The source of the generated air module for ``derivation``.

    Parameters
    ----------
    derivation : dict
        A loaded rigid derivation (:func:`rotcyl.rigid.numeric.load_derivation`).
    digest : str, optional
        The air kernel's digest written into the text (default :func:`kernel_digest`).
    hooks : str
        The stepper's hooks (default :data:`STEPPER_HOOKS`, on the air kernel; a system's
        module has its own, :data:`rotcyl.coupled.system_engine.STEPPER_HOOKS`).
    """
    digest = kernel_digest() if digest is None else digest
    return "\n".join(
        [
            module_text(derivation),
            f"# rotcyl.coupled.compiled_air + implicit_bdf sha256: {digest}",
            ENTRY_SOURCE,
            stepper_source(),
            hooks,
            njit_lines(implicit_bdf.KERNEL),
            "",
        ]
    )


def air_module(derivation: dict[str, object], key: str | None = None) -> ModuleType:
    """Write (when its text differs) and import the generated air module of ``derivation``.

    Parameters
    ----------
    derivation : dict
        A loaded rigid derivation.
    key : str, optional
        Its key in the file name (default :func:`rotcyl.rigid.numeric.derivation_key`).

    Returns
    -------
    module
        With ``rig``, ``rhs``, ``aux``, ``jac``, ``diagnostics`` (see :data:`ENTRY_SOURCE`),
        the stepper's functions (:data:`rotcyl.coupled.implicit_bdf.KERNEL`) and hooks
        (:data:`STEPPER_HOOKS`), compiled on their first call (or loaded from numba's
        cache).
    """
    key = derivation_key() if key is None else key
    # the kernel's digest in the name too: checkouts with different kernels (or entry
    # points) sharing one cache folder keep one file each instead of rewriting (and
    # recompiling) each other's
    module, _ = load_module(f"air_{key}_{module_digest()[:12]}_jit.py", air_module_text(derivation))
    return module


def flat_arguments(
    mode: int, dynamic: np.ndarray, scale: np.ndarray, p: np.ndarray, u: np.ndarray,
    packed: tuple[Any, ...],
) -> tuple[np.ndarray, np.ndarray]:
    """The arguments of the generated ``rhs_t`` and ``jac_t`` in two flat buffers.

    A Python call of a compiled function unboxes each array argument (about half a
    microsecond each), and LSODA calls the right-hand side from Python thousands of times
    a revolution: the twelve arguments of the kernel travel as one float and one integer
    buffer, which the generated ``unpack`` (:data:`ENTRY_SOURCE`) slices back into the
    same arrays (views, the same values: the same right-hand side to the bit).

    Parameters
    ----------
    mode : int
        0 free, 1 held, 2 prescribed.
    dynamic : ndarray
        The Jacobian's non-zero columns.
    scale, p, u : ndarray
        The state scales and the rigid parameter and unbalance vectors.
    packed : tuple
        ``fp, ip, elem, enodes, gapf, gapi, gp`` (:meth:`rotcyl.coupled.air_pack.Packed.args`).

    Returns
    -------
    fb : ndarray
        ``scale``, ``p``, ``u``, ``fp``, ``elem``, ``gapf``, ``gp``, flattened in turn.
    ib : ndarray of int64
        A header of 22 numbers (``mode``; the 8 bounds of the float parts in ``fb``; the
        shapes of ``elem`` and ``gapf``; the 5 bounds of the integer parts in ``ib``; the
        shapes of ``enodes`` and ``gapi``), then ``dynamic``, ``ip``, ``enodes``, ``gapi``
        flattened in turn.
    """
    fp, ip, elem, enodes, gapf, gapi, gp = packed
    floats = [scale, p, u, fp, elem, gapf, gp]
    ints = [np.asarray(dynamic, dtype=np.int64), ip, enodes, gapi]
    float_bounds = np.cumsum([0, *(a.size for a in floats)])
    int_bounds = FLAT_HEADER + np.cumsum([0, *(a.size for a in ints)])
    head = [int(mode), *float_bounds, *elem.shape, *gapf.shape, *int_bounds, *enodes.shape,
            *gapi.shape]  # fmt: skip
    fb = np.concatenate([np.ravel(a).astype(float, copy=False) for a in floats])
    ib = np.concatenate(
        [np.array(head, dtype=np.int64), *(np.ravel(a).astype(np.int64) for a in ints)]
    )
    return np.ascontiguousarray(fb), np.ascontiguousarray(ib)
