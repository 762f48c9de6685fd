"""The rigid model's right-hand side and stepper, compiled with numba (``simulation.kernel``).

One generated module per rigid derivation, written beside its cache entry: the derived
terms (:func:`rotcyl.rigid.compiled_terms.module_text`), the stepper
(:mod:`rotcyl.rigid.explicit_rk`) and the right-hand side of the state
[phi, omega, E_diss, W_ext]::

    phi' = omega
    omega' = (Q - J'/2 omega^2 - V' - c omega) / J
    E_diss' = c omega^2,  W_ext' = Q omega

the expressions of :meth:`rotcyl.rigid.numeric.RigidModel.rhs`, in the same order
(tests/rigid/test_compiled.py compares them to 1e-12). ``args`` is the parameter vector
(:func:`~rotcyl.rigid.compiled_terms.parameters`) followed by the unbalance vector
(:func:`~rotcyl.rigid.compiled_terms.unbalance_vector`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import SYMBOL_TABLE, EngineConfig
from rotcyl.rigid import explicit_rk
from rotcyl.rigid.cache_lock import cache_lock
from rotcyl.rigid.compiled_solve import kernel_source, load_module, njit_lines, warm_up
from rotcyl.rigid.compiled_terms import module_text, parameters, unbalance_vector
from rotcyl.rigid.numeric import derivation_key, load_derivation

#: The rigid right-hand side in the stepper's convention ``rhs(t, y, args, out)``.
RHS_SOURCE = """
N_PARAMETERS = {n}


def rhs(t, y, args, out):
    phi = y[0]
    omega = y[1]
    j, dj, v, dv, c, q = terms(phi, args[:N_PARAMETERS], args[N_PARAMETERS:])
    out[0] = omega
    out[1] = (q - 0.5 * dj * omega * omega - dv - c * omega) / j
    out[2] = c * omega * omega
    out[3] = q * omega
"""


@dataclass(frozen=True)
class CompiledRigid:
    """The compiled rigid module of one derivation.

    Attributes
    ----------
    module : module
        ``rhs(t, y, args, out)`` and the stepper (:mod:`rotcyl.rigid.explicit_rk`).
    path : Path
        The generated source file.
    compile_seconds : float
        Time this process spent importing, loading or compiling it [s] (0 when it was
        already loaded).
    """

    module: ModuleType
    path: Path
    compile_seconds: float


def rigid_module_text(derivation: dict[str, object]) -> str:
    """The source of the compiled rigid module for ``derivation``."""
    return "\n".join(
        [
            module_text(derivation),
            kernel_source(),
            RHS_SOURCE.format(n=len(SYMBOL_TABLE)),
            njit_lines(("rhs", *explicit_rk.KERNEL)),
            "",
        ]
    )


def rigid_args(config: EngineConfig) -> FloatArray:
    """``args`` of the compiled rigid ``rhs``: parameters, then the unbalance vector."""
    return np.concatenate([parameters(config), unbalance_vector(config)])


def compiled_rigid(derivation: dict[str, object] | None = None) -> CompiledRigid:
    """Load (compiling on the first use of a derivation) the compiled rigid module.

    Parameters
    ----------
    derivation : dict, optional
        A loaded rigid derivation (:func:`rotcyl.rigid.numeric.load_derivation`).

    Returns
    -------
    CompiledRigid
        Compiled for float64 states; ``compile_seconds`` is what that cost in this process
        (import of numba, loading from numba's cache, or compiling: ~10 s cold).
    """
    start = time.perf_counter()
    data = derivation if derivation is not None else load_derivation()
    file_name = f"rigid_{derivation_key()}_rk.py"
    with cache_lock(file_name):  # one process compiles; another waits, then loads
        module, path = load_module(file_name, rigid_module_text(data))
        seconds = 0.0
        if not getattr(module, "_rotcyl_warm", False):
            args = np.ones(len(SYMBOL_TABLE) + 5)
            args[-1] = 0.0
            warm_up(module, 4, args)
            module._rotcyl_warm = True  # type: ignore[attr-defined]
            seconds = time.perf_counter() - start
    return CompiledRigid(module=module, path=path, compile_seconds=seconds)
