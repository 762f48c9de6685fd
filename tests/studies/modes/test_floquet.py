"""Floquet analysis of the periodic linearisation (rotcyl.studies.modes.floquet) against oracles.

(a) Constant coefficients (shafts of a symmetric unit, rigid rod): Floquet = averaged.
(b) A light block (J = 0.1 kg m^2, no other inertia), where the rod couples strongly to the
    block angle: the ringing of the NONLINEAR elastic simulation, fitted for frequency and
    decay, against the Floquet value and the averaged one.
(c) Convergence of the monodromy matrix: Magnus order 4, tolerance refinement, and a second
    integrator (DOP853 on the variational equations).
Plus the structure of the linearisation (the rigid rotation's multiplier 1 from the exact
periodic reference) and the branch choice by continuity when the shift is many Omega.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import least_squares

from rotcyl.config.parameters import preset_config
from rotcyl.elastic.numeric import ElasticModel
from rotcyl.elastic.simulate import simulate_elastic
from rotcyl.signals import dominant_frequency
from rotcyl.studies.modes.floquet import (
    expm_stack,
    floquet_exponents,
    full_first_order,
    monodromy_matrix,
    steady_reference,
)
from rotcyl.studies.modes.modal import modal_analysis

SPEED = 200.0
#: The paper case with a 156 Hz rod and the block inertia J as the only rotary inertia.
LIGHT = [
    "stiffness.rod=1e6",
    f"initial.omega_block={SPEED}",
    "mass.piston_inertia=0",
    "mass.aux_stone_inertia=0",
    "mass.crank_inertia=0",
    "mass.output1_inertia=0",
    "mass.output2_inertia=0",
]


def light(block_inertia: float, *extra: str):
    return preset_config("paper", [*LIGHT, f"mass.block_inertia={block_inertia}", *extra])


def elastic_exponent(result, upper: bool = True) -> complex:
    """The Im > 0 exponent of the (single) elastic mode."""
    roots = [
        complex(result.exponents[i])
        for i in range(result.exponents.size)
        if i not in result.rigid and (result.exponents[i].imag > 0) == upper
    ]
    (root,) = roots
    return root


# ----------------------------------------------------------------------- (a) constant case


@pytest.mark.parametrize("shaft_damping", [0.0, 4.0])
def test_constant_coefficients_floquet_equals_averaged(shaft_damping):
    """Both shafts, rigid rod, e = 0: M, D, K do not depend on the angle (frozen band of zero
    width), so Phi(T) = exp(<A> T) and the Floquet values are the averaged ones. The
    monodromy is a product of 128+ propagators: round-off ~ steps x eps x (|A| T) ~ 1e-12."""
    c = preset_config(
        "paper",
        [
            "stiffness.output1_shaft=1.549e4",
            "stiffness.output2_shaft=8.458e3",
            f"damping.output1_shaft={shaft_damping}",
        ],
    )
    analysis = modal_analysis(c)
    assert len(analysis.modes) == 2
    for mode in analysis.modes:
        assert mode.band_hz[1] - mode.band_hz[0] <= 1e-12 * mode.frequency_hz
        assert mode.frequency_hz == pytest.approx(mode.averaged_frequency_hz, rel=1e-11)
        assert mode.damped_frequency_hz == pytest.approx(
            mode.averaged_damped_frequency_hz, rel=1e-11
        )
        assert mode.damping_ratio == pytest.approx(mode.averaged_damping_ratio, rel=1e-9, abs=1e-12)
        assert mode.stable and mode.averaged_stable
    if shaft_damping:
        assert analysis.modes[1].damping_ratio > 1e-3  # the damped shaft really is damped


# ----------------------------------------------------------------- (b) nonlinear ringing


def _ringing(block_inertia: float, rod_damping: float):
    """Ring the rod in the nonlinear model: unstretched start minus quasi-static start.

    Returns the fitted natural frequency [Hz], damping ratio and damped frequency [Hz] of
    the ringing, its spectral peak [Hz], the relative speed ripple of the free motion, and
    the config.
    """
    common = [
        f"damping.rod={rod_damping}",
        "simulation.t_end=0.25",
        "simulation.output_dt=0.0001",
        "simulation.rtol=1e-11",
        "simulation.atol=1e-14",
        'simulation.elastic_method="DOP853"',
    ]
    config = light(block_inertia, *common)
    loud = simulate_elastic(light(block_inertia, *common, 'initial.springs="unstretched"'))
    quiet = simulate_elastic(config)
    t = loud.t
    ring = loud["rod_deflection"] - quiet["rod_deflection"]
    speed = quiet["omega_block"]
    mean = float(np.mean(speed))
    ripple = float(np.ptp(speed)) / (2 * mean)
    peak = dominant_frequency(t, ring)

    # ring = e^{sigma t} (sidebands at omega + k Omega, the Floquet solution's harmonics)
    #        + the slow motion's difference (harmonics of the rotation, growing linearly)
    def basis(sigma: float, omega: float) -> np.ndarray:
        decay = np.exp(sigma * t)
        cols = []
        for k in (-2, -1, 0, 1, 2):
            arg = (omega + k * mean) * t
            cols += [decay * np.cos(arg), decay * np.sin(arg)]
        cols += [np.ones_like(t), t]
        for k in (1, 2, 3, 4):
            for wave in (np.cos(k * mean * t), np.sin(k * mean * t)):
                cols += [wave, t * wave]
        return np.array(cols).T

    def residual(x: np.ndarray) -> np.ndarray:
        b = basis(*x)
        coef, *_ = np.linalg.lstsq(b, ring, rcond=None)
        return b @ coef - ring

    fit = least_squares(residual, [0.0, 2 * math.pi * peak], xtol=1e-15, ftol=1e-15, gtol=1e-15)
    sigma, omega = fit.x
    assert np.sqrt(np.mean(fit.fun**2)) < 1e-3 * np.ptp(ring)  # the model explains the signal
    wn = math.hypot(sigma, omega)
    return wn / (2 * math.pi), -sigma / wn, omega / (2 * math.pi), peak, ripple, config


@pytest.mark.parametrize("block_inertia", [0.1, 0.8])
@pytest.mark.slow
def test_rod_ringing_of_the_nonlinear_model_light_block(block_inertia):
    """The frequency and decay of the rod's ringing in the nonlinear simulation are the
    Floquet values; the averaged frequency is off by ~9x the tolerance.

    Tolerance: the linearisation is about constant speed, the simulated engine runs free and
    its speed ripples by eps = (max - min) / (2 mean) (6.7e-4 at J = 0.1, 8.6e-5 at 0.8); a
    linearisation about a motion off by eps is off by O(eps) (measured: 0.17 eps in
    frequency, 0.35 eps in damping at J = 0.1; 0.19 and 0.23 eps at 0.8). The ringing is
    read to ~1e-6 (the fit and the spectral peak agree to that; 39 cycles). So allow eps.
    Averaged: 5.7e-3 (J = 0.1) and 7.3e-4 (J = 0.8) low, 8.5 eps: outside."""
    rod_damping = 4.0  # zeta ~ b / (2 sqrt(k1 m_p)) = 2e-3: 39 % decay over the run
    f_ring, zeta_ring, f_damped, peak, eps, config = _ringing(block_inertia, rod_damping)
    (mode,) = modal_analysis(config).modes
    print(
        f"J={block_inertia}: ring {f_ring:.8g} Hz zeta {zeta_ring:.6g}; Floquet "
        f"{mode.frequency_hz:.8g} Hz zeta {mode.damping_ratio:.6g}; averaged "
        f"{mode.averaged_frequency_hz:.8g} Hz zeta {mode.averaged_damping_ratio:.6g}; "
        f"ripple {eps:.3g}"
    )
    # two readings of the signal: the Hann-windowed peak of a decaying signal, ~1e-6
    assert peak == pytest.approx(f_damped, rel=2e-6)
    assert f_ring == pytest.approx(mode.frequency_hz, rel=eps)
    assert zeta_ring == pytest.approx(mode.damping_ratio, rel=eps)
    assert abs(f_ring / mode.averaged_frequency_hz - 1) > 5 * eps  # the averaged value misses
    assert mode.stable


# --------------------------------------------------------------------- (c) convergence


def test_monodromy_converges_at_fourth_order_and_matches_a_second_integrator():
    """Magnus-4: the multiplier error falls 16x per halving of the step; the converged
    monodromy matches DOP853 on the same variational equations (rtol 1e-12) to 1e-8: the
    global error of DOP853 ~ rtol x its ~10^3 steps (2.7e-9 measured), Magnus with 1024
    steps ~1e-12."""
    model = ElasticModel(light(0.1))
    grids = (32, 64, 128, 512)

    def rod_multiplier(steps: int) -> complex:
        # the elastic pair, not the rigid rotation's double 1 (a Jordan block: its
        # numerical splitting falls only as the square root of the error)
        mu = np.linalg.eigvals(monodromy_matrix(model, SPEED, steps))
        return complex(max(mu, key=lambda z: abs(z - 1) + (1e-9 if z.imag > 0 else 0)))

    mus = [rod_multiplier(n) for n in grids]
    errors = [abs(mus[i] - mus[-1]) for i in range(len(grids) - 1)]
    assert 12 < errors[0] / errors[1] < 20
    assert 12 < errors[1] / errors[2] < 20

    reference = steady_reference(model, SPEED)
    n = model.n

    def rhs(t: float, y: np.ndarray) -> np.ndarray:
        a = full_first_order(*reference.matrices(SPEED * t))
        return (a @ y.reshape(2 * n, 2 * n)).ravel()

    period = 2 * math.pi / SPEED
    sol = solve_ivp(
        rhs, (0.0, period), np.eye(2 * n).ravel(), method="DOP853", rtol=1e-12, atol=1e-14
    )
    other = sol.y[:, -1].reshape(2 * n, 2 * n)
    magnus = monodromy_matrix(model, SPEED, 1024)
    scale = np.max(np.abs(other), axis=0)
    assert np.max(np.abs(magnus - other) / scale) < 1e-8
    assert sol.t.size > 100  # a real integration, not one step


def test_exponents_converge_under_tolerance_refinement():
    """Each tightening of rtol moves the exponent by less than the looser rtol allowed; the
    last refinement's change is within rtol (and the Magnus error ~1/16 of it)."""
    model = ElasticModel(light(0.1))
    results = {rtol: floquet_exponents(model, SPEED, rtol=rtol) for rtol in (1e-6, 1e-9, 1e-12)}
    best = elastic_exponent(results[1e-12])
    for rtol, result in results.items():
        lam = elastic_exponent(result)
        assert result.error <= rtol * abs(lam)
        assert abs(lam - best) <= rtol * abs(best)
    assert results[1e-12].steps > results[1e-6].steps


# ------------------------------------------------------------------------ structure


def test_reference_is_a_periodic_solution_and_the_rotation_has_multiplier_one():
    """The steady deflections solve the deflection rows of the Lagrange expression; the
    reference's own rate (p*', p*'') is carried over one revolution into itself (the phase
    of the rotation: multiplier 1), and the undamped rod stays on the unit circle."""
    model = ElasticModel(light(0.1))
    reference = steady_reference(model, SPEED)
    assert reference.relative_residual < 1e-10
    p, pd, pdd, pddd = reference.state(0.0)
    z = np.concatenate((pd, pdd))
    phi = monodromy_matrix(model, SPEED, 1024)
    assert np.allclose(phi @ z, z, rtol=0, atol=1e-8 * np.max(np.abs(z)))
    result = floquet_exponents(model, SPEED)
    lam = elastic_exponent(result)
    assert abs(lam.real) <= 1e-8 * abs(lam)


@pytest.mark.slow
def test_branch_followed_across_many_rotation_frequencies():
    """Steel rod (3.5 kHz) at 20 rad/s (3.2 Hz) with a light block: the parametric shift is
    12 Hz, ~4 rotation frequencies, so the nearest-branch choice would be wrong. A mode this
    much faster than the rotation runs at the revolution average of its frozen-angle
    frequency (adiabatic limit): the followed branch lands there, within the band, to
    O((f_rot / f)^2)."""
    c = preset_config(
        "steel",
        [
            "mass.block_inertia=0.1",
            "mass.piston_inertia=0",
            "mass.aux_stone_inertia=0",
            "mass.crank_inertia=0",
        ],
    )
    rod = next(m for m in modal_analysis(c).modes if m.spring == "rod")
    f_rot = c.initial.omega_block / (2 * math.pi)
    assert abs(rod.frequency_hz - rod.averaged_frequency_hz) > 2 * f_rot
    assert rod.band_hz[0] <= rod.frequency_hz <= rod.band_hz[1]
    assert rod.frequency_hz == pytest.approx(rod.frozen_mean_hz, rel=1e-4)


def test_expm_stack_against_scipy():
    """The batched Pade-13 exponential against scipy.linalg.expm, small to large norms."""
    rng = np.random.default_rng(7)
    for scale in (1e-3, 1.0, 30.0):
        stack = rng.normal(size=(20, 6, 6)) * scale
        want = np.array([expm(a) for a in stack])
        got = expm_stack(stack)
        assert np.max(np.abs(got - want) / np.max(np.abs(want))) < 1e-11
