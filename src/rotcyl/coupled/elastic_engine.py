"""The compressed-air drive coupled to the elastic engine (rod and shaft springs).

Longer than 400 lines: it is one class, :class:`ElasticPneumaticEngine` (~300 lines), whose
right-hand side, held and prescribed modes and stall speed all index the one state layout
below, plus the derivation of the air force in this docstring.

The mechanism is :class:`rotcyl.elastic.numeric.ElasticModel` in its deflection
coordinates p = (phi, d1, d2, dr), each spring's deflection present only when it is
finite (:mod:`rotcyl.elastic.simulate`). The air block of :mod:`rotcyl.coupled.drive`
follows the 2n mechanical states::

    0 .. n-1      p    phi [rad], then the deflections [rad, rad, m]
    n .. 2n-1     p'   rates
    2n ..         the air block (chambers, counters, E_diss, W_ext, tank)

Air force. The chamber volumes follow the piston unit's stroke coordinate s along the
cylinder axis, V1 = V_d + A (2r - s), V2 = V_d + A (2r + s). The generalised force of the
pressures on any coordinate is Q = Σ (p_i - p_a) ∂V_i/∂q = F_s ∂s/∂q with
F_s = (p2 - p1) A, the gas force on the piston unit along +u (``force_pneumatic``; the
ambient terms cancel). ∂s/∂p comes from the model, not from a formula typed here:
:func:`stroke_coefficients` reads s and ṡ = (∂s/∂p) p' from the model's ``piston_s`` and
``piston_sdot`` at unit rates, and checks that s = 2r cos(phi) + c·(deflections) with
constant c. In absolute coordinates that is Q_x = F_s, Q_phi = 0 with a rod spring
(x = s), and Q_phi = (p1 - p2) 2 r A sin(phi) without (s = 2 r cos phi), as in the rigid
engine. In the deflection coordinates Q_phi = F_s ∂s/∂phi = (p1 - p2) 2 r A sin(phi) in
both cases: the ``torque_pneumatic`` column, the air's turning moment on the block
through the kinematics at fixed deflections (the generalised force on phi when the rod is
rigid). The mass matrix M_p(p) is solved numerically: M_p p'' = f_p(p, p') + Q.

Modes (as in :mod:`rotcyl.coupled.engine`):

* ``"free"``: every coordinate moves.
* ``"held"``: the block is held, phi' = phi'' = 0, by a torque T_hold on phi (it does no
  work); the piston unit on its rod spring and the outputs on their shafts stay free, so
  the rod takes up the gas force as the chambers fill. A held start begins at rest with
  the springs at their static deflection under gravity, the loads and the start chambers'
  air, and is released when the net torque on the block at rest,
  -T_hold = f_0 + Q_0 - M_0e p''_e, passes the threshold.
* ``"prescribed"``: phi' constant; T_hold enters W_ext.

Stall: the run ends when the block's rigid-mode speed ω_m = (∂T/∂phi') / M_p,00 falls
through 0 (:meth:`ElasticPneumaticEngine.stall_speed`), not phi' itself: with finite shaft
springs the block swings against the outputs (with the shop-air masses and steel shafts
at ~200 Hz, ±0.6 rad/s), and phi' crosses 0 within milliseconds of a start from rest
while the engine runs up.

Integration: the implicit method of the rigid drive (LSODA by default, or an implicit
``simulation.elastic_method``) with its finite-difference Jacobian over the dynamic states.
One ``atol`` suits every entry: phi is scaled by 1 rad, phi' by 1 rad/s, each deflection
and its rate by the deflection under the largest gas load, (p_s - p_a) A / k1 for the rod
and (p_s - p_a) A 2r / k for a shaft, so that ``atol`` bounds each spring's force relative
to that load. Cost: a start from rest opens the chamber to the supply at once, the gas
force rises at up to ~4e5 N/s from t = 0, and the undamped rod rings with the velocity
F'/k1 (2 % of its static deflection for the steel rod, at ~7 kHz); the shafts ring after
the release. The solver follows those rings (steps of ~2 µs), so a shop-air run with steel
springs costs ~100 times the rigid-pneumatic one; spring dampers or a looser ``atol`` make
it cheaper. A start at speed from a running state (``start_chambers``) is quiet.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.config.parameters import EngineConfig
from rotcyl.coupled.drive import AirLayout
from rotcyl.coupled.engine import CoupledEngine, Mode
from rotcyl.coupled.samples import Diagnostics
from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.elastic.simulate import _spring_columns, rigid_state
from rotcyl.errors import ConfigError
from rotcyl.rigid.shaking import shaking_from_coordinates

#: Stiffness key of each deflection coordinate.
_SPRING = {"d1": "output1_shaft", "d2": "output2_shaft", "dr": "rod"}


def stroke_coefficients(model: ElasticModel) -> FloatArray:
    """c in s(p) = 2 r cos(phi) + c · p[1:], read from the model and checked.

    ∂s/∂p_j is the model's ``piston_sdot`` at the unit rate p'_j = 1 (ṡ is linear in the
    rates), evaluated at four states with deflections of up to 1 mm (1 mrad).

    Parameters
    ----------
    model : ElasticModel
        The mechanism.

    Returns
    -------
    ndarray
        ∂s/∂d for each deflection coordinate [m/m, m/rad].

    Raises
    ------
    ValueError
        When the model's stroke coordinate is not of that form (to 1e-12 relative).
    """
    n = model.n
    two_r = 2.0 * model.config.geometry.crank_radius
    phi = np.array([0.3, 1.9, -2.4, 4.0])
    k = phi.size
    deflection = 1e-3 * np.sin(np.outer(np.arange(1, n), np.arange(1, k + 1)))
    p = np.vstack([phi, deflection])
    states = np.repeat(p, n, axis=1)  # column i n + j: sample i, unit rate j
    rates = np.tile(np.eye(n), k)
    zero = np.zeros_like(states)
    q, qd, _ = model.to_absolute(states, rates, zero)
    obs = model.observables(q, qd, zero)
    grad = obs["piston_sdot"].reshape(k, n)
    s = obs["piston_s"].reshape(k, n)[:, 0]
    c = grad[0, 1:].copy()
    expected = np.column_stack([-two_r * np.sin(phi), np.tile(c, (k, 1))])
    error = max(
        float(np.max(np.abs(grad - expected))),
        float(np.max(np.abs(s - two_r * np.cos(phi) - c @ deflection))) / two_r,
    )
    if error > 1e-12:
        raise ValueError(
            f"the elastic model's stroke coordinate is not 2 r cos(phi) + c . deflections "
            f"(mismatch {error:.3g})"
        )
    return c


class ElasticPneumaticEngine(CoupledEngine):
    """Right-hand side and bookkeeping of the elastic engine driven by the air.

    Parameters
    ----------
    config : EngineConfig
        Mechanism, springs, loads, simulation settings and the drive: ``[pneumatics]``
        and, optionally, ``[tank]`` (a finite tank behind a regulator; constant supply
        without it).
    model : ElasticModel, optional
        The numeric elastic model of ``config`` (built here if omitted).
    start_chambers : (array_like, array_like), optional
        Air mass [kg] and temperature [K] of both chambers at the start.
    """

    model_name = "elastic-pneumatic"

    def __init__(
        self,
        config: EngineConfig,
        *,
        model: ElasticModel | None = None,
        start_chambers: tuple[ArrayLike, ArrayLike] | None = None,
    ) -> None:
        pneumatics, tank = config.require_pneumatics("the elastic air engine"), config.tank
        if config.friction.any:
            raise ConfigError(
                "[friction] is invalid with simulation.model = 'elastic': allowed is "
                "simulation.model = 'rigid' (the friction laws act on the rigid mechanism's loads)"
            )
        self.model = model if model is not None else ElasticModel(config)
        n = self.n = self.model.n
        # M_p(p) and f_p(p, p') in one call: the public rhs_deflection solves M_p a = f_p
        # before the air's Q can be added
        self._dynamics = self.model._deflection()["dynamics"]
        self.names = self.model.deflection_names
        r = config.geometry.crank_radius
        area = 0.25 * math.pi * config.geometry.bore**2
        p_s = tank.regulator_pressure if tank is not None else pneumatics.supply_pressure
        force = (p_s - pneumatics.ambient_pressure) * area
        # deflection scale: the largest gas force (rod) or torque (shafts) over the spring
        load = {"d1": 2.0 * r * force, "d2": 2.0 * r * force, "dr": force}
        ref = [1.0] + [load[c] / getattr(config.stiffness, _SPRING[c]) for c in self.names[1:]]
        self.deflection_scale = np.array(ref)
        super().__init__(config, AirLayout(2 * n), [*ref, *ref], start_chambers)
        self.omega_index = n
        self.stroke = stroke_coefficients(self.model)
        self.two_r, self.area = 2.0 * r, area

    # ------------------------------------------------------------------ geometry

    def stroke_gradient(self, p: FloatArray) -> tuple[float, FloatArray]:
        """Stroke coordinate s [m] and ∂s/∂p [m/rad, m/m] at deflection coordinates p."""
        phi = float(p[0])
        grad = np.empty(self.n)
        grad[0] = -self.two_r * math.sin(phi)
        grad[1:] = self.stroke
        return self.two_r * math.cos(phi) + float(self.stroke @ p[1:]), grad

    def volumes(self, s: float) -> FloatArray:
        """V1 = V_d + A (2r - s), V2 = V_d + A (2r + s) [m^3]."""
        v_d = self.pn.dead_volume
        return np.array([v_d + self.area * (self.two_r - s), v_d + self.area * (self.two_r + s)])

    # ------------------------------------------------------------------ states

    def initial_state(self, phi0: float, omega0: float) -> FloatArray:
        """Unscaled initial state at block angle phi0 [rad] and speed omega0 [rad/s].

        The chambers hold ambient air at their volumes (or ``start_chambers``). The springs
        (``initial.springs``): ``"unstretched"``, zero deflections and deflection rates;
        ``"quasi_static"``, at rest (omega0 = 0) their static deflection with the block
        held, under gravity, the loads and the air; at speed the quasi-static start of
        :func:`rotcyl.elastic.simulate.initial_state` with the air's force included: the
        deflections with zero deflection acceleration at t = -h, 0, h along the motion
        (the block at its acceleration, the air at its rates), whose central differences
        give the deflection rates and accelerations, then the deflections that carry those.
        """
        n = self.n
        q, qd = rigid_state(self.model, phi0, omega0)
        p, pd = self.model.to_deflection(q, qd)
        y = np.zeros(self.n_states)
        y[:n], y[n : 2 * n] = p, pd
        self._set_air(y)
        if self.config.initial.springs == "unstretched" or n == 1:
            return y
        ambient = self.start_chambers is None
        if omega0 == 0.0:
            self._settle(y, "held", np.zeros(n - 1), ambient)
            return y
        self._settle(y, "free", np.zeros(n - 1), ambient)
        dy, _ = self.evaluate(y, "free")
        alpha = float(dy[n])
        h = 1e-3 / max(abs(omega0), abs(alpha) ** 0.5, 1.0 / self.config.simulation.t_end)

        def along(t: float, relative: FloatArray, rates: FloatArray) -> FloatArray:
            z = y.copy()
            z[self.layout.offset :] += t * dy[self.layout.offset :]  # the air at its rates
            z[0], z[n] = phi0 + t * omega0 + 0.5 * t * t * alpha, omega0 + t * alpha
            z[n + 1 : 2 * n] = rates
            self._settle(z, "free", relative, ambient and t == 0.0)
            return z[1:n]

        zero = np.zeros(n - 1)
        first = [along(t, zero, zero) for t in (-h, 0.0, h)]
        rate = (first[2] - first[0]) / (2 * h)
        accel = (first[2] - 2 * first[1] + first[0]) / h**2
        second = [along(t, accel, rate) for t in (-h, 0.0, h)]
        y[1:n] = second[1]
        y[n + 1 : 2 * n] = (second[2] - second[0]) / (2 * h)
        self._settle(y, "free", accel, ambient)
        return y

    def _set_air(self, y: FloatArray) -> None:
        s, _ = self.stroke_gradient(y[: self.n])
        self.drive.initial_air(y, self.layout, self.volumes(s), self.start_chambers)

    def _settle(self, y: FloatArray, mode: Mode, relative: FloatArray, ambient: bool) -> None:
        """Move the deflections (in place) to where their accelerations equal ``relative``.

        Newton's method at the current rates, with a finite-difference Jacobian; with
        ``ambient`` the chambers are refilled with ambient air at each trial's volumes.
        """
        n, ref = self.n, self.deflection_scale[1:]
        elastic = slice(n + 1, 2 * n)

        def residual(z: FloatArray) -> FloatArray:
            if ambient:
                self._set_air(z)  # ambient air at the current volumes: no gas force
            return (self.evaluate(z, mode)[0][elastic] - relative) / ref

        for _ in range(20):
            res = residual(y)
            jac = np.empty((n - 1, n - 1))
            for j in range(n - 1):
                z = y.copy()
                z[1 + j] += 1e-6 * ref[j]
                jac[:, j] = (residual(z) - res) / (1e-6 * ref[j])
            step = np.linalg.solve(jac, -res)
            y[1:n] += step
            if np.all(np.abs(step) <= 1e-13 * ref):
                break
        if ambient:
            self._set_air(y)

    # ------------------------------------------------------------------ right-hand side

    def dynamic_indices(self, mode: Mode) -> list[int]:
        """p, p' (phi and phi' not when held), the chambers' m and T, and the tank's."""
        n, lay = self.n, self.layout
        air = list(range(lay.offset, lay.offset + 4))
        if self.tank is not None:
            air += [lay.m_tank, lay.t_tank]
        air += self.drive.extra_dynamic(lay)  # line volumes and walls, if any
        mech = list(range(2 * n))
        if mode == "held":
            mech = [i for i in mech if i not in (0, n)]
        return mech + air

    def evaluate(
        self, y: FloatArray, mode: Mode, strict: bool = False, t: float = 0.0
    ) -> tuple[FloatArray, dict[str, Any]]:
        """Time derivative of the unscaled state and the diagnostic quantities.

        ``t`` [s] is not used: the elastic engine has no time-dependent loads (a config
        with load laws, ``[vehicle]`` or ``[control]`` is refused by :func:`make_engine`).

        Parameters
        ----------
        y : ndarray
            Unscaled state (see the module docstring).
        mode : {"free", "held", "prescribed"}
            How the block moves.
        strict : bool
            Raise when a real-gas state lies outside the equation of state.

        Returns
        -------
        dy : ndarray
            dy/dt, unscaled.
        diag : dict
            Pressures, flows, forces (``force_pneumatic`` [N], ``force_generalised`` Q in
            the deflection coordinates, ``torque_pneumatic``, ``torque_hold`` [N m]) and the
            accelerations ``acc`` of p.
        """
        n, lay = self.n, self.layout
        p = y[:n]
        pd = y[n : 2 * n].copy()
        if mode == "held":
            pd[0] = 0.0
        phi = float(p[0])
        s, grad = self.stroke_gradient(p)
        dvds = np.array([-self.area, self.area])
        dy = np.zeros_like(y)
        diag = self.drive.rates(
            y, dy, lay, phi, self.volumes(s), dvds * float(grad @ pd), strict, omega=float(pd[0])
        )
        force = float(np.sum((diag["p"] - self.p_amb) * dvds))  # (p2 - p1) A
        q_gen = force * grad

        m, f_mech, p_diss, p_ext = self._dynamics(*p.tolist(), *pd.tolist(), *self.model.params)
        mass = np.asarray(m, dtype=float)
        f = np.asarray(f_mech, dtype=float).ravel() + q_gen  # M_p p'' = f_p + Q
        hold, net = 0.0, math.nan  # net: only with the block held or driven
        if mode == "free":
            acc = np.linalg.solve(mass, f)
        else:
            acc = np.zeros(n)
            if n > 1:
                acc[1:] = np.linalg.solve(mass[1:, 1:], f[1:])
            net = float(f[0] - mass[0, 1:] @ acc[1:])  # -T_hold: the torque a brake resists
            hold = -net
        dy[:n], dy[n : 2 * n] = pd, acc
        dy[lay.e_diss] = float(p_diss)
        dy[lay.w_ext] = float(p_ext) + float(q_gen @ pd) + hold * pd[0]
        diag.update(
            force_pneumatic=force,
            force_generalised=q_gen,
            torque_pneumatic=float(q_gen[0]),
            torque_hold=hold,
            net_torque_at_rest=net,
            alpha=float(acc[0]),
            acc=acc,
            stroke=s,
        )
        return dy, diag

    def stall_speed(self, y: FloatArray) -> float:
        """The block's rigid-mode speed ω_m = (M_p p')_0 / M_p,00 [rad/s] at an unscaled state.

        (M_p p')_0 = ∂T/∂phi' is the momentum conjugate to phi at fixed deflections; no
        spring or spring damper acts on it (their energies depend on the deflections
        only), so ω_m follows the slow motion, and equals phi' with every spring rigid.
        phi' itself swings with the shaft modes and crosses 0 at start-up, which is no
        stall (see the module docstring).
        """
        n = self.n
        m = np.asarray(self._dynamics(*y[: 2 * n].tolist(), *self.model.params)[0], dtype=float)
        return float(m[0] @ y[n : 2 * n]) / float(m[0, 0])

    # ------------------------------------------------------------------ results

    def mechanical_columns(
        self, t: FloatArray, y: FloatArray, diags: Diagnostics
    ) -> dict[str, FloatArray]:
        """Base and spring columns as :func:`rotcyl.elastic.simulate.simulate_elastic`'s.

        ``diags``: the samples' ``evaluate`` diagnostics stacked by key
        (:mod:`rotcyl.coupled.samples`).

        A rigid rod's ``rod_force`` is its constraint reaction, which the model computes
        without the air: the gas force F_s is added (tension = F_s - E_x).
        """
        model, n = self.model, self.n
        p, pd = y[:n], y[n : 2 * n]
        pdd = np.ascontiguousarray(np.asarray(diags["acc"], dtype=float).reshape(t.size, n).T)
        q, qd, qdd = model.to_absolute(p, pd, pdd)
        obs = model.observables(q, qd, qdd)
        energy = model.energies(q, qd)
        obs.update(_spring_columns(model, p, pd))
        energy["elastic"] = obs.pop("energy_elastic")
        force = np.array(diags["force_pneumatic"], dtype=float)
        if "dr" not in self.names:
            obs["rod_force"] = obs["rod_force"] + force
        columns = {
            "t": t,
            "phi_block": q[0],
            "omega_block": qd[0],
            "alpha_block": qdd[0],
            "phi_crank": 2 * q[0],
            "omega_crank": 2 * qd[0],
        }
        for name in ("omega_out1", "omega_out2", "piston_s", "piston_x", "piston_z"):
            columns[name] = obs[name]
        columns.update(
            piston_vx=obs["piston_vx"],
            piston_vz=obs["piston_vz"],
            energy_kinetic=energy["kinetic"],
            energy_potential=energy["gravity"] + energy["elastic"],
            energy_dissipated=y[self.layout.e_diss],
            work_external=y[self.layout.w_ext],
        )
        for name in (
            "theta_out1",
            "theta_out2",
            "piston_sdot",
            "stone_s",
            "rod_deflection",
            "rod_force",
            "twist_out1_shaft",
            "torque_out1_shaft",
            "twist_out2_shaft",
            "torque_out2_shaft",
        ):
            columns[name] = obs[name]
        columns["energy_elastic"] = energy["elastic"]
        columns["force_pneumatic"] = force
        columns.update(shaking_from_coordinates(self.config, model.names, q, qd, qdd))
        return columns

    def solver_facts(self) -> dict[str, Any]:
        """Coordinates and springs for ``result.solver``."""
        return {
            "coordinates": list(self.model.names),
            "formulation": "deflection",
            "finite_springs": list(self.model.variant),
            "initial_springs": self.config.initial.springs,
            "energy_potential": "gravity + elastic (energy_elastic)",
        }
