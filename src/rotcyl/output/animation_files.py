"""Writing an :class:`rotcyl.output.animation_plan.Animation` to a file: GIF, MP4 or HTML.

GIF through Pillow (frame times in whole centiseconds, so ``fps`` must be one of
:data:`~rotcyl.output.animation_plan.GIF_FRAME_RATES`), MP4 (H.264, yuv420p) through the ffmpeg
binary the ``imageio-ffmpeg`` package ships, HTML as one page
(:func:`rotcyl.output.animation_page.animation_html`). Every file carries :data:`MARK` (a GIF
comment, an MP4 ``comment`` tag, an HTML ``meta`` at the page's very start), so
``overwrite`` replaces only a file rotcyl wrote, recognised by that mark at its place in
the format (read from a bounded part of the file, never the whole); the file is built as a
temporary sibling and renamed into place.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import TYPE_CHECKING, Any, BinaryIO

import numpy as np

from rotcyl.errors import ConfigError, OutputError
from rotcyl.extras import require
from rotcyl.output.animation_plan import FORMATS, GIF_FRAME_RATES, HTML_HEAD, MARK
from rotcyl.output.folder import replace_hint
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
    from rotcyl.output.animation import frames  # Matplotlib, once a file is written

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

    from rotcyl.output.animation import frames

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
    from rotcyl.output.animation_page import animation_html

    path.write_text(animation_html(anim, dpi, progress), encoding="utf-8")


_WRITERS: dict[str, Callable[[Animation, Path, int, ProgressFn | None], None]] = {
    "gif": _write_gif,
    "mp4": _write_mp4,
    "html": _write_html,
}


#: The exact first bytes of an HTML animation rotcyl writes (its generator mark).
HTML_PREFIX = HTML_HEAD.encode("ascii")
#: The mark of a GIF's comment and an MP4's ``comment`` tag.
MARK_BYTES = f"{MARK} animate".encode("ascii")
#: Bytes of a GIF read for its comment, before its first frame [bytes].
GIF_HEAD = 1 << 16
#: Largest MP4 ``moov`` box read for its comment tag [bytes] (100 000 frames need ~2 MB).
MP4_MOOV = 64 << 20


def _gif_ours(fh: BinaryIO) -> bool:
    """The GIF's comment extension before its first frame is :data:`MARK_BYTES`."""
    head = fh.read(GIF_HEAD)
    if head[:6] not in (b"GIF87a", b"GIF89a") or len(head) < 13:
        return False
    at = 13 + (3 * 2 ** ((head[10] & 7) + 1) if head[10] & 0x80 else 0)
    while at + 2 <= len(head) and head[at] == 0x21:  # extensions, up to the first image
        label, at = head[at + 1], at + 2
        data = bytearray()
        while at < len(head) and head[at]:
            data += head[at + 1 : at + 1 + head[at]]
            at += 1 + head[at]
        at += 1
        if label == 0xFE and bytes(data) == MARK_BYTES:
            return True
    return False


def _boxes(data: bytes, start: int, end: int) -> Iterator[tuple[bytes, int, int]]:
    """The ISO base-media boxes in ``data[start:end]``: ``(type, payload start, end)``."""
    at = start
    while at + 8 <= end:
        size, kind = int.from_bytes(data[at : at + 4], "big"), data[at + 4 : at + 8]
        head = 8
        if size == 1 and at + 16 <= end:
            size, head = int.from_bytes(data[at + 8 : at + 16], "big"), 16
        elif size == 0:
            size = end - at
        if size < head or at + size > end:
            return
        yield kind, at + head, at + size
        at += size


def _mp4_ours(fh: BinaryIO) -> bool:
    """The MP4's ``moov/udta/meta/ilst/©cmt`` tag is :data:`MARK_BYTES` (the top-level
    boxes are walked by their sizes, so a large ``mdat`` is skipped, never read)."""
    fh.seek(0, os.SEEK_END)
    total = fh.tell()
    at = 0
    while at + 8 <= total:
        fh.seek(at)
        head = fh.read(16)
        size, kind = int.from_bytes(head[:4], "big"), head[4:8]
        if size == 1 and len(head) == 16:
            size = int.from_bytes(head[8:16], "big")
        elif size == 0:
            size = total - at
        if size < 8:
            return False
        if kind == b"moov":
            if size > MP4_MOOV:
                return False
            fh.seek(at)
            moov = fh.read(size)
            return _tag_is_mark(moov)
        at += size
    return False


def _tag_is_mark(moov: bytes) -> bool:
    path = (b"moov", b"udta", b"meta", b"ilst", b"\xa9cmt", b"data")
    ranges = [(0, len(moov))]
    for depth, name in enumerate(path):
        found = []
        for start, end in ranges:
            for kind, lo, hi in _boxes(moov, start, end):
                if kind == name:
                    # a meta box is a full box (4 bytes of version and flags), a data box's
                    # value follows its type and locale (8 bytes)
                    found.append((lo + (4 if name == b"meta" else 0), hi))
        ranges = found
        if not ranges:
            return False
        if depth == len(path) - 1:
            return any(moov[lo + 8 : hi] == MARK_BYTES for lo, hi in ranges)
    return False  # pragma: no cover - the loop returns


def _ours(path: Path) -> bool:
    """True when the file at ``path`` is an animation rotcyl wrote: its structured mark at
    its place in the file's format (an HTML page's exact first bytes, a GIF's comment, an
    MP4's comment tag), read from a bounded part of it. A file that merely quotes the
    mark (a user's notes, a ``report.html`` of an output folder) is not one."""
    suffix = path.suffix.lower().lstrip(".")
    try:
        with open(path, "rb") as fh:
            if suffix == "html":
                return fh.read(len(HTML_PREFIX)) == HTML_PREFIX
            if suffix == "gif":
                return _gif_ours(fh)
            if suffix == "mp4":
                return _mp4_ours(fh)
    except OSError:
        return False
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
                f"{replace_hint(option)}"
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
