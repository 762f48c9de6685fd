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

all compiled by numba with ``cache=True``, so a new process loads machine code instead of
compiling.

Stale machine code: numba's cache checks only the source file of a cached function (its
modification time and size), not the files of the functions it calls. The derivation's
source is in the generated file, and so is the sha256 of ``compiled_air.py`` (a comment
line, :func:`kernel_digest`): a changed derivation or a changed air kernel gives a
different text, the file is rewritten and numba compiles again
(``tests/coupled/test_compiled_air.py``).
"""

from __future__ import annotations

import functools
import hashlib
from pathlib import Path
from types import ModuleType

from rotcyl.rigid.compiled_solve import load_module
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
def rhs_t(t, z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """rhs with the time first and jac_t's arguments (odeint passes both the same)."""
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
def jac_t(t, z, scale, mode, dynamic, p, u, fp, ip, elem, enodes, gapf, gapi, gp):
    """jac with the time first (odeint's call with its extra arguments)."""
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


@functools.lru_cache(maxsize=1)
def kernel_digest() -> str:
    """sha256 (hex) of the air kernel's source file :mod:`rotcyl.coupled.compiled_air`.

    Memoised per process: a running process has imported (and compiled) that file once,
    so a later edit of it does not change the kernel this process runs.
    """
    from rotcyl.coupled import compiled_air

    return hashlib.sha256(Path(compiled_air.__file__).read_bytes()).hexdigest()


def air_module_text(derivation: dict[str, object], digest: str | None = None) -> str:
    """The source of the generated air module for ``derivation``.

    Parameters
    ----------
    derivation : dict
        A loaded rigid derivation (:func:`rotcyl.rigid.numeric.load_derivation`).
    digest : str, optional
        The air kernel's digest written into the text (default :func:`kernel_digest`).
    """
    digest = kernel_digest() if digest is None else digest
    return "\n".join(
        [
            module_text(derivation),
            f"# rotcyl.coupled.compiled_air sha256: {digest}",
            ENTRY_SOURCE,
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
        compiled on their first call (or loaded from numba's cache).
    """
    key = derivation_key() if key is None else key
    # the kernel's digest in the name too: checkouts with different kernels sharing one
    # cache folder keep one file each instead of rewriting (and recompiling) each other's
    module, _ = load_module(f"air_{key}_{kernel_digest()[:12]}_jit.py", air_module_text(derivation))
    return module
