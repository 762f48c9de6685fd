"""The Campbell diagram of the elastic model: natural frequencies against block speed.

Campbell diagram
----------------
Natural frequencies against block speed, with the engine-order lines f = k |Omega| / 2 pi.
The orders drawn are 1 and 2 (2 = crank order and the two power strokes per revolution)
and every other harmonic of the excitation R(phi) found by FFT over a revolution. A
critical speed is a crossing of an order line with a frequency curve, found by root
finding on f_i(Omega) - k Omega / 2 pi between grid points.

The frequencies are those of the revolution-averaged linearisation
(:mod:`rotcyl.studies.modes.linearise`, :mod:`rotcyl.studies.modes.modal`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
from scipy.optimize import brentq

from rotcyl.config.parameters import EngineConfig
from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.errors import ConfigError
from rotcyl.progress import ProgressFn
from rotcyl.studies.modes.linearise import (
    _DEFLECTION_SPRING,
    _eigen,
    _require_springs,
    _spring_stiffness,
    averaged_matrices,
)

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.modes.modal import ModalAnalysis


@dataclass(frozen=True)
class CriticalSpeed:
    """A crossing of an engine-order line with a natural-frequency curve.

    ``mode`` is the curve (column of :attr:`CampbellDiagram.frequencies_hz`, 1-based),
    ``spring`` the spring whose mode it follows.
    """

    mode: int
    spring: str
    order: int
    speed: float  # [rad/s]
    frequency_hz: float

    @property
    def rpm(self) -> float:
        """Block speed [1/min]."""
        return self.speed * 60.0 / (2 * math.pi)


@dataclass(frozen=True)
class CampbellDiagram:
    """Natural frequencies over a speed range, and the critical speeds.

    Attributes
    ----------
    speeds : ndarray
        Block speeds [rad/s], shape (n,).
    frequencies_hz : ndarray
        Natural frequency of each spring's mode at each speed [Hz], shape (n, modes);
        NaN where a mode diverges.
    springs : tuple of str
        The spring whose mode each column follows.
    orders : tuple of int
        Engine orders drawn.
    critical : tuple of CriticalSpeed
        Order-line crossings, by speed.
    """

    speeds: FloatArray
    frequencies_hz: FloatArray
    springs: tuple[str, ...]
    orders: tuple[int, ...]
    critical: tuple[CriticalSpeed, ...]


def _spring_frequencies(model: ElasticModel, speed: float) -> FloatArray:
    """Natural frequency of each finite spring's mode [Hz], in ``model.variant`` order.

    Each mode is assigned to the spring holding most of its strain energy, so that a curve
    of the Campbell diagram follows one physical mode through crossings of the curves;
    should two modes claim the same spring (strong coupling), they are taken by frequency.
    """
    avg = averaged_matrices(model, speed)
    stiff = _spring_stiffness(model)
    springs = [_DEFLECTION_SPRING[d] for d in model.deflection_names[1:]]
    found = _eigen(avg["mass"], avg["damping"], avg["stiffness"])
    freqs = np.array([wn / (2 * math.pi) for wn, *_ in found])
    owner = []
    for *_, shape in found:
        energy = [stiff[s] * abs(shape[1 + j]) ** 2 for j, s in enumerate(springs)]
        owner.append(springs[int(np.argmax(energy))])
    if len(set(owner)) != len(owner) or len(owner) != len(model.variant):
        return np.sort(freqs)
    return np.array([freqs[owner.index(s)] for s in model.variant])


def campbell(
    config: EngineConfig,
    speeds: Sequence[float],
    orders: Sequence[int] | None = None,
    model: ElasticModel | None = None,
    progress: ProgressFn | None = None,
) -> CampbellDiagram:
    """Natural frequencies over ``speeds`` [rad/s], engine orders and critical speeds.

    Parameters
    ----------
    orders : sequence of int, optional
        Engine orders; default those of :func:`rotcyl.studies.modes.modal.modal_analysis` at
        ``initial.omega_block``.
    model : ElasticModel, optional
        The numeric model of ``config`` (built here if omitted).
    progress : callable, optional
        Handed the fraction of the speeds done [-] (:mod:`rotcyl.progress`), 1 when the
        critical speeds are found.
    """
    if config.friction.any:
        raise ConfigError(
            "[friction] is invalid with the Campbell diagram: allowed is a configuration "
            "without [friction] (the linearisation of the elastic model has no friction)"
        )
    model = model if model is not None else ElasticModel(config)
    _require_springs(model)
    speeds = np.asarray(speeds, dtype=float)
    if orders is None:
        from rotcyl.studies.modes.modal import modal_analysis  # modes imports this module

        orders = modal_analysis(config, model=model, bands=False, floquet=False).excitation_orders
    rows = []
    for w in speeds:
        rows.append(_spring_frequencies(model, float(w)))
        if progress is not None:
            progress(0.95 * len(rows) / speeds.size)
    freqs = np.array(rows)
    springs = tuple(model.variant)
    critical: list[CriticalSpeed] = []
    for order in orders:
        for j in range(freqs.shape[1]):

            def gap(w: float, j: int = j, order: int = order) -> float:
                return float(_spring_frequencies(model, w)[j] - order * abs(w) / (2 * math.pi))

            g = freqs[:, j] - order * np.abs(speeds) / (2 * math.pi)
            for i in range(len(speeds) - 1):
                a, b = g[i], g[i + 1]
                if not (np.isfinite(a) and np.isfinite(b)):
                    continue
                if a == 0.0:
                    root = float(speeds[i])
                elif a * b < 0.0:
                    root = float(
                        brentq(gap, speeds[i], speeds[i + 1], xtol=1e-12, rtol=1e-13, maxiter=200)
                    )
                else:
                    continue
                f = order * abs(root) / (2 * math.pi)
                critical.append(CriticalSpeed(j + 1, springs[j], int(order), root, f))
            if g[-1] == 0.0:
                root = float(speeds[-1])
                critical.append(
                    CriticalSpeed(
                        j + 1, springs[j], int(order), root, order * abs(root) / (2 * math.pi)
                    )
                )
    critical.sort(key=lambda c: (abs(c.speed), c.order, c.mode))
    if progress is not None:
        progress(1.0)
    return CampbellDiagram(
        speeds=speeds,
        frequencies_hz=freqs,
        springs=springs,
        orders=tuple(int(o) for o in orders),
        critical=tuple(critical),
    )


def default_speeds(analysis: ModalAnalysis, speed: float) -> FloatArray:
    """0 to max(2 |speed|, 1.5 x the speed where the 1x line meets the lowest mode), 61 points."""
    finite = [m.frequency_hz for m in analysis.modes if math.isfinite(m.frequency_hz)]
    lowest = min(finite) if finite else 0.0
    top = max(2 * abs(speed), 1.5 * 2 * math.pi * lowest, 1.0)
    return np.linspace(0.0, top, 61)


def _check_speeds(speeds: Sequence[float]) -> FloatArray:
    """``speeds`` as a float array, or a ConfigError naming the parameter."""
    try:
        grid = np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(
            f"speeds = {speeds!r} is invalid: allowed is a sequence of block speeds [rad/s]"
        ) from None
    if grid.ndim != 1 or grid.size < 2 or grid.size > 2000:
        raise ConfigError(
            f"speeds = {speeds!r} is invalid: allowed is a 1-D sequence of 2 to 2000 block "
            "speeds [rad/s]"
        )
    if not np.all(np.isfinite(grid)) or np.any(np.diff(grid) <= 0.0):
        raise ConfigError(
            f"speeds = {grid.tolist()!r} is invalid: allowed are finite block speeds [rad/s] "
            "in increasing order"
        )
    return grid
