"""A to-scale sketch of the mechanism at one block angle: ``plot_mechanism(config, phi)``.

The sketch is the picture of ``docs/conventions.md``: the functional block turning about
O with its two cylinders along u, the piston unit (two pistons on one rod, the rod stone
at A in its groove along u), the auxiliary stone at B in its groove along w, the
crankshaft about E with its pins at A and B, the block axes u and w, the angle φ from the
ground x axis and the ground axes x, z (y out of the drawing).

What is to scale. The joint points come from the closed-form kinematics of
:mod:`rotcyl.kinematics` with the configured crank radius r = stroke/4, and the bores
are ``geometry.bore``; the clearance at each cylinder head is ``pneumatics.dead_volume``
over the piston area when the config has a ``[pneumatics]`` section. The config gives
no size to the plate, the stones, the piston thickness or the rod, so these are drawn in
fixed proportions of r and the bore (:func:`sketch_dimensions`), chosen so that the
pistons never reach the plate. The data of every drawn point are in metres (the axes
are labelled in millimetres).

Handles for tests and readers: the joint markers carry ``gid = "joint:O"``,
``"joint:E"``, ``"joint:A"``, ``"joint:B"`` (one point each, its ``get_xdata()`` is
ground x and ``get_ydata()`` ground z [m]); their labels carry ``gid = "label:<name>"``;
the bodies ``"body:piston1"``, ``"body:piston2"``, ``"body:rod_stone"``,
``"body:aux_stone"``, ``"body:plate"`` and ``"body:crank_circle"`` (patches in metres).
The detail panel's artists carry the same names after ``"detail:"``.

Longer than 400 lines: ``_draw`` (~300 lines) draws one figure, bodies, joints and labels in
one frame with the ``gid`` handles listed above; split up, the handles tests and readers
rely on would be spread over several modules.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import TYPE_CHECKING

from rotcyl.output.mplconfig import matplotlib_config_dir

matplotlib_config_dir()

import numpy as np  # noqa: E402
from matplotlib.artist import Artist  # noqa: E402
from matplotlib.axes import Axes  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.patches import Arc, Circle, FancyArrowPatch  # noqa: E402
from matplotlib.ticker import FuncFormatter  # noqa: E402

from rotcyl import kinematics  # noqa: E402
from rotcyl.output.sketch_layer import MovedArtists, NewArtists  # noqa: E402

if TYPE_CHECKING:
    from rotcyl.config.parameters import EngineConfig

#: Colours of the bodies.
_BLOCK = "#d9e2ec"
_BLOCK_EDGE = "#52667a"
_PISTON = "#e8a33d"
_STONE = "#2f7d4f"
_CRANK = "#b03030"
_AXIS = "#1f4e99"


@dataclass(frozen=True)
class SketchDimensions:
    """Sizes of the sketch [m]: the configured ones and the drawn proportions.

    Attributes
    ----------
    crank_radius : float
        r = stroke/4 = |OE| (configured).
    bore : float
        Cylinder bore (configured).
    clearance : float
        Gap between a piston at its top dead centre and its cylinder head: dead volume over
        piston area with a ``[pneumatics]`` section, else 0.05 bore.
    stone_length, stone_width : float
        Stone size along / across its groove (0.6 r, 0.35 r); the groove is as wide.
    groove_half_length : float
        Each groove runs from -this to +this through O (2 r + stone_length / 2).
    plate_radius : float
        Radius of the block's plate (groove half-length + 0.25 r).
    piston_thickness : float
        Piston length along u (0.4 bore).
    rod_half_length : float
        Distance from the rod stone A to each piston's centre: the inner face of a piston
        at its bottom dead centre stays 0.1 r clear of the plate.
    cylinder_wall : float
        Wall thickness of the cylinders and heads (0.12 bore).
    """

    crank_radius: float
    bore: float
    clearance: float
    stone_length: float
    stone_width: float
    groove_half_length: float
    plate_radius: float
    piston_thickness: float
    rod_half_length: float
    cylinder_wall: float

    @property
    def head_inner(self) -> float:
        """Distance from O to the inner face of each cylinder head along u [m]."""
        return (
            2.0 * self.crank_radius
            + self.rod_half_length
            + 0.5 * self.piston_thickness
            + (self.clearance)
        )

    @property
    def extent(self) -> float:
        """Distance from O to the outer face of each cylinder head [m]."""
        return self.head_inner + self.cylinder_wall


def sketch_dimensions(config: EngineConfig) -> SketchDimensions:
    """The sizes :func:`plot_mechanism` draws, from the config's geometry.

    Parameters
    ----------
    config : EngineConfig
        Its ``geometry.stroke``, ``geometry.bore`` and, if present, ``pneumatics.dead_volume``
        are used.

    Returns
    -------
    SketchDimensions
        Every length in metres.
    """
    r = config.geometry.crank_radius
    bore = config.geometry.bore
    area = 0.25 * math.pi * bore**2
    pneumatics = config.pneumatics
    clearance = pneumatics.dead_volume / area if pneumatics is not None else 0.05 * bore
    stone_length, stone_width = 0.6 * r, 0.35 * r
    groove = 2.0 * r + 0.5 * stone_length
    plate = groove + 0.25 * r
    thickness = 0.4 * bore
    rod = plate + 2.0 * r + 0.5 * thickness + 0.1 * r
    return SketchDimensions(
        crank_radius=r,
        bore=bore,
        clearance=clearance,
        stone_length=stone_length,
        stone_width=stone_width,
        groove_half_length=groove,
        plate_radius=plate,
        piston_thickness=thickness,
        rod_half_length=rod,
        cylinder_wall=0.12 * bore,
    )


def _label_spot(
    point: np.ndarray,
    distance: float,
    segments: list[tuple[np.ndarray, np.ndarray]],
    points: list[np.ndarray],
    circle: tuple[np.ndarray, float],
) -> np.ndarray:
    """The spot at ``distance`` from ``point`` farthest from the drawn lines and points:
    of 24 spots around it, the first whose clearance (its distance to the nearest segment,
    point or the circle's line) is the largest (ties within 1e-12: the first)."""
    angles = np.linspace(0.0, 2.0 * math.pi, 24, endpoint=False)
    spots = point + distance * np.stack([np.cos(angles), np.sin(angles)], axis=1)
    gaps = []
    for a, b in segments:
        ab = b - a
        t = np.clip(((spots - a) @ ab) / max(float(ab @ ab), 1e-300), 0.0, 1.0)
        gaps.append(np.hypot(*(spots - (a + t[:, None] * ab)).T))
    gaps += [np.hypot(*(spots - q).T) for q in points]
    gaps.append(np.abs(np.hypot(*(spots - circle[0]).T) - circle[1]))
    clearance = np.min(gaps, axis=0)
    best, best_clearance = point, -1.0
    for spot, value in zip(spots, clearance.tolist(), strict=True):
        if value > best_clearance + 1e-12:
            best, best_clearance = spot, value
    return best


def plot_mechanism(
    config: EngineConfig,
    phi: float,
    detail: bool = True,
    pressures: tuple[float, float] | None = None,
) -> Figure:
    """Draw the mechanism to scale at block angle ``phi``.

    Parameters
    ----------
    config : EngineConfig
        Geometry (``geometry.stroke``, ``geometry.bore``, and ``pneumatics.dead_volume``
        when present); nothing else is used.
    phi : float
        Block angle φ [rad]: 0 = top dead centre of cylinder 1, cylinder axis u along +x;
        positive from +x toward +z.
    detail : bool
        Add a second panel with the plate, grooves, stones and crank enlarged (same
        drawing, same scale on both of its axes).
    pressures : (float, float), optional
        Absolute pressures of chambers 1 and 2 [Pa]. Each chamber (between its piston
        and its cylinder head, ``gid = "body:chamber1"``, ``"body:chamber2"``) is then
        shaded by its gauge pressure, white at ambient (``pneumatics.ambient_pressure``,
        else 101325 Pa) to dark blue at the supply pressure (``pneumatics.supply_pressure``,
        else 1 MPa), and labelled in bar.

    Returns
    -------
    Figure
        The figure (object-oriented Matplotlib, no pyplot). In the whole-engine panel the
        joints are markers with ``gid = "joint:O" | "joint:E" | "joint:A" | "joint:B"``
        whose data are the ground coordinates (x, z) [m] of the closed-form kinematics;
        in the detail panel the same markers carry ``"detail:joint:<name>"``.

    Raises
    ------
    ValueError
        When ``phi`` or a pressure is not finite.

    Examples
    --------
    >>> import math, rotcyl
    >>> fig = rotcyl.plot_mechanism(rotcyl.preset("paper"), math.radians(30.0))
    >>> joint = fig.findobj(lambda a: a.get_gid() == "joint:A")[0]
    >>> round(float(joint.get_xdata()[0]), 6), round(float(joint.get_ydata()[0]), 6)
    (0.028125, 0.016238)
    """
    phi = float(phi)
    if not math.isfinite(phi):
        raise ValueError(f"phi = {phi!r} is invalid: allowed is a finite angle [rad]")
    if pressures is not None:
        pressures = (float(pressures[0]), float(pressures[1]))
        if not all(math.isfinite(p) and p >= 0.0 for p in pressures):
            raise ValueError(
                f"pressures = {pressures!r} is invalid: allowed are two finite absolute "
                "pressures >= 0 [Pa]"
            )
    d = sketch_dimensions(config)
    if detail:
        fig = Figure(figsize=(11.5, 5.9), layout="constrained")
        whole, zoom = fig.subplots(1, 2, width_ratios=(1.0, 0.82))
    else:
        fig = Figure(figsize=(6.6, 6.2), layout="constrained")
        whole, zoom = fig.subplots(), None
    _draw(whole, d, phi, detail=False)
    if pressures is not None:
        _shade_chambers(NewArtists(whole), config, d, phi, pressures)
    whole.set_title("the engine, to scale", fontsize=10)
    if zoom is not None:
        _draw(zoom, d, phi, detail=True)
        zoom.set_title("detail: plate, grooves, stones and crank", fontsize=10)
    fig.suptitle(sketch_title(config, d, phi), fontsize=11)
    return fig


def sketch_title(config: EngineConfig, d: SketchDimensions, phi: float) -> str:
    """The figure title of :func:`plot_mechanism` at block angle ``phi`` [rad]."""
    return (
        f"stroke S = {1e3 * config.geometry.stroke:g} mm (r = |OE| = S/4 = "
        f"{1e3 * d.crank_radius:g} mm), bore {1e3 * d.bore:g} mm, "
        f"φ = {math.degrees(phi):g}°"
    )


def draw_static_parts(ax: Axes, config: EngineConfig) -> None:
    """Add to the empty ``ax`` the static layer of :func:`plot_mechanism`'s whole-engine
    panel: the plate, the ground axes, the view and the axis labels."""
    _draw(ax, sketch_dimensions(config), 0.0, detail=False, layer="static")


def draw_moving_parts(
    ax: Axes,
    config: EngineConfig,
    phi: float,
    pressures: tuple[float, float] | None = None,
) -> list[Artist]:
    """Add to ``ax`` (a whole-engine panel of :func:`plot_mechanism`) what moves with the
    block angle ``phi`` [rad]: the moving layer of the sketch and the chambers shaded by
    ``pressures`` [Pa]; returns the new artists, in the order added (an animation draws
    them over the static layer, :class:`rotcyl.output.animation.MechanismPanel`)."""
    before = {id(a) for a in ax.get_children()}
    d = sketch_dimensions(config)
    _draw(ax, d, phi, detail=False, layer="moving")
    if pressures is not None:
        _shade_chambers(NewArtists(ax), config, d, phi, pressures)
    return [a for a in ax.get_children() if id(a) not in before]


def update_moving_parts(
    artists: list[Artist],
    config: EngineConfig,
    phi: float,
    pressures: tuple[float, float] | None = None,
) -> None:
    """Move the ``artists`` of an earlier :func:`draw_moving_parts` (of the same config and
    kind of ``pressures``) to the block angle ``phi`` [rad] and ``pressures`` [Pa]: the same
    artists a new draw would make, without making them (:mod:`rotcyl.output.sketch_layer`)."""
    d = sketch_dimensions(config)
    kept = MovedArtists(artists)
    _draw_moving(kept, d, phi, detail=False)
    if pressures is not None:
        _shade_chambers(kept, config, d, phi, pressures)
    kept.check_used()


def _shade_chambers(
    ax: NewArtists | MovedArtists,
    config: EngineConfig,
    d: SketchDimensions,
    phi: float,
    pressures: tuple[float, float],
) -> None:
    """Shade chamber 1 (+u side) and chamber 2 (-u side) by their gauge pressures."""
    from matplotlib import colormaps

    air = config.pneumatics
    ambient = air.ambient_pressure if air is not None else 101325.0
    supply = air.supply_pressure if air is not None else 1.0e6
    span = max(supply - ambient, 1.0)
    r = d.crank_radius
    s = float(kinematics.stroke_coordinate(phi, 0.0, 0.0, r)[0])
    u = np.array([math.cos(phi), math.sin(phi)])
    w = np.array([-math.sin(phi), math.cos(phi)])
    half = 0.5 * d.bore
    face = d.rod_half_length + 0.5 * d.piston_thickness
    blues = colormaps["Blues"]
    for number, side in ((1, 1.0), (2, -1.0)):
        piston_face = side * s + face  # distance of the piston's outer face from O along side*u
        level = min(max((pressures[number - 1] - ambient) / span, 0.0), 1.0)
        ax.box(
            side * u,
            w,
            piston_face,
            d.head_inner,
            -half,
            half,
            limits=True,
            shade=True,
            fc=blues(0.1 + 0.85 * level),
            ec="none",
            zorder=2.5,
            gid=f"body:chamber{number}",
        )
        spot = side * 0.5 * (d.plate_radius + d.extent) * u - (
            half + d.cylinder_wall + 0.25 * d.bore
        ) * w
        ax.text(
            *spot,
            f"p{number} = {pressures[number - 1] / 1e5:.3g} bar",
            fontsize=8,
            ha="center",
            va="center",
            color="#0b3d75",
            gid=f"label:p{number}",
            zorder=7,
            clip_on=True,
        )


def _draw(ax: Axes, d: SketchDimensions, phi: float, detail: bool, layer: str = "all") -> None:
    """Draw the sketch in ``ax``: the whole engine, or (``detail``) its central part.

    ``layer`` "static" draws only what does not move with phi (the plate, a circle
    about O, the ground axes in the corner, the axis limits and labels), "moving" only
    the rest, "all" both, in the one order (an animation draws the static layer once).
    """
    if layer in ("all", "static"):
        _draw_plate(ax, d, detail)
    if layer in ("all", "moving"):
        _draw_moving(NewArtists(ax), d, phi, detail)
    if layer in ("all", "static"):
        _draw_ground(ax, d, detail)


def _axes_sizes(d: SketchDimensions, detail: bool) -> tuple[float, float, float, float, float]:
    """(reach, lim, u_len, w_len, tip_gap) of the drawn axes and the view [m]."""
    if detail:
        lim = d.plate_radius + 0.3 * d.bore
        u_len = w_len = reach = d.plate_radius + 0.05 * d.bore
        tip_gap = 0.15 * d.bore
    else:
        reach = d.extent + 0.9 * d.bore
        lim = reach + 0.7 * d.bore
        u_len, w_len = reach, d.plate_radius + 0.9 * d.bore
        tip_gap = 0.28 * d.bore
    return reach, lim, u_len, w_len, tip_gap


def _draw_plate(ax: Axes, d: SketchDimensions, detail: bool) -> None:
    """The block's plate (a circle about O: the same at every phi)."""
    prefix = "detail:" if detail else ""
    # --- the block: plate, grooves, cylinders
    ax.add_patch(
        Circle(
            (0.0, 0.0),
            d.plate_radius,
            fc=_BLOCK,
            ec=_BLOCK_EDGE,
            lw=1.2,
            zorder=1,
            gid=f"{prefix}body:plate",
        )
    )


def _draw_moving(
    ax: NewArtists | MovedArtists, d: SketchDimensions, phi: float, detail: bool
) -> None:
    """Everything of the sketch that moves with phi (see :func:`_draw`), through ``ax``:
    new artists, or moved ones (:mod:`rotcyl.output.sketch_layer`)."""
    prefix = "detail:" if detail else ""
    r = d.crank_radius
    zero = 0.0
    pin_a = kinematics.pin_a(phi, zero, zero, r)
    pin_b = kinematics.pin_b(phi, zero, zero, r)
    s = float(kinematics.stroke_coordinate(phi, zero, zero, r)[0])
    q = float(kinematics.groove_coordinate(phi, zero, zero, r)[0])
    u = np.array([math.cos(phi), math.sin(phi)])
    w = np.array([-math.sin(phi), math.cos(phi)])
    o = np.zeros(2)
    e = np.array([r, 0.0])
    a = np.array([float(pin_a.x), float(pin_a.z)])
    b = np.array([float(pin_b.x), float(pin_b.z)])

    g, half = d.groove_half_length, 0.5 * d.stone_width
    groove_style = {"fc": "white", "ec": _BLOCK_EDGE, "lw": 0.8, "zorder": 2}
    ax.box(u, w, -g, g, -half, half, **groove_style)
    ax.box(w, -u, -g, g, -half, half, **groove_style)
    bore_half, wall = 0.5 * d.bore, d.cylinder_wall
    outer_half = bore_half + wall
    foot = math.sqrt(max(d.plate_radius**2 - outer_half**2, 0.0))  # cylinder meets the plate
    for side in (1.0, -1.0):
        su = side * u
        ax.box(
            su,
            w,
            foot,
            d.extent,
            -outer_half,
            outer_half,
            fc=_BLOCK,
            ec=_BLOCK_EDGE,
            lw=1.2,
            zorder=1,
        )
        ax.box(
            su,
            w,
            d.plate_radius,
            d.head_inner,
            -bore_half,
            bore_half,
            fc="white",
            ec=_BLOCK_EDGE,
            lw=0.8,
            zorder=2,
        )
    if not detail:
        upright = math.degrees(phi) % 180.0
        upright = upright - 180.0 if upright > 90.0 else upright
        for side, name in ((1.0, "cylinder 1"), (-1.0, "cylinder 2")):
            spot = side * 0.5 * (d.plate_radius + d.extent) * u + (outer_half + 0.2 * d.bore) * w
            ax.text(
                *spot,
                name,
                ha="center",
                va="center",
                fontsize=8,
                color=_BLOCK_EDGE,
                rotation=upright,
                rotation_mode="anchor",
                zorder=6,
            )

    # --- the piston unit: rod, two pistons, rod stone at A
    rod = np.array([(s - d.rod_half_length) * u, (s + d.rod_half_length) * u])
    ax.line(*rod.T, color=_PISTON, lw=3.0, solid_capstyle="butt", zorder=3)
    t_half = 0.5 * d.piston_thickness
    for number, centre in ((1, s + d.rod_half_length), (2, s - d.rod_half_length)):
        ax.box(
            u,
            w,
            centre - t_half,
            centre + t_half,
            -bore_half,
            bore_half,
            fc=_PISTON,
            ec="#7a4f10",
            lw=0.8,
            zorder=3,
            gid=f"{prefix}body:piston{number}",
        )
    sl = 0.5 * d.stone_length
    ax.box(
        u,
        w,
        s - sl,
        s + sl,
        -half,
        half,
        fc=_PISTON,
        ec="#7a4f10",
        lw=0.8,
        zorder=4,
        gid=f"{prefix}body:rod_stone",
    )
    # --- the auxiliary stone at B, in its groove along w
    ax.box(
        w,
        -u,
        q - sl,
        q + sl,
        -half,
        half,
        fc=_STONE,
        ec="#173d27",
        lw=0.8,
        zorder=4,
        gid=f"{prefix}body:aux_stone",
    )

    # --- the crankshaft: crank circle about E, the bar from pin A through E to pin B
    ax.patch(  # about E, which the block's turning does not move
        lambda: Circle(
            tuple(e),
            r,
            fill=False,
            ec=_CRANK,
            lw=0.8,
            ls=(0, (4, 3)),
            zorder=5,
            gid=f"{prefix}body:crank_circle",
        )
    )
    ax.line(*np.array([a, b]).T, color=_CRANK, lw=4.0, alpha=0.85, solid_capstyle="round",
            zorder=5)

    # --- axes: ground x reference from O (phi = 0), block axes u and w from O
    reach, lim, u_len, w_len, tip_gap = _axes_sizes(d, detail)
    ax.line([0.0, reach], [0.0, 0.0], color="0.45", lw=0.8, ls=(0, (6, 3)), zorder=5)
    for vec, name, length in ((u, "u", u_len), (w, "w", w_len)):
        tip = tuple(length * vec)
        ax.patch(
            lambda tip=tip: FancyArrowPatch(
                (0.0, 0.0),
                tip,
                arrowstyle="-|>",
                mutation_scale=14,
                color=_AXIS,
                lw=1.2,
                zorder=6,
            ),
            lambda arrow, tip=tip: arrow.set_positions((0.0, 0.0), tip),
        )
        ax.text(
            *((length + tip_gap) * vec),
            name,
            color=_AXIS,
            fontsize=13,
            fontstyle="italic",
            ha="center",
            va="center",
            gid=f"{prefix}label:{name}",
            zorder=7,
        )

    # --- the angle phi, from +x (phi = 0) in the +phi sense
    sweep = math.degrees(phi) % 360.0
    arc_radius = (0.8 * d.plate_radius) if detail else (d.extent + 0.45 * d.bore)
    ax.patch(
        lambda: Arc(
            (0.0, 0.0),
            2.0 * arc_radius,
            2.0 * arc_radius,
            theta1=0.0,
            theta2=sweep,
            color=_AXIS,
            lw=1.0,
            zorder=6,
        ),
        lambda arc: setattr(arc, "theta2", sweep),
    )
    mid = math.radians(0.5 * sweep)
    label_radius = arc_radius + (0.12 if detail else 0.3) * d.bore
    ax.text(
        *(label_radius * np.array([math.cos(mid), math.sin(mid)])),
        "φ",
        color=_AXIS,
        fontsize=13,
        ha="center",
        va="center",
        gid=f"{prefix}label:φ",
        zorder=7,
    )

    # --- joints, labelled clear of the drawn lines
    segments = [
        (-reach * u, reach * u),
        (-reach * w, reach * w),
        (a, b),
        (o, np.array([reach, 0.0])),
    ]
    points = [o, e, a, b]
    for name, point, colour in (
        ("O", o, "black"),
        ("E", e, _CRANK),
        ("A", a, "black"),
        ("B", b, "black"),
    ):
        ax.line(
            [point[0]],
            [point[1]],
            marker="o",
            linestyle="None",
            ms=5.5,
            mfc="white" if name in "AB" else colour,
            mec=colour,
            mew=1.4,
            gid=f"{prefix}joint:{name}",
            zorder=8,
        )
        others = [p for p in points if p is not point]
        spot = _label_spot(point, (0.32 if detail else 0.55) * r, segments, others, (e, r))
        ax.text(
            *spot,
            name,
            fontsize=12,
            fontweight="bold",
            ha="center",
            va="center",
            gid=f"{prefix}label:{name}",
            zorder=9,
            bbox={"boxstyle": "round,pad=0.12", "fc": "white", "ec": "none", "alpha": 0.8},
        )

    ax.clip_texts()


def _draw_ground(ax: Axes, d: SketchDimensions, detail: bool) -> None:
    """The ground axes in the corner, the view and the axis labels (see :func:`_draw`)."""
    r = d.crank_radius
    reach, lim, _, _, _ = _axes_sizes(d, detail)
    first_text = len(ax.texts)
    if not detail:
        # --- ground axes x, z (y out of the drawing) in a corner
        corner = np.array([-reach, -reach]) * 0.97
        size = 0.55 * d.bore + r
        for vec, name in ((np.array([1.0, 0.0]), "x"), (np.array([0.0, 1.0]), "z")):
            ax.add_patch(
                FancyArrowPatch(
                    tuple(corner),
                    tuple(corner + size * vec),
                    arrowstyle="-|>",
                    mutation_scale=12,
                    color="black",
                    lw=1.1,
                    zorder=6,
                )
            )
            ax.text(
                *(corner + (size + 0.22 * d.bore) * vec),
                name,
                fontsize=12,
                fontstyle="italic",
                ha="center",
                va="center",
                gid=f"label:{name}",
                zorder=7,
            )
        ax.add_patch(Circle(tuple(corner), 0.09 * d.bore, fill=False, ec="black", lw=1.0, zorder=6))
        ax.plot([corner[0]], [corner[1]], ".", color="black", ms=3, zorder=6)
        ax.text(
            corner[0] + 0.2 * d.bore,
            corner[1] - 0.45 * d.bore,
            "y (out)",
            fontsize=10,
            fontstyle="italic",
            ha="center",
            va="center",
            gid="label:y",
            zorder=7,
        )

    for text in ax.texts[first_text:]:
        text.set_clip_on(True)
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    millimetres = FuncFormatter(lambda value, _pos: f"{1e3 * value:.4g}")
    ax.xaxis.set_major_formatter(millimetres)
    ax.yaxis.set_major_formatter(millimetres)
    ax.set_xlabel("x [mm]")
    ax.set_ylabel("z [mm]")
