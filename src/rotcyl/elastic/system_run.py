"""The elastic engine in a system: load laws, vehicle and controller on its output shafts.

In the deflection coordinates p of :mod:`rotcyl.elastic.numeric` the output speeds are
w_1 = h_1 . p' and w_2 = h_2 . p' (h_1 = i_g e_phi + e_theta1, h_2 = e_phi + e_theta2, the
twist's unit vector only where that shaft's spring is finite). A torque T resisting an
output adds -T h to the generalised force, the drive-torque actuator u adds u e_phi, and
the vehicle on output 2 adds (J_dt + kappa J_m) h_2 h_2^T to the mass matrix and
-kappa R h_2 to the force (:mod:`rotcyl.loads.system_kernel`; the branch kappa from the
solve with kappa = 1, whose sign of W = J_m a_2 + R every kappa shares). W_ext' gains the
system's power -T_law w_law + u w_phi - T_s w_2, so E_kin + E_pot + E_diss - W_ext = E0
stays a check of the engine alone.

Only the numpy kernel runs it (the compiled elastic kernel refuses a system config, one
line); implicit methods get scipy's finite-difference Jacobian.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.loads import system_kernel as sk
from rotcyl.loads.system import SystemLoads


def output_rows(elastic: ElasticModel) -> tuple[FloatArray, FloatArray]:
    """h_1, h_2: the output speeds as rows over the deflection rates (module docstring)."""
    names = elastic.names
    h1, h2 = np.zeros(elastic.n), np.zeros(elastic.n)
    h1[0], h2[0] = elastic.config.transmission.gear_ratio, 1.0
    if "theta1" in names:
        h1[names.index("theta1")] = 1.0
    if "theta2" in names:
        h2[names.index("theta2")] = 1.0
    return h1, h2


def system_functions(elastic: ElasticModel, system: SystemLoads) -> tuple[Any, Any]:
    """``rhs(t, y)`` of [p, p', E_diss, W_ext, z] and ``diagnostics(t, y)`` (kernel D_* row)."""
    n = elastic.n
    dynamics = elastic._deflection()["dynamics"]
    params = elastic.params
    sp = system.sp
    h1, h2 = output_rows(elastic)
    law_on = sp[sk.LAW_OUTPUT] != 0.0
    h_law = h1 if sp[sk.LAW_OUTPUT] == 1.0 else h2
    drive = sp[sk.CTRL] == sk.CTRL_TORQUE
    vehicle = sp[sk.VEH_ON] != 0.0
    ratio = sp[sk.V_RADIUS] / sp[sk.V_RATIO] if vehicle else 0.0
    j_m, j_dt = (sp[sk.V_MASS] * ratio * ratio, sp[sk.V_JDT]) if vehicle else (0.0, 0.0)
    outer = np.outer(h2, h2)

    def evaluate(
        t: float, y: FloatArray, d: FloatArray, dz: FloatArray
    ) -> tuple[FloatArray, float, float, float]:
        values = y[: 2 * n].tolist()
        m, f, p_diss, p_ext = dynamics(*values, *params)
        m, f = np.asarray(m, dtype=float), np.asarray(f, dtype=float).ravel().copy()
        rates = y[n : 2 * n]
        w_block, w_law, w2 = float(rates[0]), float(h_law @ rates), float(h2 @ rates)
        u = sk.actuator(t, w_block, w2, float(y[2 * n + 2]), sp, d)
        power = 0.0
        if law_on:
            torque = sk.law_torque(t, w_law, sp, d)
            f -= torque * h_law
            power -= torque * w_law
        else:
            d[sk.D_TLAW] = d[sk.D_TGEN] = d[sk.D_PELEC] = d[sk.D_PLAW] = d[sk.D_OUTSIDE] = 0.0
        if drive:
            f[0] += u
            power += u * w_block
        kappa, w_wheel, t_shaft = 1.0, 0.0, 0.0
        if vehicle:
            road = sk.road_load(w2, sp, d)
            acc = np.linalg.solve(m + (j_dt + j_m) * outer, f - road * h2)
            kappa = sk.drive_factor(j_m * float(h2 @ acc) + road, sp)
            if kappa != 1.0:
                acc = np.linalg.solve(m + (j_dt + kappa * j_m) * outer, f - kappa * road * h2)
            a2 = float(h2 @ acc)
            w_wheel = j_m * a2 + road
            t_shaft = j_dt * a2 + kappa * w_wheel
            power -= t_shaft * w2
        else:
            acc = np.linalg.solve(m, f)
            a2 = float(h2 @ acc)
        sk.finish(w_law, w2, a2, kappa, w_wheel, t_shaft, dz, d, sp)
        d[sk.D_QSYS] = power
        d[sk.D_ALPHA] = float(acc[0])
        return acc, float(p_diss), float(p_ext) + power, w2

    def rhs(t: float, y: FloatArray) -> FloatArray:
        d, dz = np.zeros(sk.N_DIAG), np.zeros(sk.N_STATES)
        acc, p_diss, p_ext, _ = evaluate(t, y, d, dz)
        out = np.empty(2 * n + 2 + sk.N_STATES)
        out[:n] = y[n : 2 * n]
        out[n : 2 * n] = acc
        out[2 * n], out[2 * n + 1] = p_diss, p_ext
        out[2 * n + 2 :] = dz
        return out

    def diagnostics(t: float, y: FloatArray) -> FloatArray:
        d, dz = np.zeros(sk.N_DIAG), np.zeros(sk.N_STATES)
        evaluate(t, y, d, dz)
        return d

    return rhs, diagnostics
