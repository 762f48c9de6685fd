"""Balancing the shaking force with a crank counterweight, verified by running again.

The shaking force is the rate of the engine's momentum less its weight
(:mod:`rotcyl.rigid.shaking`), so it is set by the first moment of the moving masses.
Relative to the crank axis E, with pins A = E + r e(2 phi) and B = E - r e(2 phi) and the
piston unit's centre of mass A + e u(phi)::

    S(phi) = m_p (A + e u) + m_s B + U e(2 phi) - (m_p + m_s) E
           = [(m_p - m_s) r + U] e(2 phi)  +  m_p e u(phi)

Two rotating unbalances, exactly, for any motion of the block:

* e(2 phi) turns with the crank: order 2 of the block speed (order 1 of the crank). The
  crank's static moment U = ``mass.crank_unbalance`` turns with it, so
  U = -(m_p - m_s) r cancels it whatever the speed does. The piston-unit offset e adds
  nothing to this term (its e(2 phi) component is zero).
* m_p e u(phi) turns with the block: order 1. A crank counterweight cannot touch it (it
  turns at twice the speed). A block counterweight can: a static moment -m_p e along +u
  (toward cylinder 1), fixed in the block, cancels it exactly. A block counterweight
  cannot cancel the order-2 term (it turns at half its speed), and no counterweight
  changes the weight (order 0). Its key is ``mass.block_unbalance``.

With both, S is constant: the centre of mass of the moving parts stands still, and the
shaking force is the weight alone, for any motion (run-up, speed ripple, gravity).
With the crank counterweight alone (``crank_only``) the order-1 force of the offset stays,
and a speed that varies over the revolution modulates it into the other orders.

The counterweight is found here from the kinematics, not from the formula above: the
first moment of the piston unit and the stone about E, sampled over a revolution with
:mod:`rotcyl.kinematics`, is projected onto exp(2 i phi) (crank) and exp(i phi) (block).
Then the engine runs twice, as configured and with those counterweights (the
configured ones replaced), and the shaking orders of the two last revolutions are
compared. The shaking moment is reported too: a counterweight changes it only through the
crank's momentum about O and the weights' moments; it cannot cancel the inertia torques.

A counterweight is a mass, and a mass off an axis has an inertia about it. The static
moment U alone does not fix it: a point mass |U|/ρ at the radius ρ has I = |U| ρ about
its axis (a real counterweight, spread out, a little more). The balanced config adds
that inertia, at the counterweight radius ρ (default: the crank radius r, the crank's own
reach), to ``mass.crank_inertia`` and ``mass.block_inertia`` for the static moment each
counterweight adds, so the balanced run and ``balanced.toml`` carry it (every model
reads those keys as the body's whole inertia, counterweight included; the multibody
model places its point mass within them). It changes the speed's response to torques,
not the shaking force, which is set by the first moment alone.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from dataclasses import replace as replace_weights
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl import kinematics
from rotcyl.config.parameters import EngineConfig, replace, to_toml
from rotcyl.results import Saveable, SimulationResult
from rotcyl.rigid.shaking import SHAKING_COLUMNS
from rotcyl.studies.balancing.orders import shaking_orders

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

#: Columns of ``shaking_orders.csv``: each quantity before and after balancing.
ORDER_QUANTITIES: tuple[str, ...] = ("forward", "backward", "force_x", "force_z", "moment")
#: Angles the first moment is sampled at to find the counterweight.
MOMENT_POINTS = 256


@dataclass(frozen=True)
class Counterweights:
    """The counterweights that cancel the rotating unbalances (module docstring).

    Attributes
    ----------
    crank_unbalance : float
        Static moment of the crank about E toward pin A that cancels the order-2 force,
        the ``mass.crank_unbalance`` of the balanced engine [kg m].
    crank_closed_form : float
        -(m_p - m_s) r [kg m], the closed form it must equal.
    offset_term : float
        The piston-unit offset's share of the crank counterweight [kg m] (zero).
    block_unbalance : float
        Static moment about O along +u of the block counterweight that cancels the
        order-1 force, -m_p e [kg m] (``mass.block_unbalance``).
    radius : float
        The counterweights' radius ρ about their axes [m] (module docstring).
    crank_inertia_added, block_inertia_added : float
        |ΔU| ρ of the static moment each adds to the configured one [kg m^2]: what the
        balanced config adds to ``mass.crank_inertia`` and ``mass.block_inertia``.
    """

    crank_unbalance: float
    crank_closed_form: float
    offset_term: float
    block_unbalance: float
    radius: float = 0.0
    crank_inertia_added: float = 0.0
    block_inertia_added: float = 0.0

    def to_dict(self) -> dict[str, float]:
        """The fields as a dict."""
        return {
            "crank_unbalance": self.crank_unbalance,
            "crank_closed_form": self.crank_closed_form,
            "offset_term": self.offset_term,
            "block_unbalance": self.block_unbalance,
            "radius": self.radius,
            "crank_inertia_added": self.crank_inertia_added,
            "block_inertia_added": self.block_inertia_added,
        }


def counterweights(config: EngineConfig, radius: float | None = None) -> Counterweights:
    """The counterweights, from the first moment of the sliders sampled over a revolution.

    Parameters
    ----------
    config : EngineConfig
        Geometry and masses.
    radius : float, optional
        The counterweights' radius ρ about their axes [m]; default the crank radius r.

    Returns
    -------
    Counterweights
        The crank one (projection on exp(2 i phi)) and the block one (on exp(i phi)),
        with the inertia |ΔU| ρ each adds.

    Raises
    ------
    ConfigError
        A radius that is not a finite number > 0.
    """
    from rotcyl.errors import ConfigError

    rho = config.geometry.crank_radius if radius is None else radius
    if (
        isinstance(rho, bool)
        or not isinstance(rho, int | float)
        or not (math.isfinite(rho) and rho > 0.0)
    ):
        raise ConfigError(f"counterweight_radius = {rho!r} is invalid: allowed is a radius > 0 [m]")
    geo, mass = config.geometry, config.mass
    r, e = geo.crank_radius, geo.piston_com_offset
    phi = 2.0 * math.pi * np.arange(MOMENT_POINTS) / MOMENT_POINTS
    zero = np.zeros_like(phi)
    piston = kinematics.piston_com(phi, zero, zero, r, e)
    stone = kinematics.aux_stone_com(phi, zero, zero, r)
    pin_a = kinematics.pin_a(phi, zero, zero, r)
    m_p, m_s = mass.piston_mass, mass.aux_stone_mass

    # the mean of MOMENT_POINTS products carries a round-off of a few eps of the first
    # moments' scale; below that a counterweight is zero (e.g. a balanced engine's)
    floor = 64.0 * np.finfo(float).eps * (m_p + m_s) * (2.0 * r + abs(e))

    def along(k: int, sx: np.ndarray, sz: np.ndarray) -> float:
        # the component of the first moment turning with exp(i k phi); its direction at
        # phi = 0 is +x, i.e. toward pin A for k = 2 (A - E = r e(2 phi)) and +u for k = 1
        value = float(np.real(np.mean(np.exp(-1j * k * phi) * (sx + 1j * sz))))
        return value if abs(value) > floor else 0.0

    # first moment of the piston unit and the stone about E = (r, 0)
    sx = m_p * piston.x + m_s * stone.x - (m_p + m_s) * r
    sz = m_p * piston.z + m_s * stone.z
    # the offset's own share: the piston unit's centre of mass relative to pin A
    ox, oz = m_p * (piston.x - pin_a.x), m_p * (piston.z - pin_a.z)
    crank, block = -along(2, sx, sz), -along(1, sx, sz)
    return Counterweights(
        crank_unbalance=crank,
        crank_closed_form=-(m_p - m_s) * r,
        offset_term=-along(2, ox, oz),
        block_unbalance=block,
        radius=float(rho),
        crank_inertia_added=abs(crank - mass.crank_unbalance) * rho,
        block_inertia_added=abs(block - mass.block_unbalance) * rho,
    )


def _run(config: EngineConfig) -> SimulationResult:
    """One run of the model the config asks for (:func:`rotcyl.models.select`, as
    :func:`rotcyl.api.simulate`)."""
    from rotcyl.models import run

    return run(config)


@dataclass(frozen=True)
class BalanceStudy(Saveable):
    """The engine as configured and with the counterweights, run and compared.

    Attributes
    ----------
    config : EngineConfig
        The configuration as given.
    balanced_config : EngineConfig
        The same with ``mass.crank_unbalance`` = :attr:`Counterweights.crank_unbalance`
        and, unless :attr:`crank_only`, ``mass.block_unbalance`` =
        :attr:`Counterweights.block_unbalance`.
    weights : Counterweights
        The counterweights.
    crank_only : bool
        Only the crank counterweight was added (the block's left as configured).
    before, after : SimulationResult
        The two runs.
    orders_before, orders_after : dict
        Their :func:`rotcyl.studies.balancing.orders.shaking_orders`.
    wall_time : float
        Wall time of the study [s].
    """

    config: EngineConfig
    balanced_config: EngineConfig
    weights: Counterweights
    crank_only: bool
    before: SimulationResult = field(repr=False)
    after: SimulationResult = field(repr=False)
    orders_before: dict[str, Any] = field(repr=False)
    orders_after: dict[str, Any] = field(repr=False)
    wall_time: float = 0.0

    # ------------------------------------------------------------------ the data

    def _order(self, which: dict[str, Any], k: int, quantity: str) -> float:
        if not which.get("complete"):
            return math.nan
        return float(which["orders"][k - 1][quantity])

    @property
    def message(self) -> str:
        """The one line ``rotcyl balance`` prints."""
        w = self.weights
        added = f"mass.crank_unbalance = {w.crank_unbalance + 0.0:.6g} kg m"
        if not self.crank_only:
            added += f", mass.block_unbalance = {w.block_unbalance + 0.0:.6g} kg m"
        if not (self.orders_before.get("complete") and self.orders_after.get("complete")):
            return (
                f"counterweights {added}; the run holds no complete revolution, so no "
                "orders (raise simulation.t_end)"
            )
        before, after = self.orders_before, self.orders_after
        parts = [
            f"order {k} {self._order(before, k, 'forward'):.4g} -> "
            f"{self._order(after, k, 'forward'):.3g} N"
            for k in (1, 2)
        ]
        return (
            f"counterweights {added}: shaking force {', '.join(parts)} (forward); peak "
            f"{before['peak_force']:.4g} -> {after['peak_force']:.4g} N of which the weight "
            f"{self._weight():.4g} N"
        )

    def _weight(self) -> float:
        mass = self.config.mass
        return (mass.piston_mass + mass.aux_stone_mass) * self.config.environment.gravity

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return {
            "counterweights": self.weights.to_dict(),
            "crank_only": self.crank_only,
            "weight": self._weight(),
            "model": self.before.model,
            "before": self.orders_before,
            "after": self.orders_after,
            "balanced_config": "balanced.toml",
            "wall_time_s": self.wall_time,
            "message": self.message,
        }

    def orders_table(self) -> dict[str, list[float]]:
        """``shaking_orders.csv`` as columns: ``order``, ``crank_order``, then each quantity
        ``<q>_before`` and ``<q>_after`` (:data:`ORDER_QUANTITIES`) [N, N m]."""
        n = len(self.orders_before.get("orders", [])) or len(self.orders_after.get("orders", []))
        table: dict[str, list[float]] = {
            "order": [float(k) for k in range(1, n + 1)],
            "crank_order": [k / 2.0 for k in range(1, n + 1)],
        }
        for q in ORDER_QUANTITIES:
            for tag, which in (("before", self.orders_before), ("after", self.orders_after)):
                table[f"{q}_{tag}"] = [self._order(which, k, q) for k in range(1, n + 1)]
        return table

    def csv_text(self) -> str:
        """The ``shaking_orders.csv`` text."""
        table = self.orders_table()
        rows = [",".join(table)]
        for i in range(len(table["order"])):
            cells = [f"{int(table['order'][i])}", f"{table['crank_order'][i]:g}"]
            cells += [f"{table[name][i]:.17g}" for name in list(table)[2:]]
            rows.append(",".join(cells))
        return "\n".join(rows) + "\n"

    def shaking_text(self) -> str:
        """``shaking.csv``: t, and the block angle and shaking columns of both runs."""
        names = ["phi_block", *SHAKING_COLUMNS]
        header = ["t"] + [f"{n}_{tag}" for tag in ("before", "after") for n in names]
        data = [self.before.t] + [
            np.asarray(run[n]) for run in (self.before, self.after) for n in names
        ]
        rows = [",".join(header)]
        for i in range(len(self.before.t)):
            rows.append(",".join(f"{col[i]:.17g}" for col in data))
        return "\n".join(rows) + "\n"

    def to_pandas(self) -> pandas.DataFrame:
        """``shaking_orders.csv`` as a DataFrame indexed by ``order`` (units in ``attrs``)."""
        import pandas as pd

        table = self.orders_table()
        index = pd.Index([int(k) for k in table.pop("order")], name="order")
        frame = pd.DataFrame(table, index=index)
        frame.attrs["units"] = {
            name: ("-" if name == "crank_order" else "N m" if "moment" in name else "N")
            for name in frame.columns
        }
        return frame

    # ------------------------------------------------------------------ the views

    def plot(self) -> Figure:
        """``figures/shaking_orders.png``: force and moment by order, before and after."""
        from rotcyl.studies.balancing.figures import plot_orders

        return plot_orders(self.orders_table())

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``shaking_orders.csv``, ``shaking.csv``, ``summary.json``, ``balanced.toml`` and
        ``figures/`` (orders and the force locus) into the existing ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / "shaking_orders.csv", self.csv_text())
        write_text_atomic(folder / "shaking.csv", self.shaking_text())
        write_json(folder / "summary.json", self.summary)
        write_text_atomic(folder / "balanced.toml", to_toml(self.balanced_config, False))
        if figures:
            from rotcyl.studies.balancing.figures import write_balance_figures

            write_balance_figures(self, folder / "figures")


def balance(
    config: EngineConfig, crank_only: bool = False, counterweight_radius: float | None = None
) -> BalanceStudy:
    """Find the counterweights, run the engine with and without them, compare the orders.

    Parameters
    ----------
    config : EngineConfig
        Any config :func:`rotcyl.api.simulate` runs (every model takes counterweights).
    crank_only : bool
        Add the crank counterweight only (keep ``mass.block_unbalance`` as configured).
    counterweight_radius : float, optional
        Radius ρ of the counterweights about their axes [m] (default the crank radius):
        each adds |ΔU| ρ to its body's inertia in the balanced config.

    Returns
    -------
    BalanceStudy
        Both runs, their shaking orders and the balanced config.

    Raises
    ------
    ConfigError
        A counterweight beyond the range of its key.
    """
    start = time.perf_counter()
    weights = counterweights(config, counterweight_radius)
    values = {
        "mass.crank_unbalance": weights.crank_unbalance,
        "mass.crank_inertia": config.mass.crank_inertia + weights.crank_inertia_added,
    }
    if not crank_only:
        values["mass.block_unbalance"] = weights.block_unbalance
        values["mass.block_inertia"] = config.mass.block_inertia + weights.block_inertia_added
    elif weights.block_inertia_added:
        weights = replace_weights(weights, block_inertia_added=0.0)
    balanced = replace(config, values)
    after = _run(balanced)
    before = _run(config)
    return BalanceStudy(
        config=config,
        balanced_config=balanced,
        weights=weights,
        crank_only=crank_only,
        before=before,
        after=after,
        orders_before=shaking_orders(before),
        orders_after=shaking_orders(after),
        wall_time=time.perf_counter() - start,
    )
