"""The loss of every friction couple over one revolution at the operating point (``rotcyl losses``).

The operating point is the block turning at the constant speed ``initial.omega_block``
against the output torques of ``[load]``, driven by whatever torque that takes. Over one
revolution at constant speed (phi'' = 0) the reactions, with the friction loads in them,
follow from :mod:`rotcyl.loads` (the implicit equation is trivial: phi'' is given). The
kinetic and potential energies return to their values after a revolution, so the work of
the drive is::

    W_in = W_out + W_damping + sum over the couples W_couple,   W_out = 2 pi (i_g T_1 + T_2)

and the simulated mechanical efficiency is eta = W_out / W_in. Beside it stands the paper's
product formula fed with the same coefficients, eta_paper = (1 - f_A)^2 (1 - f_B)^2 (1 - f_C)^2
(:mod:`rotcyl.studies.losses.efficiency`), read as f_A = ``friction.guide`` (the pistons in their
cylinders), f_B = ``friction.pin`` (the stones on their pins), f_C = ``friction.block_bearing``
and ``friction.crank_bearing`` (one each: (1 - f_O)(1 - f_E) for (1 - f_C)^2). The paper's
product ignores the loads: the simulated losses scale with the reactions (inertia and
load), and the seals, drags and gearbox have no term in it.

The gas force is not in this revolution (it is set by the air drive, not by the speed);
with ``[pneumatics]`` the air-driven run's cycle metrics give ``mechanical_efficiency``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.errors import ConfigError
from rotcyl.loads.friction import COUPLES, FrictionLaw
from rotcyl.results import Saveable
from rotcyl.rigid.numeric import RigidModel

if TYPE_CHECKING:
    import pandas
    from matplotlib.figure import Figure

#: Columns of ``losses.csv`` and their units.
CSV_COLUMNS: dict[str, str] = {
    "couple": "-",
    "energy_per_revolution_j": "J",
    "mean_power_w": "W",
    "share": "-",
}


def paper_efficiency(config: EngineConfig) -> float:
    """The paper's product formula with this config's coefficients (module docstring) [-]."""
    f = config.friction
    return (
        (1.0 - f.guide) ** 2
        * (1.0 - f.pin) ** 2
        * (1.0 - f.block_bearing)
        * (1.0 - f.crank_bearing)
    )


@dataclass(frozen=True)
class LossBreakdown(Saveable):
    """The losses of one revolution at the operating point: the result of ``rotcyl losses``.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration.
    speed : float
        Block speed of the operating point [rad/s].
    phi : ndarray
        Block angles over the revolution, endpoint excluded [rad].
    power : dict of str to ndarray
        Loss power of each couple of :data:`rotcyl.loads.friction.COUPLES` at each angle [W].
    damping_power : ndarray
        Power of the viscous dampers [W].
    output_work : float
        Work delivered to the output loads per revolution [J].
    """

    config: EngineConfig = field(repr=False)
    speed: float
    phi: FloatArray = field(repr=False)
    power: dict[str, FloatArray] = field(repr=False)
    damping_power: FloatArray = field(repr=False)
    output_work: float

    @property
    def period(self) -> float:
        """Duration of the revolution [s]."""
        return 2.0 * math.pi / abs(self.speed)

    @property
    def energy(self) -> dict[str, float]:
        """Loss of each couple over the revolution [J] (mean over the uniform angles)."""
        return {k: float(np.mean(v)) * self.period for k, v in self.power.items()}

    @property
    def friction_work(self) -> float:
        """All couples' loss over the revolution [J]."""
        return float(sum(self.energy.values()))

    @property
    def damping_work(self) -> float:
        """The viscous dampers' loss over the revolution [J]."""
        return float(np.mean(self.damping_power)) * self.period

    @property
    def input_work(self) -> float:
        """Work of the drive over the revolution [J]."""
        return self.output_work + self.damping_work + self.friction_work

    @property
    def efficiency(self) -> float | None:
        """Simulated mechanical efficiency W_out / W_in [-]; None without an output load."""
        if not self.output_work > 0.0:
            return None
        return self.output_work / self.input_work

    @property
    def paper_efficiency(self) -> float:
        """The paper's product formula with the same coefficients [-]."""
        return paper_efficiency(self.config)

    @property
    def shares(self) -> dict[str, float]:
        """Each couple's share of the friction loss [-] (0 without friction loss)."""
        total = self.friction_work
        return {k: (v / total if total > 0.0 else 0.0) for k, v in self.energy.items()}

    @property
    def message(self) -> str:
        """The one line ``rotcyl losses`` prints."""
        top = max(self.energy, key=lambda k: self.energy[k])
        eta = self.efficiency
        eta_text = f"{100 * eta:.1f} %" if eta is not None else "none (no output load)"
        return (
            f"losses at {self.speed:.4g} rad/s: friction {self.friction_work:.4g} J per "
            f"revolution ({100 * self.shares[top]:.0f} % {top}); mechanical efficiency "
            f"{eta_text}, paper formula {100 * self.paper_efficiency:.1f} %"
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return {
            "speed_rad_s": self.speed,
            "period_s": self.period,
            "output_work_j": self.output_work,
            "input_work_j": self.input_work,
            "damping_work_j": self.damping_work,
            "friction_work_j": self.friction_work,
            "energy_per_revolution_j": self.energy,
            "shares": self.shares,
            "mechanical_efficiency": self.efficiency,
            "paper_efficiency": self.paper_efficiency,
            "paper_coefficients": {
                "f_A (friction.guide)": self.config.friction.guide,
                "f_B (friction.pin)": self.config.friction.pin,
                "f_C (friction.block_bearing, friction.crank_bearing)": [
                    self.config.friction.block_bearing,
                    self.config.friction.crank_bearing,
                ],
            },
            "message": self.message,
        }

    def csv_text(self) -> str:
        """The ``losses.csv`` text: one row per couple."""
        rows = [",".join(CSV_COLUMNS)]
        energy, shares = self.energy, self.shares
        for k in COUPLES:
            rows.append(f"{k},{energy[k]:.17g},{energy[k] / self.period:.17g},{shares[k]:.17g}")
        return "\n".join(rows) + "\n"

    def to_pandas(self) -> pandas.DataFrame:
        """``losses.csv`` as a DataFrame indexed by ``couple``; units in ``attrs["units"]``."""
        import pandas as pd

        energy, shares = self.energy, self.shares
        frame = pd.DataFrame(
            {
                "energy_per_revolution_j": [energy[k] for k in COUPLES],
                "mean_power_w": [energy[k] / self.period for k in COUPLES],
                "share": [shares[k] for k in COUPLES],
            },
            index=pd.Index(list(COUPLES), name="couple"),
        )
        frame.attrs["units"] = dict(CSV_COLUMNS)
        return frame

    def plot(self) -> Figure:
        """The figure ``figures/loss_breakdown.png``."""
        from rotcyl.studies.losses.figures import plot_loss_breakdown

        return plot_loss_breakdown(self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``losses.csv``, ``summary.json`` and ``figures/loss_breakdown.png``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / "losses.csv", self.csv_text())
        write_json(folder / "summary.json", self.summary)
        if figures:
            from rotcyl.output import plotting

            plotting.save(self.plot(), folder / "figures" / "loss_breakdown.png")


def losses(config: EngineConfig, *, points: int = 720) -> LossBreakdown:
    """The losses of one revolution at the constant speed ``initial.omega_block``.

    Parameters
    ----------
    config : EngineConfig
        Configuration with ``[friction]`` (and the loads of ``[load]``).
    points : int
        Block angles over the revolution [-] (the losses are averaged over them: the
        trapezoidal rule on a periodic integrand, exponentially accurate in ``points``).

    Returns
    -------
    LossBreakdown

    Raises
    ------
    ConfigError
        Without friction, at zero speed, or with ``points`` < 8.
    """
    if not config.friction.any:
        raise ConfigError("losses() needs a [friction] section: allowed is any friction.* > 0")
    speed = float(config.initial.omega_block)
    if speed == 0.0:
        raise ConfigError(
            "initial.omega_block = 0 is invalid for losses(): allowed is a speed != 0 "
            "(the operating point's constant speed)"
        )
    if not 8 <= points <= 1_000_000:
        raise ConfigError(f"points = {points} is invalid: allowed is 8 <= points <= 1000000")
    phi = config.initial.phi_block + np.linspace(0.0, 2.0 * math.pi, points, endpoint=False)
    omega = np.full_like(phi, speed)
    law = FrictionLaw(config)
    st = law.solve(phi, omega, lambda p, w: (np.zeros_like(p), np.full_like(p, np.inf)))
    terms = RigidModel(config).terms(phi)
    ld, ig = config.load, config.transmission.gear_ratio
    out = 2.0 * math.pi * (ig * ld.output1_torque + ld.output2_torque) * math.copysign(1.0, speed)
    return LossBreakdown(
        config=config,
        speed=speed,
        phi=phi,
        power={k: np.asarray(st.losses[k], dtype=float) for k in COUPLES},
        damping_power=terms.c * omega**2,
        output_work=out,
    )
