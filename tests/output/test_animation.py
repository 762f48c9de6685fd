"""Animations of a run and of the mode shapes: frames, timing, files, the command line.

Oracles:
- frame times: the stated rule t_k = t0 + k speed / fps written out here, and the frame
  count floor((t1 - t0) fps / speed) + 1 by hand for chosen numbers;
- the shown state: linear interpolation between the two neighbouring output samples,
  written out here (not np.interp);
- the first frame: an independent rendering of ``rotcyl.plot_mechanism`` at phi(0)
  (savefig to PNG, decoded by Pillow) must equal the frame's left part. HTML frames are
  PNG (lossless): equal to the pixel. GIF frames are palette images (at most 256
  colours): the mean difference stays below 2 levels of 255 while the drawing at
  phi(0) + 0.5 rad differs by far more (checked too, so the comparison can fail). MP4 is
  H.264 yuv420p (lossy, half-resolution colour): mean difference below 6 levels, again
  against a wrong angle's far larger one;
- the files read back with their own readers: Pillow (GIF frame count and durations),
  imageio-ffmpeg's ffmpeg (MP4 frame count, fps, duration).
"""

from __future__ import annotations

import base64
import io
import json
import math
import re

import numpy as np
import pytest
from matplotlib.lines import Line2D
from PIL import Image

import rotcyl
from helpers import run as run_cli
from rotcyl.errors import ConfigError, OutputError
from rotcyl.output.animation import RunPanel
from rotcyl.output.animation_plan import modes_document_animation, run_animation

DPI = 40  # small frames keep the tests fast; the drawing is the same at any dpi


@pytest.fixture(scope="module")
def paper_run() -> rotcyl.Run:
    return rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.2"]))


@pytest.fixture(scope="module")
def air_run() -> rotcyl.Run:
    return rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.12"]))


def mechanism_pixels(config, phi: float, pressures=None) -> np.ndarray:
    """plot_mechanism rendered the public way: savefig to PNG, decoded by Pillow."""
    fig = rotcyl.plot_mechanism(config, phi, detail=False, pressures=pressures)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    return np.asarray(Image.open(buf).convert("RGB")).astype(int)


def left(frame: np.ndarray, like: np.ndarray) -> np.ndarray:
    return frame[: like.shape[0], : like.shape[1]].astype(int)


def test_frame_times_follow_the_real_time_factor(paper_run) -> None:
    anim = run_animation(paper_run.result, speed=0.25, fps=20)
    # 0.2 s of run at 0.25 real time and 20 fps: floor(0.2 * 20 / 0.25) + 1 = 17 frames
    assert anim.frame_count == 17
    assert anim.duration == pytest.approx(17 / 20)
    k = np.arange(17)
    np.testing.assert_allclose(anim.frame_times, 0.0 + k * 0.25 / 20, rtol=0, atol=1e-15)
    windowed = run_animation(paper_run.result, speed=0.1, fps=10, start=0.05, end=0.15)
    assert windowed.frame_count == 11  # floor(0.1 * 10 / 0.1) + 1
    assert windowed.frame_times[0] == 0.05 and windowed.frame_times[-1] == pytest.approx(0.15)
    assert windowed.series["t"][0] >= 0.05 - 1e-12 and windowed.series["t"][-1] <= 0.15 + 1e-12


def test_frames_interpolate_the_samples(air_run) -> None:
    result = air_run.result
    anim = run_animation(result, speed=0.0137, fps=25)  # frame times between samples
    t = result.t
    for k in (0, 3, anim.frame_count // 2, anim.frame_count - 1):
        tk = anim.frame_times[k]
        i = min(int(np.searchsorted(t, tk, side="right")) - 1, len(t) - 2)
        w = (tk - t[i]) / (t[i + 1] - t[i])
        for name in ("phi_block", "omega_block", "p1", "p2", "V1", "V2"):
            y = result[name]
            hand = (1.0 - w) * y[i] + w * y[i + 1]
            assert anim.frames[name][k] == pytest.approx(hand, rel=1e-12, abs=1e-12 * abs(y).max())
    assert anim.frames["phi_block"][0] == result["phi_block"][0]  # a sample exactly
    # the markers of the side panel sit on the frame's state
    panel = RunPanel(anim)
    panel.at(5, DPI)
    dots = {a.get_gid(): a for a in panel.fig.findobj(Line2D) if a.get_gid()}
    assert dots["marker:omega_block"].get_xdata()[0] == anim.frame_times[5]
    assert dots["marker:omega_block"].get_ydata()[0] == anim.frames["omega_block"][5]
    assert dots["marker:pv1"].get_xdata()[0] == pytest.approx(1e6 * anim.frames["V1"][5])
    assert dots["marker:pv2"].get_ydata()[0] == pytest.approx(anim.frames["p2"][5] / 1e5)


def test_bad_options_are_refused(paper_run) -> None:
    for kwargs, word in (
        ({"speed": 0.0}, "speed"),
        ({"speed": math.nan}, "speed"),
        ({"fps": 0}, "fps"),
        ({"fps": 2.5}, "fps"),
        ({"start": 0.15, "end": 0.1}, "start"),
        ({"end": 5.0}, "start"),
        ({"speed": 1e-4}, "max_frames"),
    ):
        with pytest.raises(ConfigError, match=word):
            run_animation(paper_run.result, **kwargs)


def test_gif_frames_duration_and_first_frame(paper_run, tmp_path) -> None:
    anim = rotcyl.animate(paper_run, speed=0.5, fps=10)
    path = anim.save(tmp_path / "run.gif", dpi=DPI)
    with Image.open(path) as gif:
        assert gif.n_frames == anim.frame_count == 5
        durations = []
        for k in range(gif.n_frames):
            gif.seek(k)
            durations.append(gif.info["duration"])
            if k == 0:
                first = np.asarray(gif.convert("RGB"))
        assert durations == [100] * 5  # [ms]: 1 / fps
        assert sum(durations) / 1000.0 == pytest.approx(anim.duration)
        assert b"written by rotcyl" in gif.info["comment"]
    phi0 = float(paper_run["phi_block"][0])
    right = mechanism_pixels(paper_run.config, phi0)
    wrong = mechanism_pixels(paper_run.config, phi0 + 0.5)
    assert np.abs(left(first, right) - right).mean() < 2.0
    assert np.abs(left(first, wrong) - wrong).mean() > 4.0
    # an existing animation is replaced only with overwrite, anything else never
    with pytest.raises(OutputError, match="overwrite"):
        anim.save(path, dpi=DPI)
    (tmp_path / "mine.gif").write_bytes(b"GIF89a not rotcyl's")
    with pytest.raises(OutputError, match="did not write"):
        anim.save(tmp_path / "mine.gif", overwrite=True, dpi=DPI)
    assert (tmp_path / "mine.gif").read_bytes() == b"GIF89a not rotcyl's"
    with pytest.raises(ConfigError, match="GIF"):
        rotcyl.animate(paper_run, speed=0.5, fps=30).save(tmp_path / "b.gif", dpi=DPI)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine.gif", "run.gif"]


@pytest.mark.slow
def test_html_is_self_contained_and_its_first_frame_is_the_mechanism(air_run, tmp_path) -> None:
    anim = rotcyl.animate(air_run, speed=0.5, fps=25)
    path = anim.save(tmp_path / "run.html", dpi=DPI)
    text = path.read_text(encoding="utf-8")
    assert not re.search(r"https?://", text)
    assert not re.search(r"<(link|iframe|object)\b|<script[^>]+src=", text)
    frames = json.loads(re.search(r"data-frames='([^']*)'", text).group(1))
    assert len(frames) == anim.frame_count == math.floor(0.12 * 25 / 0.5) + 1
    first = np.asarray(Image.open(io.BytesIO(base64.b64decode(frames[0]))).convert("RGB"))
    pressures = (float(air_run["p1"][0]), float(air_run["p2"][0]))
    phi0 = float(air_run["phi_block"][0])
    expected = mechanism_pixels(air_run.config, phi0, pressures)
    np.testing.assert_array_equal(left(first, expected), expected)  # PNG: lossless
    # the notebook view carries the same frames
    assert anim._repr_html_().count("data:image/png;base64,") >= 1


@pytest.mark.slow
def test_mp4_frames_and_duration(paper_run, tmp_path) -> None:
    imageio_ffmpeg = pytest.importorskip("imageio_ffmpeg")
    anim = rotcyl.animate(paper_run, speed=0.4, fps=20)  # floor(0.2 * 20 / 0.4) + 1 = 11
    path = anim.save(tmp_path / "run.mp4", dpi=DPI)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = next(reader)
    frames = [
        np.frombuffer(f, dtype=np.uint8).reshape(meta["size"][1], meta["size"][0], 3)
        for f in reader
    ]
    assert len(frames) == anim.frame_count == 11
    assert meta["fps"] == 20.0
    assert meta["duration"] == pytest.approx(anim.duration, abs=0.5 / 20)
    phi0 = float(paper_run["phi_block"][0])
    right = mechanism_pixels(paper_run.config, phi0)
    wrong = mechanism_pixels(paper_run.config, phi0 + 0.5)
    assert np.abs(left(frames[0], right) - right).mean() < 6.0
    assert (
        np.abs(left(frames[0], wrong) - wrong).mean()
        > 2.0 * np.abs(left(frames[0], right) - right).mean()
    )


@pytest.mark.slow
def test_mode_shapes_oscillate(tmp_path) -> None:
    doc = {
        "speed_rad_s": 20.0,
        "modes": [
            {
                "mode": 1,
                "spring": "rod",
                "frequency_hz": 50.0,
                "shape": {"phi_block": 0.2, "piston_x": -1.0},
            },
            {
                "mode": 2,
                "spring": "output1_shaft",
                "frequency_hz": 120.0,
                "shape": {"phi_block": 1.0, "piston_x": 0.1},
            },
        ],
    }
    from rotcyl.output.animation import ModesPanel

    anim = modes_document_animation(rotcyl.preset("steel"), doc, fps=10, frames_per_period=8)
    assert anim.frame_count == 8 and anim.duration == pytest.approx(0.8)
    panel = ModesPanel(anim)
    for k in (0, 2, 3, 4):
        panel.at(k, DPI)
        for number, mode in ((1, doc["modes"][0]), (2, doc["modes"][1])):
            bars = panel.fig.findobj(lambda a, n=number: a.get_gid() == f"mode:{n}")
            heights = [r.get_height() for r in bars]
            hand = [v * math.cos(2.0 * math.pi * k / 8) for v in mode["shape"].values()]
            np.testing.assert_allclose(heights, hand, atol=1e-15)
    assert "mode 1 50 Hz slowed 40x" in anim.message  # 50 Hz shown at one period per 0.8 s
    path = anim.save(tmp_path / "modes.gif", dpi=DPI)
    with Image.open(path) as gif:
        assert gif.n_frames == 8


@pytest.mark.slow
def test_command_line_from_a_run_folder(capsys, tmp_path) -> None:
    folder = tmp_path / "run"
    code, _, err = run_cli(
        capsys,
        "simulate",
        "paper",
        "--set",
        "simulation.t_end=0.1",
        "--out",
        str(folder),
        "--no-progress",
    )
    assert code == 0, err
    assert (folder / "figures" / "mechanism.png").is_file()
    out = tmp_path / "run.gif"
    code, line, err = run_cli(
        capsys,
        "animate",
        str(folder),
        "--out",
        str(out),
        "--speed",
        "0.5",
        "--fps",
        "10",
        "--dpi",
        str(DPI),
    )
    assert code == 0, err
    assert line.strip() == (
        f"animation of t = 0 to 0.1 s: 3 frames at 10 fps (0.3 s), real-time factor 0.5; "
        f"written to {out}"
    )
    with Image.open(out) as gif:
        assert gif.n_frames == 3
    code, _, err = run_cli(capsys, "animate", str(folder), "--out", str(out))
    assert code == 2 and "--overwrite" in err and "Traceback" not in err
    code, _, err = run_cli(capsys, "animate", str(folder), "--out", str(tmp_path / "a.avi"))
    assert code == 2 and ".gif, .mp4, .html" in err
    code, _, err = run_cli(
        capsys, "animate", str(folder), "--out", str(tmp_path / "b.gif"), "--fps", "30"
    )
    assert code == 2 and err.startswith("rotcyl: error: --fps 30 is invalid for a GIF")
    code, _, err = run_cli(capsys, "animate", str(tmp_path), "--out", str(tmp_path / "c.gif"))
    assert code == 2 and "not a rotcyl output" in err
    assert not (tmp_path / "b.gif").exists() and not (tmp_path / "c.gif").exists()


@pytest.mark.slow
def test_command_line_mode_shapes(capsys, tmp_path) -> None:
    out = tmp_path / "modes.gif"
    code, line, err = run_cli(
        capsys,
        "animate",
        "steel",
        "--modes",
        "--fps",
        "10",
        "--frames-per-period",
        "4",
        "--dpi",
        str(DPI),
        "--out",
        str(out),
    )
    assert code == 0, err
    study = rotcyl.modes(rotcyl.preset("steel"), speeds=[0.0, 20.0])
    first = study.analysis.modes[0]
    # one period in 4 frames at 10 fps = 0.4 s: a mode of f Hz is shown 0.4 f times slower
    assert f"mode 1 {first.frequency_hz:.4g} Hz slowed {first.frequency_hz * 0.4:.3g}x" in line
    with Image.open(out) as gif:
        assert gif.n_frames == 4
    # the same from the folder of `rotcyl modes` (its modes.json)
    folder = tmp_path / "modes"
    code, _, err = run_cli(
        capsys, "modes", "steel", "--speeds", "0:20:2", "--out", str(folder), "--no-progress"
    )
    assert code == 0, err
    code, again, err = run_cli(
        capsys,
        "animate",
        str(folder),
        "--fps",
        "10",
        "--frames-per-period",
        "4",
        "--dpi",
        str(DPI),
        "--out",
        str(tmp_path / "again.gif"),
    )
    assert code == 0, err
    assert again.replace("again.gif", "modes.gif") == line


@pytest.mark.slow
def test_command_line_from_a_config(capsys, tmp_path) -> None:
    out = tmp_path / "paper.html"
    code, line, err = run_cli(
        capsys,
        "animate",
        "paper",
        "--set",
        "simulation.t_end=0.1",
        "--speed",
        "0.25",
        "--fps",
        "20",
        "--dpi",
        str(DPI),
        "--out",
        str(out),
    )
    assert code == 0, err
    # floor(0.1 * 20 / 0.25) + 1 = 9 frames, 9 / 20 = 0.45 s
    assert line.startswith("animation of t = 0 to 0.1 s: 9 frames at 20 fps (0.45 s)")
    frames = json.loads(re.search(r"data-frames='([^']*)'", out.read_text()).group(1))
    assert len(frames) == 9
    code, _, err = run_cli(
        capsys, "animate", str(tmp_path), "--set", "a.b=1", "--out", str(tmp_path / "x.gif")
    )
    assert code == 2 and "--set is invalid with a folder" in err


@pytest.mark.slow
def test_every_frame_equals_a_full_draw_of_its_state(air_run) -> None:
    """Frames after the first redraw only what moves over a kept background (blitting):
    the mechanism equals plot_mechanism drawn afresh at the frame's angle and pressures,
    the side panel a full draw of the same panel at that frame, to the pixel."""
    from rotcyl.output.animation import (
        MechanismPanel,
        RunPanel,
        _drawn_angle,
        _pressures,
        frames,
        render,
    )

    anim = run_animation(air_run.result, speed=0.2, fps=25)
    drawn = list(frames(anim, DPI))
    reference = RunPanel(anim)
    reference.at(0, DPI)  # its layout, as the animation's
    for k in (1, anim.frame_count // 2, anim.frame_count - 1):
        fig = rotcyl.plot_mechanism(air_run.config, _drawn_angle(anim, k), detail=False,
                                    pressures=_pressures(anim, k))
        mechanism = render(fig, DPI)
        reference.blit = None  # a full draw of frame k
        side = reference.at(k, DPI)
        np.testing.assert_array_equal(left(drawn[k], mechanism), mechanism)
        np.testing.assert_array_equal(drawn[k][: side.shape[0], mechanism.shape[1]:][
            :, : side.shape[1]], side)
    assert not np.array_equal(drawn[1], drawn[-1])  # it moves
    panel = MechanismPanel(anim)
    assert np.array_equal(panel.at(0, DPI), left(drawn[0], mechanism))


@pytest.mark.slow
def test_frames_report_their_progress(paper_run) -> None:
    from rotcyl.output.animation import frames

    anim = run_animation(paper_run.result, speed=0.5, fps=10)
    seen: list[float] = []
    assert len(list(frames(anim, DPI, seen.append))) == anim.frame_count
    assert seen == [pytest.approx((k + 1) / anim.frame_count) for k in range(anim.frame_count)]
