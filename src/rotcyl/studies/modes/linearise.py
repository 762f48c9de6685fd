"""The linearisation of the elastic model about steady rotation (see :mod:`rotcyl.studies.modes.modal`).

The revolution-averaged and frozen-angle coefficient matrices, the eigenvalues of the
first-order form and their grouping into modes, and the harmonics of the excitation.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.optimize import linear_sum_assignment

from rotcyl.elastic.numeric import ElasticModel, FloatArray
from rotcyl.errors import ConfigError
from rotcyl.studies.modes.floquet import FloquetResult, first_order_matrix

#: Angles over one revolution for the averages and the frozen-angle bands.
N_ANGLES = 64
#: Highest engine order searched in the excitation.
MAX_ORDER = 12
#: Orders always drawn: the block speed and the crank / power-stroke order.
BASE_ORDERS = (1, 2)
#: Absolute coordinate of each deflection coordinate, and the spring behind it.
_DEFLECTION_SPRING = {"d1": "output1_shaft", "d2": "output2_shaft", "dr": "rod"}
_COORDINATE_LABEL = {
    "phi": "phi_block",
    "theta1": "theta_out1",
    "theta2": "theta_out2",
    "x": "piston_x",
}


# --------------------------------------------------------------------------- linearisation


def _angles(n: int = N_ANGLES) -> FloatArray:
    return 2 * np.pi * np.arange(n) / n


def frozen_matrices(model: ElasticModel, phi: float, speed: float) -> dict[str, FloatArray]:
    """M, D, K of the linearisation at one block angle, K's phi column set to zero."""
    lin = model.linear(phi, speed)
    lin["stiffness"] = lin["stiffness"].copy()
    lin["stiffness"][:, 0] = 0.0
    return lin


def averaged_matrices(
    model: ElasticModel, speed: float, n_angles: int = N_ANGLES
) -> dict[str, FloatArray]:
    """Revolution averages of M, D, K, H and the sampled excitation R (see module docstring).

    Returns
    -------
    dict
        ``mass``, ``damping``, ``stiffness``, ``transform`` (averaged), ``residual`` (each
        angle, shape (n_angles, n)) and ``phase_column`` (the largest |dR/dphi| average,
        relative, before it is set to zero: a check of the averaging, ~1e-16).
    """
    samples = [model.linear(phi, speed) for phi in _angles(n_angles)]
    avg = {
        k: np.mean([s[k] for s in samples], axis=0)
        for k in ("mass", "damping", "stiffness", "transform")
    }
    col = np.abs(avg["stiffness"][:, 0])
    scale = max(float(np.max(np.abs([s["stiffness"][:, 0] for s in samples]))), 1e-300)
    avg["phase_column"] = np.asarray(float(np.max(col)) / scale)
    avg["stiffness"] = avg["stiffness"].copy()
    avg["stiffness"][:, 0] = 0.0
    avg["residual"] = np.array([s["residual"] for s in samples])
    return avg


def _roots(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> tuple[np.ndarray, np.ndarray, list[tuple[int, ...]]]:
    """Eigenvalues, eigenvectors and elastic-mode groups of M p'' + D p' + K p = 0.

    K[:, 0] = 0 (phi cyclic). Each group is ``(i,)`` for an oscillating mode (the root with
    Im > 0) or ``(i1, i2)`` for two real roots paired in order; the rigid-rate root is left
    out. Groups come in no particular order.
    """
    m = mass.shape[0] - 1
    lam, vec = np.linalg.eig(first_order_matrix(mass, damping, stiffness))
    # the rigid-rate eigenvalue: real, with its motion mostly the block's speed
    scale = float(np.max(np.abs(lam))) or 1.0
    real = [i for i in range(lam.size) if abs(lam[i].imag) <= 1e-9 * scale]

    def block_share(i: int) -> float:
        v = vec[:, i]
        kin = np.concatenate(([v[0]], v[m + 1 :]))  # phi', d'
        total = float(np.real(np.conj(kin) @ mass @ kin))
        return float(mass[0, 0] * abs(v[0]) ** 2) / max(total, 1e-300)

    rigid = max(real, key=block_share) if real else None
    groups: list[tuple[int, ...]] = [(i,) for i in range(lam.size) if lam[i].imag > 1e-9 * scale]
    leftover = sorted((lam[i].real, i) for i in real if i != rigid)
    groups += [(i1, i2) for (_, i1), (_, i2) in zip(leftover[0::2], leftover[1::2], strict=False)]
    return lam, vec, groups


def _root_values(roots: Sequence[complex], scale: float) -> tuple[float, float, float, bool]:
    """(natural angular frequency, damped angular frequency, damping ratio, stable) of a group.

    One root: |lambda|, |Im lambda|, -Re lambda / |lambda|. Two roots: a complex pair
    (taken as its Im >= 0 member) or two real roots l1, l2: sqrt(l1 l2), 0,
    -(l1 + l2) / (2 sqrt(l1 l2)); NaN when l1 l2 <= 0 (divergence).
    """
    if len(roots) == 2 and all(abs(r.imag) <= 1e-9 * scale for r in roots):
        l1, l2 = (float(r.real) for r in roots)
        prod = l1 * l2
        if prod > 0:
            wn = math.sqrt(prod)
            return wn, 0.0, -(l1 + l2) / (2 * wn), max(l1, l2) <= 1e-12 * scale
        return math.nan, 0.0, math.nan, False
    root = max(roots, key=lambda r: r.imag)
    wn = float(abs(root))
    return wn, float(abs(root.imag)), float(-root.real / wn), bool(root.real <= 1e-12 * scale)


def _eigen(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> list[tuple[float, float, float, bool, np.ndarray]]:
    """Elastic modes of M p'' + D p' + K p = 0 with K[:, 0] = 0 (phi cyclic).

    Returns (natural angular frequency, damped angular frequency, damping ratio, stable,
    displacement eigenvector in p) for each elastic mode, by frequency.
    """
    return [item[:5] for item in _eigen_groups(mass, damping, stiffness)]


def _eigen_groups(
    mass: FloatArray, damping: FloatArray, stiffness: FloatArray
) -> list[tuple[float, float, float, bool, np.ndarray, tuple[int, ...], np.ndarray]]:
    """:func:`_eigen`, each mode also with its root group and all the eigenvalues."""
    m = mass.shape[0] - 1
    lam, vec, groups = _roots(mass, damping, stiffness)
    scale = float(np.max(np.abs(lam))) or 1.0
    out = []
    for group in groups:
        wn, wd, zeta, stable = _root_values([complex(lam[i]) for i in group], scale)
        first = group[0]
        v = vec[:, first]
        root = lam[first]
        head = v[0] / root if root else 0.0
        shape = np.concatenate(([head], v[1 : m + 1])).astype(complex)
        out.append((wn, wd, zeta, stable, shape, group, lam))
    out.sort(key=lambda item: (math.isnan(item[0]), item[0]))
    return out


def _harmonics(residual: FloatArray) -> dict[int, float]:
    """Relative amplitude of each harmonic 1..MAX_ORDER of the sampled excitation."""
    spectrum = np.abs(np.fft.rfft(residual, axis=0)) / residual.shape[0]  # (harmonics, eqs)
    out: dict[int, float] = {}
    for eq in range(residual.shape[1]):
        col = spectrum[:, eq]
        top = float(np.max(col[1 : MAX_ORDER + 1])) if col.size > 1 else 0.0
        floor = 1e-12 * (float(col[0]) + top)
        if top <= floor:
            continue
        for k in range(1, min(MAX_ORDER, col.size - 1) + 1):
            rel = float(col[k]) / top
            if col[k] > floor and rel > 1e-6:
                out[k] = max(out.get(k, 0.0), rel)
    return dict(sorted(out.items()))


def _mass_weights(model: ElasticModel) -> FloatArray:
    """sqrt of the revolution-averaged diagonal of the absolute mass matrix."""
    from rotcyl.elastic.simulate import rigid_state

    diag = []
    for phi in _angles():
        q, qd = rigid_state(model, float(phi), 0.0)
        diag.append(np.diag(model.matrices(q, qd)["M"]))
    return np.sqrt(np.mean(diag, axis=0))


def _spring_stiffness(model: ElasticModel) -> dict[str, float]:
    k = model.config.stiffness
    return {s: float(getattr(k, s)) for s in model.variant}


def _require_springs(model: ElasticModel) -> None:
    if not model.variant:
        raise ConfigError(
            "every [stiffness] value is inf (rigid), so the engine has no elastic mode: give "
            "stiffness.rod, stiffness.output1_shaft or stiffness.output2_shaft a finite value"
        )


def _floquet_values(
    floquet: FloquetResult, lam: np.ndarray, groups: list[tuple[int, ...]], group: tuple[int, ...]
) -> tuple[float, float, float, bool, complex]:
    """Floquet (wn, wd, zeta, stable, multiplier) of the averaged root group ``group``.

    ``lam`` are the averaged eigenvalues the ``groups`` index (rigid rotation left out); they
    are matched one to one to the non-rigid roots the Floquet exponents were followed from.
    """
    old = sorted(i for g in groups for i in g)
    new = [i for i in range(floquet.exponents.size) if i not in floquet.rigid]
    rows, cols = linear_sum_assignment(np.abs(lam[old][:, None] - floquet.averaged[new][None, :]))
    match = {old[r]: new[c] for r, c in zip(rows, cols, strict=True)}
    roots = [complex(floquet.exponents[match[i]]) for i in group]
    scale = max(float(np.max(np.abs(floquet.exponents))), abs(floquet.speed), 1e-300)
    wn, wd, zeta, _ = _root_values(roots, scale)
    margin = [floquet.rtol * max(abs(r), abs(floquet.speed)) for r in roots]
    stable = all(r.real <= tol for r, tol in zip(roots, margin, strict=True))
    if math.isnan(wn):
        stable = False
    top = max(roots, key=lambda r: r.imag)
    mult = complex(np.exp(top * floquet.period)) if math.isfinite(floquet.period) else 1.0 + 0j
    return wn, wd, zeta, stable, mult
