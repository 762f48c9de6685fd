"""The Tusi engine beside a conventional slider-crank of the same stroke, bore and masses.

Both engines run at one constant speed Omega over one revolution (kinetostatics: the
motion is prescribed, the shaft torque is what holds it) under the same gas force:

* the force law is the Tusi engine's net force on its piston unit, F(phi) = (p2 - p1) A,
  from the cyclic steady state of its air drive at Omega (``[pneumatics]``,
  :func:`rotcyl.coupled.cycle.steady_cycle`), or a given ``gas_force(phi)``; a config
  without ``[pneumatics]`` and no ``gas_force`` runs without gas force (the mechanism's
  inertia and weight loads alone; the summary's ``gas_force`` says so);
* the slider-crank's piston feels that force at the same piston position in the same
  stroke (:func:`rotcyl.conventional.kinematics.tusi_equivalent_angle`), so both have the
  same indicator diagram and the same indicated work per revolution.

The slider-crank: crank radius R = S/2 (the Tusi's 2 r), rod length l = R / lambda,
piston mass = the piston unit's, rod mass = the auxiliary stone's (the Tusi's second
moving link) unless given, a uniform rod (inertia m_r l^2 / 12, centre at l/2) unless
given, and a crank inertia that gives it the Tusi engine's mean reduced inertia (the same
flywheel effect). Friction, from the same ``[friction]`` coefficients, on the loads of
the frictionless motion (first order in mu): mu r |F| times the joint's relative rate for
the bearings (the slider-crank's main bearing takes ``block_bearing``, the output shaft's
bearing in both engines) and pins, mu |N| times the sliding speed for the guides.

The figures of merit (shaking orders, torque smoothness, friction) are in
:mod:`rotcyl.studies.slider_crank.merits`.

Longer than 400 lines: by a few; the result class carries its 40 CSV columns, summary and
views, and the comparison builds both engines' columns in one place.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.arrays import FloatArray
from rotcyl.config.parameters import EngineConfig
from rotcyl.conventional.kinematics import tusi_equivalent_angle
from rotcyl.conventional.numeric import SliderCrankModel, SliderCrankParameters
from rotcyl.conventional.reactions import slider_crank_loads
from rotcyl.conventional.tusi import SPLITS, Split, tusi_loads
from rotcyl.errors import ConfigError
from rotcyl.results import Saveable
from rotcyl.studies.slider_crank.merits import (
    SLIDER_COUPLES,
    TUSI_COUPLES,
    engine_summary,
    friction_slider,
    friction_tusi,
    magnitude,
)

if TYPE_CHECKING:
    import pandas

#: The CSV file and its columns, in order, with their units.
CSV_NAME = "slider_crank.csv"
CSV_COLUMNS: dict[str, str] = {
    "angle": "rad",
    "angle_deg": "deg",
    "tusi_gas_force": "N",
    "tusi_piston_lateral": "N",
    "tusi_guide_piston_normal": "N",
    "tusi_guide_stone_normal": "N",
    "tusi_force_O": "N",
    "tusi_force_E": "N",
    "tusi_force_pinA": "N",
    "tusi_force_pinB": "N",
    "tusi_shaft_torque": "N m",
    "tusi_reduced_inertia": "kg m^2",
    "tusi_shaking_force_x": "N",
    "tusi_shaking_force_z": "N",
    **{f"tusi_power_loss_{c}": "W" for c in TUSI_COUPLES},
    "slider_gas_force": "N",
    "slider_piston_x": "m",
    "slider_rod_angle": "rad",
    "slider_side_force": "N",
    "slider_side_force_gas": "N",
    "slider_force_O": "N",
    "slider_force_crank_pin": "N",
    "slider_force_piston_pin": "N",
    "slider_shaft_torque": "N m",
    "slider_reduced_inertia": "kg m^2",
    "slider_shaking_force_x": "N",
    "slider_shaking_force_z": "N",
    **{f"slider_power_loss_{c}": "W" for c in SLIDER_COUPLES},
}


def _ratio(value: float) -> str:
    return "none (no mean torque)" if math.isnan(value) else f"{value:.3g}"


@dataclass(frozen=True)
class SliderCrankComparison(Saveable):
    """The two engines over one revolution: the result of ``rotcyl slider-crank``.

    Attributes
    ----------
    config : EngineConfig
        The resolved configuration of the Tusi engine.
    slider : SliderCrankParameters
        The slider-crank it is compared with.
    speed : float
        Constant speed of both output shafts [rad/s].
    split : str
        The Tusi engine's choice of its indeterminate radial load (``"mbs"``, ``"axial"``).
    gas_source : str
        Where the gas force came from.
    columns : dict of ndarray
        :data:`CSV_COLUMNS` over the revolution (``angle`` is phi = theta).
    results : dict
        The numbers of ``summary.json`` (without the message).
    """

    config: EngineConfig = field(repr=False)
    slider: SliderCrankParameters
    speed: float
    split: str
    gas_source: str
    columns: dict[str, FloatArray] = field(repr=False)
    results: dict[str, Any] = field(repr=False)

    @property
    def message(self) -> str:
        """The one line ``rotcyl slider-crank`` prints."""
        s, t = self.results["slider_crank"], self.results["tusi"]
        return (
            f"slider-crank (lambda {self.slider.rod_ratio:.3g}) vs Tusi at {self.speed:.4g} "
            f"rad/s: peak piston side force {s['side_force_peak']:.4g} N "
            f"({s['side_force_gas_peak']:.4g} N of it gas) vs Tusi piston unit "
            f"{t['piston_lateral_peak']:.4g} N lateral (no gas part; its cylinder guide "
            f"{t['guide_piston_normal_peak']:.4g} N, stone groove "
            f"{t['guide_stone_normal_peak']:.4g} N in the {t['split']} split); friction loss {s['power_loss_total']:.4g} W vs "
            f"{t['power_loss_total']:.4g} W; shaking force orders 1/2 "
            f"{s['shaking_orders'][1]:.4g}/{s['shaking_orders'][2]:.4g} N vs "
            f"{t['shaking_orders'][1]:.4g}/{t['shaking_orders'][2]:.4g} N; torque fluctuation "
            f"{_ratio(s['torque']['fluctuation'])} vs {_ratio(t['torque']['fluctuation'])}"
        )

    @property
    def summary(self) -> dict[str, Any]:
        """The ``summary.json`` document."""
        return {**self.results, "message": self.message}

    def csv_text(self) -> str:
        """The ``slider_crank.csv`` text, one row per angle."""
        names = list(CSV_COLUMNS)
        data = np.column_stack([self.columns[k] for k in names])
        rows = [",".join(names)]
        rows += [",".join(f"{v:.17g}" for v in row) for row in data]
        return "\n".join(rows) + "\n"

    def to_pandas(self) -> pandas.DataFrame:
        """The CSV table as a DataFrame indexed by ``angle`` [rad]; units in ``attrs``."""
        import pandas as pd

        data = {k: v for k, v in self.columns.items() if k != "angle"}
        frame = pd.DataFrame(data, index=pd.Index(self.columns["angle"], name="angle"))
        frame.attrs["units"] = dict(CSV_COLUMNS)
        return frame

    def plot(self, kind: str = "side_force") -> Any:
        """A figure of the comparison (a matplotlib Figure, no pyplot state).

        Parameters
        ----------
        kind : {"side_force", "friction_loss", "shaking_orders", "inertia_torque"}
            The figure of ``figures/<kind>.png``.

        Raises
        ------
        ConfigError
            An unknown ``kind`` (one line).
        """
        from rotcyl.studies.slider_crank import figures as slider_figures

        makers = {
            "side_force": slider_figures.plot_side_force,
            "friction_loss": slider_figures.plot_friction,
            "shaking_orders": slider_figures.plot_shaking_orders,
            "inertia_torque": slider_figures.plot_inertia_torque,
        }
        if kind not in makers:
            raise ConfigError(
                f"kind = {kind!r} is invalid: allowed are " + ", ".join(map(repr, makers))
            )
        return makers[kind](self)

    def write_into(self, folder: Path, figures: bool = True) -> None:
        """Write ``slider_crank.csv``, ``summary.json`` and ``figures/*.png`` into ``folder``."""
        from rotcyl.output.writers import write_json, write_text_atomic

        folder = Path(folder)
        write_text_atomic(folder / CSV_NAME, self.csv_text())
        write_json(folder / "summary.json", self.summary)
        if not figures:
            return
        from rotcyl.output import plotting
        from rotcyl.studies.slider_crank.figures import figures as slider_figures

        for name, fig in slider_figures(self).items():
            plotting.save(fig, folder / "figures" / f"{name}.png")


# --------------------------------------------------------------------------- the inputs


def _check_positive(name: str, value: float | None, allowed: str) -> None:
    if value is not None and not (math.isfinite(value) and value >= 0.0):
        raise ConfigError(f"{name} = {value!r} is invalid: allowed is {allowed}")


def slider_parameters(
    config: EngineConfig,
    rod_ratio: float,
    rod_mass: float | None = None,
    rod_inertia: float | None = None,
) -> SliderCrankParameters:
    """The slider-crank of the same stroke and masses (module docstring), crank inertia 0.

    Raises
    ------
    ConfigError
        ``rod_ratio`` not in (0, 1), a negative or non-finite rod mass or inertia.
    """
    if isinstance(rod_ratio, bool) or not (
        isinstance(rod_ratio, (int, float)) and math.isfinite(rod_ratio) and 0.0 < rod_ratio < 1.0
    ):
        raise ConfigError(
            f"rod_ratio = {rod_ratio!r} is invalid: allowed is crank radius / rod length, "
            "0 < rod_ratio < 1 (typical 0.2 to 0.35)"
        )
    _check_positive("rod_mass", rod_mass, "a mass >= 0 [kg]")
    _check_positive("rod_inertia", rod_inertia, "an inertia >= 0 [kg m^2]")
    big_r = 0.5 * config.geometry.stroke
    length = big_r / float(rod_ratio)
    m_r = config.mass.aux_stone_mass if rod_mass is None else float(rod_mass)
    i_r = m_r * length**2 / 12.0 if rod_inertia is None else float(rod_inertia)
    return SliderCrankParameters(
        crank_radius=big_r,
        rod_length=length,
        rod_com=0.5 * length,
        rod_mass=m_r,
        rod_inertia=i_r,
        piston_mass=config.mass.piston_mass,
        crank_inertia=0.0,
        gravity=config.environment.gravity,
    )


def _speed(config: EngineConfig, speed: float | None) -> float:
    if speed is not None:
        if not (math.isfinite(speed) and speed > 0.0):
            raise ConfigError(f"speed = {speed!r} is invalid: allowed is a block speed > 0 rad/s")
        return float(speed)
    if config.initial.omega_block > 0.0:
        return float(config.initial.omega_block)
    if config.pneumatics is None:
        raise ConfigError(
            "speed is missing: initial.omega_block is not > 0 and the config has no "
            "[pneumatics] to find a running speed; allowed is a speed > 0 rad/s"
        )
    from rotcyl.studies.map.operating import running_speed

    return float(running_speed(config).speed)


def _gas_force(
    config: EngineConfig,
    speed: float,
    points: int,
    gas_force: Callable[[FloatArray], Any] | None,
) -> tuple[Callable[[FloatArray], FloatArray], str]:
    """F(phi) on the Tusi piston unit along +u [N], and where it comes from."""
    if gas_force is not None:
        if not callable(gas_force):
            raise ConfigError(
                f"gas_force = {gas_force!r} is invalid: allowed is a function of the block "
                "angle [rad] returning the force on the piston unit along +u [N]"
            )

        def given(phi: FloatArray) -> FloatArray:
            values = np.broadcast_to(np.asarray(gas_force(phi), float), phi.shape)
            if not np.all(np.isfinite(values)):
                raise ConfigError("gas_force returned a non-finite force: allowed are finite [N]")
            return np.array(values)

        return given, "given gas_force(phi)"
    if config.pneumatics is None:
        return (
            lambda phi: np.zeros_like(phi),
            "none: the config has no [pneumatics] and no gas_force was given (inertia and "
            "weight loads only)",
        )
    from rotcyl.coupled.cycle import steady_cycle

    cycle = steady_cycle(config, speed, samples_per_cycle=max(points, 360))
    res = cycle.result
    area = 0.25 * math.pi * config.geometry.bore**2
    phi_s = np.mod(np.asarray(res["phi_block"], float), 2.0 * math.pi)
    force_s = (np.asarray(res["p2"], float) - np.asarray(res["p1"], float)) * area
    order = np.argsort(phi_s)
    phi_s, force_s = phi_s[order], force_s[order]

    def table(phi: FloatArray) -> FloatArray:
        return np.interp(np.mod(phi, 2.0 * math.pi), phi_s, force_s, period=2.0 * math.pi)

    state = "converged" if cycle.converged else f"not converged ({cycle.change:.1e})"
    return table, f"[pneumatics] cyclic steady state at {speed:.4g} rad/s, {state}"


# --------------------------------------------------------------------------- the comparison


def slider_crank_comparison(
    config: EngineConfig,
    rod_ratio: float = 0.25,
    *,
    speed: float | None = None,
    gas_force: Callable[[FloatArray], Any] | None = None,
    split: Split = "mbs",
    rod_mass: float | None = None,
    rod_inertia: float | None = None,
    points: int = 720,
) -> SliderCrankComparison:
    """Compare the Tusi engine with a slider-crank of the same stroke, bore and masses.

    Parameters
    ----------
    config : EngineConfig
        The Tusi engine (geometry, masses, gravity, ``[friction]``, ``[pneumatics]``).
    rod_ratio : float
        lambda = R / l of the slider-crank, 0 < lambda < 1.
    speed : float, optional
        Constant output speed [rad/s]; default ``initial.omega_block`` if > 0, else the
        steady running speed under the config's load (needs ``[pneumatics]``).
    gas_force : callable, optional
        F(phi): net gas force on the Tusi piston unit along +u [N] at block angles
        [rad]; default the air drive's cyclic steady state at ``speed`` (none without
        ``[pneumatics]``).
    split : {"mbs", "axial"}
        The Tusi engine's indeterminate radial load (:mod:`rotcyl.conventional.tusi`).
    rod_mass, rod_inertia : float, optional
        The slider-crank's rod [kg], [kg m^2] about its centre (module docstring).
    points : int
        Angles over the revolution, 36 to 100000.

    Raises
    ------
    ConfigError
        A bad argument, or ``friction.guide`` without ``geometry.guide_length``.
    """
    from rotcyl.rigid.numeric import RigidModel

    if split not in SPLITS:
        raise ConfigError(f"split = {split!r} is invalid: allowed are 'mbs', 'axial'")
    if (
        isinstance(points, bool)
        or not isinstance(points, (int, np.integer))
        or not (36 <= points <= 100000)
    ):
        raise ConfigError(f"points = {points!r} is invalid: allowed is an integer 36 to 100000")
    params = slider_parameters(config, rod_ratio, rod_mass, rod_inertia)
    omega = _speed(config, speed)
    force_of, source = _gas_force(config, omega, int(points), gas_force)
    angle = np.linspace(0.0, 2.0 * math.pi, int(points), endpoint=False)
    r = config.geometry.crank_radius

    # the Tusi engine
    f_t = force_of(angle)
    tl = tusi_loads(config, angle, omega, 0.0, f_t, split)
    j_t = RigidModel(config).terms(angle).J
    torque_t = -tl.reactions["shaft_torque"]
    # the shaking force BY the frame ON the engine, as timeseries.csv's shaking_force_x/z
    # (docs/conventions.md): the bearing reactions at O and E
    shake_t = (
        tl.reactions["force_O_x"] + tl.reactions["force_E_x"],
        tl.reactions["force_O_z"] + tl.reactions["force_E_z"],
    )
    loss_t = friction_tusi(config, tl, omega)

    # the slider-crank: the same force at the same piston position and stroke direction
    f_s = force_of(tusi_equivalent_angle(angle, params.crank_radius, params.rod_length))
    bare = SliderCrankModel(params)
    j_bare = bare.terms(angle).J
    crank_inertia = float(np.mean(j_t) - np.mean(j_bare))
    if crank_inertia < 0.0:
        raise ConfigError(
            "rod_mass, rod_inertia are invalid: the slider-crank's piston and rod alone "
            "exceed the Tusi engine's mean reduced inertia; allowed is a lighter rod"
        )
    params = replace(params, crank_inertia=crank_inertia)
    model = SliderCrankModel(params)
    sl = slider_crank_loads(params, angle, omega, 0.0, f_s)
    mo = sl.motion
    j_s = model.terms(angle).J
    torque_s = -sl.shaft_torque
    # BY the frame ON the engine: the main bearing, the cylinder wall and, the cylinder
    # being the frame, the gas force on the piston (its head feels the opposite)
    shake_s = (sl.force_O[0] + f_s, sl.force_O[1] + sl.side_force)
    loss_s = friction_slider(config, sl, omega)

    # indicated power: the gas force's power on each engine's piston, averaged
    ind_t = float(np.mean(-f_t * 2.0 * r * np.sin(angle))) * omega
    ind_s = float(np.mean(f_s * model.terms(angle).lever)) * omega
    columns: dict[str, FloatArray] = {
        "angle": angle,
        "angle_deg": np.degrees(angle),
        "tusi_gas_force": f_t,
        "tusi_piston_lateral": tl.lateral_piston,
        "tusi_guide_piston_normal": tl.reactions["guide_piston_normal"],
        "tusi_guide_stone_normal": tl.reactions["guide_stone_normal"],
        "tusi_force_O": magnitude(tl.reactions["force_O_x"], tl.reactions["force_O_z"]),
        "tusi_force_E": magnitude(tl.reactions["force_E_x"], tl.reactions["force_E_z"]),
        "tusi_force_pinA": magnitude(tl.reactions["force_pinA_x"], tl.reactions["force_pinA_z"]),
        "tusi_force_pinB": magnitude(tl.reactions["force_pinB_x"], tl.reactions["force_pinB_z"]),
        "tusi_shaft_torque": torque_t,
        "tusi_reduced_inertia": j_t,
        "tusi_shaking_force_x": shake_t[0],
        "tusi_shaking_force_z": shake_t[1],
        **{f"tusi_power_loss_{k}": v for k, v in loss_t.items()},
        "slider_gas_force": f_s,
        "slider_piston_x": mo.x,
        "slider_rod_angle": mo.beta,
        "slider_side_force": sl.side_force,
        "slider_side_force_gas": -f_s * np.tan(mo.beta),
        "slider_force_O": magnitude(*sl.force_O),
        "slider_force_crank_pin": magnitude(*sl.force_crank_pin),
        "slider_force_piston_pin": magnitude(*sl.force_piston_pin),
        "slider_shaft_torque": torque_s,
        "slider_reduced_inertia": j_s,
        "slider_shaking_force_x": shake_s[0],
        "slider_shaking_force_z": shake_s[1],
        **{f"slider_power_loss_{k}": v for k, v in loss_s.items()},
    }
    tusi = engine_summary(angle, loss_t, torque_t, j_t, shake_t, omega, ind_t)
    tusi.update(
        {
            "split": split,
            "piston_lateral_peak": float(np.max(np.abs(tl.lateral_piston))),
            "guide_piston_normal_peak": float(np.max(np.abs(tl.reactions["guide_piston_normal"]))),
            "guide_stone_normal_peak": float(np.max(np.abs(tl.reactions["guide_stone_normal"]))),
        }
    )
    slider = engine_summary(angle, loss_s, torque_s, j_s, shake_s, omega, ind_s)
    slider.update(
        {
            "rod_ratio": params.rod_ratio,
            "crank_radius": params.crank_radius,
            "rod_length": params.rod_length,
            "rod_mass": params.rod_mass,
            "rod_inertia": params.rod_inertia,
            "piston_mass": params.piston_mass,
            "crank_inertia": params.crank_inertia,
            "side_force_peak": float(np.max(np.abs(sl.side_force))),
            "side_force_gas_peak": float(np.max(np.abs(columns["slider_side_force_gas"]))),
        }
    )
    results = {
        "speed": omega,
        "points": int(points),
        "gas_force": source,
        "gas_force_peak": float(np.max(np.abs(f_t))),
        "tusi": tusi,
        "slider_crank": slider,
    }
    return SliderCrankComparison(
        config=config,
        slider=params,
        speed=omega,
        split=split,
        gas_source=source,
        columns=columns,
        results=results,
    )
