"""``animate --overwrite`` replaces only rotcyl's own animations, recognised by a structured
mark at its place in each format, read from a bounded part of the file.

Oracles: the files rotcyl itself writes in each format (recognised), and files that merely
quote the mark, or hold it elsewhere, or are large (not recognised, not read whole).
"""

from __future__ import annotations

import resource
from pathlib import Path

import pytest

import rotcyl
from rotcyl.errors import OutputError
from rotcyl.output.animation_files import _ours, check_target
from rotcyl.output.animation_plan import MARK

DPI = 20


@pytest.fixture(scope="module")
def movie() -> object:
    return rotcyl.animate(rotcyl.simulate(rotcyl.preset("paper", ["simulation.t_end=0.05"])), speed=0.5, fps=10)


@pytest.mark.parametrize("suffix", ["html", "gif", "mp4"])
@pytest.mark.slow
def test_rotcyl_files_are_recognised_and_replaced(movie, tmp_path: Path, suffix: str) -> None:
    path = tmp_path / f"a.{suffix}"
    movie.save(path, dpi=DPI)  # type: ignore[attr-defined]
    assert _ours(path)
    movie.save(path, overwrite=True, dpi=DPI)  # type: ignore[attr-defined]
    with pytest.raises(OutputError, match="--overwrite"):
        check_target(path, overwrite=False, option="--out")


@pytest.mark.parametrize(
    ("name", "content"),
    [
        ("notes.html", f'<p>this page quotes "{MARK} animate"</p>'.encode()),
        ("late.html", b"<!DOCTYPE html>\n<html><body>" + f"<meta name='generator' content='{MARK} animate'>".encode()),
        ("notes.gif", b"GIF89a" + b"\0" * 7 + f"{MARK} animate".encode()),
        ("notes.mp4", b"\0\0\0\x20ftypisom" + b"\0" * 20 + f"{MARK} animate".encode()),
        ("empty.html", b""),
    ],
)
def test_a_file_that_merely_quotes_the_mark_is_kept(tmp_path: Path, name: str, content: bytes) -> None:
    """Issue 21 item 1: a user's notes.html quoting the mark was replaced."""
    path = tmp_path / name
    path.write_bytes(content)
    assert not _ours(path)
    with pytest.raises(OutputError, match="rotcyl did not write it"):
        check_target(path, overwrite=True, option="--out")
    assert path.read_bytes() == content


@pytest.mark.parametrize("suffix", ["html", "gif", "mp4"])
@pytest.mark.slow
def test_a_huge_file_is_not_read_whole(tmp_path: Path, suffix: str) -> None:
    """Issue 21 item 13: a 4 GB file was read whole (MemoryError). Under a 1 GB address
    space limit in a child process, a sparse 4 GB file is checked and refused."""
    import subprocess
    import sys

    path = tmp_path / f"big.{suffix}"
    with open(path, "wb") as fh:
        fh.truncate(4 << 30)
    code = (
        "import resource, sys\n"
        "resource.setrlimit(resource.RLIMIT_AS, (1 << 30, 1 << 30))\n"
        "from pathlib import Path\n"
        "from rotcyl.output.animation_files import _ours\n"
        f"sys.exit(3 if _ours(Path({str(path)!r})) else 0)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr[-500:]
    assert resource.RLIMIT_AS  # the limit exists on this platform
