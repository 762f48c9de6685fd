"""report.html: every output folder carries one self-contained page of itself.

Checked without a browser, by parsing the HTML (html.parser): one file, every ``<img>``
a ``data:`` URI whose bytes are the folder's figure, no external URL, script, style or
frame, every figure of the folder present, the summary table with the numbers of
summary.json, the config text, the provenance of the manifest, and the file listed in
the manifest like every file. The inline script passes ``node --check`` when Node.js is
installed (a syntax check; the browser tests run it).
"""

from __future__ import annotations

import base64
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

import rotcyl
from helpers import files_under
from helpers import run as run_cli
from rotcyl.output.markdown_html import markdown_html


class Page(HTMLParser):
    """Every tag with its attributes, the text of each element id, the inline scripts."""

    def __init__(self) -> None:
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict[str, str | None]]] = []
        self.scripts: list[str] = []
        self.text_by_id: dict[str, str] = {}
        self._open: list[tuple[str, str | None]] = []
        self._script = False

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        self.tags.append((tag, attributes))
        if tag in ("img", "meta", "input", "br"):
            return
        self._open.append((tag, attributes.get("id")))
        if attributes.get("id"):
            self.text_by_id[attributes["id"]] = ""
        self._script = tag == "script" and attributes.get("type") is None
        if self._script:
            self.scripts.append("")

    def handle_endtag(self, tag):
        while self._open:
            name, _ = self._open.pop()
            if name == tag:
                break
        self._script = False

    def handle_data(self, data):
        for _, ident in self._open:
            if ident:
                self.text_by_id[ident] += data
        if self._script:
            self.scripts[-1] += data


def parse(path: Path) -> tuple[str, Page]:
    text = path.read_text(encoding="utf-8")
    page = Page()
    page.feed(text)
    return text, page


def assert_self_contained(folder: Path) -> Page:
    text, page = parse(folder / "report.html")
    assert not re.search(r"https?://|//[a-z0-9.-]+\.[a-z]{2,}/|@import|url\(", text, re.I)
    for tag, attrs in page.tags:
        assert tag not in ("link", "iframe", "object", "embed", "base"), tag
        if tag == "script":
            assert "src" not in attrs
        for key in ("src", "href", "action", "poster"):
            if attrs.get(key) is not None:
                assert attrs[key].startswith("data:"), (tag, key, attrs[key][:60])
    # every figure of the folder, byte for byte
    shown = {
        base64.b64decode(a["src"].split(",", 1)[1])
        for t, a in page.tags
        if t == "img" and a.get("src")
    }
    for png in folder.rglob("*.png"):
        assert png.read_bytes() in shown, png.name
    # listed in the manifest like every file, with its hash
    manifest = json.loads((folder / "rotcyl.json").read_text())
    assert "report.html" in manifest["files"]
    assert set(manifest["files"]) == files_under(folder) - {"rotcyl.json"}
    node = shutil.which("node")
    if node is not None:
        for n, script in enumerate(page.scripts):
            js = folder.parent / f"script{n}.js"
            js.write_text(script, encoding="utf-8")
            subprocess.run([node, "--check", str(js)], check=True, capture_output=True)
    return page


@pytest.fixture(scope="module")
def run_folder(tmp_path_factory) -> tuple[rotcyl.Run, Path]:
    run = rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.15"]))
    return run, run.save(tmp_path_factory.mktemp("report") / "run")


@pytest.mark.slow
def test_run_report_is_self_contained(run_folder) -> None:
    run, folder = run_folder
    page = assert_self_contained(folder)
    assert "figures/mechanism.png" in files_under(folder)
    # the summary: the energy balance residual and the signal table, as summary.json has them
    doc = json.loads((folder / "summary.json").read_text())
    summary = page.text_by_id["summary"]
    assert f"{doc['energy_balance_residual']:.6g}" in summary
    assert doc["cycle"]["reason"] in summary  # 0.15 s: no complete revolution, and why
    signals = page.text_by_id["signals"]
    assert f"{doc['signals']['omega_block']['max']:.6g}" in signals and "rad/s" in signals
    # the resolved config, verbatim
    assert page.text_by_id["config"] == (folder / "config.toml").read_text()
    manifest = json.loads((folder / "rotcyl.json").read_text())
    provenance = page.text_by_id["provenance"]
    assert manifest["rotcyl_version"] in provenance
    assert " ".join(manifest["command_line"]) in provenance
    # the waveforms: every k-th sample of timeseries.csv and the last one, with units
    data = json.loads(page.text_by_id["wave-data"])
    t = run.t
    step = data["step"]
    assert data["columns"]["t"][:3] == pytest.approx(list(t[: 3 * step : step]), abs=0)
    assert data["columns"]["t"][-1] == float(t[-1])
    assert data["units"]["p1"] == "Pa"
    assert len(data["columns"]["t"]) <= 2001


def test_study_report_and_the_command_line(capsys, tmp_path) -> None:
    out = tmp_path / "start"
    code, line, err = run_cli(
        capsys, "starting-torque", "shop-air", "--points", "37", "--out", str(out)
    )
    assert code == 0, err
    page = assert_self_contained(out)
    assert page.text_by_id["message"] == line.strip()
    assert any(a.get("data-file") == "figures/starting_torque.png" for _, a in page.tags)


def test_markdown_report_becomes_html(tmp_path) -> None:
    (tmp_path / "figures").mkdir()
    png = tmp_path / "figures" / "a.png"
    png.write_bytes(b"\x89PNG\r\n\x1a\n fake")
    used: set[str] = set()
    text = (
        "# Title\n\nSome `code` and **bold** <tag>.\n\n| a | b |\n|---|---|\n| 1 | ![](figures/a.png) |\n"
        "\n- one\n- two [link](http://example.org)\n\n```\nx < 1\n```\n"
    )
    out = markdown_html(text, tmp_path, used)
    assert "<h2>Title</h2>" in out
    assert "<code>code</code>" in out and "<b>bold</b>" in out and "&lt;tag&gt;" in out
    assert "<table><tr><td>a</td><td>b</td></tr><tr><td>1</td><td><img" in out
    assert base64.b64encode(png.read_bytes()).decode() in out and used == {"figures/a.png"}
    assert "<ul><li>one</li><li>two link (" in out
    assert "<pre>x &lt; 1</pre>" in out
    assert "href" not in out


def test_the_waveform_says_in_words_what_it_shows() -> None:
    """"Every 1. sample of 1002" was the review's slip: all samples, or the k-th in English."""
    from rotcyl.output.report_html import sampled_text

    assert sampled_text(1, 1002, 1002) == "All 1002 samples."
    assert sampled_text(2, 6001, 3001) == "Every 2nd sample of 6001 (3001 shown, the last one always)."
    assert sampled_text(3, 6001, 2001).startswith("Every 3rd sample of 6001")
    assert sampled_text(11, 22001, 2001).startswith("Every 11th sample")
    assert sampled_text(21, 42001, 2001).startswith("Every 21st sample")
    assert sampled_text(112, 200001, 1787).startswith("Every 112th sample")


@pytest.mark.parametrize(
    "text",
    [
        "",
        "t,x\n",
        "t,x",
        "t,x\n0.0,1.5\n1.0,2.5",
        "t,x\n0.0,1.5\n\n1.0,2.5\n",
        't,x\n0.0,"a,b"\n1.0,2.5\n',  # a quoted cell: csv.reader's rows, not lines
        "t,x\r\n0.0,1.5\r\n",
        "t,é\n" + "".join(f"{k * 0.5!r},{k}é\n" for k in range(4 * 2000 + 3)),
    ],
    ids=["empty", "header", "header-no-newline", "no-last-newline", "blank-row", "quoted",
         "crlf", "many-rows"],
)  # fmt: skip
def test_the_waveform_rows_are_csv_reader_s(tmp_path, text: str) -> None:
    """The rows the report shows, counted from the bytes and split only where kept, are
    those of ``csv.reader`` over the whole file (every row counted, each step-th kept)."""
    import csv
    import math

    from rotcyl.output.report_html import WAVEFORM_POINTS, _csv_shape, _picked_rows

    path = tmp_path / "x.csv"
    path.write_text(text, encoding="utf-8", newline="")
    with open(path, encoding="utf-8", newline="") as fh:
        rows = list(csv.reader(fh))
    header, data = (rows[0], rows[1:]) if rows else ([], [])
    step = max(1, math.ceil(len(data) / WAVEFORM_POINTS))
    kept = data[::step] + ([data[-1]] if data and (len(data) - 1) % step else [])
    assert _csv_shape(path) == (header, len(data))
    assert _picked_rows(path) == (header, kept, len(data), step)
