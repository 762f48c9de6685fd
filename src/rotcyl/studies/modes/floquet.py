"""Floquet analysis of the angle-periodic linearisation: frequencies without averaging.

Longer than 400 lines: the steady reference, the monodromy matrix and the homotopy from the
rigid roots are one algorithm whose steps share one coefficient object (``_Coefficients``)
on one angle grid, and its derivation below is a third of the length.

Reference motion
----------------
The **steady periodic motion at constant block speed**: phi = phi0 + Omega t exactly, the
springs in their steady periodic deflection d*(phi) at that speed (the forced response to
the reciprocating inertia, the centrifugal stretch and gravity), and the block carried by
the angle-dependent torque tau(phi) that this motion needs (an ideal drive; for the
undamped, unloaded engine it is the torque that removes the speed ripple of the free
motion). This is an exact periodic solution of the elastic equations with that drive.
With the block angle prescribed, the deflection equations are linear in the deflections
(T and V_elastic quadratic, gravity linear in them), so d*(phi) follows exactly from a
Fourier collocation on ``N_REFERENCE`` angles, Omega^2 M_dd d*_phiphi + Omega D_dd d*_phi +
K_dd d* = -R_d with the coefficients of :meth:`ElasticModel.linear`; the deflection rows of
the Lagrange expression are checked to vanish along it.

Linearisation
-------------
The deflection-coordinate equations E(p, p', p'') = 0 are linearised about that motion,
p* = (phi, d*), p*' = (Omega, Omega d*_phi), p*'' = (0, Omega^2 d*_phiphi), with the drive
torque a function of the block angle::

    M(p*) dp'' + D dp' + K dp = 0,   D = dE/dp',   K = dE/dp - tau'(phi) e_phi e_phi^T

M, dE/dp' and dE/dp from the generated Jacobians at (p*, p*', p*''); tau'(phi) =
(dE_phi/dt) / Omega along the motion. The block angle stays in the state z = (p, p'),
z' = A(t) z, A periodic with T = 2 pi / |Omega|. Since the reference is a periodic solution
of an autonomous system, z = (p*', p*'') solves the linearisation: the rigid rotation has
the double multiplier 1 (phase and speed), and these two roots are left out. The
revolution-averaged analysis of :mod:`rotcyl.studies.modes.modal` linearises instead about
phi' = Omega with zero deflections, drops the phi column and averages; that misses the
parametric coupling of the deflections to the block angle and the stretch of the reference.

Monodromy matrix
----------------
Phi(T) with Phi' = A(t) Phi, Phi(0) = I, by the fourth-order Magnus integrator (two
Gauss-Legendre nodes per step: Y_{j+1} = exp(h/2 (A1 + A2) + sqrt(3)/12 h^2 [A2, A1]) Y_j).
The propagators are exact for constant A, so a mode much faster than the rotation does not
need steps shorter than its period. The steps per revolution are doubled from
``MIN_STEPS`` until every elastic exponent changes by at most ``rtol`` x max(|lambda|,
|Omega|) from the previous grid (the result is the finer grid, whose error is ~1/16 of that
change for this fourth-order method).

Multipliers, exponents, branch
------------------------------
The Floquet multipliers mu (eigenvalues of Phi(T)) give the characteristic exponents
lambda = log(mu) / T, defined only modulo i Omega: a solution e^{lambda t} p(t), p
periodic, is also e^{(lambda + i k Omega) t} (e^{-i k Omega t} p(t)). The branch is fixed
by continuity from the averaged estimate: M, D and K are blended,
X_s = <X> + s (X(phi) - <X>), from s = 0 (constant coefficients: Phi(T) = exp(<A> T), the
exponents are the eigenvalues of <A>, no ambiguity) to s = 1, following each exponent with
its phase unwrapped; the s step is halved until no elastic exponent moves by more than
``MAX_PHASE_STEP`` rad of multiplier phase from its extrapolation. For a mode much faster
than the rotation this is the branch whose Floquet solution has most of its content at
harmonic 0: the frequency a ringing signal shows. It can lie many Omega away from the
averaged value (a steel rod at 3.2 Hz rotation: 12 Hz).

Mode values as in the averaged analysis: natural frequency |lambda| / 2 pi, damping ratio
-Re(lambda) / |lambda|, damped frequency |Im lambda| / 2 pi; overdamped modes from their
two real exponents. At Omega = 0 there is no period: the modes are those of the
coefficients frozen at phi0 (rest, zero deflections, phi cyclic).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import linear_sum_assignment

from rotcyl.elastic.numeric import ElasticModel, FloatArray

#: Collocation angles of the steady deflections d*(phi) (doubled until resolved).
N_REFERENCE = 64
#: Most collocation angles of d*(phi).
MAX_REFERENCE = 1024
#: Largest relative Fourier tail of d*(phi) accepted as resolved.
REFERENCE_TAIL = 1e-11
#: Largest deflection-row residual of the reference, relative to the load it carries.
REFERENCE_RESIDUAL = 1e-8
#: Magnus steps per revolution the refinement starts from.
MIN_STEPS = 32
#: Most Magnus steps per revolution before the refinement gives up.
MAX_STEPS = 1 << 14
#: Largest change of any multiplier's phase [rad] from its extrapolation in one s step.
MAX_PHASE_STEP = 0.5
#: Largest multiplier phase change [rad] between two grids for the branch to be followed.
BRANCH_PHASE = 0.05
#: Smallest s step of the homotopy before it gives up.
MIN_S_STEP = 1.0 / (1 << 16)
#: Default tolerance on the characteristic exponents, relative to max(|lambda|, |Omega|).
RTOL = 1e-8

_GAUSS = (0.5 - math.sqrt(3.0) / 6.0, 0.5 + math.sqrt(3.0) / 6.0)
_MAGNUS_COMMUTATOR = math.sqrt(3.0) / 12.0
#: Coefficients of the [13/13] Pade approximant of exp, and the 1-norm up to which it is
#: accurate to double precision (Higham, SIAM J. Matrix Anal. Appl. 26 (2005) 1179).
_PADE13 = (
    64764752532480000.0,
    32382376266240000.0,
    7771770303897600.0,
    1187353796428800.0,
    129060195264000.0,
    10559470521600.0,
    670442572800.0,
    33522128640.0,
    1323241920.0,
    40840800.0,
    960960.0,
    16380.0,
    182.0,
    1.0,
)
_THETA13 = 5.371920351148152


def expm_stack(a: FloatArray) -> FloatArray:
    """exp of each matrix of a stack (..., k, k): scaling and squaring, [13/13] Pade.

    One scaling per matrix (its 1-norm over theta_13, rounded up to a power of 2); the
    batched form of scipy.linalg.expm's algorithm for many small matrices. Written out
    because scipy 1.17's ``expm`` treats a stack one matrix at a time in Python: 2.0 s
    against 3.4 ms here for 512 matrices of 8 x 8, equal to 1.5e-13 (tested against it).
    """
    a = np.asarray(a, float)
    k = a.shape[-1]
    flat = a.reshape(-1, k, k)
    norms = np.max(np.sum(np.abs(flat), axis=-2), axis=-1)
    squarings = np.maximum(0, np.ceil(np.log2(np.maximum(norms, 1e-300) / _THETA13))).astype(int)
    scaled = flat / (2.0**squarings)[:, None, None]
    b = _PADE13
    eye = np.eye(k)
    a2 = scaled @ scaled
    a4 = a2 @ a2
    a6 = a4 @ a2
    u = scaled @ (
        a6 @ (b[13] * a6 + b[11] * a4 + b[9] * a2) + b[7] * a6 + b[5] * a4 + b[3] * a2 + b[1] * eye
    )
    v = a6 @ (b[12] * a6 + b[10] * a4 + b[8] * a2) + b[6] * a6 + b[4] * a4 + b[2] * a2 + b[0] * eye
    out = np.linalg.solve(v - u, v + u)
    for level in range(int(squarings.max(initial=0))):
        more = squarings > level
        out[more] = out[more] @ out[more]
    return out.reshape(a.shape)


@dataclass(frozen=True)
class FloquetResult:
    """Characteristic exponents of the periodic linearisation at one block speed.

    Attributes
    ----------
    speed : float
        Block speed Omega of the reference [rad/s].
    period : float
        T = 2 pi / |Omega| [s] (``inf`` at Omega = 0).
    exponents : ndarray of complex
        lambda of every root, in the order of ``averaged`` (each followed from its
        averaged value, so on the branch continuous with it) [1/s].
    averaged : ndarray of complex
        Eigenvalues of the revolution-averaged first-order matrix of the same
        linearisation (the start of the homotopy) [1/s].
    rigid : tuple of int
        Indices of the rigid-rotation roots (left out of the modes).
    multipliers : ndarray of complex
        exp(lambda T) [-].
    steps : int
        Magnus steps per revolution of the accepted monodromy matrix.
    error : float
        Largest change of an elastic exponent at the last refinement [1/s].
    rtol : float
        The tolerance that change met, relative to max(|lambda|, |Omega|) [-].
    homotopy_steps : int
        Accepted s steps from the averaged to the periodic coefficients.
    reference_angles : int
        Collocation angles of the steady deflections d*(phi).
    reference_residual : float
        Largest deflection-row residual of the reference motion, relative to the load [-].
    """

    speed: float
    period: float
    exponents: np.ndarray
    averaged: np.ndarray
    rigid: tuple[int, ...]
    multipliers: np.ndarray
    steps: int
    error: float
    rtol: float
    homotopy_steps: int
    reference_angles: int = 0
    reference_residual: float = 0.0


def first_order_matrix(mass: FloatArray, damping: FloatArray, stiffness: FloatArray) -> FloatArray:
    """A of z' = A z, z = (phi', d, d'), for M p'' + D p' + K p = 0 with K[:, 0] = 0 [SI].

    The reduced form of the averaged analysis (phi cyclic): M [phi'' ; d''] =
    -D[:, 0] phi' - K[:, 1:] d - D[:, 1:] d'.
    """
    mass = np.asarray(mass, float)
    n = mass.shape[-1]
    m = n - 1
    rhs = np.concatenate((damping[..., :, :1], stiffness[..., :, 1:], damping[..., :, 1:]), axis=-1)
    rows = -np.linalg.solve(mass, rhs)
    a = np.zeros((*mass.shape[:-2], 2 * m + 1, 2 * m + 1))
    a[..., 0, :] = rows[..., 0, :]
    a[..., 1 : m + 1, m + 1 :] = np.eye(m)
    a[..., m + 1 :, :] = rows[..., 1:, :]
    return a


def full_first_order(mass: FloatArray, damping: FloatArray, stiffness: FloatArray) -> FloatArray:
    """A of z' = A z, z = (p, p'), for M p'' + D p' + K p = 0 (stacked input allowed) [SI]."""
    n = mass.shape[-1]
    a = np.zeros((*mass.shape[:-2], 2 * n, 2 * n))
    a[..., :n, n:] = np.eye(n)
    a[..., n:, :n] = -np.linalg.solve(mass, stiffness)
    a[..., n:, n:] = -np.linalg.solve(mass, damping)
    return a


class SteadyReference:
    """The steady periodic deflections d*(phi) at constant block speed (module docstring).

    Parameters
    ----------
    model : ElasticModel
        Numeric model with at least one finite spring.
    speed : float
        Block speed Omega, nonzero [rad/s].
    n_angles : int
        Collocation angles over one revolution (even).

    Attributes
    ----------
    coefficients : ndarray of complex
        Fourier coefficients of d*(phi), shape (n_angles, deflections) [rad, m].
    tail : float
        Largest |coefficient| of the upper half of the harmonics, relative to the largest
        deflection: the truncation check [-].
    """

    def __init__(self, model: ElasticModel, speed: float, n_angles: int = N_REFERENCE) -> None:
        self.model, self.speed, self.n_angles = model, float(speed), int(n_angles)
        self.relative_residual = math.nan
        n, m = self.n_angles, model.n - 1
        self.wavenumbers = np.fft.fftfreq(n, 1.0 / n)
        angles = 2 * np.pi * np.arange(n) / n
        basis = np.fft.fft(np.eye(n), axis=0)
        d1 = np.real(np.fft.ifft((1j * self.wavenumbers)[:, None] * basis, axis=0))
        d2 = np.real(np.fft.ifft(-(self.wavenumbers**2)[:, None] * basis, axis=0))
        w = self.speed
        system = np.zeros((n, m, n, m))
        rhs = np.zeros((n, m))
        self.load = 0.0
        for j, phi in enumerate(angles):
            lin = model.linear(float(phi), w)
            mdd, ddd, kdd = (lin[k][1:, 1:] for k in ("mass", "damping", "stiffness"))
            system[j] += np.einsum("ab,c->acb", w * w * mdd, d2[j])
            system[j] += np.einsum("ab,c->acb", w * ddd, d1[j])
            system[j, :, j, :] += kdd
            rhs[j] = -lin["residual"][1:]
        self.load = float(np.max(np.abs(rhs)))
        try:
            values = np.linalg.solve(system.reshape(n * m, n * m), rhs.ravel()).reshape(n, m)
        except np.linalg.LinAlgError as exc:
            raise RuntimeError(
                f"Floquet analysis: no steady periodic deflection at {w:g} rad/s "
                "(an undamped resonance of a harmonic of the rotation)"
            ) from exc
        self.coefficients = np.fft.fft(values, axis=0) / n
        size = float(np.max(np.abs(values)))
        upper = np.abs(self.wavenumbers) >= n // 4
        self.tail = float(np.max(np.abs(self.coefficients[upper]))) / size if size > 0 else 0.0

    def state(self, phi: float) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """p*, p*', p*'' and p*''' at block angle ``phi`` [rad or m, per s^k]."""
        e = np.exp(1j * self.wavenumbers * phi)
        out = []
        for order in range(4):
            d = np.real(((1j * self.wavenumbers) ** order * e) @ self.coefficients)
            head = (phi, self.speed, 0.0, 0.0)[order]
            out.append(np.concatenate(([head], d * self.speed**order)))
        return out[0], out[1], out[2], out[3]

    def matrices(self, phi: float) -> tuple[FloatArray, FloatArray, FloatArray]:
        """M, D, K of the linearisation about the reference at ``phi`` (module docstring)."""
        p, pd, pdd, pddd = self.state(phi)
        model = self.model
        # the generated deflection-coordinate functions (rotcyl.elastic.numeric): M and f,
        # and the Jacobians df/d(p, p') and d(M a)/dp at a given acceleration a
        fns = model._deflection()
        n = model.n
        mass, _, _, _ = fns["dynamics"](*p, *pd, *model.params)
        jf, jm, _ = fns["jacobian"](*p, *pd, *pdd, *model.params)
        mass = np.asarray(mass, float)
        jf = np.asarray(jf, float)
        stiffness = np.asarray(jm, float) - jf[:, :n]
        damping = -jf[:, n:]
        # the drive torque tau(phi) = E_phi along the motion: tau' = (dE_phi/dt) / Omega
        slope = (stiffness[0] @ pd + damping[0] @ pdd + mass[0] @ pddd) / self.speed
        stiffness[0, 0] -= slope
        return mass, damping, stiffness

    def residual(self, phi: float) -> FloatArray:
        """E(p*, p*', p*'') at ``phi``: the drive torque, then the deflection rows (~0)."""
        p, pd, pdd, _ = self.state(phi)
        return self.model.deflection_lagrange(p, pd, pdd)


def steady_reference(model: ElasticModel, speed: float) -> SteadyReference:
    """d*(phi) at ``speed``, collocation angles doubled until its Fourier tail is resolved.

    Raises
    ------
    RuntimeError
        When d*(phi) is not resolved with ``MAX_REFERENCE`` angles, or the deflection rows
        of the Lagrange expression do not vanish along it.
    """
    n = N_REFERENCE
    while True:
        ref = SteadyReference(model, speed, n)
        if ref.tail <= REFERENCE_TAIL:
            break
        if 2 * n > MAX_REFERENCE:
            raise RuntimeError(
                f"Floquet analysis: the steady deflections at {speed:g} rad/s are not "
                f"resolved by {MAX_REFERENCE} angles (Fourier tail {ref.tail:.2g})"
            )
        n *= 2
    check = 2 * np.pi * (np.arange(7) + 0.37) / 7
    worst = max(float(np.max(np.abs(ref.residual(float(phi))[1:]))) for phi in check)
    scale = max(ref.load, 1e-300)
    if ref.load > 0 and worst > REFERENCE_RESIDUAL * scale:
        raise RuntimeError(
            "Floquet analysis: the steady deflections do not solve the deflection equations "
            f"(residual {worst / scale:.2g} of the load)"
        )
    ref.relative_residual = worst / scale if ref.load > 0 else 0.0
    return ref


class _Coefficients:
    """M, D, K about the reference at the Gauss nodes of a Magnus grid, and their means."""

    def __init__(self, reference: SteadyReference, steps: int, phi0: float) -> None:
        speed = reference.speed
        self.reference, self.phi0, self.steps = reference, phi0, int(steps)
        self.h = 2 * math.pi / abs(speed) / self.steps
        times = (np.arange(self.steps)[:, None] + np.array(_GAUSS)[None, :]).ravel() * self.h
        mats = [reference.matrices(phi0 + speed * t) for t in times]
        self.mass = np.array([x[0] for x in mats])
        self.damping = np.array([x[1] for x in mats])
        self.stiffness = np.array([x[2] for x in mats])
        # the means over the Gauss nodes (two uniform grids of ``steps`` angles): revolution
        # averages (exact for trigonometric polynomials of degree < steps)
        self.mean = tuple(x.mean(axis=0) for x in (self.mass, self.damping, self.stiffness))

    def refined(self) -> _Coefficients:
        if 2 * self.steps > MAX_STEPS:
            raise RuntimeError(
                "Floquet analysis: the monodromy matrix did not converge within "
                f"{MAX_STEPS} Magnus steps per revolution"
            )
        return _Coefficients(self.reference, 2 * self.steps, self.phi0)

    def monodromy(self, s: float = 1.0) -> FloatArray:
        """Phi(T) of the coefficients blended with weight ``s`` (0: averaged, 1: periodic)."""
        m, d, k = (
            mean + s * (x - mean)
            for x, mean in zip((self.mass, self.damping, self.stiffness), self.mean, strict=True)
        )
        a = full_first_order(m, d, k)
        a1, a2 = a[0::2], a[1::2]
        h = self.h
        omega = 0.5 * h * (a1 + a2) + _MAGNUS_COMMUTATOR * h * h * (a2 @ a1 - a1 @ a2)
        props = expm_stack(omega)
        # ordered product P_{N-1} ... P_1 P_0, by pairs (log2 N batched products)
        while props.shape[0] > 1:
            if props.shape[0] % 2:
                props = np.concatenate((props, np.eye(props.shape[-1])[None]), axis=0)
            props = props[1::2] @ props[0::2]
        return props[0]


def monodromy_matrix(
    model: ElasticModel, speed: float, steps: int, phi0: float = 0.0, blend: float = 1.0
) -> FloatArray:
    """Monodromy matrix Phi(T) of z' = A(t) z, z = (p, p'), over one revolution [SI].

    Parameters
    ----------
    model : ElasticModel
        Numeric model with at least one finite spring.
    speed : float
        Block speed Omega, nonzero [rad/s].
    steps : int
        Magnus steps per revolution.
    phi0 : float
        Block angle at t = 0 [rad] (the multipliers do not depend on it).
    blend : float
        Weight s of the periodic part of the coefficients (1: as derived, 0: averaged).
    """
    if speed == 0.0:
        raise ValueError("speed = 0: the linearisation has no period")
    return _Coefficients(steady_reference(model, speed), steps, phi0).monodromy(blend)


def _wrap(x: float) -> float:
    return (x + math.pi) % (2 * math.pi) - math.pi


def _follow(
    predicted: np.ndarray, multipliers: np.ndarray, period: float
) -> tuple[np.ndarray, np.ndarray]:
    """Assign the new multipliers to the followed exponents; each one's jump [rad].

    ``predicted`` are the exponents extrapolated to the new s; each new multiplier goes to
    the nearest prediction (one to one), and its exponent takes the branch of the
    imaginary part nearest the prediction.
    """
    logs = np.log(multipliers.astype(complex)) / period
    pred_mu = np.exp(predicted * period)
    rows, cols = linear_sum_assignment(np.abs(pred_mu[:, None] - multipliers[None, :]))
    out = np.empty(predicted.shape, dtype=complex)
    jump = np.zeros(predicted.shape)
    for r, c in zip(rows, cols, strict=True):
        lam = logs[c]
        turns = round((predicted[r].imag - lam.imag) * period / (2 * math.pi))
        lam = complex(lam.real, lam.imag + 2 * math.pi * turns / period)
        out[r] = lam
        diff = (lam - predicted[r]) * period
        jump[r] = max(abs(_wrap(diff.imag)), abs(diff.real))
    return out, jump


def _rigid_roots(a: FloatArray, mass: FloatArray) -> tuple[np.ndarray, tuple[int, int]]:
    """Eigenvalues of the averaged full A and the two of the rigid rotation.

    The rigid pair: the two roots whose displacement is least a deflection, by the share
    v_d^H M_dd v_d / v^H M v of the deflections in the mass-weighted displacement (0 for a
    pure rotation of the block).
    """
    n = mass.shape[0]
    lam, vec = np.linalg.eig(a)
    share = []
    for i in range(lam.size):
        v = vec[:n, i]
        total = float(np.real(np.conj(v) @ mass @ v))
        defl = float(np.real(np.conj(v[1:]) @ mass[1:, 1:] @ v[1:]))
        share.append(defl / max(total, 1e-300))
    order = np.argsort(share)
    return lam, (int(order[0]), int(order[1]))


def _homotopy(
    coef: _Coefficients, averaged: np.ndarray, period: float, rigid: tuple[int, ...]
) -> tuple[np.ndarray, int]:
    """Exponents of the periodic coefficients, followed from the averaged ones (s = 0 -> 1)."""
    elastic = np.array([i for i in range(averaged.size) if i not in rigid], dtype=int)
    s, lam = 0.0, averaged.astype(complex)
    history = [(0.0, lam.copy())]
    ds, accepted = 0.25, 0
    while s < 1.0:
        ds = min(ds, 1.0 - s)
        if len(history) >= 2:
            (s0, l0), (s1, l1) = history[-2], history[-1]
            predicted = l1 + (l1 - l0) * (s + ds - s1) / (s1 - s0)
        else:
            predicted = lam
        found, jump = _follow(predicted, np.linalg.eigvals(coef.monodromy(s + ds)), period)
        worst = float(np.max(jump[elastic])) if elastic.size else 0.0
        if worst > MAX_PHASE_STEP:
            ds *= 0.5
            if ds < MIN_S_STEP:
                raise RuntimeError(
                    "Floquet analysis: the multipliers could not be followed from the "
                    f"averaged to the periodic coefficients (s = {s:.6g})"
                )
            continue
        s += ds
        lam = found
        history.append((s, lam.copy()))
        accepted += 1
        if worst < 0.25 * MAX_PHASE_STEP:
            ds *= 2.0
    return lam, accepted


def floquet_exponents(
    model: ElasticModel, speed: float, rtol: float = RTOL, phi0: float = 0.0
) -> FloquetResult:
    """Characteristic exponents of the linearisation about the steady periodic motion.

    Parameters
    ----------
    model : ElasticModel
        Numeric model with at least one finite spring.
    speed : float
        Block speed Omega [rad/s]; at 0 the coefficients frozen at ``phi0``.
    rtol : float
        Tolerance of the monodromy refinement on the elastic exponents, each relative to
        max(|lambda|, |Omega|) [-].
    phi0 : float
        Block angle of the reference at t = 0 [rad].

    Raises
    ------
    RuntimeError
        When the steady deflections or the monodromy matrix do not converge, or the
        multipliers cannot be followed.
    """
    speed = float(speed)
    if speed == 0.0:
        lin = model.linear(phi0, 0.0)
        lin["stiffness"][:, 0] = 0.0
        a = first_order_matrix(lin["mass"], lin["damping"], lin["stiffness"])
        lam = np.linalg.eigvals(a).astype(complex)
        rigid = (int(np.argmin(np.abs(lam))),)
        return FloquetResult(0.0, math.inf, lam, lam, rigid, np.ones_like(lam), 0, 0.0, rtol, 0)
    period = 2 * math.pi / abs(speed)
    reference = steady_reference(model, speed)
    coef = _Coefficients(reference, MIN_STEPS, phi0)
    # 1) refine on the multipliers alone (phases wrapped, no branch needed) until the grid
    #    moves no multiplier by more than BRANCH_PHASE rad: fine enough to follow branches
    mu = np.linalg.eigvals(coef.monodromy())
    while True:
        coef = coef.refined()
        finer = np.linalg.eigvals(coef.monodromy())
        rows, cols = linear_sum_assignment(np.abs(mu[:, None] - finer[None, :]))
        phase = float(np.max(np.abs(np.log(finer[cols].astype(complex) / mu[rows]))))
        mu = finer
        if phase <= BRANCH_PHASE:
            break
    # 2) follow the exponents from the averaged coefficients (s = 0) to the periodic ones
    averaged, rigid = _rigid_roots(full_first_order(*coef.mean), coef.mean[0])
    lam, homotopy = _homotopy(coef, averaged, period, rigid)
    elastic = np.array([i for i in range(lam.size) if i not in rigid], dtype=int)
    # 3) refine further, each exponent keeping its branch, to rtol
    while True:
        coef = coef.refined()
        finer, jump = _follow(lam, np.linalg.eigvals(coef.monodromy()), period)
        if float(np.max(jump[elastic])) > MAX_PHASE_STEP:
            raise RuntimeError(
                "Floquet analysis: a multiplier moved by more than "
                f"{MAX_PHASE_STEP} rad on refining to {coef.steps} steps per revolution"
            )
        change = np.abs(finer - lam)[elastic]
        lam = finer
        if np.all(change <= rtol * np.maximum(np.abs(lam[elastic]), abs(speed))):
            break
    return FloquetResult(
        speed=speed,
        period=period,
        exponents=lam,
        averaged=averaged,
        rigid=rigid,
        multipliers=np.exp(lam * period),
        steps=coef.steps,
        error=float(np.max(change)) if change.size else 0.0,
        rtol=rtol,
        homotopy_steps=homotopy,
        reference_angles=reference.n_angles,
        reference_residual=reference.relative_residual,
    )
