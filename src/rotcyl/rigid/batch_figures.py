"""The figure of a batch of rigid designs: a column of every design against time."""

from __future__ import annotations

from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

from matplotlib.figure import Figure  # noqa: E402

from rotcyl.errors import ConfigError  # noqa: E402

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.rigid.batch import RigidBatch

#: The states a batch keeps, by column name: (row of ``states``, unit).
BATCH_COLUMNS = {"phi_block": (0, "rad"), "omega_block": (1, "rad/s")}
#: Designs drawn at most (a legend beyond a few is noise; the rest are drawn grey).
LABELLED = 8


def plot_batch(batch: RigidBatch, column: str = "omega_block") -> Figure:
    """``column`` of every design against time, the first designs labelled by their values."""
    if column not in BATCH_COLUMNS:
        raise ConfigError(
            f"column = {column!r} is invalid: allowed are " + ", ".join(map(repr, BATCH_COLUMNS))
        )
    row, unit = BATCH_COLUMNS[column]
    fig = Figure(figsize=(7.0, 4.0), layout="constrained")
    ax = fig.subplots()
    for i in range(len(batch)):
        design = ", ".join(f"{k} = {v[i]:.4g}" for k, v in batch.values.items())
        labelled = i < LABELLED
        ax.plot(
            batch.t,
            batch.states[i, row],
            lw=1.0,
            color=None if labelled else "0.7",
            label=design if labelled else None,
        )
    ax.set_xlabel("t [s]")
    ax.set_ylabel(f"{column} [{unit}]")
    ax.set_title(f"{len(batch)} rigid designs", fontsize="medium")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize="x-small")
    return fig
