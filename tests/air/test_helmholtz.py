"""The compiled Helmholtz equation of air against CoolProp's HEOS backend (the oracle).

``rotcyl.air.helmholtz`` evaluates inside numba the equation CoolProp evaluates for
"Air", from CoolProp's own coefficients. The two are the same formulas in double
precision, summed in a slightly different order, so they should agree to a few units of
the last place. Measured (20 000 random (ρ, T), ρ log-uniform 1e-3..400 kg/m^3,
T 60..1000 K, the single-phase ones): max relative difference 7e-16 in p, 2.4e-15 in u
and h (relative to max(|u|, c_v T)), 8e-16 in c_v, 7.4e-15 in (∂u/∂ρ)_T. The tolerance
below, 1e-12, is the target set for this module and leaves a factor > 100 above that.

The flashes. CoolProp's PT flash agrees with ours to ~1e-14 in ρ (3000 states).
CoolProp's HmassP flash is looser: measured up to 9.2e-10 relative in T (8.7e-10 at
0.1 MPa, 150 K; its own iteration tolerance), so it is not the oracle for
``temperature_ph``. The oracle is the round trip: h = h(p, T) from CoolProp's PT flash,
then ``temperature_ph(p, h)`` must give T back (measured ≤ 4.6e-15 over 3000 states,
from guesses 0.2..5 T); it must also lie within 1e-10 of CoolProp's HmassP answer, or
else closer to that T than CoolProp's answer is.
"""

from __future__ import annotations

import copy
import json
import math

import CoolProp.CoolProp as cp
import numba
import numpy as np
import pytest

from rotcyl.air import helmholtz

TOL_STATE = 1e-12
TOL_FLASH = 1e-10
#: Our flashes converge to relative steps < STEP_TOL (1e-9) then take one more Newton
#: step, so their error is round-off (measured <= 5e-15 in T and ρ); 1e-13 leaves ~20x.
TOL_ROUND_TRIP = 1e-13


@pytest.fixture(scope="module")
def hp() -> np.ndarray:
    return helmholtz.coefficients()


@pytest.fixture(scope="module")
def air():
    return cp.AbstractState("HEOS", "Air")


def _bad_phases() -> set[int]:
    return {cp.iphase_twophase, cp.iphase_liquid, cp.iphase_critical_point}


def _oracle(air, rho: float, t: float) -> np.ndarray:
    air.update(cp.DmassT_INPUTS, rho, t)
    return np.array(
        [
            air.p(),
            air.umass(),
            air.hmass(),
            air.cvmass(),
            air.first_partial_deriv(cp.iUmass, cp.iDmass, cp.iT),
        ]
    )


def _relative_errors(ours: np.ndarray, ref: np.ndarray, t: float) -> np.ndarray:
    """|ours - ref| over p, max(|u|, c_v T), max(|h|, c_v T), c_v, |(∂u/∂ρ)_T|."""
    cvt = ref[3] * t
    scale = np.array(
        [abs(ref[0]), max(abs(ref[1]), cvt), max(abs(ref[2]), cvt), abs(ref[3]), abs(ref[4])]
    )
    return np.abs(ours - ref) / scale


def _gas_states(air, n: int, seed: int) -> list[tuple[float, float]]:
    rng = np.random.default_rng(seed)
    rho = np.exp(rng.uniform(math.log(1e-3), math.log(400.0), n))
    temp = rng.uniform(60.0, 1000.0, n)
    out = []
    for r, t in zip(rho, temp, strict=True):
        try:
            air.update(cp.DmassT_INPUTS, float(r), float(t))
        except ValueError:
            continue
        if air.phase() not in _bad_phases():
            out.append((float(r), float(t)))
    return out


def test_random_gas_states_match_coolprop(hp, air):
    states = _gas_states(air, 3000, seed=20261220)
    assert len(states) > 2500  # most of the box is gas; the dome is a corner of it
    worst = np.zeros(5)
    for r, t in states:
        err = _relative_errors(np.array(helmholtz.state(r, t, hp)), _oracle(air, r, t), t)
        worst = np.maximum(worst, err)
    assert np.all(worst <= TOL_STATE), worst


def test_entropy_matches_coolprop(hp, air):
    """s as CoolProp's smass(), relative to max(|s|, c_v) (s crosses zero); measured 2.1e-15."""
    worst = 0.0
    for r, t in _gas_states(air, 1000, seed=99):
        air.update(cp.DmassT_INPUTS, r, t)
        ref = air.smass()
        worst = max(worst, abs(helmholtz.entropy(r, t, hp) - ref) / max(abs(ref), air.cvmass()))
    assert worst <= TOL_STATE


def test_state_outside_its_domain_is_not_finite(hp):
    """No exception inside a kernel: non-positive ρ or T give NaN (numpy error model)."""
    for rho, t in [(-1.0, 300.0), (1.0, 0.0), (1.0, -5.0)]:
        assert not np.all(np.isfinite(helmholtz.state(rho, t, hp)))
    assert not math.isfinite(helmholtz.state(0.0, 300.0, hp)[4])


def _explicit_states(air) -> list[tuple[float, float]]:
    """A charged tank, a cold expanded chamber, and states near the critical point."""
    pts = []
    for p, t in [(20e6, 293.0), (0.1e6, 150.0), (0.1e6, 293.15), (1e3, 60.0)]:
        air.update(cp.PT_INPUTS, p, t)
        pts.append((air.rhomass(), t))
    rho_r = helmholtz.coefficients()[2]
    t_max = helmholtz.max_condensing_temperature()
    for t in (t_max + 1e-3, t_max + 0.1, 133.0, 135.0, 140.0):
        for f in (0.5, 0.9, 1.0, 1.1, 1.5):
            pts.append((f * rho_r, t))
    rho_c = air.rhomass_critical()  # 342.7 kg/m^3, not the reducing 302.6 kg/m^3
    for t in (air.T_critical() + 1e-3, t_max + 1e-3, 133.5):
        for f in (0.8, 0.95, 1.0, 1.05, 1.2):
            pts.append((f * rho_c, t))
    for p, t in [(3.8e6, 133.0), (3.7e6, 132.7), (3.9e6, 140.0)]:
        air.update(cp.PT_INPUTS, p, t)
        pts.append((air.rhomass(), t))
    return pts


def test_explicit_states_match_coolprop(hp, air):
    for r, t in _explicit_states(air):
        ref = _oracle(air, r, t)
        assert air.phase() not in _bad_phases(), (r, t)
        err = _relative_errors(np.array(helmholtz.state(r, t, hp)), ref, t)
        assert np.all(err <= TOL_STATE), (r, t, err)


def _pt_gas(air, n: int, seed: int) -> list[tuple[float, float]]:
    """(p, T) of random single-phase states."""
    out = [(20e6, 293.0), (0.1e6, 150.0), (3.8e6, 133.0), (3.7e6, 132.7), (1e3, 60.0)]
    for r, t in _gas_states(air, n, seed):
        air.update(cp.DmassT_INPUTS, r, t)
        p = air.p()
        try:  # a few states next to the dew line: CoolProp's PT flash of the pseudo-pure
            air.update(cp.PT_INPUTS, p, t)  # fluid, which uses the ancillary dew line,
        except ValueError:  # calls them two-phase
            continue
        if air.phase() not in _bad_phases():
            out.append((p, t))
    return out


def test_density_pt_matches_coolprop(hp, air):
    for p, t in _pt_gas(air, 400, seed=7):
        air.update(cp.PT_INPUTS, p, t)
        ref = air.rhomass()
        for guess in (-1.0, 0.9 * ref, 1.05 * ref):
            rho = helmholtz.density_pt(p, t, hp, guess)
            assert abs(rho - ref) <= TOL_FLASH * ref, (p, t, guess, rho, ref)
            assert abs(helmholtz.state(rho, t, hp)[0] - p) <= TOL_ROUND_TRIP * p


def test_temperature_ph_round_trip_and_coolprop(hp, air):
    rng = np.random.default_rng(11)
    for p, t in _pt_gas(air, 400, seed=8):
        air.update(cp.PT_INPUTS, p, t)
        h = air.hmass()
        lo, hi = [(0.9, 1.2), (0.2, 0.5), (2.0, 5.0)][int(rng.integers(3))]
        guess = t * float(rng.uniform(lo, hi))  # near T, and far below or above it
        ours = helmholtz.temperature_ph(p, h, hp, guess)
        assert abs(ours - t) <= TOL_ROUND_TRIP * t, (p, t, guess, ours)
        try:
            air.update(cp.HmassP_INPUTS, h, p)
        except ValueError:  # CoolProp's HP flash fails near the dome of the pseudo-pure fluid
            continue
        theirs = air.T()
        # CoolProp's own answer is off by up to ~1e-9 (its flash tolerance): ours must be
        # within 1e-10 of it or else closer to the true T than CoolProp's.
        assert abs(ours - theirs) <= max(TOL_FLASH * t, abs(theirs - t) + TOL_ROUND_TRIP * t)


def test_explicit_flash_points(hp, air):
    for p, t in [(20e6, 293.0), (0.1e6, 150.0)]:
        air.update(cp.PT_INPUTS, p, t)
        rho, h = air.rhomass(), air.hmass()
        assert helmholtz.density_pt(p, t, hp, -1.0) == pytest.approx(rho, rel=TOL_FLASH)
        assert helmholtz.temperature_ph(p, h, hp, 293.15) == pytest.approx(t, rel=TOL_ROUND_TRIP)


def test_flash_nan_on_invalid_input(hp):
    assert math.isnan(helmholtz.density_pt(-1.0, 300.0, hp, -1.0))
    assert math.isnan(helmholtz.temperature_ph(-1.0, 4e5, hp, 300.0))
    assert math.isnan(helmholtz.temperature_ph(1e5, 4e5, hp, -3.0))
    assert math.isnan(helmholtz.temperature_ph(1e5, -1e9, hp, 300.0))  # no such gas state


def test_callable_from_numba(hp, air):
    """The use the module exists for: the functions inside another compiled function."""

    @numba.njit
    def chain(p, t, hp):
        rho = helmholtz.density_pt(p, t, hp, -1.0)
        _p, _u, h, _cv, _dudrho = helmholtz.state(rho, t, hp)
        return helmholtz.temperature_ph(p, h, hp, t + 20.0)

    assert chain(5e5, 250.0, hp) == pytest.approx(250.0, rel=TOL_ROUND_TRIP)


def _eos() -> dict:
    data = json.loads(cp.get_fluid_param_string("Air", "JSON"))
    return (data[0] if isinstance(data, list) else data)["EOS"][0]


def test_pack_eos_is_coefficients():
    np.testing.assert_array_equal(helmholtz.pack_eos(_eos()), helmholtz.coefficients("Air"))


@pytest.mark.parametrize(
    ("part", "term"),
    [
        ("alphar", {"type": "ResidualHelmholtzGaussian", "n": [1.0], "d": [1], "t": [1]}),
        ("alpha0", {"type": "IdealGasHelmholtzCP0PolyT", "c": [1.0], "t": [1.0]}),
        (
            "alphar",
            {"type": "ResidualHelmholtzPower", "n": [1.0], "d": [1], "t": [1], "l": [0], "g": [1]},
        ),
        ("alpha0", {"type": "IdealGasHelmholtzPlanckEinstein", "n": [1.0], "t": [1.0], "c": [1.0]}),
    ],
)
def test_unknown_term_raises(part, term):
    eos = copy.deepcopy(_eos())
    eos[part].append(term)
    with pytest.raises(ValueError, match="not implemented|unexpected keys|unknown keys"):
        helmholtz.pack_eos(eos)


def test_exactly_one_lead_term():
    eos = copy.deepcopy(_eos())
    eos["alpha0"] = [t for t in eos["alpha0"] if t["type"] != "IdealGasHelmholtzLead"]
    with pytest.raises(ValueError, match="IdealGasHelmholtzLead"):
        helmholtz.pack_eos(eos)


def test_max_condensing_temperature(air):
    t_max = helmholtz.max_condensing_temperature()
    assert t_max >= air.T_critical()
    # Just above it no density is two-phase or liquid (up to 3x the critical density).
    for rho in np.exp(np.linspace(math.log(1e-3), math.log(900.0), 400)):
        air.update(cp.DmassT_INPUTS, float(rho), t_max + 1e-3)
        assert air.phase() not in _bad_phases(), rho
    # ... and 0.15 K below it, some is (it is the top of the envelope, not a loose bound).
    phases = set()
    for rho in np.linspace(200.0, 450.0, 100):
        air.update(cp.DmassT_INPUTS, float(rho), t_max - 0.15)
        phases.add(air.phase())
    assert cp.iphase_twophase in phases
