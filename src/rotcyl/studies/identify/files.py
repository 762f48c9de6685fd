"""The files of an identification folder (written by ``save`` and ``rotcyl identify``).

* ``fit.csv``: one row per parameter: key, unit, initial, estimate, standard error, 95 %
  interval, bounds and the at-bound flag (1: the estimate sits on a bound, so its interval
  is not a real one);
* ``identified.toml``: the config with the estimates (the keys fitted for every record),
  fully resolved, runnable by ``rotcyl simulate``;
* ``residuals_<record>.csv``: the record's abscissa, then per channel its measured value,
  sigma, the model at the start and at the estimate, the residual and the normalised
  residual (residual / sigma);
* ``profile.csv`` (with a profile): the held value, Δ and every parameter along it;
* ``summary.json``: cost, s², residual RMS per record, condition number, singular values,
  correlation matrix, findings, the starts, iterations, evaluations and wall time;
* ``figures/``: ``fit_<record>.png`` each, ``correlation.png``, ``profile.png``.

Every number is ``repr(float)`` (the shortest text that reads back to the same double), so
the Python API and the command line write identical files for the same fit.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.config.parameters import to_toml
from rotcyl.output.writers import version, write_json, write_text_atomic

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.studies.identify.result import Identification

#: The abscissa column of a residuals file, by the record's abscissa.
X_COLUMNS = {"t": "t", "speed": "speed_rad_s", "angle": "angle_rad"}
#: The columns of a residuals file per channel, after the channel's name.
CHANNEL_SUFFIXES = ("measured", "sigma", "initial", "fitted", "residual", "normalized")


def _cell(value: Any) -> str:
    if isinstance(value, str):
        return value
    if isinstance(value, bool | int | np.integer):
        return str(int(value))
    value = float(value)
    return (
        repr(value)
        if math.isfinite(value)
        else ("inf" if value > 0 else "-inf" if value < 0 else "")
    )


def _csv(columns: dict[str, list[Any]]) -> str:
    rows = [",".join(columns)]
    rows += [",".join(_cell(v) for v in row) for row in zip(*columns.values(), strict=True)]
    return "\n".join(rows) + "\n"


def residual_tables(ident: Identification) -> dict[str, dict[str, list[Any]]]:
    """``{record: columns}`` of every ``residuals_<record>.csv``."""
    tables: dict[str, dict[str, list[Any]]] = {}
    by_record = {r.name: r for r in ident.records}
    for ch in ident.channels():
        rec = by_record[ch.record]
        table = tables.setdefault(rec.name, {X_COLUMNS[rec.x_name]: list(rec.x)})
        n = rec.x.size
        cols = {
            "measured": ch.measured,
            "sigma": ch.sigma,
            "initial": ch.initial,
            "fitted": ch.fitted,
            "residual": ch.residual,
            "normalized": ch.residual / ch.sigma,
        }
        for suffix in CHANNEL_SUFFIXES:
            full = np.full(n, np.nan)
            full[ch.index] = cols[suffix]
            table[f"{ch.name}_{suffix}"] = list(full)
    return tables


def _finding(f: Any) -> dict[str, Any]:
    return {"kind": f.kind, "keys": list(f.keys), "value": f.value, "text": f.text}


def summary_document(ident: Identification) -> dict[str, Any]:
    """The ``summary.json`` document of an identification."""
    u = ident.uncertainty
    best = ident.best
    keys = ident.keys
    table = ident.fit_table()
    channels = ident.channels()
    records = []
    for rec in ident.records:
        mine = [c for c in channels if c.record == rec.name]
        records.append(
            {
                "name": rec.name,
                "file": rec.path,
                "kind": rec.kind,
                "points": rec.x.size,
                "overrides": dict(rec.overrides),
                **(
                    {"speed_rad_s": rec.speed, "chamber": rec.chamber}
                    if rec.kind == "indicator"
                    else {}
                ),
                "channels": [
                    {
                        "name": c.name,
                        "unit": c.unit,
                        "values": int(c.measured.size),
                        "sigma": "estimated" if c.sigma_estimated else "given",
                        "sigma_value": float(np.median(c.sigma)),
                        "residual_rms": c.rms(),
                        "residual_rms_initial": c.rms(initial=True),
                    }
                    for c in mine
                ],
            }
        )
    cost0 = 0.5 * float(np.sum(((ident.initial_model - ident.measured) / ident.sigma) ** 2))
    doc: dict[str, Any] = {
        "rotcyl_version": version(),
        "study": "identify",
        "parameters": {
            k: {name: table[name][i] for name in table if name != "key"} for i, k in enumerate(keys)
        },
        "records": records,
        "values": u.n,
        "degrees_of_freedom": u.dof,
        "cost": best.cost,
        "cost_initial": cost0,
        "s2": u.s2,
        "absolute_sigma": ident.absolute_sigma,
        "interval_quantile": u.quantile,
        "residual_rms": ident.residual_rms(),
        "sigma_estimated": [f"{r}:{c}" for r, c in ident.sigma_estimated],
        "condition_number": u.condition_number,
        "singular_values": [float(v) for v in u.singular_values],
        "correlation": {"keys": keys, "matrix": u.correlation.tolist()},
        "identifiable": ident.identifiable,
        "findings": [_finding(f) for f in u.findings],
        "converged": best.converged,
        "optimizer_message": best.message,
        "iterations": best.njev,
        "least_squares_evaluations": best.nfev,
        "evaluations": ident.evaluations,
        "model_calls": ident.model_calls,
        "noise_passes": ident.noise_passes,
        "difference_step": ident.difference_step,
        "batched_records": list(ident.batched),
        "workers": ident.workers,
        "multi_start": {
            **ident.start_spread(),
            "seed": ident.seed,
            "optima": [
                {
                    "start": list(f.start),
                    "estimate": list(f.x),
                    "cost": f.cost,
                    "converged": f.converged,
                }
                for f in ident.fits
            ],
        },
        "wall_time_s": ident.wall_time,
        "message": ident.message,
    }
    if ident.profile is not None:
        pr = ident.profile
        doc["profile"] = {
            "key": pr.key,
            "lower": pr.lower,
            "upper": pr.upper,
            "threshold": pr.threshold,
            "values": list(pr.values),
            "delta": list(pr.delta),
        }
    return doc


def identified_toml(ident: Identification) -> str:
    """``identified.toml``: the config with the estimates, every value resolved."""
    scoped = [p.key for p in ident.params if p.record is not None]
    head = [
        "# The identified configuration, written by rotcyl identify: the study's config with",
        "# the estimates of fit.csv (every value resolved; run it with rotcyl simulate).",
    ]
    if scoped:
        head.append(f"# Not in it (they belong to one record each): {', '.join(scoped)}.")
    return "\n".join(head) + "\n" + to_toml(ident.identified, with_preset=False)


def write_identification(ident: Identification, folder: Path, figures: bool = True) -> None:
    """Write the files of the module docstring into the existing ``folder``."""
    write_text_atomic(folder / "fit.csv", _csv(ident.fit_table()))
    write_text_atomic(folder / "identified.toml", identified_toml(ident))
    for name, table in residual_tables(ident).items():
        write_text_atomic(folder / f"residuals_{name}.csv", _csv(table))
    if ident.profile is not None:
        pr = ident.profile
        table = {"value": list(pr.values), "delta": list(pr.delta)}
        table |= {k: list(pr.others[:, i]) for i, k in enumerate(ident.keys)}
        write_text_atomic(folder / "profile.csv", _csv(table))
    write_json(folder / "summary.json", ident.summary)
    if figures:
        from rotcyl.output import plotting

        for rec in ident.records:
            plotting.save(ident.plot(rec.name), folder / "figures" / f"fit_{rec.name}.png")
        plotting.save(ident.plot("correlation"), folder / "figures" / "correlation.png")
        if ident.profile is not None:
            plotting.save(ident.plot("profile"), folder / "figures" / "profile.png")
