"""A small markdown subset as HTML, for the markdown reports inside ``report.html``.

Headings, tables, lists, fenced code and paragraphs; inline code, bold, images (a PNG of
the folder becomes a ``data:`` URI) and links (kept as text with their target, never a
link: the page fetches nothing). Everything else is escaped text.
"""

from __future__ import annotations

import base64
import html
import re
from pathlib import Path


def _esc(value: object) -> str:
    return html.escape(str(value), quote=True)


#: The media type of each figure format a page can show inline.
IMAGE_TYPES = {".png": "image/png", ".svg": "image/svg+xml"}


def image_uri(path: Path) -> str:
    """The PNG or SVG file at ``path`` as a ``data:`` URI."""
    kind = IMAGE_TYPES.get(path.suffix, "image/png")
    return f"data:{kind};base64," + base64.b64encode(path.read_bytes()).decode("ascii")


def _inline(text: str, folder: Path, used: set[str]) -> str:
    """Markdown inline: images (local PNGs as data URIs), links as text, code, bold."""
    pieces: list[str] = []
    pos = 0
    pattern = re.compile(r"!\[([^\]]*)\]\(([^)\s]+)\)|\[([^\]]+)\]\(([^)\s]+)\)")
    for m in pattern.finditer(text):
        pieces.append(_plain(text[pos : m.start()]))
        if m.group(2) is not None:
            target = (folder / m.group(2)).resolve()
            if (
                target.is_file()
                and target.suffix in IMAGE_TYPES
                and target.is_relative_to(folder.resolve())
            ):
                used.add(m.group(2))
                pieces.append(f"<img alt='{_esc(m.group(1))}' src='{image_uri(target)}'>")
            else:
                pieces.append(_esc(f"[image {m.group(1)}: {m.group(2)}]"))
        else:
            pieces.append(f"{_plain(m.group(3))} ({_esc(m.group(4))})")
        pos = m.end()
    pieces.append(_plain(text[pos:]))
    return "".join(pieces)


def _plain(text: str) -> str:
    out = _esc(text)
    out = re.sub(r"`([^`]+)`", r"<code>\1</code>", out)
    return re.sub(r"\*\*([^*]+)\*\*", r"<b>\1</b>", out)


def markdown_html(text: str, folder: Path, used: set[str]) -> str:
    """A small markdown subset as HTML: headings, tables, lists, code blocks, paragraphs."""
    lines = text.splitlines()
    out: list[str] = []
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("```"):
            block = []
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                block.append(lines[i])
                i += 1
            out.append(f"<pre>{_esc(chr(10).join(block))}</pre>")
        elif m := re.match(r"^(#{1,6})\s+(.*)$", line):
            level = min(len(m.group(1)) + 1, 6)
            out.append(f"<h{level}>{_inline(m.group(2), folder, used)}</h{level}>")
        elif line.lstrip().startswith("|"):
            rows = []
            while i < len(lines) and lines[i].lstrip().startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                if not all(re.fullmatch(r":?-{2,}:?", c) for c in cells if c):
                    rows.append(cells)
                i += 1
            i -= 1
            body = "".join(
                "<tr>" + "".join(f"<td>{_inline(c, folder, used)}</td>" for c in r) + "</tr>"
                for r in rows
            )
            out.append(f"<table>{body}</table>")
        elif re.match(r"^\s*([-*]|\d+\.)\s+", line):
            items = []
            while i < len(lines) and re.match(r"^\s*([-*]|\d+\.)\s+", lines[i]):
                item = re.sub(r"^\s*([-*]|\d+\.)\s+", "", lines[i])
                items.append(f"<li>{_inline(item, folder, used)}</li>")
                i += 1
            i -= 1
            out.append(f"<ul>{''.join(items)}</ul>")
        elif line.strip():
            para = [line]
            while (
                i + 1 < len(lines)
                and lines[i + 1].strip()
                and not re.match(r"^(#|\||```|\s*([-*]|\d+\.)\s)", lines[i + 1])
            ):
                i += 1
                para.append(lines[i])
            out.append(f"<p>{_inline(' '.join(para), folder, used)}</p>")
        i += 1
    return "\n".join(out)
