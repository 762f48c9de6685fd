"""Writing an :class:`rotcyl.output.animation_plan.Animation` to a file: GIF, MP4 or HTML.

GIF through Pillow (frame times in whole centiseconds, so ``fps`` must be one of
:data:`~rotcyl.output.animation_plan.GIF_FRAME_RATES`), MP4 (H.264, yuv420p) through the ffmpeg
binary the ``imageio-ffmpeg`` package ships, HTML as one page
(:func:`rotcyl.output.animation_page.animation_html`). Every file carries :data:`MARK` (a GIF
comment, an MP4 ``comment`` tag, an HTML ``meta``), so ``overwrite`` replaces only a file
rotcyl wrote; the file is built as a temporary sibling and renamed into place.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from rotcyl.errors import ConfigError, OutputError
from rotcyl.extras import require
from rotcyl.output.animation import frames
from rotcyl.output.animation_page import MARK, animation_html
from rotcyl.output.animation_plan import FORMATS, GIF_FRAME_RATES
from rotcyl.progress import ProgressFn

if TYPE_CHECKING:  # pragma: no cover
    from rotcyl.output.animation_plan import Animation


#: Frames, evenly spaced, whose colours make a GIF's one palette [-].
PALETTE_FRAMES = 6


def gif_images(rgb: list[np.ndarray]) -> list[Any]:
    """The frames as palette images of one palette of 256 colours: Pillow's maximum
    coverage quantization of :data:`PALETTE_FRAMES` frames stacked, each frame then mapped
    to its nearest colours without dithering (a plot has few colours: about 0.3 levels of
    255 from the drawing on average; a palette per frame costs 50 ms a frame)."""
    from PIL import Image

    picks = np.unique(np.linspace(0, len(rgb) - 1, min(PALETTE_FRAMES, len(rgb))).round())
    sample = Image.fromarray(np.concatenate([rgb[int(k)] for k in picks], axis=0))
    palette = sample.quantize(256, method=Image.Quantize.MAXCOVERAGE)
    return [Image.fromarray(f).quantize(palette=palette, dither=Image.Dither.NONE) for f in rgb]


def _write_gif(anim: Animation, path: Path, dpi: int, progress: ProgressFn | None) -> None:
    images = gif_images(list(frames(anim, dpi, progress)))
    images[0].save(
        path,
        format="GIF",
        save_all=True,
        append_images=images[1:],
        duration=round(1000 / anim.fps),
        loop=0,
        comment=f"{MARK} animate".encode("ascii"),
    )


def _write_mp4(anim: Animation, path: Path, dpi: int, progress: ProgressFn | None) -> None:
    imageio_ffmpeg = require("video")  # the one-line hint without rotcyl[video]

    writer = None
    try:
        for image in frames(anim, dpi, progress):
            if writer is None:
                writer = imageio_ffmpeg.write_frames(
                    str(path),
                    (image.shape[1], image.shape[0]),
                    fps=anim.fps,
                    codec="libx264",
                    pix_fmt_out="yuv420p",
                    quality=8,
                    macro_block_size=2,
                    output_params=["-metadata", f"comment={MARK} animate", "-f", "mp4"],
                    ffmpeg_log_level="error",
                )
                writer.send(None)
            writer.send(np.ascontiguousarray(image))
    finally:
        if writer is not None:
            writer.close()


def _write_html(anim: Animation, path: Path, dpi: int, progress: ProgressFn | None) -> None:
    path.write_text(animation_html(anim, dpi, progress), encoding="utf-8")


_WRITERS: dict[str, Callable[[Animation, Path, int, ProgressFn | None], None]] = {
    "gif": _write_gif,
    "mp4": _write_mp4,
    "html": _write_html,
}


def _ours(path: Path) -> bool:
    """True when the file at ``path`` carries ``written by rotcyl animate`` (an animation
rotcyl wrote; a ``report.html`` of an output folder is not one)."""
    try:
        return f"{MARK} animate".encode("ascii") in path.read_bytes()
    except OSError:
        return False


def _check_gif_rate(fps: int) -> None:
    if fps not in GIF_FRAME_RATES:
        raise ConfigError(
            f"fps = {fps} is invalid for a GIF: allowed are "
            + ", ".join(str(r) for r in GIF_FRAME_RATES)
            + " (GIF frame times are whole centiseconds)"
        )


def check_target(
    path: str | os.PathLike[str], overwrite: bool, option: str = "path", fps: int | None = None
) -> Path:
    """Check an animation file's path before any work; returns it, absolute.

    Raises
    ------
    ConfigError
        A suffix other than .gif, .mp4, .html, or (given ``fps``) a frame rate a GIF
        cannot show.
    OutputError
        A link, a folder, a missing folder, or an existing file rotcyl did not write (or
        wrote, without ``overwrite``).
    """
    text = os.fspath(path)
    target = Path(os.path.abspath(Path(text).expanduser()))
    suffix = target.suffix.lower().lstrip(".")
    if suffix not in FORMATS:
        raise ConfigError(
            f"{option} {text!r} is invalid: allowed is a file name ending in "
            + ", ".join(f".{f}" for f in FORMATS)
        )
    if suffix == "gif" and fps is not None:
        _check_gif_rate(fps)
    if target.is_symlink():
        raise OutputError(f"{option} {text!r} is refused: it is a symbolic link")
    if not target.parent.is_dir():
        raise OutputError(f"{option} {text!r} is refused: its folder does not exist")
    if not os.access(target.parent, os.W_OK | os.X_OK):
        raise OutputError(f"{option} {text!r} is refused: its folder is not writable")
    if target.exists():
        if not target.is_file():
            raise OutputError(f"{option} {text!r} is refused: it exists and is not a file")
        if not _ours(target):
            raise OutputError(
                f"{option} {text!r} is refused: it exists and rotcyl did not write it"
            )
        if not overwrite:
            raise OutputError(
                f"{option} {text!r} is refused: it holds an earlier rotcyl animation: "
                "add --overwrite to replace it"
            )
    return target


def write_animation(
    anim: Animation,
    path: str | os.PathLike[str],
    overwrite: bool = False,
    dpi: int = 80,
    progress: ProgressFn | None = None,
) -> Path:
    """Write ``anim`` to ``path`` by its suffix (see the module docstring); returns it.

    The file is built as a temporary sibling and renamed into place; on any failure the
    temporary is removed and ``path`` is left as it was. ``progress`` is handed the
    fraction of the frames drawn [-] (:mod:`rotcyl.progress`).
    """
    target = check_target(path, overwrite)
    suffix = target.suffix.lower().lstrip(".")
    if suffix == "gif":
        _check_gif_rate(anim.fps)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{target.stem}.", suffix=f".tmp.{suffix}", dir=target.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        _WRITERS[suffix](anim, tmp, dpi, progress)
        mask = os.umask(0o022)
        os.umask(mask)
        os.chmod(tmp, 0o666 & ~mask)
        os.replace(tmp, target)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target
