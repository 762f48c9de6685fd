"""The rigid pneumatic engine's right-hand side compiled with numba (``simulation.kernel``).

One function, :func:`engine_rhs`, computes what
:meth:`rotcyl.coupled.engine.PneumaticEngine.evaluate` computes without friction, for the
ideal gas or CoolProp's real-gas air (:func:`gas_state`: the same Helmholtz equation,
evaluated by :mod:`rotcyl.air.helmholtz`): the rotary valve (:func:`rotcyl.air.valve.window_fraction_scalar`), the ISO 6358
flows with reverse flow and the laminar band (:func:`rotcyl.air.flow.mass_flow`), the
chamber balances (:func:`rotcyl.air.chamber.chamber_rates`), the wall heat, the
indicated-work, enthalpy and heat counters, the tank behind its regulator and, with any of
``[leakage]``, ``[lines]``, ``[heat]``, the air path of :mod:`rotcyl.air.path` (gap flows
with the skirt's drag, line volumes, muffler, drooping regulator, Annand's coefficient,
lumped walls), then the shaft's equation of motion in the free, held and prescribed modes.
The same formulas in the same order as the numpy reference, so the two agree to rounding
(``tests/coupled/test_compiled_air.py``).

Everything the kernel needs is packed once into flat arrays by
:mod:`rotcyl.coupled.air_pack` (no Python objects inside): ``fp`` (floats, indices ``F_*``
below), ``ip`` (ints, ``I_*``), ``elem`` (the ISO 6358 elements: valve ports then muffler
and gap entrances), ``enodes`` (their from/to nodes), ``gapf``/``gapi`` (gap dimensions and
nodes). The rigid mechanism's J, J', V, V', c, Q at φ come in as ``rig`` (six floats,
evaluated inside compiled code by the entry points of the generated module of
:mod:`rotcyl.coupled.air_module`), so this module holds no dispatcher of another module
and is cached by numba (``cache=True``) like any file.

Longer than 400 lines: numba's cache checks only the source file of a cached function, not
of the functions it calls, so the kernel and everything it calls stay in this one file (a
change anywhere in it recompiles them all).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from rotcyl.air import gap as _gap
from rotcyl.air import helmholtz as _hz
from rotcyl.air.flow import RHO_REF, T_REF
from rotcyl.air.gap import K_REF, MU_REF, SUTHERLAND_K, SUTHERLAND_MU
from rotcyl.air.gas import R_AIR

#: sha256 of the text of :mod:`rotcyl.air.helmholtz` this file was last checked against.
#: numba's cache sees only this file's changes, not those of the functions it calls: a
#: test fails when helmholtz.py changes and this line does not, and editing this line
#: recompiles the kernel.
HELMHOLTZ_SHA256 = "8ae3c66334fb8eb8fc1ec1a0ea87d9bd23c95a9b391b7d7ca3d4d7bcfa9a0fc3"

#: sha256 of :mod:`rotcyl.air.gap`, whose :func:`~rotcyl.air.gap.series_flow` is compiled
#: here: pinned for the same reason as helmholtz.py's (a test checks it).
GAP_SHA256 = "bd2e467712bf97ffc0db77bc4f4aefd460ec26e91485c61a2a9684e3859fdb3b"
#: The gap law of :mod:`rotcyl.air.gap`, the very function, compiled.
series_flow = numba.njit(cache=True)(_gap.series_flow)

#: Modes of the shaft (``mode`` argument): free, held, prescribed.
FREE, HELD, PRESCRIBED = 0, 1, 2

# float parameters (fp)
F_R, F_CV, F_CP = 0, 1, 2  # gas constant, cv, cp
F_K, F_V0, F_AREA, F_BORE, F_CRANK = 3, 4, 5, 6, 7  # 2 r A, dead volume, A, bore, r
F_PAMB, F_TAMB, F_HAMB = 8, 9, 10
F_PS, F_TS, F_HS = 11, 12, 13  # supply without a tank
F_ADM0, F_ADM1, F_EXH0, F_EXH1, F_RAMP = 14, 15, 16, 17, 18
F_CS, F_CE, F_HW, F_TW, F_MFLOOR = 19, 20, 21, 22, 23
F_TANK_V, F_TANK_REG, F_TANK_G = 24, 25, 26
F_VE, F_VSL, F_DROOP, F_CL, F_BL, F_LA, F_LC, F_LYL = 27, 28, 29, 30, 31, 32, 33, 34
F_ANN_A, F_ANN_B, F_CW, F_GW = 35, 36, 37, 38
F_TMIN = 39  # the real-gas equation's lowest temperature [K]
N_FP = 40
# int parameters (ip)
I_TANK, I_PATH, I_EXH, I_SUP, I_WALL, I_ANNAND, I_NEXTRA, I_OFFSET, I_NGAP = range(9)
N_IP = 9
#: extra (air path) state counters and nodes, as rotcyl.air.path
CH1, CH2, EXH, INLET, AMB, SRC = range(6)
# diagnostics (``diag`` of engine_rhs): where each quantity of the numpy ``evaluate``'s
# diagnostics dict sits (two entries from the pairs, chamber 1 then 2); see DIAGNOSTICS
D_P, D_T, D_M, D_U, D_V, D_FS, D_FE, D_MS, D_ME = 0, 2, 4, 6, 8, 10, 12, 14, 16
D_PS, D_TS, D_QP, D_HOLD, D_NET, D_ALPHA, D_J, D_VPOT, D_DV = 18, 19, 20, 21, 22, 23, 24, 25, 26
D_PT, D_TT, D_MT, D_UT = 28, 29, 30, 31  # the tank's
D_PEXH, D_PIN, D_TIN, D_MMUF, D_MREG, D_PREG = 32, 33, 34, 35, 36, 37  # the air path's
D_MEL, D_TEL, D_UEL, D_MSL, D_TSL, D_USL, D_TWALL, D_HCOEF = 38, 39, 40, 41, 42, 43, 44, 46
D_LEAK = 48  # then one gap flow per gap (ip[I_NGAP] of them)
#: (key of the numpy diagnostics, first index, entries) of each quantity in ``diag``
DIAGNOSTICS = (
    ("p", D_P, 2),
    ("T", D_T, 2),
    ("m", D_M, 2),
    ("u", D_U, 2),
    ("V", D_V, 2),
    ("f_supply", D_FS, 2),
    ("f_exhaust", D_FE, 2),
    ("mdot_supply", D_MS, 2),
    ("mdot_exhaust", D_ME, 2),
    ("p_supply", D_PS, 1),
    ("T_supply", D_TS, 1),
    ("torque_pneumatic", D_QP, 1),
    ("torque_hold", D_HOLD, 1),
    ("net_torque_at_rest", D_NET, 1),
    ("alpha", D_ALPHA, 1),
    ("J", D_J, 1),
    ("V_pot", D_VPOT, 1),
    ("dV", D_DV, 2),
)
#: the tank's quantities (with a tank)
TANK_DIAGNOSTICS = (("p_tank", D_PT, 1), ("T_tank", D_TT, 1), ("m_tank", D_MT, 1), ("u_tank", D_UT, 1))
#: the air path's (with one): always, with an exhaust line, with a supply line
PATH_DIAGNOSTICS = (
    ("p_exhaust", D_PEXH, 1),
    ("p_valve_inlet", D_PIN, 1),
    ("T_valve_inlet", D_TIN, 1),
    ("T_wall", D_TWALL, 2),
    ("heat_coefficient", D_HCOEF, 2),
)
EXHAUST_LINE_DIAGNOSTICS = (
    ("mdot_muffler", D_MMUF, 1), ("m_exhaust_line", D_MEL, 1), ("T_exhaust_line", D_TEL, 1),
    ("u_exhaust_line", D_UEL, 1),
)  # fmt: skip
SUPPLY_LINE_DIAGNOSTICS = (
    ("mdot_regulator", D_MREG, 1), ("p_regulator", D_PREG, 1), ("m_supply_line", D_MSL, 1),
    ("T_supply_line", D_TSL, 1), ("u_supply_line", D_USL, 1),
)  # fmt: skip

_TWO_PI = 2.0 * math.pi
_T_SUTH = 273.15


@numba.njit(cache=True)
def gas_state(
    rho: float, t: float, fp: np.ndarray, gp: np.ndarray
) -> tuple[float, float, float, float, float]:
    """p [Pa], u, h [J/kg], c_v [J/(kg K)], (∂u/∂ρ)_T [J m^3/kg^2] at ρ [kg/m^3], T [K].

    The ideal gas of ``fp`` when ``gp`` is empty (:class:`rotcyl.air.gas.IdealGas`),
    else the Helmholtz equation packed in ``gp`` (:func:`rotcyl.air.helmholtz.state`,
    CoolProp's equation for air). Below the equation's lowest temperature, or where it
    gives no finite state with c_v > 0 (a wild trial iterate of the implicit solver), the
    ideal-gas values of ``fp`` instead, as :meth:`rotcyl.air.gas.CoolPropAir.state` does
    with ``strict=False``: the solver rejects such an iterate, and the gas-range event
    refuses any accepted state there.
    """
    if gp.size != 0 and t >= fp[F_TMIN]:
        p, u, h, cv, dudrho = _hz.state(rho, t, gp)
        if math.isfinite(p + u + h + cv + dudrho) and cv > 0.0:
            return p, u, h, cv, dudrho
    cv = fp[F_CV]
    return rho * fp[F_R] * t, cv * t, fp[F_CP] * t, cv, 0.0


@numba.njit(cache=True)
def gas_temperature_ph(
    p: float, h: float, t_guess: float, fp: np.ndarray, gp: np.ndarray, memo: np.ndarray
) -> float:
    """T [K] at p [Pa] and h [J/kg] (the regulator's isenthalpic outlet).

    Ideal gas: h / c_p. Real gas: :func:`rotcyl.air.helmholtz.flash_ph` from ``t_guess``
    [K], or from ``memo`` (density, temperature of the call before; empty or 0: none),
    which then holds this one's (the same T to round-off in fewer iterations); where the
    flash fails (a wild trial iterate), ``t_guess``, as the numpy non-strict evaluation.
    """
    if gp.size == 0:
        return h / fp[F_CP]
    if memo.size == 0:
        t = _hz.temperature_ph(p, h, gp, t_guess)
    else:
        t, rho = _hz.flash_ph(p, h, gp, t_guess, memo[0], memo[1])
        if math.isfinite(t):
            memo[0], memo[1] = rho, t
    return t if math.isfinite(t) else t_guess


@numba.njit(cache=True)
def window(theta: float, start: float, end: float, ramp: float) -> float:
    """:func:`rotcyl.air.valve.window_fraction_scalar` [-]."""
    x = (theta - start) % _TWO_PI
    length = end - start
    if x > length:
        return 0.0
    if x < ramp:
        return 0.5 * (1.0 - math.cos(math.pi * x / ramp))
    if length - x < ramp:
        return 0.5 * (1.0 - math.cos(math.pi * (length - x) / ramp))
    return 1.0


@numba.njit(cache=True)
def iso_flow(
    p1: float,
    t1: float,
    p2: float,
    t2: float,
    cond: float,
    b: float,
    a: float,
    c: float,
    y_l: float,
) -> float:
    """:func:`rotcyl.air.flow.mass_flow` of one element [kg/s] (signed, from 1 to 2)."""
    forward = p1 >= p2
    if forward:
        p_up, t_up, p_dn = p1, t1, p2
    else:
        p_up, t_up, p_dn = p2, t2, p1
    ratio = p_dn / p_up if p_up > 0.0 else 1.0
    y = min(max((1.0 - ratio) / (1.0 - b), 0.0), 1.0)
    if y < y_l:
        psi = (a + c * y * y) * y
    else:
        psi = math.sqrt(y * (2.0 - y))
    magnitude = cond * RHO_REF * p_up * math.sqrt(T_REF / t_up) * psi
    return magnitude if forward else -magnitude


@numba.njit(cache=True)
def _iso_forward(
    p_up: float, t_up: float, p_down: float, cond: float, b: float, a: float, c: float, y_l: float
) -> tuple[float, float]:
    """:func:`rotcyl.air.lines._iso_forward`: flow [kg/s] and d/dp_up [kg/(s Pa)]."""
    k = cond * RHO_REF * math.sqrt(T_REF / t_up)
    r = p_down / p_up
    y = (1.0 - r) / (1.0 - b)
    if y >= 1.0:
        psi, dpsi_dy = 1.0, 0.0
    elif y < y_l:
        psi, dpsi_dy = (a + c * y * y) * y, a + 3.0 * c * y * y
    else:
        psi = math.sqrt(y * (2.0 - y))
        dpsi_dy = (1.0 - y) / psi
    dpsi = dpsi_dy * r / ((1.0 - b) * p_up)
    return k * p_up * psi, k * (psi + p_up * dpsi)


@numba.njit(cache=True)
def regulator(p_set: float, t_set: float, p_line: float, fp: np.ndarray) -> tuple[float, float]:
    """:func:`rotcyl.air.lines.regulator_flow`: flow [kg/s] and outlet pressure [Pa]."""
    droop, cond, b = fp[F_DROOP], fp[F_CL], fp[F_BL]
    a, c, y_l = fp[F_LA], fp[F_LC], fp[F_LYL]
    if not p_set > p_line:
        return 0.0, p_set
    hi, _ = _iso_forward(p_set, t_set, p_line, cond, b, a, c, y_l)
    if droop == 0.0:
        return hi, p_set
    lo, m = 0.0, hi
    for _ in range(60):
        p_r = p_set - droop * m
        if p_r <= p_line:
            g, dg = m, 1.0
        else:
            f, df = _iso_forward(p_r, t_set, p_line, cond, b, a, c, y_l)
            g, dg = m - f, 1.0 + droop * df
        if g > 0.0:
            hi = m
        else:
            lo = m
        step = m - g / dg
        new = step if lo < step < hi else 0.5 * (lo + hi)
        if abs(new - m) <= 1e-14 * max(hi, 1e-300):
            m = new
            break
        m = new
    return m, p_set - droop * m


@numba.njit(cache=True)
def _sutherland(t: float, ref: float, const: float) -> float:
    return ref * (t / _T_SUTH) ** 1.5 * (_T_SUTH + const) / (t + const)


@numba.njit(cache=True)
def _line_rate(
    m: float,
    volume: float,
    p: float,
    u: float,
    cv: float,
    dudrho: float,
    dm: float,
    dh: float,
) -> float:
    """:func:`rotcyl.air.lines.volume_temperature_rate` of a rigid adiabatic volume [K/s]."""
    du_total = dh + 0.0 - p * 0.0
    drho = (dm - m / volume * 0.0) / volume
    return (du_total - dm * u - m * dudrho * drho) / (m * cv)


@numba.njit(cache=True)
def engine_rhs(
    y: np.ndarray,
    mode: int,
    rig: np.ndarray,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
    dy: np.ndarray,
    aux: np.ndarray,
    diag: np.ndarray,
    memo: np.ndarray,
) -> None:
    """Write dy/dt of the unscaled state ``y`` into ``dy`` (the numpy ``evaluate``'s).

    Parameters
    ----------
    y, dy : ndarray
        Unscaled state and its derivative (see :mod:`rotcyl.coupled.engine`).
    mode : int
        :data:`FREE`, :data:`HELD` or :data:`PRESCRIBED`.
    rig : ndarray
        J, J', V, V', c, Q_mech at φ = y[0] [kg m^2, kg m^2/rad, J, N m, N m s, N m].
    fp, ip, elem, enodes, gapf, gapi : ndarray
        The packed config (:mod:`rotcyl.coupled.air_pack`).
    aux : ndarray
        Out: net torque at rest [N m], tank pressure [Pa] (0 without a tank), the
        lowest temperature [K] and pressure [Pa] of the air in any volume (chambers,
        tank, behind the regulator, lines).
    diag : ndarray
        Out: the diagnostics of the numpy ``evaluate`` at ``y`` (SI), at the ``D_*``
        indices (:data:`DIAGNOSTICS`; ``D_LEAK + ip[I_NGAP]`` entries); entries of
        sections the config lacks are left as they were.
    memo : ndarray
        Empty, or the regulator flash's start, kept between calls (:func:`gas_temperature_ph`).
    """
    off = ip[I_OFFSET]
    p_amb, t_amb = fp[F_PAMB], fp[F_TAMB]
    phi = y[0]
    omega = 0.0 if mode == HELD else y[1]
    cos, sin = math.cos(phi), math.sin(phi)
    k, v0 = fp[F_K], fp[F_V0]
    vol = np.empty(2)
    dvol = np.empty(2)
    vol[0], vol[1] = v0 + k * (1.0 - cos), v0 + k * (1.0 + cos)
    dvol[0], dvol[1] = k * sin, -k * sin
    vrate = np.empty(2)
    vrate[0], vrate[1] = dvol[0] * omega, dvol[1] * omega
    for i in range(dy.size):
        dy[i] = 0.0
    m_floor = fp[F_MFLOOR]
    mass = np.empty(2)
    temp = np.empty(2)
    pres = np.empty(2)
    u_ch = np.empty(2)
    h_ch = np.empty(2)
    cv_ch = np.empty(2)
    dudrho_ch = np.empty(2)
    for i in range(2):
        mass[i] = max(y[off + i], m_floor)
        temp[i] = max(y[off + 2 + i], 1.0)
        pres[i], u_ch[i], h_ch[i], cv_ch[i], dudrho_ch[i] = gas_state(
            mass[i] / vol[i], temp[i], fp, gp
        )
    has_tank = ip[I_TANK] != 0
    m_t = t_t = p_tank = u_t = cv_t = dudrho_t = 0.0
    if has_tank:
        m_t = max(y[off + 16], m_floor)
        t_t = max(y[off + 17], 1.0)
        p_tank, u_t, h_s, cv_t, dudrho_t = gas_state(m_t / fp[F_TANK_V], t_t, fp, gp)
        p_s = min(fp[F_TANK_REG], p_tank)
        t_s = gas_temperature_ph(p_s, h_s, t_t, fp, gp, memo)
    else:
        p_s, h_s, t_s = fp[F_PS], fp[F_HS], fp[F_TS]
    ramp = fp[F_RAMP]
    cond = np.empty(4)
    for i in range(2):
        tdc = 0.0 if i == 0 else math.pi
        diag[D_FS + i] = window(phi - tdc, fp[F_ADM0], fp[F_ADM1], ramp)
        diag[D_FE + i] = window(phi - tdc, fp[F_EXH0], fp[F_EXH1], ramp)
        cond[i] = fp[F_CS] * diag[D_FS + i]
        cond[2 + i] = fp[F_CE] * diag[D_FE + i]
    mdot_s = np.empty(2)
    mdot_e = np.empty(2)
    src_m = 0.0  # mass [kg/s] and enthalpy [W] drawn from the supply (the tank's outflow)
    src_h = 0.0
    if ip[I_PATH] == 0:
        for i in range(2):
            mdot_s[i] = iso_flow(
                p_s, t_s, pres[i], temp[i], cond[i], elem[1, i], elem[2, i], elem[3, i], elem[4, i]
            )
            mdot_e[i] = iso_flow(
                pres[i],
                temp[i],
                p_amb,
                t_amb,
                cond[2 + i],
                elem[1, 2 + i],
                elem[2, 2 + i],
                elem[3, 2 + i],
                elem[4, 2 + i],
            )
        for i in range(2):
            area = 2.0 * fp[F_AREA] + math.pi * fp[F_BORE] * vol[i] / fp[F_AREA]
            heat = fp[F_HW] * area * (fp[F_TW] - temp[i])
            h_in = h_s if mdot_s[i] > 0.0 else h_ch[i]
            h_out = h_ch[i] if mdot_e[i] > 0.0 else fp[F_HAMB]
            enthalpy = mdot_s[i] * h_in - mdot_e[i] * h_out
            dm = mdot_s[i] - mdot_e[i]
            du_total = enthalpy + heat - pres[i] * vrate[i]
            rho = mass[i] / vol[i]
            drho = (dm - rho * vrate[i]) / vol[i]
            dy[off + i] = dm
            dy[off + 2 + i] = (du_total - dm * u_ch[i] - mass[i] * dudrho_ch[i] * drho) / (
                mass[i] * cv_ch[i]
            )
            dy[off + 4 + i], dy[off + 6 + i] = mdot_s[i], mdot_e[i]
            dy[off + 8 + i], dy[off + 10 + i] = enthalpy, heat
        if has_tank:
            h_out0 = (h_s if mdot_s[0] > 0.0 else h_ch[0]) * mdot_s[0]
            h_out1 = (h_s if mdot_s[1] > 0.0 else h_ch[1]) * mdot_s[1]
            src_h = h_out0 + h_out1
            src_m = mdot_s[0] + mdot_s[1]
    else:
        src_m, src_h = _path(
            y,
            omega,
            fp,
            ip,
            elem,
            enodes,
            gapf,
            gapi,
            gp,
            mass,
            temp,
            pres,
            h_ch,
            u_ch,
            cv_ch,
            dudrho_ch,
            vol,
            vrate,
            cond,
            p_s,
            t_s,
            h_s,
            dy,
            diag,
        )
        for i in range(2):  # the valve ports' flows (the numpy diagnostics' mdot_*)
            mdot_s[i], mdot_e[i] = dy[off + 4 + i], dy[off + 6 + i]
    for i in range(2):
        dy[off + 12 + i] = (pres[i] - p_amb) * vrate[i]
    if has_tank:
        q_tank = fp[F_TANK_G] * (t_amb - t_t)
        dm = -src_m
        drho = dm / fp[F_TANK_V]
        dy[off + 16] = dm
        dy[off + 17] = (-src_h + q_tank - dm * u_t - m_t * dudrho_t * drho) / (m_t * cv_t)
    # the shaft (rotcyl.coupled.engine.PneumaticEngine.evaluate, without friction)
    q_pneu = (pres[0] - p_amb) * dvol[0] + (pres[1] - p_amb) * dvol[1]
    j, dj, dv, c, q_mech = rig[0], rig[1], rig[3], rig[4], rig[5]
    q_f = 0.0
    hold = 0.0
    if mode == FREE:
        alpha = (q_mech + q_pneu + q_f - 0.5 * dj * omega**2 - dv - c * omega) / j
        dy[0], dy[1] = omega, alpha
    else:
        hold = 0.5 * dj * omega**2 + dv + c * omega - q_mech - q_pneu - q_f
        dy[0] = omega
    dy[off + 14] = c * omega**2 - q_f * omega
    dy[off + 15] = (q_mech + q_pneu + hold) * omega
    aux[0] = q_mech + q_pneu - dv
    aux[1] = p_tank
    # the coldest and the lowest-pressure air anywhere (the gas-range check's prefilter)
    t_min, p_min = min(temp[0], temp[1]), min(pres[0], pres[1])
    if has_tank:
        t_min, p_min = min(t_min, t_t, t_s), min(p_min, p_tank, p_s)
    if ip[I_PATH] != 0 and ip[I_EXH] >= 0:
        t_min, p_min = min(t_min, diag[D_TEL]), min(p_min, diag[D_PEXH])
    if ip[I_PATH] != 0 and ip[I_SUP] >= 0:
        t_min, p_min = min(t_min, diag[D_TSL]), min(p_min, diag[D_PIN])
    aux[2], aux[3] = t_min, p_min
    for i in range(2):
        diag[D_P + i], diag[D_T + i], diag[D_M + i] = pres[i], temp[i], mass[i]
        diag[D_U + i], diag[D_V + i], diag[D_DV + i] = u_ch[i], vol[i], dvol[i]
        diag[D_MS + i], diag[D_ME + i] = mdot_s[i], mdot_e[i]
    diag[D_PS], diag[D_TS] = p_s, t_s
    diag[D_QP], diag[D_HOLD], diag[D_NET] = q_pneu, hold, aux[0]
    diag[D_ALPHA] = dy[1] if mode == FREE else 0.0
    diag[D_J], diag[D_VPOT] = j, rig[2]
    if has_tank:
        diag[D_PT], diag[D_TT], diag[D_MT], diag[D_UT] = p_tank, t_t, m_t, u_t


@numba.njit(cache=True)
def _path(
    y: np.ndarray,
    omega: float,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
    mass: np.ndarray,
    temp: np.ndarray,
    pres_ch: np.ndarray,
    h_ch: np.ndarray,
    u_ch: np.ndarray,
    cv_ch: np.ndarray,
    dudrho_ch: np.ndarray,
    vol: np.ndarray,
    vrate: np.ndarray,
    cond: np.ndarray,
    p_set: float,
    t_set: float,
    h_set: float,
    dy: np.ndarray,
    diag: np.ndarray,
) -> tuple[float, float]:
    """:func:`rotcyl.coupled.path_drive.path_rates` and :meth:`rotcyl.air.path.AirPath.rates`.

    Writes the chambers' and the extra states' rates into ``dy`` and the path's
    diagnostics into ``diag`` (see :func:`engine_rhs`); returns the mass [kg/s] and
    enthalpy [W] drawn from the supply.
    """
    off = ip[I_OFFSET]
    k0 = off + (18 if ip[I_TANK] != 0 else 16)  # first extra state
    p_amb, t_amb, h_amb = fp[F_PAMB], fp[F_TAMB], fp[F_HAMB]
    m_floor = fp[F_MFLOOR]
    pres = np.empty(6)
    tmp = np.empty(6)
    ent = np.empty(6)
    pres[0], pres[1], pres[2], pres[3], pres[4], pres[5] = (
        pres_ch[0],
        pres_ch[1],
        p_amb,
        p_set,
        p_amb,
        p_set,
    )
    tmp[0], tmp[1], tmp[2], tmp[3], tmp[4], tmp[5] = temp[0], temp[1], t_amb, t_set, t_amb, t_set
    ent[0], ent[1], ent[2], ent[3], ent[4], ent[5] = h_ch[0], h_ch[1], h_amb, h_set, h_amb, h_set
    i_exh, i_sup, i_wall = ip[I_EXH], ip[I_SUP], ip[I_WALL]
    m_e = t_e = m_l = t_l = 0.0
    u_e = cv_e = dudrho_e = u_l = cv_l = dudrho_l = 0.0
    if i_exh >= 0:
        m_e = max(y[k0 + i_exh], m_floor)
        t_e = max(y[k0 + i_exh + 1], 1.0)
        pres[EXH], u_e, ent[EXH], cv_e, dudrho_e = gas_state(m_e / fp[F_VE], t_e, fp, gp)
        tmp[EXH] = t_e
    if i_sup >= 0:
        m_l = max(y[k0 + i_sup], m_floor)
        t_l = max(y[k0 + i_sup + 1], 1.0)
        pres[INLET], u_l, ent[INLET], cv_l, dudrho_l = gas_state(m_l / fp[F_VSL], t_l, fp, gp)
        tmp[INLET] = t_l
    n_iso = elem.shape[1]
    n_gap = ip[I_NGAP]
    n_el = n_iso + (1 if i_sup >= 0 else 0)
    mdot = np.empty(n_el)
    frm = np.empty(n_el, dtype=np.int64)
    to = np.empty(n_el, dtype=np.int64)
    for e in range(n_iso):
        f, t = enodes[0, e], enodes[1, e]
        frm[e], to[e] = f, t
        c_e = cond[e] if e < 4 else elem[0, e]
        mdot[e] = iso_flow(
            pres[f], tmp[f], pres[t], tmp[t], c_e, elem[1, e], elem[2, e], elem[3, e], elem[4, e]
        )
    g0 = n_iso - n_gap  # the gap entrances are the last ISO elements
    area_p = fp[F_AREA]
    any_moving = False
    for g in range(n_gap):
        if gapi[0, g] >= 0:
            any_moving = True
    for g in range(n_gap):
        e = g0 + g
        f, t = frm[e], to[e]
        h, w, ell = gapf[0, g], gapf[1, g], gapf[2, g]
        t_up = tmp[f] if pres[f] >= pres[t] else tmp[t]
        lam = (
            w
            * h**3.0
            * (pres[f] * pres[f] - pres[t] * pres[t])
            / (24.0 * _sutherland(t_up, MU_REF, SUTHERLAND_MU) * R_AIR * t_up * ell)
        )
        ent_flow = mdot[e]
        den = math.hypot(lam, ent_flow)
        guess = abs(lam * ent_flow) / den if den > 0.0 else 0.0
        forward = pres[f] >= pres[t]
        p_up, p_dn = (pres[f], pres[t]) if forward else (pres[t], pres[f])
        k_lam = w * h**3.0 / (24.0 * _sutherland(t_up, MU_REF, SUTHERLAND_MU) * R_AIR * t_up * ell)
        m_choked = elem[0, e] * RHO_REF * p_up * math.sqrt(T_REF / t_up)
        blended = series_flow(
            p_up, p_dn, k_lam, m_choked, elem[1, e], elem[2, e], elem[3, e], elem[4, e], guess
        )
        if not forward:
            blended = -blended
        if any_moving:
            piston = gapi[0, g]
            speed = vrate[piston] / area_p if piston >= 0 else 0.0
            rho = 0.5 * (pres[f] / (R_AIR * tmp[f]) + pres[t] / (R_AIR * tmp[t]))
            blended = blended + 0.5 * rho * w * h * speed
        mdot[e] = blended
        diag[D_LEAK + g] = blended
    if i_sup >= 0:
        m_r, p_r = regulator(p_set, t_set, pres[INLET], fp)
        e = n_el - 1
        mdot[e], frm[e], to[e] = m_r, SRC, INLET
        diag[D_MREG], diag[D_PREG] = m_r, p_r
        diag[D_MSL], diag[D_TSL], diag[D_USL] = m_l, t_l, u_l
    if i_exh >= 0:
        diag[D_MMUF] = mdot[4]
        diag[D_MEL], diag[D_TEL], diag[D_UEL] = m_e, t_e, u_e
    diag[D_PEXH], diag[D_PIN], diag[D_TIN] = pres[EXH], pres[INLET], tmp[INLET]
    to_m = np.zeros(6)
    from_m = np.zeros(6)
    to_h = np.zeros(6)
    from_h = np.zeros(6)
    for e in range(n_el):
        h_elem = ent[frm[e]] if mdot[e] > 0.0 else ent[to[e]]
        energy = mdot[e] * h_elem
        to_m[to[e]] += mdot[e]
        from_m[frm[e]] += mdot[e]
        to_h[to[e]] += energy
        from_h[frm[e]] += energy
    net_m = to_m - from_m
    net_h = to_h - from_h
    # wall heat
    h_coef = np.empty(2)
    for i in range(2):
        if ip[I_ANNAND] != 0:
            u_p = 4.0 * fp[F_CRANK] * abs(omega) / math.pi
            bore = fp[F_BORE]
            reynolds = mass[i] / vol[i] * u_p * bore / _sutherland(temp[i], MU_REF, SUTHERLAND_MU)
            h_coef[i] = (
                fp[F_ANN_A]
                * _sutherland(temp[i], K_REF, SUTHERLAND_K)
                / bore
                * reynolds ** fp[F_ANN_B]
            )
        else:
            h_coef[i] = fp[F_HW]
    q_gas = np.empty(2)
    q_amb_sum = 0.0
    for i in range(2):
        t_wall = y[k0 + i_wall + i] if i_wall >= 0 else fp[F_TW]
        area = 2.0 * area_p + math.pi * fp[F_BORE] * vol[i] / area_p
        q_gas[i] = h_coef[i] * area * (t_wall - temp[i])
        diag[D_TWALL + i], diag[D_HCOEF + i] = t_wall, h_coef[i]
        if i_wall >= 0:
            q_amb = fp[F_GW] * (t_amb - t_wall)
            dy[k0 + i_wall + i] = (q_amb - q_gas[i]) / fp[F_CW]
            q_amb_sum += q_amb
    if i_wall >= 0:
        dy[k0 + 5] = q_amb_sum
    if i_exh >= 0:
        dy[k0 + i_exh] = net_m[EXH]
        dy[k0 + i_exh + 1] = _line_rate(
            m_e, fp[F_VE], pres[EXH], u_e, cv_e, dudrho_e, net_m[EXH], net_h[EXH]
        )
    if i_sup >= 0:
        dy[k0 + i_sup] = net_m[INLET]
        dy[k0 + i_sup + 1] = _line_rate(
            m_l, fp[F_VSL], pres[INLET], u_l, cv_l, dudrho_l, net_m[INLET], net_h[INLET]
        )
    leak_out = -(net_m[CH1] + net_m[CH2] - (mdot[0] + mdot[1]) + (mdot[2] + mdot[3]))
    dy[k0] = leak_out
    dy[k0 + 1], dy[k0 + 2] = -net_m[SRC], net_m[AMB]
    dy[k0 + 3], dy[k0 + 4] = -net_h[SRC], net_h[AMB]
    for i in range(2):
        du_total = net_h[i] + q_gas[i] - pres[i] * vrate[i]
        drho = (net_m[i] - mass[i] / vol[i] * vrate[i]) / vol[i]
        dy[off + i] = net_m[i]
        dy[off + 2 + i] = (du_total - net_m[i] * u_ch[i] - mass[i] * dudrho_ch[i] * drho) / (
            mass[i] * cv_ch[i]
        )
        dy[off + 4 + i], dy[off + 6 + i] = mdot[i], mdot[2 + i]
        dy[off + 8 + i], dy[off + 10 + i] = net_h[i], q_gas[i]
    return -net_m[SRC], -net_h[SRC]


@numba.njit(cache=True)
def scaled_rhs(
    z: np.ndarray,
    scale: np.ndarray,
    mode: int,
    rig: np.ndarray,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
) -> np.ndarray:
    """dz/dt of the scaled state z = y / scale (the solver's right-hand side)."""
    y = z * scale
    dy = np.empty(z.size)
    aux = np.empty(4)
    diag = np.empty(D_LEAK + ip[I_NGAP])
    engine_rhs(y, mode, rig, fp, ip, elem, enodes, gapf, gapi, gp, dy, aux, diag, np.zeros(0))
    return dy / scale


@numba.njit(cache=True)
def tank_pressure(z: np.ndarray, scale: np.ndarray, fp: np.ndarray, ip: np.ndarray, gp: np.ndarray) -> float:
    """The tank pressure [Pa] at the scaled state z, as :func:`engine_rhs` has it (0 without a tank)."""
    if ip[I_TANK] == 0:
        return 0.0
    off = ip[I_OFFSET]
    m_t = max(z[off + 16] * scale[off + 16], fp[F_MFLOOR])
    t_t = max(z[off + 17] * scale[off + 17], 1.0)
    return gas_state(m_t / fp[F_TANK_V], t_t, fp, gp)[0]


@numba.njit(cache=True)
def aux_at(
    z: np.ndarray,
    scale: np.ndarray,
    mode: int,
    rig: np.ndarray,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
) -> np.ndarray:
    """Net torque at rest [N m] and tank pressure [Pa] at the scaled state z (events)."""
    y = z * scale
    dy = np.empty(z.size)
    aux = np.empty(4)
    diag = np.empty(D_LEAK + ip[I_NGAP])
    engine_rhs(y, mode, rig, fp, ip, elem, enodes, gapf, gapi, gp, dy, aux, diag, np.zeros(0))
    return aux


@numba.njit(cache=True)
def scaled_jac(
    z: np.ndarray,
    scale: np.ndarray,
    mode: int,
    rig: np.ndarray,
    rig_phi: np.ndarray,
    dynamic: np.ndarray,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
) -> np.ndarray:
    """Forward-difference Jacobian of :func:`scaled_rhs` over the ``dynamic`` columns.

    The steps of the numpy path (``1.5e-8 max(|z_j|, 1e-6)``); ``rig_phi`` holds the rigid
    terms at the stepped angle (used when column 0, φ, is dynamic).
    """
    n = z.size
    f0 = scaled_rhs(z, scale, mode, rig, fp, ip, elem, enodes, gapf, gapi, gp)
    out = np.zeros((n, n))
    for j in dynamic:
        step = 1.5e-8 * max(abs(z[j]), 1e-6)
        zj = z.copy()
        zj[j] += step
        r = rig_phi if j == 0 else rig
        fj = scaled_rhs(zj, scale, mode, r, fp, ip, elem, enodes, gapf, gapi, gp)
        for i in range(n):
            out[i, j] = (fj[i] - f0[i]) / step
    return out


@numba.njit(cache=True)
def diagnostics_table(
    ys: np.ndarray,
    mode: int,
    rigs: np.ndarray,
    fp: np.ndarray,
    ip: np.ndarray,
    elem: np.ndarray,
    enodes: np.ndarray,
    gapf: np.ndarray,
    gapi: np.ndarray,
    gp: np.ndarray,
) -> np.ndarray:
    """The diagnostics of :func:`engine_rhs` at many unscaled states, one row each.

    ``ys``: states, shape (samples, n_states); ``rigs``: the rigid terms at each, shape
    (samples, 6). Entries of sections the config lacks are 0. The regulator flash of
    each sample starts from the sample's before (:func:`gas_temperature_ph`).
    """
    n = ys.shape[0]
    out = np.zeros((n, D_LEAK + ip[I_NGAP]))
    dy = np.empty(ys.shape[1])
    aux = np.empty(4)
    memo = np.zeros(2)  # each sample's regulator flash starts from the one before
    for k in range(n):
        engine_rhs(
            ys[k], mode, rigs[k], fp, ip, elem, enodes, gapf, gapi, gp, dy, aux, out[k], memo
        )
    return out
