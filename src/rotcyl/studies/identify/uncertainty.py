"""Uncertainty and identifiability at the optimum of a weighted least-squares fit.

With J the Jacobian of the weighted residuals r = (y - m) / σ at the estimate x̂ (n values,
p parameters) and S = Σ r² (twice the cost):

* s² = S / (n - p), the residual variance factor (1 when σ is right and the model fits);
* covariance C = s² (JᵀJ)⁻¹ (Bates & Watts; with ``absolute_sigma`` the given σ are taken
  as exact and C = (JᵀJ)⁻¹), computed from the singular value decomposition of J;
* standard errors SE_i = √C_ii; 95 % intervals x̂_i ± t_{0.975, n-p} SE_i (with
  ``absolute_sigma`` the normal quantile 1.96);
* correlation ρ_ij = C_ij / √(C_ii C_jj);
* singular values σ_k of the scaled Jacobian J·diag(scale) (unit-free: each column per
  relative change of its parameter, the scale being the start's size) and its condition
  number σ_max / σ_min.

Identifiability, reported as one line each (:class:`Finding`). Not identifiable:

* ``no_effect``: a parameter whose scaled column is zero next to the largest
  (< :data:`ZERO_COLUMN` of it): the records do not depend on it;
* ``direction``: a null direction of a rank-deficient Jacobian: a combination the records
  do not depend on at all;
* ``correlated``: a pair with |ρ| ≥ :data:`CORRELATION_LIMIT`: only a combination of the
  two is determined. The remedy names what separates them (for an inertia and a loss
  from coast-downs: a record with a known added inertia or a known torque);
* ``collinear``: an eigenvector of the correlation matrix with an eigenvalue below
  1 - :data:`CORRELATION_LIMIT` that no correlated pair explains (three or more
  parameters, one of them predicted by the others with a multiple correlation near 1; for
  two parameters the eigenvalues are 1 ± ρ, so the limits agree).

Identifiable, with a warning: ``strongly_correlated`` (a pair or a combination as above
between :data:`CORRELATION_WARNING` and :data:`CORRELATION_LIMIT`: determined mainly as a
combination, with large, correlated errors) and ``poorly_determined`` (a standard error
above :data:`RELATIVE_SE_LIMIT` of the estimate: identifiable in principle, not at this
noise). Correlations and eigenvalues are free of the parameters' units and scales; the
singular values of the scaled Jacobian are not (a parameter that moves every value, such
as an initial speed, makes the condition number large without anything undetermined), so
they are reported, not used for the findings.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy import stats

from rotcyl.arrays import FloatArray
from rotcyl.studies.identify.keys import FitParameter

#: |ρ| at which two parameters are reported as not identifiable separately [-].
CORRELATION_LIMIT = 0.999
#: |ρ| at which two parameters are reported as strongly correlated (still identifiable) [-].
CORRELATION_WARNING = 0.99
#: Scaled column norm over the largest below which a parameter has no effect [-].
ZERO_COLUMN = 1e-10
#: SE / |estimate| above which a parameter is reported as poorly determined [-].
RELATIVE_SE_LIMIT = 0.5
#: Confidence level of the intervals [-].
LEVEL = 0.95


@dataclass(frozen=True)
class Finding:
    """One identifiability finding, in one line.

    Attributes
    ----------
    kind : {"no_effect", "direction", "correlated", "collinear", "strongly_correlated", "poorly_determined"}
    keys : tuple of str
        The parameters concerned.
    value : float
        The correlation (``correlated``), the singular value ratio (``direction``), the
        relative standard error (``poorly_determined``) or the column ratio (``no_effect``).
    text : str
        The line: what, how much, and the remedy.
    """

    kind: str
    keys: tuple[str, ...]
    value: float
    text: str

    @property
    def identifiable(self) -> bool:
        """True for the warnings (the parameters are determined, if loosely); False for
        the findings that leave a parameter or combination undetermined."""
        return self.kind in ("strongly_correlated", "poorly_determined")


@dataclass(frozen=True)
class Uncertainty:
    """The statistics at the optimum (see the module docstring).

    Attributes
    ----------
    n, dof : int
        Measured values, and n - p.
    s2 : float
        Residual variance factor S / (n - p) [-].
    covariance : ndarray
        p x p, in the parameters' units.
    standard_error, lower, upper : ndarray
        SE and the 95 % interval [parameter units]; inf where not determined.
    quantile : float
        The t (or normal) quantile of the intervals [-].
    correlation : ndarray
        p x p [-] (NaN where not determined).
    singular_values : ndarray
        Of the scaled Jacobian, descending [-].
    condition_number : float
        σ_max / σ_min (inf for a rank-deficient Jacobian) [-].
    findings : tuple of Finding
    """

    n: int
    dof: int
    s2: float
    covariance: FloatArray
    standard_error: FloatArray
    lower: FloatArray
    upper: FloatArray
    quantile: float
    correlation: FloatArray
    singular_values: FloatArray
    condition_number: float
    findings: tuple[Finding, ...]

    @property
    def identifiable(self) -> bool:
        """Every parameter is determined by the records (no finding but poorly determined)."""
        return all(f.identifiable for f in self.findings)


def _category(key: str) -> str:
    name = key.rpartition(":")[2]
    section, _, field = name.partition(".")
    if section == "mass":
        return "inertia"
    if section in ("damping", "friction") or section == "load":
        return "loss"
    if section == "initial":
        return "initial"
    return section


def remedy(keys: Sequence[str], kinds: Sequence[str]) -> str:
    """What separates the parameters ``keys``, given the record kinds."""
    cats = {_category(k) for k in keys}
    if {"inertia", "loss"} <= cats and set(kinds) & {"coastdown", "timeseries"}:
        return (
            "a free coast-down determines only loss torque / inertia; add a record with a "
            "known added inertia (a coast-down with a flywheel, its override "
            "mass.output2_inertia = the known value) or with a known applied torque "
            "(load.block_drive_torque, load.output2_torque)"
        )
    if cats == {"loss"}:
        return (
            "these losses act on the block alike; fix all but one at known values, or add "
            "records at other speeds or loads that weigh them differently"
        )
    if cats == {"inertia"}:
        return "inertias reduced to the block act alike; fix all but one at known values"
    return (
        "fix one of them at a known value (leave it out of fit), or add a record that moves "
        "them differently (another kind, speed, supply pressure, load or added inertia)"
    )


def _direction_text(v: FloatArray, keys: Sequence[str]) -> str:
    order = np.argsort(-np.abs(v))
    terms = [f"{v[i]:+.2f} {keys[i]}" for i in order if abs(v[i]) >= 0.1]
    return " ".join(terms).lstrip("+")


def uncertainty(
    jac: FloatArray,
    residuals: FloatArray,
    estimate: FloatArray,
    params: Sequence[FitParameter],
    kinds: Sequence[str],
    absolute_sigma: bool = False,
) -> Uncertainty:
    """The statistics of the fit (module docstring).

    Parameters
    ----------
    jac : ndarray
        d(weighted residuals)/dx at the estimate, (n, p) [1 / parameter unit].
    residuals : ndarray
        Weighted residuals at the estimate [-].
    estimate : ndarray
        The estimate [parameter units].
    params : sequence of FitParameter
    kinds : sequence of str
        The record kinds (for the remedies).
    absolute_sigma : bool
        The given σ are exact: C = (JᵀJ)⁻¹ and normal intervals.
    """
    n, p = jac.shape
    dof = n - p
    keys = [q.key for q in params]
    s2 = float(np.sum(residuals**2) / dof) if dof > 0 else math.nan
    scale = np.array([q.scale for q in params])  # the start's size: an estimate may sit at 0
    scaled = jac * scale
    u, sv, vt = np.linalg.svd(scaled, full_matrices=False)
    cond = float(sv[0] / sv[-1]) if sv[-1] > 0.0 else math.inf
    rank_tol = sv[0] * max(n, p) * np.finfo(float).eps if sv.size else 0.0
    keep = sv > rank_tol
    inv = (vt[keep].T / sv[keep] ** 2) @ vt[keep]  # (scaled JᵀJ)⁻¹ on its range
    factor = 1.0 if absolute_sigma else s2
    cov = factor * inv * np.outer(scale, scale)
    null = vt[~keep]
    undetermined = np.any(np.abs(null) > 1e-8, axis=0) if null.size else np.zeros(p, bool)
    se = np.sqrt(np.clip(np.diag(cov), 0.0, None))
    se[undetermined] = math.inf
    quantile = (
        float(stats.norm.ppf(0.5 + LEVEL / 2))
        if absolute_sigma or dof <= 0
        else float(stats.t.ppf(0.5 + LEVEL / 2, dof))
    )
    with np.errstate(invalid="ignore", divide="ignore"):  # from (JᵀJ)⁻¹: s² = 0 leaves it
        d = np.sqrt(np.diag(inv))
        corr = inv / np.outer(d, d)
    corr[undetermined, :] = np.nan
    corr[:, undetermined] = np.nan
    np.fill_diagonal(corr, 1.0)
    findings = _findings(scaled, vt, keep, corr, se, estimate, keys, kinds)
    return Uncertainty(
        n=n,
        dof=dof,
        s2=s2,
        covariance=cov,
        standard_error=se,
        lower=estimate - quantile * se,
        upper=estimate + quantile * se,
        quantile=quantile,
        correlation=corr,
        singular_values=sv,
        condition_number=cond,
        findings=tuple(findings),
    )


def _findings(
    scaled: FloatArray,
    vt: FloatArray,
    keep: FloatArray,
    corr: FloatArray,
    se: FloatArray,
    estimate: FloatArray,
    keys: Sequence[str],
    kinds: Sequence[str],
) -> list[Finding]:
    out: list[Finding] = []
    norms = np.linalg.norm(scaled, axis=0)
    biggest = float(norms.max()) if norms.size else 0.0
    dead = set()
    for i, key in enumerate(keys):
        ratio = norms[i] / biggest if biggest > 0.0 else 0.0
        if ratio < ZERO_COLUMN:
            dead.add(i)
            out.append(
                Finding(
                    "no_effect",
                    (key,),
                    float(ratio),
                    (
                        f"{key} is not identifiable: the records do not depend on it (its Jacobian "
                        f"column is {ratio:.1e} of the largest); remedy: a record that depends on "
                        "it, or leave it out of fit"
                    ),
                )
            )
    for v in vt[~keep]:  # exact null directions of a rank-deficient Jacobian
        involved = [i for i in np.flatnonzero(np.abs(v) >= 0.1) if i not in dead]
        if len(involved) >= 2:
            names = [keys[i] for i in involved]
            out.append(
                Finding(
                    "direction",
                    tuple(names),
                    0.0,
                    (
                        f"the combination {_direction_text(v, keys)} (each per relative change) is "
                        f"not determined by these records (the Jacobian is rank-deficient); remedy: "
                        f"{remedy(names, kinds)}"
                    ),
                )
            )
    live = [i for i in range(len(keys)) if np.isfinite(corr[i]).all()]
    pairs: set[frozenset[int]] = set()
    for a, i in enumerate(live):
        for j in live[a + 1 :]:
            rho = float(corr[i, j])
            if abs(rho) < CORRELATION_WARNING:
                continue
            pairs.add(frozenset((i, j)))
            fix = remedy((keys[i], keys[j]), kinds)
            if abs(rho) >= CORRELATION_LIMIT:
                text = (
                    f"{keys[i]} and {keys[j]} are not identifiable separately from these "
                    f"records (correlation {rho:+.6f}); remedy: {fix}"
                )
                out.append(Finding("correlated", (keys[i], keys[j]), rho, text))
            else:
                text = (
                    f"{keys[i]} and {keys[j]} are strongly correlated (correlation "
                    f"{rho:+.4f}): the records determine mainly a combination of them; "
                    f"remedy: {fix}"
                )
                out.append(Finding("strongly_correlated", (keys[i], keys[j]), rho, text))
    if len(live) >= 3:
        lam, vec = np.linalg.eigh(corr[np.ix_(live, live)])
        for k in np.flatnonzero(lam < 1.0 - CORRELATION_WARNING):
            v = np.zeros(len(keys))
            v[live] = vec[:, k]
            involved = frozenset(int(i) for i in np.flatnonzero(np.abs(v) >= 0.2))
            if len(involved) < 3 or any(pair <= involved for pair in pairs):
                continue
            names = [keys[i] for i in sorted(involved)]
            blocking = lam[k] < 1.0 - CORRELATION_LIMIT
            verdict = "is not determined by" if blocking else "is only weakly determined by"
            limit = CORRELATION_LIMIT if blocking else CORRELATION_WARNING
            out.append(
                Finding(
                    "collinear" if blocking else "strongly_correlated",
                    tuple(names),
                    float(lam[k]),
                    (
                        f"the combination {_direction_text(v, keys)} (in standard errors) {verdict} "
                        f"these records (eigenvalue {lam[k]:.1e} of the correlation matrix: a "
                        f"multiple correlation above {limit}); remedy: {remedy(names, kinds)}"
                    ),
                )
            )
    flagged = {k for f in out for k in f.keys}
    for i, key in enumerate(keys):
        rel = se[i] / abs(estimate[i]) if estimate[i] != 0.0 else math.inf
        if key not in flagged and rel > RELATIVE_SE_LIMIT:
            out.append(
                Finding(
                    "poorly_determined",
                    (key,),
                    float(rel),
                    (
                        f"{key} is poorly determined at this noise: its standard error is "
                        f"{100 * rel:.0f} % of its estimate; remedy: longer or less noisy records, "
                        "or records more sensitive to it"
                    ),
                )
            )
    return out
