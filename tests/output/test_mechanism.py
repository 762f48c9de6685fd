"""The mechanism sketch, read back from its Figure: drawn where the kinematics put things.

Oracle: the Tusi-couple loop closure written out by hand here (O = (0, 0), E = (r, 0),
A = E + r (cos 2φ, sin 2φ), B = E - r (cos 2φ, sin 2φ), r = stroke/4), independent of
both the figure module and :mod:`rotcyl.kinematics`; and :mod:`rotcyl.kinematics`
itself, which the figure uses. The drawn points are the same floating-point numbers as
the kinematics (the figure stores metres, no scaling), so the tolerance 1e-12 m is
round-off of the few operations of the hand formula (|A| <= 4e-2 m, 1e-16 relative).
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Polygon
from matplotlib.text import Text

from rotcyl import kinematics
from rotcyl.config.parameters import preset_config
from rotcyl.output.mechanism import plot_mechanism, sketch_dimensions

ANGLES = (math.radians(30.0), 2.0, -4.0)  # 30°, 114.6°, -229.2° (every quadrant of 2φ)
TOL = 1e-12  # [m]


def drawn_point(fig: Figure, gid: str) -> np.ndarray:
    """The (x, z) data [m] of the one marker with ``gid``."""
    found = fig.findobj(lambda a: isinstance(a, Line2D) and a.get_gid() == gid)
    assert len(found) == 1, gid
    line = found[0]
    return np.array([line.get_xdata()[0], line.get_ydata()[0]], dtype=float)


def texts(fig: Figure) -> set[str]:
    return {t.get_text() for t in fig.findobj(Text)}


@pytest.mark.parametrize("phi", ANGLES)
def test_joints_drawn_at_the_closed_form_kinematics(paper_config, phi: float) -> None:
    r = paper_config.geometry.stroke / 4.0
    fig = plot_mechanism(paper_config, phi)
    c, s = math.cos(2.0 * phi), math.sin(2.0 * phi)
    hand = {
        "O": (0.0, 0.0),
        "E": (r, 0.0),
        "A": (r + r * c, r * s),
        "B": (r - r * c, -r * s),
    }
    a = kinematics.pin_a(phi, 0.0, 0.0, r)
    b = kinematics.pin_b(phi, 0.0, 0.0, r)
    module = {"A": (float(a.x), float(a.z)), "B": (float(b.x), float(b.z))}
    for name, expected in hand.items():
        for prefix in ("", "detail:"):
            point = drawn_point(fig, f"{prefix}joint:{name}")
            np.testing.assert_allclose(point, expected, rtol=0.0, atol=TOL, err_msg=name)
            if name in module:
                np.testing.assert_allclose(point, module[name], rtol=0.0, atol=TOL)
    # the loop itself: A on u, B on w, |OE| = r, |AB| = 2r
    u = np.array([math.cos(phi), math.sin(phi)])
    pa, pb = drawn_point(fig, "joint:A"), drawn_point(fig, "joint:B")
    assert abs(pa @ np.array([-u[1], u[0]])) < TOL
    assert abs(pb @ u) < TOL
    assert abs(np.linalg.norm(pa - pb) - 2.0 * r) < TOL


@pytest.mark.parametrize("phi", ANGLES)
def test_labels_present(paper_config, phi: float) -> None:
    fig = plot_mechanism(paper_config, phi)
    assert {"O", "E", "A", "B", "u", "w", "φ", "x", "z"} <= texts(fig)
    # each joint label sits near its joint (within one crank radius)
    r = paper_config.geometry.stroke / 4.0
    for name in "OEAB":
        label = fig.findobj(lambda t, n=name: isinstance(t, Text) and t.get_gid() == f"label:{n}")
        assert len(label) == 1
        spot = np.array(label[0].get_position())
        assert np.linalg.norm(spot - drawn_point(fig, f"joint:{name}")) < r


def polygon(fig: Figure, gid: str) -> np.ndarray:
    found = fig.findobj(lambda a: isinstance(a, Polygon) and a.get_gid() == gid)
    assert len(found) == 1, gid
    return np.asarray(found[0].get_xy(), dtype=float)[:4]


@pytest.mark.parametrize("name", ["paper", "shop-air"])
def test_drawn_to_scale(name: str) -> None:
    """The pistons are a bore wide and move with s = 2r cos φ; the stones sit on A and B."""
    config = preset_config(name)
    phi = 0.7
    fig = plot_mechanism(config, phi)
    d = sketch_dimensions(config)
    r = config.geometry.stroke / 4.0
    u = np.array([math.cos(phi), math.sin(phi)])
    w = np.array([-math.sin(phi), math.cos(phi)])
    s = 2.0 * r * math.cos(phi)
    for number, sign in ((1, 1.0), (2, -1.0)):
        corners = polygon(fig, f"body:piston{number}")
        across = corners @ w
        assert across.max() - across.min() == pytest.approx(config.geometry.bore, abs=TOL)
        assert corners.mean(axis=0) @ u == pytest.approx(s + sign * d.rod_half_length, abs=TOL)
    np.testing.assert_allclose(
        polygon(fig, "body:rod_stone").mean(axis=0), drawn_point(fig, "joint:A"), atol=TOL
    )
    np.testing.assert_allclose(
        polygon(fig, "body:aux_stone").mean(axis=0), drawn_point(fig, "joint:B"), atol=TOL
    )
    # the piston stays clear of the plate at bottom dead centre, and of its head at TDC
    assert d.rod_half_length - 2.0 * r - 0.5 * d.piston_thickness > d.plate_radius
    assert d.head_inner - (2.0 * r + d.rod_half_length + 0.5 * d.piston_thickness) == (
        pytest.approx(d.clearance)
    )
    if config.pneumatics is not None:
        area = math.pi * config.geometry.bore**2 / 4.0
        assert d.clearance == pytest.approx(config.pneumatics.dead_volume / area)
    for axes in fig.axes:
        assert axes.get_aspect() == 1.0


def test_single_panel_and_bad_angle(paper_config) -> None:
    fig = plot_mechanism(paper_config, 0.0, detail=False)
    assert len(fig.axes) == 1
    np.testing.assert_allclose(drawn_point(fig, "joint:A"), (2.0 * 0.075 / 4.0, 0.0), atol=TOL)
    with pytest.raises(ValueError, match="phi"):
        plot_mechanism(paper_config, float("nan"))


def test_chambers_shaded_between_piston_and_head() -> None:
    """With pressures, chamber i spans from piston i's outer face to its head, bore wide,
    and the darker the higher its pressure (oracle: s = 2r cos φ and the sketch sizes)."""
    import rotcyl

    config = preset_config("shop-air")
    phi = 0.9
    low, high = 1.5e5, 5.5e5
    fig = rotcyl.plot_mechanism(config, phi, detail=False, pressures=(high, low))
    d = sketch_dimensions(config)
    r = config.geometry.stroke / 4.0
    u = np.array([math.cos(phi), math.sin(phi)])
    w = np.array([-math.sin(phi), math.cos(phi)])
    s = 2.0 * r * math.cos(phi)
    face = d.rod_half_length + 0.5 * d.piston_thickness
    shades = {}
    for number, side in ((1, 1.0), (2, -1.0)):
        corners = polygon(fig, f"body:chamber{number}")
        along = corners @ (side * u)
        assert along.min() == pytest.approx(side * s + face, abs=TOL)
        assert along.max() == pytest.approx(d.head_inner, abs=TOL)
        across = corners @ w
        assert across.max() - across.min() == pytest.approx(config.geometry.bore, abs=TOL)
        patch = fig.findobj(lambda a, n=number: a.get_gid() == f"body:chamber{n}")[0]
        shades[number] = sum(patch.get_facecolor()[:3])
    assert shades[1] < shades[2]  # chamber 1 at the higher pressure is darker
    assert {"p1 = 5.5 bar", "p2 = 1.5 bar"} <= texts(fig)
    # the API name draws the same joints as the module function
    np.testing.assert_array_equal(
        drawn_point(fig, "joint:B"), drawn_point(plot_mechanism(config, phi), "joint:B")
    )
    with pytest.raises(ValueError, match="pressures"):
        rotcyl.plot_mechanism(config, phi, pressures=(float("nan"), 1e5))
