"""Friction in every couple of the rigid mechanism, driven by the joint reactions.

Laws (coefficients and radii from ``[friction]``; S(v) = tanh(v / v_s) regularises
Coulomb's sign with v_s = ``velocity_scale`` [m/s]; each law opposes its relative motion):

=================  ==========================================================  ===============
couple             load on the mechanism                                       speed in S
=================  ==========================================================  ===============
block bearing O    couple -mu_O r_O |F_O| S on the block                       r_O phi'
crank bearing E    couple -mu_E r_E |F_E| S on the crank                       r_E 2 phi'
pins A, B          couple -mu_p r_p |F_A| S on the piston unit (|F_B|, stone)  r_p (phi' - 2 phi')
                   (the crank feels the opposite)
guides             force -mu_g N_eff S along the groove on the slider, with    s' (a' for the
                   N_eff = |N/2 - M/L| + |N/2 + M/L| (two end contacts a       stone)
                   guide length L apart carry the normal force N and couple M)
piston seals       force -(2 F_seal + k_p A (|p1 - p_a| + |p2 - p_a|)) S on    s'
                   the piston unit along u
valve plate, drag  couple -(T_valve or T_drag) S on the block                  r phi'
gearbox            couple -(1 - eta) / eta |i_g T_1| S on the block (the mesh  r phi'
                   loss of the output-1 gear driven by the block)
=================  ==========================================================  ===============

(r = crank radius: the speed scale of the load-independent couples, which have no radius.)
Each couple's loss power [W] is minus the power of its load on the relative motion, >= 0.

The implicit equation of motion
-------------------------------
The friction loads depend on the reactions and the reactions on phi'' (and on the friction
loads), so phi'' solves phi'' = (Q0 + Q_f(phi''))/J, with Q0 the frictionless generalised
force of the Lagrange model and Q_f the generalised force of the friction loads (virtual
work: each couple times its body's angle rate over phi', each axial force times ds/dphi or
da/dphi). It is solved at every evaluation by fixed-point iteration on (phi'', loads): the
reactions at the current phi'' and loads give new loads and a new phi''. The map contracts
when dQ_f/dphi'' < J (friction far from self-locking); :data:`MAX_ITERATIONS` iterations
without reaching :data:`TOLERANCE` raise :class:`FrictionNotConverged`.

Longer than 400 lines: the laws and the fixed point that solves them are one contract, and
the fixed point has a float path (a right-hand side) beside its array path (the samples)
that must stay the same iteration; they sit together so that one cannot change alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError, FrictionNotConverged
from rotcyl.loads.newton_euler import REACTION_COLUMNS, AppliedLoads, reactions, self_stress
from rotcyl.loads.split import redundant_force, stiffnesses

#: The couples, in the order of their ``power_loss_<couple>`` columns.
COUPLES: tuple[str, ...] = (
    "block_bearing",
    "crank_bearing",
    "pins",
    "guides",
    "piston_seals",
    "valve_plate",
    "gearbox",
    "drag",
)
#: Relative change of phi'' at which the fixed point counts as reached [-].
TOLERANCE = 1e-12
#: Most fixed-point iterations of one evaluation [-].
MAX_ITERATIONS = 200


class _Ops:
    """The elementary functions of the friction laws, on arrays or on Python floats."""

    def __init__(self, scalar: bool) -> None:
        if scalar:  # math on floats: ~50x faster than numpy on 0-d arrays
            self.sin, self.cos, self.hypot, self.tanh = math.sin, math.cos, math.hypot, math.tanh
            self.abs: Callable[[Any], Any] = abs
            self.sign: Callable[[Any], Any] = lambda v: float((v > 0.0) - (v < 0.0))
        else:
            self.sin, self.cos, self.hypot, self.tanh = np.sin, np.cos, np.hypot, np.tanh
            self.abs, self.sign = np.abs, np.sign


_SCALAR, _ARRAY = _Ops(True), _Ops(False)


@dataclass(frozen=True)
class FrictionState:
    """The consistent solution at one or more samples.

    Attributes
    ----------
    alpha : ndarray
        phi'' [rad/s^2].
    reactions : dict of str to ndarray
        The reaction columns with the friction loads included [N, N m].
    losses : dict of str to ndarray
        Loss power of each couple of :data:`COUPLES` [W].
    generalized_force : ndarray
        Q_f, the generalised force of all friction loads on phi' [N m].
    iterations : int
        Fixed-point iterations spent.
    """

    alpha: FloatArray
    reactions: dict[str, FloatArray]
    losses: dict[str, FloatArray]
    generalized_force: FloatArray
    iterations: int


def check_friction(config: EngineConfig) -> None:
    """Raise :class:`ConfigError` for a ``[friction]`` the laws cannot evaluate."""
    f = config.friction
    if f.guide > 0.0 and config.geometry.guide_length is None:
        raise ConfigError(
            "friction.guide > 0 needs geometry.guide_length: allowed is a length > 0 [m] "
            "(the guide's couple is spread over it)"
        )


class FrictionLaw:
    """The friction laws of ``config.friction`` and the implicit equation they make.

    Parameters
    ----------
    config : EngineConfig
        Engine configuration (``[friction]``, ``[bearings]``, geometry, masses).
    """

    def __init__(self, config: EngineConfig) -> None:
        check_friction(config)
        self.config = config
        self.f = config.friction
        self.r = config.geometry.crank_radius
        self.length = config.geometry.guide_length or 1.0
        self.area = np.pi * config.geometry.bore**2 / 4.0
        self.stiffness = stiffnesses(config.bearings)
        f = self.f
        #: no couple depends on the reactions (only drags and constant seal forces): the
        #: friction loads are known without them, and phi'' is explicit
        self.load_free = (
            f.block_bearing == f.crank_bearing == f.pin == f.guide == f.piston_seal_pressure == 0.0
            and f.gearbox_efficiency == 1.0
        )

    def split_reactions(
        self, phi: FloatArray, omega: FloatArray, alpha: FloatArray, applied: AppliedLoads
    ) -> dict[str, FloatArray]:
        """Reactions with X from the force method (as :func:`rotcyl.loads.reaction_columns`)."""
        base = reactions(self.config, phi, omega, alpha, applied=applied)
        unit = self_stress(phi)
        x = redundant_force(base, unit, self.stiffness)
        return {k: base[k] + x * unit[k] for k in base}

    def loads(
        self,
        phi: FloatArray,
        omega: FloatArray,
        rx: dict[str, FloatArray],
        gauge: tuple[FloatArray, FloatArray] | None,
        static: float = 1.0,
        saturate: bool = False,
    ) -> tuple[AppliedLoads, dict[str, FloatArray], FloatArray]:
        """Friction loads, loss powers and Q_f from reactions ``rx`` at (phi, phi').

        ``gauge`` holds p1 - p_a and p2 - p_a [Pa] (None: no air); ``static`` multiplies
        every coefficient (the breakaway ratio at rest); ``saturate`` takes Coulomb's sign
        unregularised (sign(v) for S(v): the breakaway check).
        """
        f, r = self.f, self.r
        ops = _SCALAR if isinstance(phi, float) else _ARRAY  # floats: the fast scalar path

        def sign(speed: FloatArray) -> FloatArray:
            return ops.sign(speed) if saturate else ops.tanh(speed / f.velocity_scale)

        s_dot = -2.0 * r * ops.sin(phi) * omega
        a_dot = -2.0 * r * ops.cos(phi) * omega
        ds, da = -2.0 * r * ops.sin(phi), -2.0 * r * ops.cos(phi)
        f_o = ops.hypot(rx["force_O_x"], rx["force_O_z"])
        f_e = ops.hypot(rx["force_E_x"], rx["force_E_z"])
        f_a = ops.hypot(rx["force_pinA_x"], rx["force_pinA_z"])
        f_b = ops.hypot(rx["force_pinB_x"], rx["force_pinB_z"])
        tau_o = (
            -static
            * f.block_bearing
            * f.block_bearing_radius
            * f_o
            * sign(f.block_bearing_radius * omega)
        )
        tau_e = (
            -static
            * f.crank_bearing
            * f.crank_bearing_radius
            * f_e
            * sign(2.0 * f.crank_bearing_radius * omega)
        )
        pin_sign = sign(-f.pin_radius * omega)  # piston (and stone) relative to the crank
        tau_a = -static * f.pin * f.pin_radius * f_a * pin_sign
        tau_b = -static * f.pin * f.pin_radius * f_b * pin_sign

        def spread(n: FloatArray, m: FloatArray) -> FloatArray:
            return ops.abs(n / 2.0 - m / self.length) + ops.abs(n / 2.0 + m / self.length)

        n_p = spread(rx["guide_piston_normal"], rx["guide_piston_moment"])
        n_s = spread(rx["guide_stone_normal"], rx["guide_stone_moment"])
        f_gp = -static * f.guide * n_p * sign(s_dot)
        f_gs = -static * f.guide * n_s * sign(a_dot)
        seal = 2.0 * f.piston_seal_force
        if gauge is not None:
            seal = seal + f.piston_seal_pressure * self.area * (
                ops.abs(gauge[0]) + ops.abs(gauge[1])
            )
        f_seal = -static * seal * sign(s_dot)
        block_sign = sign(r * omega)
        tau_valve = -static * f.valve_plate_torque * block_sign
        tau_drag = -static * f.drag_torque * block_sign
        ig = self.config.transmission.gear_ratio
        eta = f.gearbox_efficiency
        tau_gear = -static * (1.0 - eta) / eta * ops.abs(ig * rx["torque_out1_shaft"]) * block_sign
        applied = AppliedLoads(
            axial_piston=f_gp + f_seal,
            axial_stone=f_gs,
            torque_O=tau_o + tau_valve + tau_drag + tau_gear,
            torque_E=tau_e,
            torque_pinA=tau_a,
            torque_pinB=tau_b,
        )
        losses = {
            "block_bearing": -tau_o * omega,
            "crank_bearing": -tau_e * 2.0 * omega,
            "pins": (tau_a + tau_b) * omega,
            "guides": -(f_gp * s_dot + f_gs * a_dot),
            "piston_seals": -f_seal * s_dot,
            "valve_plate": -tau_valve * omega,
            "gearbox": -tau_gear * omega,
            "drag": -tau_drag * omega,
        }
        q_f = (
            tau_o
            + tau_valve
            + tau_drag
            + tau_gear
            + 2.0 * tau_e
            - (tau_a + tau_b)
            + (f_gp + f_seal) * ds
            + f_gs * da
        )
        return applied, losses, q_f

    def solve(
        self,
        phi: ArrayLike,
        omega: ArrayLike,
        frictionless: Callable[[FloatArray, FloatArray], tuple[FloatArray, FloatArray]],
        applied: AppliedLoads | None = None,
        gauge: tuple[FloatArray, FloatArray] | None = None,
        with_reactions: bool = True,
    ) -> FrictionState:
        """phi'' and the friction loads that agree with each other (module docstring).

        Parameters
        ----------
        phi, omega : array_like
            Block angle [rad] and speed [rad/s].
        frictionless : callable
            ``(phi, omega) -> (Q0, J)``: the generalised force without friction [N m] (drive,
            loads, gravity, dampers, inertia terms, gas) and the reduced inertia [kg m^2],
            so that phi'' = (Q0 + Q_f) / J.
        applied : AppliedLoads, optional
            Loads other than friction (gas force, holding torque) for the reactions.
        gauge : (ndarray, ndarray), optional
            p1 - p_a, p2 - p_a [Pa] for the seals (None: no air).
        with_reactions : bool
            False: leave ``reactions`` empty where they are not needed to find phi'' (no
            couple depends on them), to save their evaluation in a right-hand side.

        Returns
        -------
        FrictionState

        Raises
        ------
        FrictionNotConverged
            After :data:`MAX_ITERATIONS` iterations.
        """
        phi_a = np.asarray(phi, dtype=float)
        omega_a = np.asarray(omega, dtype=float)
        base = applied if applied is not None else AppliedLoads()
        q0, j = frictionless(phi_a, omega_a)
        if self.load_free:  # the loads do not depend on the reactions: nothing to iterate
            zero = {k: np.zeros_like(phi_a) for k in REACTION_COLUMNS}
            extra, losses, q_f = self.loads(phi_a, omega_a, zero, gauge)
            alpha = (q0 + q_f) / j
            rx = (
                self.split_reactions(phi_a, omega_a, alpha, _sum(base, extra))
                if with_reactions
                else {}
            )
            return FrictionState(alpha, rx, losses, q_f, 1)
        # the split reactions are affine in (phi'', the six friction loads): their basis from
        # one batched evaluation, [value at 0, d/dphi'', d/dload_1 .. d/dload_6]
        fields = tuple(AppliedLoads.__dataclass_fields__)
        n = 2 + len(fields)
        eye = np.eye(n)
        batch = AppliedLoads(
            **{
                k: np.asarray(getattr(base, k), dtype=float)[..., None] + eye[2 + i]
                for i, k in enumerate(fields)
            }
        )
        rb = self.split_reactions(phi_a[..., None], omega_a[..., None], eye[1], batch)
        names = tuple(rb)
        # shape (..., columns, n): column i of the basis is [R(0), dR/dalpha, dR/dload_k]
        basis = np.stack([rb[k] for k in names], axis=-2)
        basis[..., 1:] -= basis[..., :1]

        scalar = phi_a.ndim == 0
        if scalar:  # one state (a right-hand side): iterate on Python floats
            rows = basis.tolist()
            q0f, jf = float(q0), float(j)
            phif, omegaf = float(phi_a), float(omega_a)
            gaugef = None if gauge is None else (float(gauge[0]), float(gauge[1]))

            def at_f(alpha: float, loads: AppliedLoads) -> dict[str, float]:
                a, b, c, d, e, g = (float(getattr(loads, k)) for k in fields)
                return {
                    k: r0 + alpha * r1 + a * r2 + b * r3 + c * r4 + d * r5 + e * r6 + g * r7
                    for k, (r0, r1, r2, r3, r4, r5, r6, r7) in zip(names, rows, strict=True)
                }

            alpha_f, q_prev_f = q0f / jf, 0.0
            extra_f = AppliedLoads()
            for it in range(1, MAX_ITERATIONS + 1):
                rx_f = at_f(alpha_f, extra_f)
                extra_f, losses_f, q_f_f = self.loads(phif, omegaf, rx_f, gaugef)
                new_f = (q0f + q_f_f) / jf
                done = abs(q_f_f - q_prev_f) <= TOLERANCE * (
                    abs(q_f_f) + abs(q0f) + 1e-300
                ) and abs(new_f - alpha_f) <= TOLERANCE * (abs(new_f) + abs(q0f / jf) + 1.0)
                alpha_f, q_prev_f = new_f, q_f_f
                if done:
                    return FrictionState(alpha_f, at_f(alpha_f, extra_f), losses_f, q_f_f, it)
            raise FrictionNotConverged(
                f"friction did not converge in {MAX_ITERATIONS} iterations at phi = "
                f"{phif:.6g} rad: the friction coefficients are near self-locking (lower the "
                "friction.* coefficients)"
            )

        def at(alpha: FloatArray, loads: AppliedLoads) -> dict[str, FloatArray]:
            vec = np.stack(
                np.broadcast_arrays(
                    np.ones_like(alpha),
                    alpha,
                    *(np.asarray(getattr(loads, k), dtype=float) for k in fields),
                ),
                axis=-1,
            )
            values = np.matmul(basis, vec[..., None])[..., 0]
            return {k: values[..., i] for i, k in enumerate(names)}

        alpha = q0 / j
        extra = AppliedLoads()
        q_prev = np.zeros_like(alpha)
        for it in range(1, MAX_ITERATIONS + 1):
            rx = at(alpha, extra)
            extra, losses, q_f = self.loads(phi_a, omega_a, rx, gauge)
            new = (q0 + q_f) / j
            # converged when both phi'' and the friction's generalised force have settled
            # (with J = inf, a prescribed phi'' = 0, only the latter moves)
            scale = np.abs(q_f) + np.abs(q0) + 1e-300
            done = np.all(np.abs(q_f - q_prev) <= TOLERANCE * scale) and np.all(
                np.abs(new - alpha) <= TOLERANCE * (np.abs(new) + np.abs(q0 / j) + 1.0)
            )
            alpha, q_prev = new, q_f
            if done:
                rx = at(alpha, extra)
                return FrictionState(alpha, rx, losses, q_f, it)
        raise FrictionNotConverged(
            f"friction did not converge in {MAX_ITERATIONS} iterations at phi = "
            f"{float(np.ravel(phi_a)[0]):.6g} rad: the friction coefficients are near "
            "self-locking (lower the friction.* coefficients)"
        )


def _sum(a: AppliedLoads, b: AppliedLoads) -> AppliedLoads:
    return AppliedLoads(
        *(
            np.asarray(getattr(a, k), dtype=float) + np.asarray(getattr(b, k), dtype=float)
            for k in AppliedLoads.__dataclass_fields__
        )
    )


def breakaway_torque(
    law: FrictionLaw,
    phi: ArrayLike,
    applied: AppliedLoads | None = None,
    gauge: tuple[FloatArray, FloatArray] | None = None,
) -> FloatArray:
    """The static friction torque the block must overcome to start forward from rest [N m].

    Every coefficient times ``friction.breakaway``, Coulomb's sign unregularised, on the
    reactions at rest (phi' = phi'' = 0) under ``applied`` (the gas force); the friction
    loads' own share of those reactions is left out (first order in the coefficients).

    Parameters
    ----------
    law : FrictionLaw
        The friction laws.
    phi : array_like
        Block angles [rad].
    applied : AppliedLoads, optional
        Loads at rest besides friction (gas force).
    gauge : (ndarray, ndarray), optional
        p1 - p_a, p2 - p_a [Pa] (seal friction).

    Returns
    -------
    ndarray
        >= 0, one per angle.
    """
    p = np.asarray(phi, dtype=float)
    zero = np.zeros_like(p)
    rx = law.split_reactions(p, zero, zero, applied if applied is not None else AppliedLoads())
    _, _, q_f = law.loads(p, np.ones_like(p), rx, gauge, static=law.f.breakaway, saturate=True)
    return np.abs(q_f)
