"""The mechanism's outlines at a block angle, as polylines for the page's animation.

The same drawing as :func:`rotcyl.output.mechanism.plot_mechanism`, reduced to lines:
the sizes come from :func:`rotcyl.output.mechanism.sketch_dimensions` (to scale: the
crank radius r = stroke/4 and the bore; the plate, stones and pistons in its fixed
proportions) and the joints from :mod:`rotcyl.kinematics` (A on the crank circle about
E, B = 2E - A). Every point is in metres in the ground frame (x, z).

Pure: no Dash, no files.
"""

from __future__ import annotations

import math

import numpy as np

from rotcyl import kinematics
from rotcyl.arrays import FloatArray
from rotcyl.output.mechanism import SketchDimensions

#: Points on a drawn circle.
_CIRCLE_POINTS = 25

#: The outlines :func:`outlines` returns, in drawing order.
PARTS: tuple[str, ...] = (
    "plate",
    "grooves",
    "cylinders",
    "rod",
    "piston1",
    "piston2",
    "rod_stone",
    "aux_stone",
    "crank_circle",
    "crank",
    "axes",
    "axis_tips",
    "joints",
)


def _box(u: FloatArray, w: FloatArray, u0: float, u1: float, w0: float, w1: float) -> FloatArray:
    """Closed outline of the block-frame box [u0, u1] x [w0, w1] in ground coordinates."""
    corners = [(u0, w0), (u1, w0), (u1, w1), (u0, w1), (u0, w0)]
    return np.array([a * u + b * w for a, b in corners])


def _circle(centre: FloatArray, radius: float) -> FloatArray:
    angle = np.linspace(0.0, 2.0 * math.pi, _CIRCLE_POINTS)
    return np.column_stack([centre[0] + radius * np.cos(angle), centre[1] + radius * np.sin(angle)])


def _joined(pieces: list[FloatArray]) -> FloatArray:
    """Several polylines as one, separated by NaN rows (one trace for the page)."""
    gap = np.full((1, 2), np.nan)
    out: list[FloatArray] = []
    for piece in pieces:
        out.extend([piece, gap])
    return np.vstack(out[:-1])


def joints(d: SketchDimensions, phi: float) -> dict[str, FloatArray]:
    """O, E, A and B at the block angle ``phi`` [rad]: ground (x, z) [m]."""
    r = d.crank_radius
    a = kinematics.pin_a(phi, 0.0, 0.0, r)
    b = kinematics.pin_b(phi, 0.0, 0.0, r)
    return {
        "O": np.zeros(2),
        "E": np.array([r, 0.0]),
        "A": np.array([float(a.x), float(a.z)]),
        "B": np.array([float(b.x), float(b.z)]),
    }


def outlines(d: SketchDimensions, phi: float) -> dict[str, FloatArray]:
    """Every part of the drawing at the block angle ``phi`` [rad].

    Returns
    -------
    dict
        ``{part: (n, 2) array}`` of ground (x, z) [m] for each of :data:`PARTS`; several
        polylines of one part are separated by NaN rows; ``axis_tips`` holds the ends of
        the block axes u and w, ``joints`` O, E, A, B, in that order.
    """
    r = d.crank_radius
    u = np.array([math.cos(phi), math.sin(phi)])
    w = np.array([-math.sin(phi), math.cos(phi)])
    j = joints(d, phi)
    s = float(kinematics.stroke_coordinate(phi, 0.0, 0.0, r)[0])
    q = float(kinematics.groove_coordinate(phi, 0.0, 0.0, r)[0])
    g, half = d.groove_half_length, 0.5 * d.stone_width
    bore_half, outer = 0.5 * d.bore, 0.5 * d.bore + d.cylinder_wall
    foot = math.sqrt(max(d.plate_radius**2 - outer**2, 0.0))
    cylinders = []
    for side in (1.0, -1.0):
        cylinders.append(_box(side * u, w, foot, d.extent, -outer, outer))
        cylinders.append(_box(side * u, w, d.plate_radius, d.head_inner, -bore_half, bore_half))
    t_half, sl = 0.5 * d.piston_thickness, 0.5 * d.stone_length
    pistons = {
        f"piston{n}": _box(u, w, c - t_half, c + t_half, -bore_half, bore_half)
        for n, c in ((1, s + d.rod_half_length), (2, s - d.rod_half_length))
    }
    reach = d.plate_radius + 0.5 * d.bore
    return {
        "plate": _circle(j["O"], d.plate_radius),
        "grooves": _joined([_box(u, w, -g, g, -half, half), _box(w, -u, -g, g, -half, half)]),
        "cylinders": _joined(cylinders),
        "rod": np.array([(s - d.rod_half_length) * u, (s + d.rod_half_length) * u]),
        **pistons,
        "rod_stone": _box(u, w, s - sl, s + sl, -half, half),
        "aux_stone": _box(w, -u, q - sl, q + sl, -half, half),
        "crank_circle": _circle(j["E"], r),
        "crank": np.array([j["A"], j["E"], j["B"]]),
        "axes": _joined([np.array([j["O"], reach * u]), np.array([j["O"], reach * w])]),
        "axis_tips": np.array([reach * u, reach * w]),
        "joints": np.array([j["O"], j["E"], j["A"], j["B"]]),
    }
