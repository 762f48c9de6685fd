"""The parts dimensioned: strength at one operating point, the safe envelope, material trades.

``strength``           every part of ``[parts]`` over one steady revolution
``strength_envelope``  the smallest safety factor and shortest life over speed x pressure
``trade``              every combination of part materials at the operating point
``materials``          the shipped materials table (and a config's own)
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import TYPE_CHECKING

from rotcyl.config.parameters import EngineConfig
from rotcyl.config.system import refuse_system

if TYPE_CHECKING:  # pragma: no cover - the study is imported when called
    from rotcyl.studies.strength.envelope import StrengthEnvelope
    from rotcyl.studies.strength.materials import MaterialList
    from rotcyl.studies.strength.study import StrengthReport
    from rotcyl.studies.strength.trade import TradeStudy


def strength(
    config: EngineConfig, speed: float | None = None, *, criterion: str | None = None
) -> StrengthReport:
    """Every part of ``[parts]`` checked over one steady revolution: which fails first.

    The loads are the reaction columns of the revolution at the operating point (a steady
    cycle with ``[pneumatics]``, else the block held at ``initial.omega_block``); each part
    gets its stress history, static and fatigue safety factors (Goodman by default), the
    rod its buckling factor, the stones their Hertz contact and the bearings their rating
    life or p, v, pv (:mod:`rotcyl.studies.strength`, ``docs/strength.md``).

    Parameters
    ----------
    config : EngineConfig
        With ``[parts]``; ``simulation.model = "rigid"``.
    speed : float, optional
        Block speed [rad/s] (default: the operating point).
    criterion : {"goodman", "gerber", "soderberg"}, optional
        Fatigue criterion (default ``parts.criterion``).

    Raises
    ------
    ConfigError
        Without ``[parts]``, a bad argument, or a part its check cannot honour.

    Examples
    --------
    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["initial.omega_block=20",
    ...     "parts.block_bearing='rolling'", "parts.block_bearing_dynamic_rating=9950"])
    >>> report = rotcyl.strength(cfg)
    >>> report.shortest_life.part, round(report.shortest_life.life_hours, -3) > 1e6
    ('block_bearing', True)
    """
    from rotcyl.studies.strength.study import strength as _strength

    refuse_system(config, "strength()")

    return _strength(config, speed, criterion=criterion)


def strength_envelope(
    config: EngineConfig,
    speeds: Sequence[float],
    pressures: Sequence[float] | None = None,
    *,
    margin: float = 1.5,
    workers: int | None = None,
) -> StrengthEnvelope:
    """The safe operating envelope: the parts checked over speed x supply pressure.

    Each point is a steady cycle at its speed [rad/s] and supply pressure [Pa abs] (without
    ``[pneumatics]``: the speeds alone); each keeps the smallest safety factor of all parts,
    the part that gives it and the shortest bearing life. The figure draws the contour of
    ``margin``.

    Raises
    ------
    ConfigError
        A bad argument or a config without ``[parts]``.

    Examples
    --------
    The paper's engine (no air drive: over speed alone) with a 6004 ball bearing at O; its
    static factor C0 / P0 falls as the speed squared:

    >>> import rotcyl
    >>> cfg = rotcyl.preset("paper", ["parts.block_bearing='rolling'",
    ...     "parts.block_bearing_dynamic_rating=9950", "parts.block_bearing_static_rating=5000"])
    >>> env = rotcyl.strength_envelope(cfg, [10.0, 20.0, 40.0], margin=50)
    >>> env.to_pandas()["min_safety_factor"].round(1).tolist()
    [1466.7, 366.7, 91.7]
    """
    from rotcyl.studies.strength.envelope import strength_envelope as _envelope

    refuse_system(config, "strength_envelope()")

    return _envelope(config, speeds, pressures, margin=margin, workers=workers)


def trade(
    config: EngineConfig,
    materials: Mapping[str, Sequence[str]] | None = None,
    *,
    sets: str | Sequence[str] | Mapping[str, Mapping[str, str]] | None = None,
    speed: float | None = None,
    friction_from_materials: bool = True,
) -> TradeStudy:
    """Material trade study: every combination of part materials at the operating point.

    Each option sets its parts' materials with ``mass.from_parts = true`` (and the friction
    of its materials' pairs) and reports the moving mass, reduced inertia, mechanical
    efficiency, smallest safety factor and shortest bearing life; the Pareto front is
    marked. ``sets="paper"`` gives the paper's steel, prototype and bronze sets.

    Raises
    ------
    ConfigError
        No option, an unknown part, material or set, or a missing friction pair.

    Examples
    --------
    The paper's three material sets on the parts of ``docs/examples``:

    >>> import rotcyl
    >>> cfg = rotcyl.load_config("docs/examples/strength-paper-sets.toml")
    >>> study = rotcyl.trade(cfg, sets="paper")
    >>> study.to_pandas()["friction_pin"].tolist()  # the paper's f_B of each set
    [0.08, 0.8, 0.1]
    >>> round(study.options[1].moving_mass, 3)  # the prototype: PTFE pistons, copper stones
    0.162
    """
    from rotcyl.studies.strength.trade import trade as _trade

    refuse_system(config, "trade()")

    return _trade(
        config,
        materials,
        sets=sets,
        speed=speed,
        friction_from_materials=friction_from_materials,
    )


def materials(config: EngineConfig | None = None) -> MaterialList:
    """The materials table: every shipped material with its sources (and ``config``'s own).

    Examples
    --------
    >>> import rotcyl
    >>> table = rotcyl.materials()
    >>> table.to_pandas().loc["steel-42CrMo4", "fatigue_strength_pa"]  # 0.5 Sut
    np.float64(550000000.0)
    """
    from rotcyl.studies.strength.materials import materials as _materials

    return _materials(config)
