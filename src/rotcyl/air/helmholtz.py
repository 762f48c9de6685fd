"""CoolProp's Helmholtz equation of state for air, evaluated inside numba-compiled code.

Longer than 400 lines: the packing of the coefficients and the compiled functions that
read them are one file on purpose, so that a caller's numba cache, keyed on this file's
text, goes stale whenever either changes.

CoolProp cannot be called from numba. This module evaluates the same equation that
CoolProp's ``HEOS`` backend uses for ``"Air"`` (the pseudo-pure fluid of Lemmon,
Jacobsen, Penoncello, Friend, J. Phys. Chem. Ref. Data 29:331, 2000), with the
coefficients read at run time from CoolProp's own fluid file
(``get_fluid_param_string(fluid, "JSON")``, ``EOS[0]``); none is typed here.

The equation. With δ = ρ/ρ_r and τ = T_r/T (the reducing state ``STATES.reducing``),
the molar Helmholtz energy is a = R̄ T (α⁰(δ, τ) + αʳ(δ, τ)), R̄ the fluid file's gas
constant (8.31451 J/(mol K) for air, not CODATA's), and

* αʳ = Σ n_i δ^d_i τ^t_i exp(-δ^l_i) (the exponential only where l_i > 0):
  ``ResidualHelmholtzPower``;
* α⁰ = ln δ + a₁ + a₂ τ (``IdealGasHelmholtzLead``) + Σ n τ^t (``IdealGasHelmholtzPower``)
  + a ln τ (``IdealGasHelmholtzLogTau``) + Σ n ln(1 - exp(-t τ))
  (``IdealGasHelmholtzPlanckEinstein``) + Σ n ln(c + d exp(t τ))
  (``IdealGasHelmholtzPlanckEinsteinGeneralized``) + a₁ + a₂ τ
  (``IdealGasHelmholtzEnthalpyEntropyOffset``, CoolProp's default reference state;
  added with the sign as stored, which the tests check against CoolProp's u and h).

Any other term type makes :func:`coefficients` raise ``ValueError``, so that a change of
CoolProp's fluid file cannot make the compiled equation silently differ.

From the reduced derivatives (subscripts: partial derivatives), with R = R̄/M::

    p        = ρ R T (1 + δ αʳ_δ)
    u        = R T τ (α⁰_τ + αʳ_τ)
    h        = R T (τ (α⁰_τ + αʳ_τ) + 1 + δ αʳ_δ)
    c_v      = -R τ² (α⁰_ττ + αʳ_ττ)
    (∂u/∂ρ)_T = R T δ τ αʳ_δτ / ρ

Packed coefficients. :func:`coefficients` returns one flat float64 array ``hp``:

=========  ==========================================================================
index      content
=========  ==========================================================================
0          layout version (1.0)
1          reducing temperature T_r [K]
2          reducing density ρ_r [kg/m^3] (``rhomolar`` × M)
3          specific gas constant R = R̄/M [J/(kg K)]
4          a_τ: the τ coefficients of ``Lead`` and ``EnthalpyEntropyOffset``, summed [-]
5          a_c: their constants, summed [-] (enters :func:`entropy` only)
6          a: the ``LogTau`` coefficient [-]
7          N_r, the number of residual power terms
8          N_p, the number of ideal-gas power terms
9          N_e, the number of Planck-Einstein terms
10         N_g, the number of generalized Planck-Einstein terms
11         molar mass M [kg/mol]
12 ...     n[N_r], d[N_r], t[N_r], l[N_r] (residual), then n[N_p], t[N_p] (ideal power),
           then n[N_e], t[N_e] (Planck-Einstein), then n[N_g], t[N_g], c[N_g], d[N_g]
=========  ==========================================================================

The numba functions (:func:`state`, :func:`entropy`, :func:`temperature_ph`,
:func:`flash_ph`, :func:`density_pt`) use only numpy, math and numba, and no other rotcyl module, so that
a caller that digests this file's text knows when its own numba cache is stale. They are
compiled with numpy's error model: a division by zero gives inf or NaN, not an
exception. They hold for the single-phase gas (and the supercritical fluid); above
:func:`max_condensing_temperature` every state is one.
"""

from __future__ import annotations

import json
import math
from typing import Any

import numba
import numpy as np

#: Version of the packed layout of :func:`coefficients` (``hp[0]``).
LAYOUT_VERSION = 1.0
#: Index of the first term coefficient in the packed array.
HEADER = 12
#: Relative Newton step below which a flash takes one last step and stops [-]. Newton
#: converges quadratically, so after a step of 1e-9 the error is O(1e-18) plus
#: round-off; the last step brings it to round-off (measured <= 5e-15 in T and ρ).
STEP_TOL = 1e-9

_IDEAL_TYPES = (
    "IdealGasHelmholtzLead",
    "IdealGasHelmholtzPower",
    "IdealGasHelmholtzLogTau",
    "IdealGasHelmholtzPlanckEinstein",
    "IdealGasHelmholtzPlanckEinsteinGeneralized",
    "IdealGasHelmholtzEnthalpyEntropyOffset",
)


def _floats(values: Any, name: str) -> list[float]:
    """A list of finite floats from a JSON scalar or list (ValueError otherwise)."""
    seq = values if isinstance(values, list) else [values]
    out = [float(v) for v in seq]
    if not all(math.isfinite(v) for v in out):
        raise ValueError(f"non-finite coefficient in {name}")
    return out


def pack_eos(eos: dict[str, Any]) -> np.ndarray:
    """Pack one ``EOS`` entry of CoolProp's fluid JSON into the flat array ``hp``.

    Parameters
    ----------
    eos : dict
        ``json.loads(get_fluid_param_string(fluid, "JSON"))["EOS"][0]``-like mapping
        with ``alphar``, ``alpha0``, ``STATES.reducing``, ``gas_constant`` [J/(mol K)]
        and ``molar_mass`` [kg/mol].

    Returns
    -------
    ndarray
        The packed coefficients (layout in the module docstring).

    Raises
    ------
    ValueError
        A term type this module does not evaluate, a term with unknown parameters, or
        units other than the SI ones CoolProp stores.
    """
    for key, unit in (("gas_constant_units", "J/mol/K"), ("molar_mass_units", "kg/mol")):
        if key in eos and eos[key] != unit:
            raise ValueError(f"{key} = {eos[key]!r}: only {unit!r} is supported")
    reducing = eos["STATES"]["reducing"]
    for key, unit in (("T_units", "K"), ("rhomolar_units", "mol/m^3")):
        if key in reducing and reducing[key] != unit:
            raise ValueError(f"reducing {key} = {reducing[key]!r}: only {unit!r} is supported")
    molar_mass = float(eos["molar_mass"])
    t_r = float(reducing["T"])
    rho_r = float(reducing["rhomolar"]) * molar_mass
    r_mass = float(eos["gas_constant"]) / molar_mass

    res: list[list[float]] = [[], [], [], []]
    for term in eos["alphar"]:
        kind = term.get("type")
        if kind != "ResidualHelmholtzPower":
            raise ValueError(f"residual Helmholtz term type {kind!r} is not implemented")
        if set(term) - {"type", "n", "d", "t", "l"}:
            raise ValueError(f"ResidualHelmholtzPower with unknown keys {sorted(set(term))}")
        cols = [_floats(term[k], f"alphar {k}") for k in ("n", "d", "t", "l")]
        if len({len(c) for c in cols}) != 1:
            raise ValueError("ResidualHelmholtzPower: n, d, t, l differ in length")
        if any(v < 0.0 for v in cols[3]):
            raise ValueError("ResidualHelmholtzPower: negative l")
        for acc, col in zip(res, cols, strict=True):
            acc.extend(col)

    a_tau = 0.0
    a_const = 0.0
    a_log = 0.0
    power: list[list[float]] = [[], []]
    planck: list[list[float]] = [[], []]
    general: list[list[float]] = [[], [], [], []]
    leads = sum(term.get("type") == "IdealGasHelmholtzLead" for term in eos["alpha0"])
    if leads != 1:  # it carries the ln δ that the compiled α⁰ always adds
        raise ValueError(f"alpha0 has {leads} IdealGasHelmholtzLead terms: exactly 1 is supported")
    for term in eos["alpha0"]:
        kind = term.get("type")
        keys = set(term) - {"type"}
        if kind == "IdealGasHelmholtzLead" and keys == {"a1", "a2"}:
            a_const += float(term["a1"])
            a_tau += float(term["a2"])
        elif kind == "IdealGasHelmholtzEnthalpyEntropyOffset" and keys <= {"a1", "a2", "reference"}:
            a_const += float(term["a1"])
            a_tau += float(term["a2"])
        elif kind == "IdealGasHelmholtzLogTau" and keys == {"a"}:
            a_log += float(term["a"])
        elif kind == "IdealGasHelmholtzPower" and keys == {"n", "t"}:
            cols = [_floats(term[k], f"alpha0 power {k}") for k in ("n", "t")]
            if len(cols[0]) != len(cols[1]):
                raise ValueError("IdealGasHelmholtzPower: n, t differ in length")
            for acc, col in zip(power, cols, strict=True):
                acc.extend(col)
        elif kind == "IdealGasHelmholtzPlanckEinstein" and keys == {"n", "t"}:
            cols = [_floats(term[k], f"alpha0 Planck-Einstein {k}") for k in ("n", "t")]
            if len(cols[0]) != len(cols[1]):
                raise ValueError("IdealGasHelmholtzPlanckEinstein: n, t differ in length")
            for acc, col in zip(planck, cols, strict=True):
                acc.extend(col)
        elif kind == "IdealGasHelmholtzPlanckEinsteinGeneralized" and keys == {"n", "t", "c", "d"}:
            cols = [_floats(term[k], f"alpha0 generalized Planck-Einstein {k}") for k in "ntcd"]
            if len({len(c) for c in cols}) != 1:
                raise ValueError(
                    "IdealGasHelmholtzPlanckEinsteinGeneralized: n, t, c, d differ in length"
                )
            for acc, col in zip(general, cols, strict=True):
                acc.extend(col)
        elif kind in _IDEAL_TYPES:
            raise ValueError(
                f"ideal-gas Helmholtz term {kind!r} with unexpected keys {sorted(keys)}"
            )
        else:
            raise ValueError(f"ideal-gas Helmholtz term type {kind!r} is not implemented")

    header = [
        LAYOUT_VERSION,
        t_r,
        rho_r,
        r_mass,
        a_tau,
        a_const,
        a_log,
        float(len(res[0])),
        float(len(power[0])),
        float(len(planck[0])),
        float(len(general[0])),
        molar_mass,
    ]
    assert len(header) == HEADER
    body = [*res[0], *res[1], *res[2], *res[3], *power[0], *power[1], *planck[0], *planck[1]]
    body += [*general[0], *general[1], *general[2], *general[3]]
    return np.array(header + body, dtype=np.float64)


def coefficients(fluid: str = "Air") -> np.ndarray:
    """The packed Helmholtz coefficients of CoolProp's ``fluid`` (default air).

    Parameters
    ----------
    fluid : str
        CoolProp fluid name.

    Returns
    -------
    ndarray
        Flat float64 array ``hp`` (layout in the module docstring), read from
        ``CoolProp.CoolProp.get_fluid_param_string(fluid, "JSON")``, ``EOS[0]``.

    Raises
    ------
    ValueError
        The fluid's equation has a term type this module does not evaluate.
    """
    import CoolProp.CoolProp as cp  # a dependency; imported here to keep the module light

    data = json.loads(cp.get_fluid_param_string(fluid, "JSON"))
    if isinstance(data, list):
        data = data[0]
    return pack_eos(data["EOS"][0])


def max_condensing_temperature(fluid: str = "Air") -> float:
    """Highest temperature at which CoolProp's ``fluid`` can be two-phase or liquid [K].

    The maximum of CoolProp's critical temperature (``T_critical``) and, from the fluid
    file, ``STATES.temperature_max_sat`` (for a pseudo-pure fluid such as air, the top of
    its dew/bubble envelope, the maxcondentherm; 132.6312 K for air, above the critical
    132.5306 K) and the reducing temperature. Above it every state of the equation is a
    gas (or supercritical fluid).

    Parameters
    ----------
    fluid : str
        CoolProp fluid name.

    Returns
    -------
    float
        The temperature [K].
    """
    import CoolProp.CoolProp as cp

    data = json.loads(cp.get_fluid_param_string(fluid, "JSON"))
    if isinstance(data, list):
        data = data[0]
    states = data["EOS"][0]["STATES"]
    candidates = [float(cp.PropsSI("Tcrit", fluid)), float(states["reducing"]["T"])]
    if "temperature_max_sat" in states:
        candidates.append(float(states["temperature_max_sat"]["T"]))
    return max(candidates)


@numba.njit(cache=True, error_model="numpy")
def _reduced(
    delta: float, tau: float, hp: np.ndarray
) -> tuple[float, float, float, float, float, float, float]:
    """Scaled reduced derivatives at (δ, τ).

    Returns δαʳ_δ, δ²αʳ_δδ, ταʳ_τ, τ²αʳ_ττ, δταʳ_δτ, τα⁰_τ, τ²α⁰_ττ [-].
    """
    nr = int(hp[7])
    npow = int(hp[8])
    npe = int(hp[9])
    npg = int(hp[10])
    k = HEADER
    lnd = math.log(delta)
    lnt = math.log(tau)
    ad = 0.0
    add = 0.0
    at = 0.0
    att = 0.0
    adt = 0.0
    for i in range(nr):
        n = hp[k + i]
        d = hp[k + nr + i]
        t = hp[k + 2 * nr + i]
        lexp = hp[k + 3 * nr + i]
        if lexp > 0.0:
            if lexp == 1.0:
                dl = delta
            elif lexp == 2.0:
                dl = delta * delta
            elif lexp == 3.0:
                dl = delta * delta * delta
            else:
                dl = delta**lexp
            term = n * math.exp(t * lnt + d * lnd - dl)
            b = d - lexp * dl
            bb = b * (b - 1.0) - lexp * lexp * dl
        else:
            term = n * math.exp(t * lnt + d * lnd)
            b = d
            bb = d * (d - 1.0)
        ad += term * b
        add += term * bb
        at += term * t
        att += term * t * (t - 1.0)
        adt += term * t * b
    k += 4 * nr
    it = hp[4] * tau + hp[6]
    itt = -hp[6]
    for i in range(npow):
        n = hp[k + i]
        t = hp[k + npow + i]
        x = n * math.exp(t * lnt)
        it += x * t
        itt += x * t * (t - 1.0)
    k += 2 * npow
    for i in range(npe):
        n = hp[k + i]
        x = hp[k + npe + i] * tau
        em = math.expm1(x)  # e^x - 1
        it += n * x / em
        itt -= n * x * x * (em + 1.0) / (em * em)
    k += 2 * npe
    for i in range(npg):
        n = hp[k + i]
        x = hp[k + npg + i] * tau
        c = hp[k + 2 * npg + i]
        dd = hp[k + 3 * npg + i]
        # n ln(c + d e^x): τ α_τ = n x d/(c e^-x + d), τ² α_ττ = n x² c d e^-x/(c e^-x + d)²
        emx = math.exp(-x)
        den = c * emx + dd
        it += n * x * dd / den
        itt += n * x * x * c * dd * emx / (den * den)
    return ad, add, at, att, adt, it, itt


@numba.njit(cache=True, error_model="numpy")
def state(rho: float, t: float, hp: np.ndarray) -> tuple[float, float, float, float, float]:
    """Gas properties at density and temperature (explicit in the equation).

    Parameters
    ----------
    rho : float
        Density [kg/m^3].
    t : float
        Temperature [K].
    hp : ndarray
        Packed coefficients from :func:`coefficients`.

    Returns
    -------
    p : float
        Pressure [Pa].
    u : float
        Specific internal energy [J/kg] (CoolProp HEOS's reference state).
    h : float
        Specific enthalpy [J/kg] (same reference).
    cv : float
        Isochoric specific heat capacity [J/(kg K)].
    dudrho : float
        (∂u/∂ρ)_T [J m^3/kg^2].

    Notes
    -----
    ρ and T must be positive; otherwise the results are NaN or meaningless (compiled
    with numpy's error model: no exception is raised inside a kernel).
    """
    r = hp[3]
    delta = rho / hp[2]
    tau = hp[1] / t
    ad, _add, at, att, adt, it, itt = _reduced(delta, tau, hp)
    rt = r * t
    u = rt * (it + at)
    return rho * rt * (1.0 + ad), u, u + rt * (1.0 + ad), -r * (itt + att), rt * adt / rho


@numba.njit(cache=True, error_model="numpy")
def _alpha(delta: float, tau: float, hp: np.ndarray) -> tuple[float, float]:
    """The reduced Helmholtz energies α⁰ and αʳ at (δ, τ) [-]."""
    nr = int(hp[7])
    npow = int(hp[8])
    npe = int(hp[9])
    npg = int(hp[10])
    k = HEADER
    lnd = math.log(delta)
    lnt = math.log(tau)
    ar = 0.0
    for i in range(nr):
        lexp = hp[k + 3 * nr + i]
        arg = hp[k + 2 * nr + i] * lnt + hp[k + nr + i] * lnd
        if lexp > 0.0:
            arg -= delta**lexp
        ar += hp[k + i] * math.exp(arg)
    k += 4 * nr
    a0 = lnd + hp[5] + hp[4] * tau + hp[6] * lnt
    for i in range(npow):
        a0 += hp[k + i] * math.exp(hp[k + npow + i] * lnt)
    k += 2 * npow
    for i in range(npe):
        a0 += hp[k + i] * math.log1p(-math.exp(-hp[k + npe + i] * tau))
    k += 2 * npe
    for i in range(npg):
        x = hp[k + npg + i] * tau
        c = hp[k + 2 * npg + i]
        dd = hp[k + 3 * npg + i]
        if dd > 0.0 and x > 0.0:  # ln(c + d e^x) = x + ln(c e^-x + d), no overflow
            a0 += hp[k + i] * (x + math.log(c * math.exp(-x) + dd))
        else:
            a0 += hp[k + i] * math.log(c + dd * math.exp(x))
    return a0, ar


@numba.njit(cache=True, error_model="numpy")
def entropy(rho: float, t: float, hp: np.ndarray) -> float:
    """Specific entropy at density and temperature.

    s = R (τ (α⁰_τ + αʳ_τ) - α⁰ - αʳ), CoolProp HEOS's reference state (``smass()``).

    Parameters
    ----------
    rho : float
        Density [kg/m^3].
    t : float
        Temperature [K].
    hp : ndarray
        Packed coefficients from :func:`coefficients`.

    Returns
    -------
    float
        Specific entropy [J/(kg K)].
    """
    delta = rho / hp[2]
    tau = hp[1] / t
    _ad, _add, at, _att, _adt, it, _itt = _reduced(delta, tau, hp)
    a0, ar = _alpha(delta, tau, hp)
    return hp[3] * (it + at - a0 - ar)


@numba.njit(cache=True, error_model="numpy")
def _p_h_jacobian(
    rho: float, t: float, hp: np.ndarray
) -> tuple[float, float, float, float, float, float]:
    """p [Pa], h [J/kg] and their partials in ρ (at T) and in T (at ρ)."""
    r = hp[3]
    delta = rho / hp[2]
    tau = hp[1] / t
    ad, add, at, att, adt, it, itt = _reduced(delta, tau, hp)
    rt = r * t
    p = rho * rt * (1.0 + ad)
    h = rt * (it + at + 1.0 + ad)
    dp_drho = rt * (1.0 + 2.0 * ad + add)
    dp_dt = rho * r * (1.0 + ad - adt)
    dh_drho = rt * (adt + ad + add) / rho
    dh_dt = r * (-(itt + att) + 1.0 + ad - adt)
    return p, h, dp_drho, dp_dt, dh_drho, dh_dt


@numba.njit(cache=True, error_model="numpy")
def _density(
    p: float, t: float, hp: np.ndarray, rho_guess: float, tol: float, final: bool
) -> float:
    """:func:`density_pt` to a relative step ``tol``, then one more Newton step if ``final``."""
    if not (p > 0.0 and t > 0.0):
        return math.nan
    rc = hp[2]
    r = hp[3]
    tau = hp[1] / t
    rho = rho_guess
    if not (rho > 0.0 and math.isfinite(rho)):
        rho = p / (r * t)
    lo = 0.0  # the largest density known to give p(ρ) < p
    hi = math.inf  # the smallest density known to give p(ρ) > p
    polish = False
    for _ in range(100):
        ad, add, _at, _att, _adt, _it, _itt = _reduced(rho / rc, tau, hp)
        rt = r * t
        f = rho * rt * (1.0 + ad) - p
        df = rt * (1.0 + 2.0 * ad + add)
        if polish:
            return rho - f / df if df > 0.0 and final else rho
        if f < 0.0:
            lo = max(lo, rho)
        elif f > 0.0:
            hi = min(hi, rho)
        else:
            return rho
        if df > 0.0:
            new = rho - f / df
        else:
            new = math.nan
        if not (new > lo and new < hi):  # outside the bracket: bisect (or halve)
            new = 0.5 * (lo + hi) if hi < math.inf else 2.0 * rho
        if abs(new - rho) <= tol * new:
            polish = True
        rho = new
    return math.nan


@numba.njit(cache=True, error_model="numpy")
def density_pt(p: float, t: float, hp: np.ndarray, rho_guess: float) -> float:
    """Gas-phase density at pressure and temperature (safeguarded Newton on ρ).

    Parameters
    ----------
    p : float
        Pressure [Pa].
    t : float
        Temperature [K].
    hp : ndarray
        Packed coefficients from :func:`coefficients`.
    rho_guess : float
        Starting density [kg/m^3]; a non-positive or non-finite value starts from the
        ideal gas p/(R T). Below the critical temperature start at or below the gas
        root (the ideal-gas value is), so Newton cannot run to the liquid branch.

    Returns
    -------
    float
        Density [kg/m^3], converged to a relative Newton step below :data:`STEP_TOL`
        and then polished by one more step (quadratic convergence: to round-off); NaN if it does not converge in 100 iterations.
    """
    return _density(p, t, hp, rho_guess, STEP_TOL, True)


@numba.njit(cache=True, error_model="numpy")
def _ph_iterate(p: float, h: float, hp: np.ndarray, rho: float, t: float) -> tuple[float, float]:
    """Newton on (ρ, T) for p(ρ, T) = p, h(ρ, T) = h from (``rho``, ``t``): (T, ρ), NaN: failed."""
    polish = False
    for _ in range(60):
        pp, hh, pr, pt, hr, ht = _p_h_jacobian(rho, t, hp)
        fp = pp - p
        fh = hh - h
        det = pr * ht - pt * hr
        if not (det != 0.0 and math.isfinite(det)):
            return math.nan, math.nan
        drho = -(fp * ht - pt * fh) / det
        dt = -(pr * fh - hr * fp) / det
        if polish:
            return t + dt, rho + drho
        scale = 1.0
        if drho < -0.5 * rho:
            scale = min(scale, -0.5 * rho / drho)
        if dt < -0.5 * t:
            scale = min(scale, -0.5 * t / dt)
        if dt > t:
            scale = min(scale, t / dt)
        drho *= scale
        dt *= scale
        rho += drho
        t += dt
        if abs(drho) <= STEP_TOL * rho and abs(dt) <= STEP_TOL * t:
            polish = True
    return math.nan, math.nan


@numba.njit(cache=True, error_model="numpy")
def _ph_newton(p: float, h: float, hp: np.ndarray, t_start: float) -> tuple[float, float]:
    """:func:`_ph_iterate` from T = ``t_start`` and the gas density there: (T, ρ)."""
    rho = _density(p, t_start, hp, -1.0, 1e-6, False)  # a start on the gas branch
    if not (rho > 0.0):
        rho = p / (hp[3] * t_start)
    return _ph_iterate(p, h, hp, rho, t_start)


@numba.njit(cache=True, error_model="numpy")
def flash_ph(
    p: float, h: float, hp: np.ndarray, t_guess: float, rho_near: float, t_near: float
) -> tuple[float, float]:
    """:func:`temperature_ph`, with the density, and from a solution nearby when one is known.

    Parameters
    ----------
    p, h, hp, t_guess
        As :func:`temperature_ph` [Pa, J/kg, -, K].
    rho_near, t_near : float
        Density [kg/m^3] and temperature [K] of the flash of a nearby (p, h), e.g. the
        previous call's; non-positive: none. Newton starts there, which saves the gas
        density at ``t_guess`` and most iterations; where that fails, as
        :func:`temperature_ph`.

    Returns
    -------
    T, rho : float
        Temperature [K] and density [kg/m^3], to round-off (the same polish), NaN if no
        start converges.
    """
    if not (p > 0.0 and t_guess > 0.0):
        return math.nan, math.nan
    if rho_near > 0.0 and t_near > 0.0:
        t, rho = _ph_iterate(p, h, hp, rho_near, t_near)
        if not math.isnan(t):
            return t, rho
    t, rho = _ph_newton(p, h, hp, t_guess)
    if math.isnan(t):
        t, rho = _ph_newton(p, h, hp, max(2.0 * t_guess, 2.0 * hp[1]))
    return t, rho


@numba.njit(cache=True, error_model="numpy")
def temperature_ph(p: float, h: float, hp: np.ndarray, t_guess: float) -> float:
    """Temperature of the single-phase gas at pressure and specific enthalpy.

    Newton on (ρ, T) for p(ρ, T) = p and h(ρ, T) = h, from T = ``t_guess`` and the gas
    density there, with steps limited to keep ρ and T positive. If that fails (a start
    deep in the liquid or two-phase region), once more from max(2 ``t_guess``, 2 T_r),
    a supercritical start from which the gas is reached.

    Parameters
    ----------
    p : float
        Pressure [Pa].
    h : float
        Specific enthalpy [J/kg] (CoolProp HEOS's reference state).
    hp : ndarray
        Packed coefficients from :func:`coefficients`.
    t_guess : float
        Starting temperature [K] (e.g. the tank temperature).

    Returns
    -------
    float
        Temperature [K], converged to relative Newton steps below :data:`STEP_TOL` in ρ
        and T and then polished by one more step (quadratic convergence: to round-off);
        NaN if neither start converges in 60 iterations. The result solves the equation
        of state; whether that state is the stable gas (and not, for a (p, h) inside the
        dome, a metastable one) is the caller's check.
    """
    return flash_ph(p, h, hp, t_guess, -1.0, -1.0)[0]
