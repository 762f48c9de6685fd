"""pv-compare: the indicator reader (tolerant in form, strict in meaning), the loop work,
and a record made of the simulated loop itself, through the API and the command line."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

import rotcyl
from helpers import run
from rotcyl.coupled.cycle import steady_cycle
from rotcyl.errors import ConfigError
from rotcyl.studies.pv_compare.indicator_file import read_indicator
from rotcyl.studies.pv_compare.study import loop_work

P_A = 101325.0
ANGLES = np.arange(0.0, 360.0, 10.0)
BAR = 1.0 + 4.0 * np.cos(np.radians(ANGLES)) ** 2


def write(tmp_path, text: str, name: str = "m.csv"):
    path = tmp_path / name
    path.write_text(text)
    return path


def table(header: str, first, second, sep: str = ",", units: str | None = None) -> str:
    rows = [header] + ([units] if units else [])
    rows += [f"{a}{sep}{b}" for a, b in zip(first, second, strict=True)]
    return "\n".join(rows) + "\n"


@pytest.mark.parametrize(
    ("header", "units", "sep", "angle_scale", "p_scale", "p_offset"),
    [
        ("angle [deg],pressure [bar]", None, ",", 1.0, 1.0, 0.0),
        ("Angle (rad);P (kPa)", None, ";", math.pi / 180.0, 100.0, 0.0),
        ("phi/deg\tp/MPa", None, "\t", 1.0, 0.1, 0.0),
        ("theta_rad pressure_Pa", None, " ", math.pi / 180.0, 1e5, 0.0),
        ("crank angle,pressure", "[deg],[bar(g)]", ",", 1.0, 1.0, -P_A / 1e5),
        ("ca,p", "deg,barg", ",", 1.0, 1.0, -P_A / 1e5),
        ("crank angle [°CA],p [bar abs]", None, ",", 1.0, 1.0, 0.0),
        ("theta [degrees],p [bara]", None, ",", 1.0, 1.0, 0.0),
        ("phi (rad)\tp (psia)", None, "\t", math.pi / 180.0, 1e5 / 6894.757293168, 0.0),
    ],
)
def test_reader_takes_every_stated_form(
    tmp_path, header, units, sep, angle_scale, p_scale, p_offset
):
    text = "# a comment line\n\n" + table(
        header, ANGLES * angle_scale, (BAR + p_offset) * p_scale, sep, units
    )
    rec = read_indicator(write(tmp_path, text), P_A)
    assert rec.volume is None and rec.rows == ANGLES.size
    np.testing.assert_allclose(rec.angle, np.radians(ANGLES), rtol=1e-12)
    np.testing.assert_allclose(rec.pressure, BAR * 1e5, rtol=1e-12)


def test_reader_decimal_comma_with_semicolons(tmp_path):
    rows = ["angle [deg];pressure [bar]"] + [
        f"{a:.1f};{p:.6f}".replace(".", ",") for a, p in zip(ANGLES, BAR, strict=True)
    ]
    rec = read_indicator(write(tmp_path, "\n".join(rows)), P_A)
    np.testing.assert_allclose(rec.angle, np.radians(ANGLES), rtol=1e-12)
    np.testing.assert_allclose(rec.pressure, BAR * 1e5, rtol=1e-6)


@pytest.mark.parametrize(
    ("unit", "factor"), [("m^3", 1.0), ("cm^3", 1e-6), ("l", 1e-3), ("mm3", 1e-9)]
)
def test_reader_volume_units(tmp_path, unit, factor):
    v = np.linspace(1.0, 2.0, 10)
    rec = read_indicator(
        write(tmp_path, table(f"volume [{unit}],p [psi]", v, np.full(10, 100.0))), P_A
    )
    np.testing.assert_allclose(rec.volume, v * factor, rtol=1e-12)
    np.testing.assert_allclose(rec.pressure, 100.0 * 6894.757293168, rtol=1e-12)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("", "is empty"),
        ("1,2\n3,4\n", "no header row"),
        (table("angle,pressure [bar]", ANGLES, BAR), "states no unit"),
        (table("angle [grad],pressure [bar]", ANGLES, BAR), "'grad'"),
        (table("angle [deg],pressure [atm]", ANGLES, BAR), "'atm'"),
        (table("angle [deg],temperature [K]", ANGLES, BAR), "no pressure column"),
        (table("time [s],pressure [bar]", ANGLES, BAR), "no angle or volume column"),
        (table("angle [deg],pressure [bar]", ANGLES[:5], BAR[:5]), "at least 8"),
        (
            table("angle [deg],pressure [bar]", ANGLES, BAR).replace("\n10.0,", "\n10.0,x"),
            "not a finite",
        ),
        (
            table("angle [deg],pressure [bar]", ANGLES, BAR).replace("\n10.0,", "\n10.0,nan,"),
            "cells",
        ),
        (table("angle [deg],pressure [bar]", ANGLES, -BAR), "<= 0"),
        (table("volume [cm^3],pressure [bar]", -ANGLES - 1, BAR), "volume is <= 0"),
    ],
)
def test_bad_files_refused_with_one_line(tmp_path, text, needle):
    with pytest.raises(ConfigError) as err:
        read_indicator(write(tmp_path, text), P_A)
    assert "\n" not in str(err.value) and needle in str(err.value)
    assert "m.csv" in str(err.value)


def test_missing_file_refused(tmp_path):
    with pytest.raises(ConfigError, match="cannot be read"):
        read_indicator(tmp_path / "absent.csv", P_A)


def test_loop_work_against_closed_forms():
    # a rectangle in the p-V plane, clockwise (expansion at high pressure): exact
    v = np.array([1.0, 3.0, 3.0, 1.0])
    p = np.array([5.0, 5.0, 2.0, 2.0])
    assert loop_work(v, p) == pytest.approx((5.0 - 2.0) * (3.0 - 1.0), rel=1e-15)
    # an ellipse p = p0 + a cos t, V = V0 + b sin t: ∮ p dV = π a b, trapezoids O(h²)
    errors = []
    for n in (64, 128):
        t = np.linspace(0.0, 2.0 * math.pi, n, endpoint=False)
        w = loop_work(2.0 + 0.5 * np.sin(t), 3.0 + 2.0 * np.cos(t))
        errors.append(abs(w - math.pi * 2.0 * 0.5) / (math.pi * 1.0))
    assert errors[1] < 1e-3 and 3.5 < errors[0] / errors[1] < 4.5


@pytest.fixture(scope="module")
def own_loop(tmp_path_factory):
    """The simulated steady loop of chamber 2 at 150 rad/s written as a 'measured' record."""
    cfg = rotcyl.preset("shop-air")
    sc = steady_cycle(cfg, 150.0, samples_per_cycle=720)
    r = sc.result
    theta = np.mod(r["phi_block"][:-1] - math.pi, 2.0 * math.pi)
    folder = tmp_path_factory.mktemp("pv")
    text = table("theta [rad],p [kPa]", theta, r["p2"][:-1] / 1e3)
    path = folder / "own.csv"
    path.write_text(text)
    return cfg, sc, path


def test_own_loop_compares_to_itself(own_loop):
    cfg, sc, path = own_loop
    cmp = rotcyl.pv_compare(cfg, path, speed=150.0, chamber=2)
    # two independent integrals of the same loop: the solver's ∫ p dV and trapezoids on
    # 720 samples of V(θ) from the geometry (valve ramps of 10 deg: ~1e-4)
    assert cmp.work_measured == pytest.approx(sc.metrics.indicated_work2, rel=2e-4)
    assert cmp.work_simulated == pytest.approx(sc.metrics.indicated_work2, rel=1e-12)
    m = cmp.metrics
    assert m["pressure_rms_error"] < 1e-6 * 6e5  # the same samples, interpolated in place
    assert abs(m["work_error_relative"]) < 2e-4
    doc = cmp.summary
    assert doc["indicated_work_measured"] == cmp.work_measured and doc["chamber"] == 2
    assert list(cmp.to_pandas().columns) == [
        "angle_rad",
        "volume_m3",
        "p_measured_pa",
        "p_simulated_pa",
    ]


def test_cli_writes_the_comparison(tmp_path, capsys, own_loop):
    _, _, path = own_loop
    out = tmp_path / "out"
    code, stdout, _ = run(
        capsys,
        "pv-compare",
        "shop-air",
        "--measured",
        str(path),
        "--speed",
        "150",
        "--chamber",
        "2",
        "--out",
        str(out),
    )
    assert code == 0 and stdout.startswith("pv-compare, chamber 2")
    for name in ("pv_measured.csv", "pv_simulated.csv", "summary.json", "figures/pv_compare.png"):
        assert (out / name).is_file()
    doc = json.loads((out / "summary.json").read_text())
    assert abs(doc["work_error_relative"]) < 2e-4
    header = (out / "pv_measured.csv").read_text().splitlines()[0].split(",")
    from rotcyl.columns import csv_columns_document

    assert all(
        v["meaning"] != "?" for v in csv_columns_document("pv_measured.csv", header).values()
    )


def test_cli_refuses_a_bad_file_with_one_line(tmp_path, capsys):
    bad = write(tmp_path, table("angle,pressure [bar]", ANGLES, BAR))
    code, stdout, stderr = run(
        capsys, "pv-compare", "shop-air", "--measured", str(bad), "--out", str(tmp_path / "o")
    )
    assert code == 2 and "states no unit" in stderr and "Traceback" not in stderr
    assert len(stderr.strip().splitlines()) == 1 and not (tmp_path / "o").exists()
