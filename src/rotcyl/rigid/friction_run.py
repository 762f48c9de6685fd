"""The rigid engine with friction in every couple (``[friction]``, :mod:`rotcyl.loads.friction`).

The Lagrange model gives the frictionless generalised force Q0 = Q - J'/2 phi'^2 - V' - c phi'
and the reduced inertia J; the friction laws add Q_f, which depends on the reactions and so
on phi'' itself: every evaluation solves phi'' = (Q0 + Q_f(phi''))/J by the fixed point of
:meth:`rotcyl.loads.friction.FrictionLaw.solve`. The dissipated energy integrates
c phi'^2 + sum of the couples' losses (= c phi'^2 - Q_f phi').

Sticking at the start: a run from rest (``initial.omega_block = 0``) whose net torque at
rest, |Q - V'|, does not exceed the static friction (every coefficient times
``friction.breakaway``, on the reactions at rest) stays at rest; its samples are written
without integrating (``solver["stuck"] = True``).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import FrictionNotConverged
from rotcyl.loads.friction import COUPLES, FrictionLaw, FrictionState, breakaway_torque
from rotcyl.progress import ProgressFn
from rotcyl.results import SimulationResult
from rotcyl.rigid.numeric import RigidModel


class FrictionRigid:
    """Right-hand side and sample columns of the rigid engine with friction.

    Parameters
    ----------
    config : EngineConfig
        Configuration with ``[friction]``.
    rigid : RigidModel
        The compiled rigid model of ``config``.
    """

    def __init__(self, config: EngineConfig, rigid: RigidModel) -> None:
        self.config = config
        self.rigid = rigid
        self.law = FrictionLaw(config)

    def frictionless(self, phi: FloatArray, omega: FloatArray) -> tuple[FloatArray, FloatArray]:
        """Q0 [N m] and J [kg m^2] at (phi, phi') (module docstring)."""
        t = self.rigid.terms(phi)
        return t.Q - 0.5 * t.dJ * omega**2 - t.dV - t.c * omega, t.J

    def state(self, phi: FloatArray, omega: FloatArray) -> FrictionState:
        """The consistent phi'', reactions and losses at samples."""
        return self.law.solve(phi, omega, self.frictionless)

    def rhs(self, t: float, y: FloatArray) -> list[float]:
        """d/dt [phi, omega, E_diss, W_ext] with friction."""
        phi, omega = np.asarray(y[0], dtype=float), np.asarray(y[1], dtype=float)
        st = self.state(phi, omega)
        terms = self.rigid.terms_at(float(phi))
        c, q = terms[4], terms[5]
        w = float(omega)
        return [w, float(st.alpha), c * w * w - float(st.generalized_force) * w, q * w]

    def sticks(self, phi: float) -> bool:
        """True when the block, at rest at ``phi``, does not break away (module docstring)."""
        p = np.full(1, float(phi))
        q0, _ = self.frictionless(p, np.zeros(1))
        return bool(abs(q0[0]) <= breakaway_torque(self.law, p)[0])


def simulate_with_friction(
    config: EngineConfig,
    rigid: RigidModel,
    method: str,
    t_eval: FloatArray,
    y0: list[float],
    max_rhs_calls: int,
    progress: ProgressFn | None,
    **solver_options: Any,
) -> SimulationResult:
    """The rigid run with friction (called by :func:`rotcyl.rigid.simulate.simulate_rigid`).

    Parameters
    ----------
    config : EngineConfig
        Configuration with ``[friction]``.
    rigid : RigidModel
        Its compiled rigid model.
    method : str
        ``solve_ivp`` method.
    t_eval : ndarray
        Sample times [s].
    y0 : list of float
        [phi, omega, E_diss, W_ext] at t = 0.
    max_rhs_calls : int
        Budget of right-hand-side evaluations [-].
    progress : callable or None
        Fraction of the run simulated [-].
    **solver_options
        Passed on to ``solve_ivp``.

    Returns
    -------
    SimulationResult
        The rigid run's columns, the reactions with the friction loads in them, each
        couple's ``power_loss_<couple>`` [W] (their integrals are in ``energy_dissipated``).
    """
    from rotcyl.errors import SolverError
    from rotcyl.rigid.lazy_run import lazy_rigid_columns, require_finite_blocks
    from rotcyl.rigid.solve import integrate

    sim = config.simulation
    model = FrictionRigid(config, rigid)
    stuck = y0[1] == 0.0 and model.sticks(y0[0])
    if stuck:
        n = t_eval.size
        y = np.zeros((4, n))
        y[0] = y0[0]
        nfev, wall = 0, 0.0
        if progress is not None:
            progress(1.0)
    else:
        try:
            sol, wall = integrate(
                model.rhs,
                y0,
                t_eval,
                method,
                sim.rtol,
                sim.atol,
                max_rhs_calls,
                progress=progress,
                **solver_options,
            )
        except FrictionNotConverged as exc:
            raise SolverError(f"rigid run failed: {exc}") from None
        y, nfev = sol.y, int(sol.nfev)
    phi, omega, e_diss, w_ext = y
    st = model.state(phi, omega)
    alpha = np.zeros_like(phi) if stuck else st.alpha
    losses = {
        f"power_loss_{couple}": np.zeros_like(phi) if stuck else st.losses[couple]
        for couple in COUPLES
    }
    columns = lazy_rigid_columns(
        config, rigid, t_eval, phi, omega, e_diss, w_ext,
        alpha=alpha, reactions=st.reactions, extra=losses,
    )
    require_finite_blocks(columns, "rigid")
    return SimulationResult(
        model="rigid",
        config=config,
        t=t_eval,
        columns=columns,
        solver={
            "method": method,
            "rtol": sim.rtol,
            "atol": sim.atol,
            "nfev": nfev,
            "wall_time_s": wall,
            "friction": "implicit in phi'': fixed point at every evaluation",
            "kernel": "numpy",
            "stuck": stuck,
        },
    )
