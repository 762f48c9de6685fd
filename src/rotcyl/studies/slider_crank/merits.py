"""Figures of merit of one engine over one revolution at constant speed.

Shaking force by harmonic order, turning-moment smoothness, and the friction loss of
every couple from the joint loads (first order in the friction coefficients: the loads
are those of the frictionless motion), for the Tusi engine
(:func:`rotcyl.conventional.tusi_loads`) and the slider-crank
(:func:`rotcyl.conventional.slider_crank_loads`). Pure: no files, no solver.

The friction laws, with the ``[friction]`` coefficients: mu r |F| times the joint's
relative rotation rate for bearings and pins, mu |N| times the sliding speed for guides
(a guide's normal load from its resultant force and moment spread over
``geometry.guide_length``: two end contacts). The slider-crank's main bearing takes
``block_bearing``, the output shaft's bearing in both engines.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.conventional.reactions import SliderCrankLoads
from rotcyl.conventional.tusi import TusiLoads
from rotcyl.errors import ConfigError

#: Friction couples of each engine, in the order of the CSV and the figure.
TUSI_COUPLES: tuple[str, ...] = (
    "block_bearing",
    "crank_bearing",
    "pins",
    "piston_guide",
    "stone_guide",
)
SLIDER_COUPLES: tuple[str, ...] = ("main_bearing", "pins", "cylinder_wall")

#: Harmonic orders of the shaking force reported (per revolution of the output shaft).
ORDERS: int = 6


def shaking_orders(fx: FloatArray, fz: FloatArray, orders: int = ORDERS) -> list[float]:
    """Amplitude of each harmonic order of a planar force over one revolution [N].

    Parameters
    ----------
    fx, fz : ndarray
        The force at uniform angles over one revolution, endpoint excluded [N].
    orders : int
        Highest order.

    Returns
    -------
    list of float
        Index k: the largest magnitude of the order-k component vector over the
        revolution (the semi-major axis of its ellipse: a rotating force of magnitude F
        gives F, a reciprocating F cos(k theta) gives F); index 0 the mean force's
        magnitude.
    """
    n = fx.size
    cx, cz = np.fft.rfft(fx) / n, np.fft.rfft(fz) / n
    out = [float(math.hypot(cx[0].real, cz[0].real))]
    for k in range(1, orders + 1):
        mat = 2.0 * np.array([[cx[k].real, -cx[k].imag], [cz[k].real, -cz[k].imag]])
        out.append(float(np.linalg.svd(mat, compute_uv=False)[0]))
    return out


def torque_smoothness(
    angle: FloatArray, torque: FloatArray, inertia: FloatArray, speed: float
) -> dict[str, float]:
    """Turning-moment figures of one revolution at constant speed.

    Parameters
    ----------
    angle : ndarray
        Uniform angles over one revolution, endpoint excluded [rad].
    torque : ndarray
        Torque the engine delivers [N m].
    inertia : ndarray
        Reduced moment of inertia [kg m^2].
    speed : float
        Omega [rad/s].

    Returns
    -------
    dict
        ``mean``, ``min``, ``max`` [N m]; ``fluctuation`` (max - min) / |mean| [-] (nan
        when the mean is zero to round-off, e.g. without gas force);
        ``energy_fluctuation`` dE, the range of the integral of torque - mean [J];
        ``speed_fluctuation`` dE / (J_mean Omega^2), the coefficient the engine's own
        inertia would hold the speed to [-] (nan without inertia).
    """
    step = 2.0 * math.pi / angle.size
    mean = float(np.mean(torque))
    work = np.concatenate([[0.0], np.cumsum(torque - mean) * step])
    d_e = float(np.ptp(work))
    j = float(np.mean(inertia))
    return {
        "mean": mean,
        "min": float(np.min(torque)),
        "max": float(np.max(torque)),
        # no mean torque (no gas force): a ratio to round-off would be meaningless
        "fluctuation": float(np.ptp(torque) / abs(mean))
        if abs(mean) > 1e-9 * float(np.max(np.abs(torque)))
        else math.nan,
        "energy_fluctuation": d_e,
        "speed_fluctuation": d_e / (j * speed**2) if j > 0.0 else math.nan,
    }


def guide_normal(normal: FloatArray, moment: FloatArray, length: float | None) -> FloatArray:
    """The normal load of a guide from its resultant force and moment [N]: two end
    contacts a guide length apart, |N/2 + M/L| + |N/2 - M/L| (just |N| without moment)."""
    if length is None:
        return np.abs(normal)
    return np.abs(0.5 * normal + moment / length) + np.abs(0.5 * normal - moment / length)


def magnitude(x: FloatArray, z: FloatArray) -> FloatArray:
    return np.hypot(x, z)


def friction_tusi(config: EngineConfig, loads: TusiLoads, speed: float) -> dict[str, FloatArray]:
    fr, geo = config.friction, config.geometry
    rc = loads.reactions
    if fr.guide > 0.0 and geo.guide_length is None:
        raise ConfigError(
            "friction.guide > 0 needs geometry.guide_length: allowed is a guide length > 0 [m]"
        )
    return {
        "block_bearing": fr.block_bearing
        * fr.block_bearing_radius
        * magnitude(rc["force_O_x"], rc["force_O_z"])
        * speed,
        "crank_bearing": fr.crank_bearing
        * fr.crank_bearing_radius
        * magnitude(rc["force_E_x"], rc["force_E_z"])
        * 2.0
        * speed,
        # each pin turns at the crank's 2 Omega relative to its slider's Omega
        "pins": fr.pin
        * fr.pin_radius
        * (
            magnitude(rc["force_pinA_x"], rc["force_pinA_z"])
            + magnitude(rc["force_pinB_x"], rc["force_pinB_z"])
        )
        * speed,
        "piston_guide": fr.guide
        * guide_normal(rc["guide_piston_normal"], rc["guide_piston_moment"], geo.guide_length)
        * np.abs(loads.slide_speed_piston),
        "stone_guide": fr.guide
        * guide_normal(rc["guide_stone_normal"], rc["guide_stone_moment"], geo.guide_length)
        * np.abs(loads.slide_speed_stone),
    }


def friction_slider(
    config: EngineConfig, loads: SliderCrankLoads, speed: float
) -> dict[str, FloatArray]:
    fr = config.friction
    mo = loads.motion
    return {
        "main_bearing": fr.block_bearing
        * fr.block_bearing_radius
        * magnitude(*loads.force_O)
        * speed,
        # crank pin: crank theta against rod -beta; piston pin: rod against the piston
        "pins": fr.pin
        * fr.pin_radius
        * (
            magnitude(*loads.force_crank_pin) * np.abs(mo.omega + mo.beta_dot)
            + magnitude(*loads.force_piston_pin) * np.abs(mo.beta_dot)
        ),
        "cylinder_wall": fr.guide * np.abs(loads.side_force) * np.abs(mo.x_dot),
    }


def engine_summary(
    angle: FloatArray,
    losses: dict[str, FloatArray],
    torque: FloatArray,
    inertia: FloatArray,
    shaking: tuple[FloatArray, FloatArray],
    speed: float,
    indicated_power: float,
) -> dict[str, Any]:
    mean_loss = {k: float(np.mean(v)) for k, v in losses.items()}
    smooth = torque_smoothness(angle, torque, inertia, speed)
    if not indicated_power > 0.0:  # no gas work: no mean torque to refer the range to
        smooth["fluctuation"] = math.nan
    total = float(sum(mean_loss.values()))
    return {
        "power_loss": mean_loss,
        "power_loss_total": total,
        "indicated_power": indicated_power,
        "mechanical_efficiency": 1.0 - total / indicated_power if indicated_power > 0 else None,
        "shaking_orders": shaking_orders(*shaking),
        "reduced_inertia": {
            "mean": float(np.mean(inertia)),
            "min": float(np.min(inertia)),
            "max": float(np.max(inertia)),
            "variation": float(np.ptp(inertia) / np.mean(inertia)) if np.mean(inertia) else None,
        },
        "torque": smooth,
    }
