"""The columns of a rigid run as :class:`rotcyl.lazy_columns.LazyColumns`.

The run keeps what it integrated (t, phi, omega, E_diss, W_ext; with friction also phi'',
the reactions and the couples' power losses) and computes the other columns when read, in
four groups of formulas: the block's energies (and phi'' of the frictionless equation of
motion), the mechanism's kinematics, the shaking force and the reactions. Each group runs
the functions :func:`rotcyl.rigid.columns.rigid_columns` runs, on blocks of the same
samples, so every column equals the eager one bit for bit (every formula is sample by
sample). 600 000 samples: 24 MB held instead of 168 MB; reading a derived column costs a
pass of its group (0.03 to 0.35 s).

Finiteness is checked once, when the run is built (:func:`require_finite_blocks`): every
column a block at a time, nothing kept, with the message of
:func:`rotcyl.rigid.solve.require_finite`.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Mapping

import numpy as np

from rotcyl import kinematics
from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.lazy_columns import SHORT_RUN_VALUES, ColumnGroup, LazyColumns
from rotcyl.loads import REACTION_COLUMNS, reaction_columns
from rotcyl.results import BASE_COLUMNS
from rotcyl.rigid import pointwise
from rotcyl.rigid.numeric import RigidModel, RigidTerms
from rotcyl.rigid.shaking import SHAKING_COLUMNS, shaking_columns

#: The mechanism's kinematic columns (:func:`rotcyl.rigid.columns.mechanism_columns`):
#: those of :data:`rotcyl.results.BASE_COLUMNS` from phi_crank up to the energies.
MECHANISM_COLUMNS: tuple[str, ...] = BASE_COLUMNS[
    BASE_COLUMNS.index("phi_crank") : BASE_COLUMNS.index("energy_kinetic")
]
#: The energy columns after the kinematics, in timeseries.csv order.
ENERGY_COLUMNS: tuple[str, ...] = (
    *BASE_COLUMNS[BASE_COLUMNS.index("energy_kinetic") :],
    "reduced_inertia",
)


def eom_alpha(terms: RigidTerms, omega: FloatArray) -> FloatArray:
    """phi'' of the frictionless equation of motion [rad/s^2] from the terms at phi."""
    return (terms.Q - 0.5 * terms.dJ * omega**2 - terms.dV - terms.c * omega) / terms.J


def _quiet(fn: Callable[..., dict[str, FloatArray]]) -> Callable[..., dict[str, FloatArray]]:
    """``fn`` under the eager code's ``np.errstate`` (overflow is reported by the check)."""

    @functools.wraps(fn)
    def run(**block: FloatArray) -> dict[str, FloatArray]:
        with np.errstate(over="ignore", invalid="ignore"):
            return fn(**block)

    return run


def lazy_rigid_columns(
    config: EngineConfig,
    rigid: RigidModel,
    t: FloatArray,
    phi: FloatArray,
    omega: FloatArray,
    e_diss: FloatArray,
    w_ext: FloatArray,
    alpha: FloatArray | None = None,
    reactions: Mapping[str, FloatArray] | None = None,
    extra: Mapping[str, FloatArray] | None = None,
) -> LazyColumns:
    """The columns of :func:`rotcyl.rigid.columns.rigid_columns`, derived ones on read.

    Parameters are those of ``rigid_columns``; ``extra`` are further stored columns
    appended in order (a friction run's ``power_loss_<couple>``). Nothing is computed here.
    """
    from rotcyl.rigid.columns import mechanism_columns

    inputs: dict[str, FloatArray] = {"phi": phi, "omega": omega}
    if alpha is not None:
        inputs["alpha"] = alpha

    def accel(phi: FloatArray, omega: FloatArray, b: Mapping[str, FloatArray]) -> FloatArray:
        given = b.get("alpha")
        return eom_alpha(rigid.terms(phi), omega) if given is None else given

    def energies(phi: FloatArray, omega: FloatArray, **b: FloatArray) -> dict[str, FloatArray]:
        terms = rigid.terms(phi)
        out = {"energy_kinetic": 0.5 * terms.J * omega**2, "energy_potential": terms.V,
               "reduced_inertia": terms.J}
        if "alpha" not in b:
            out["alpha_block"] = eom_alpha(terms, omega)
        return out

    def mechanism(phi: FloatArray, omega: FloatArray, **b: FloatArray) -> dict[str, FloatArray]:
        return mechanism_columns(config, phi, phi, omega, accel(phi, omega, b))

    def shaking(phi: FloatArray, omega: FloatArray, **b: FloatArray) -> dict[str, FloatArray]:
        return shaking_columns(config, phi, omega, accel(phi, omega, b))

    def loads(phi: FloatArray, omega: FloatArray, **b: FloatArray) -> dict[str, FloatArray]:
        return reaction_columns(config, phi, omega, accel(phi, omega, b))

    def every(phi: FloatArray, omega: FloatArray, **b: FloatArray) -> dict[str, FloatArray]:
        """Every group's formulas on one block, the terms at phi and phi'' computed once."""
        terms = rigid.terms(phi)
        given = b.get("alpha")
        alpha = eom_alpha(terms, omega) if given is None else given
        out = {"energy_kinetic": 0.5 * terms.J * omega**2, "energy_potential": terms.V,
               "reduced_inertia": terms.J}
        if given is None:
            out["alpha_block"] = alpha
        geo = config.geometry
        motions = (
            kinematics.piston_com(phi, omega, alpha, geo.crank_radius, geo.piston_com_offset),
            kinematics.aux_stone_com(phi, omega, alpha, geo.crank_radius),
        )
        out.update(mechanism_columns(config, phi, phi, omega, alpha, piston=motions[0]))
        out.update(shaking_columns(config, phi, omega, alpha, motions=motions))
        if reactions is None:
            out.update(reaction_columns(config, phi, omega, alpha, motions=motions))
        return out

    stored: dict[str, FloatArray] = {"t": t, "phi_block": phi, "omega_block": omega}
    if alpha is not None:
        stored["alpha_block"] = alpha
    stored.update(energy_dissipated=e_diss, work_external=w_ext)
    groups = [
        ColumnGroup(("energy_kinetic", "energy_potential", "reduced_inertia", "alpha_block"),
                    _quiet(energies)),
        ColumnGroup(MECHANISM_COLUMNS, _quiet(mechanism)),
        ColumnGroup(SHAKING_COLUMNS, _quiet(shaking)),
    ]
    if reactions is None:
        groups.append(ColumnGroup(REACTION_COLUMNS, _quiet(loads)))
        reaction_names: tuple[str, ...] = REACTION_COLUMNS
    else:
        stored.update(reactions)
        reaction_names = tuple(reactions)
    stored.update(extra or {})
    order = (
        "t", "phi_block", "omega_block", "alpha_block", *MECHANISM_COLUMNS, *ENERGY_COLUMNS,
        *SHAKING_COLUMNS, *reaction_names, *(k for k in (extra or {}) if k not in reaction_names),
    )
    return LazyColumns(order, stored, inputs, groups, pointwise.CHUNK_SAMPLES, SHORT_RUN_VALUES,
                       together=_quiet(every))


def require_finite_blocks(columns: LazyColumns, what: str) -> None:
    """:func:`rotcyl.rigid.solve.require_finite` of lazy columns, a block at a time.

    Raises
    ------
    SolverError
        Naming the first non-finite column (in column order, then the energy balance) and
        the time of its first bad sample [s].
    """
    from rotcyl.rigid.solve import require_finite

    names = list(columns)
    energy = ("energy_kinetic", "energy_potential", "energy_dissipated", "work_external")
    balance = all(k in columns for k in energy)
    first: dict[str, int] = {}
    start = 0
    with np.errstate(over="ignore", invalid="ignore"):
        for block in columns.blocks(names):
            size = len(block["t"])
            checked = dict(block)
            if balance:
                checked["balance"] = (
                    block[energy[0]] + block[energy[1]] + block[energy[2]] - block[energy[3]]
                )
            for name, values in checked.items():
                if name not in first:
                    bad = ~np.isfinite(values)
                    if np.any(bad):
                        first[name] = start + int(np.argmax(bad))
            start += size
    bad_name = next((n for n in [*names, "balance"] if n in first), None)
    if bad_name is None:
        return
    k = first[bad_name]  # the eager check on that one sample: the same message
    wanted = ["t", *energy] if bad_name == "balance" else ["t", bad_name]
    require_finite(columns.compute(wanted, k, k + 1), what)
