"""The counterweights' gravity in the elastic model's generated functions.

A crank or block counterweight (``mass.crank_unbalance``, ``mass.block_unbalance``) adds
only a potential V_U(phi) to the engine (the inertias are about E and O, so the kinetic
energy stays): the derived term of :func:`rotcyl.rigid.derive.unbalance_potential`, compiled
by the rigid derivation cache. In the elastic model the crank and the block stay rigidly
on the block angle phi, the first coordinate of both coordinate sets, so V_U enters

    G[0] += V_U'(phi)           (the gravity vector of the phi equation)
    K[0, 0] += V_U''(phi)        (its linearisation)
    V_gravity += V_U(phi)

and nothing else. Rather than a second derivation of every variant, the generated
functions of an :class:`~rotcyl.elastic.numeric.ElasticModel` are wrapped here when an
unbalance is set; with both unbalances zero nothing is wrapped, so those runs are the
plain derivation's bit for bit.

In the absolute coordinates the accelerations come from the printed equations solved
symbolically, so the term is added as M^-1 e_0 (-V_U'); its share of their Jacobian is
taken by central differences in q (only the block angle and the mass matrix vary), which
the stiff integrators and the quasi-static start use as a Newton matrix.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    from rotcyl.elastic.numeric import ElasticModel

#: ``(fn, args)``: ``fn(phi, *args) -> (V_U, V_U', V_U'')``
#: (:func:`rotcyl.rigid.numeric.unbalance_function`).
Unbalance = tuple[Callable[..., Any], tuple[float, ...]]

#: Relative step of the central differences of the absolute Jacobian's unbalance share.
DIFFERENCE_STEP = 1e-6


def _terms(unbalance: Unbalance, phi: Any) -> tuple[Any, Any, Any]:
    fn, args = unbalance
    return fn(phi, *args)


def wrap_deflection(
    fns: dict[str, Callable[..., Any]], unbalance: Unbalance
) -> dict[str, Callable[..., Any]]:
    """The deflection-coordinate functions with V_U added (``dynamics``, ``jacobian``,
    ``linear``, ``lagrange``; ``absolute`` is kinematics and stays)."""
    out = dict(fns)
    dynamics, jacobian, linear, lagrange = (
        fns["dynamics"],
        fns["jacobian"],
        fns["linear"],
        fns["lagrange"],
    )

    def dynamics_u(*args: float) -> tuple[Any, Any, Any, Any]:
        m, f, p_diss, p_ext = dynamics(*args)
        f = np.array(f, dtype=float)
        f.flat[0] -= _terms(unbalance, args[0])[1]  # M p'' = f: gravity is -G
        return m, f, p_diss, p_ext

    def jacobian_u(*args: float) -> tuple[Any, Any, Any]:
        jf, jm, jp = jacobian(*args)
        jf = np.array(jf, dtype=float)
        jf[0, 0] -= _terms(unbalance, args[0])[2]
        return jf, jm, jp

    def linear_u(phi: float, speed: float, *params: float) -> tuple[Any, ...]:
        m, d, k, res, h = linear(phi, speed, *params)
        _, dv, d2v = _terms(unbalance, phi)
        k, res = np.array(k, dtype=float), np.array(res, dtype=float)
        k[0, 0] += d2v  # E = d/dt dL/dp' - dL/dp + ...: +G
        res.flat[0] += dv
        return m, d, k, res, h

    def lagrange_u(*args: float) -> Any:
        e = np.array(lagrange(*args), dtype=float)
        e.flat[0] += _terms(unbalance, args[0])[1]
        return e

    out.update(dynamics=dynamics_u, jacobian=jacobian_u, linear=linear_u, lagrange=lagrange_u)
    return out


def wrap_absolute(model: ElasticModel, unbalance: Unbalance) -> None:
    """Replace ``model``'s absolute-coordinate functions by ones with V_U added."""
    n, params = model.n, len(model.params)
    rates, jacobian, matrices = model._rates, model._jacobian, model._matrices
    force, energies, lagrange = model._force, model._energies, model._lagrange

    def extra(q: list[float], qd: list[float], p: tuple[float, ...]) -> np.ndarray:
        """M^-1 e_0 (-V_U'): the accelerations the unbalance adds [rad/s^2, m/s^2]."""
        m = np.array(matrices(*q, *qd, *p)[0], dtype=float)
        unit = np.zeros(n)
        unit[0] = -_terms(unbalance, q[0])[1]
        return np.linalg.solve(m, unit)

    def split(args: tuple[float, ...]) -> tuple[list[float], list[float], tuple[float, ...]]:
        values = [float(v) for v in args]
        return values[:n], values[n : 2 * n], tuple(values[2 * n : 2 * n + params])

    def rates_u(*args: float) -> list[float]:
        out = list(rates(*args))
        q, qd, p = split(args)
        add = extra(q, qd, p)
        return [float(out[i]) + float(add[i]) for i in range(n)] + [float(v) for v in out[n:]]

    def jacobian_u(*args: float) -> np.ndarray:
        jac = np.array(jacobian(*args), dtype=float)
        q, qd, p = split(args)
        for j in range(n):
            h = DIFFERENCE_STEP * max(1.0, abs(q[j]))
            up, down = list(q), list(q)
            up[j] += h
            down[j] -= h
            jac[:n, j] += (extra(up, qd, p) - extra(down, qd, p)) / (2.0 * h)
        return jac

    def force_u(*args: float) -> np.ndarray:
        f = np.array(force(*args), dtype=float)
        f.flat[0] -= _terms(unbalance, args[0])[1]
        return f

    def energies_u(*args: Any) -> tuple[Any, ...]:
        kinetic, elastic, gravity, p_diss, p_ext = energies(*args)
        return kinetic, elastic, gravity + _terms(unbalance, args[0])[0], p_diss, p_ext

    def lagrange_u(*args: float) -> np.ndarray:
        e = np.array(lagrange(*args), dtype=float)
        e.flat[0] += _terms(unbalance, args[0])[1]
        return e

    model._rates, model._jacobian = rates_u, jacobian_u
    model._force, model._energies, model._lagrange = force_u, energies_u, lagrange_u
