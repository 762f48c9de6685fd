"""The page in a real browser: headless Chromium drives ``rotcyl app`` as a user would.

The server is the command itself (``python -m rotcyl.cli app --port 0``, which takes a
free local port and prints its URL), in its own process group; the module's fixture
kills that group at the end and checks that no process of it is left. Chromium is the
system's (``/usr/bin/chromium``, Debian's ``chromium`` package), driven by Playwright
with ``--no-sandbox`` (CI runs as root); without it, or without Playwright, every test
here is skipped with the reason.

Oracle of the numbers: the same config run through the public API
(``rotcyl.preset(...).with_values(...)``, ``rotcyl.simulate``) in this test process, with
the run length and sampling the page documents (two revolutions at the initial speed,
360 samples per revolution at least); the page
shows six significant digits, so the text must equal the API's value printed the same
way, character for character (the runs are deterministic, bit for bit).
"""

from __future__ import annotations

import math
import os
import re
import select
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import pytest

import rotcyl

playwright_api = pytest.importorskip(
    "playwright.sync_api", reason="Playwright is not installed (pip install -e '.[test]')"
)

CHROMIUM = next(
    (p for p in (os.environ.get("ROTCYL_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")) if p and Path(p).exists()),
    None,
)
pytestmark = pytest.mark.skipif(
    CHROMIUM is None,
    reason="no Chromium found (apt-get install chromium chromium-driver, or set ROTCYL_CHROMIUM)",
)

ROOT = Path(__file__).resolve().parents[2]
STARTUP = 120.0  # [s] imports (Dash, Matplotlib, rotcyl) on a busy 2-core machine
ANSWER = 60_000  # [ms] one answer of the page, an air run included, on a busy machine


def start_server() -> tuple[subprocess.Popen[str], str]:
    """``rotcyl app --port 0`` in a new process group; returns it and the URL it printed."""
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotcyl.cli", "app", "paper", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        start_new_session=True,
        cwd=ROOT,
    )
    deadline = time.monotonic() + STARTUP
    assert proc.stdout is not None
    while time.monotonic() < deadline:
        ready, _, _ = select.select([proc.stdout], [], [], 1.0)
        if ready:
            line = proc.stdout.readline()
            if "serving http://" in line:
                return proc, line.split("serving ", 1)[1].split()[0]
            if not line and proc.poll() is not None:
                break
    stop_server(proc)
    raise AssertionError(f"rotcyl app did not start (exit code {proc.returncode})")


def group_alive(pgid: int) -> bool:
    try:
        os.killpg(pgid, 0)
    except ProcessLookupError:
        return False
    return True


def stop_server(proc: subprocess.Popen[str]) -> int:
    """SIGTERM to the server's group (SIGKILL after 10 s); its exit code."""
    pgid = proc.pid  # start_new_session: the group id is the leader's pid
    try:
        os.killpg(pgid, signal.SIGTERM)
        proc.wait(timeout=10)
    except ProcessLookupError:
        pass
    except subprocess.TimeoutExpired:
        os.killpg(pgid, signal.SIGKILL)
        proc.wait(timeout=10)
    finally:
        if proc.stdout is not None:
            proc.stdout.close()
    deadline = time.monotonic() + 5.0
    while group_alive(pgid) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not group_alive(pgid), "a process of the app's group is still running"
    return int(proc.returncode)


@pytest.fixture(scope="module")
def server() -> Iterator[str]:
    proc, url = start_server()
    try:
        yield url
    finally:
        stop_server(proc)


@pytest.fixture(scope="module")
def browser() -> Iterator[object]:
    """One browser context for the module: the page's scripts are fetched and parsed once."""
    with playwright_api.sync_playwright() as p:
        chromium = p.chromium.launch(executable_path=CHROMIUM, args=["--no-sandbox"], headless=True)
        try:
            yield chromium.new_context(viewport={"width": 1500, "height": 1400})
        finally:
            chromium.close()


class Page:
    """One browser tab on the app, recording console errors and page errors."""

    def __init__(self, browser: object, url: str) -> None:
        self.errors: list[str] = []
        self.page = browser.new_page()  # type: ignore[attr-defined]
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.goto(url)
        self.wait_for_text("number-omega_mean", lambda text: text != "")

    def text(self, element: str) -> str:
        return self.page.inner_text(f"#{element}")

    def wait_for_text(self, element: str, check, timeout: float = ANSWER) -> str:
        """Wait until the text of ``#element`` passes ``check``; returns it."""
        deadline = time.monotonic() + timeout / 1e3
        while True:
            node = self.page.query_selector(f"#{element}")
            text = node.inner_text() if node is not None else None
            if text is not None and check(text):
                return text
            assert time.monotonic() < deadline, f"#{element} shows {text!r}"
            self.page.wait_for_timeout(50)

    def figure_data(self, graph: str) -> list[list[float]]:
        """The y data of every trace the graph ``#graph`` draws (read from Plotly's DOM node)."""
        # on a loaded machine Plotly may still be drawing after the callbacks settled
        self.page.wait_for_function(
            "id => { const g = document.getElementById(id);"
            " const p = g && g.querySelector('.js-plotly-plot'); return p && p.data; }",
            arg=graph,
            timeout=ANSWER,
        )
        return self.page.evaluate(
            "id => document.getElementById(id).querySelector('.js-plotly-plot').data"
            ".map(t => Array.from(t.y || []))",
            graph,
        )

    def press(self, key: str, slider: str, times: int = 1) -> None:
        thumb = self.page.locator(f"#{slider} [role=slider]")
        thumb.focus()
        for _ in range(times):
            self.page.keyboard.press(key)

    def slider_value(self, slider: str) -> float:
        return float(self.page.locator(f"#{slider} [role=slider]").get_attribute("aria-valuenow"))

    def settled(self) -> None:
        """Wait until no Dash callback is pending."""
        self.page.wait_for_function(
            "() => !document.querySelector('[data-dash-is-loading=\"true\"]')", timeout=ANSWER
        )


@pytest.fixture()
def tab(browser, server) -> Iterator[Page]:
    page = Page(browser, server)
    try:
        yield page
    finally:
        page.page.close()
    assert page.errors == []


def api_numbers(preset: str, values: dict[str, float]) -> dict[str, str]:
    """The page's numbers for ``preset`` with ``values``, from the public API, as shown."""
    cfg = rotcyl.preset(preset).with_values(values)
    # the page: two revolutions (at 15 rad/s at least), 360 samples or more per revolution
    t_end = 2 * 2 * math.pi / max(cfg.initial.omega_block, 15.0)
    dt = min(cfg.simulation.output_dt, t_end / 720)
    run = rotcyl.simulate(cfg.with_values({"simulation.t_end": t_end, "simulation.output_dt": dt}))
    omega = run["omega_block"]
    return {
        "t_end": f"{run.t[-1]:.6g}",
        "omega_mean": f"{np.mean(omega):.6g}",
        "omega_min": f"{np.min(omega):.6g}",
        "omega_max": f"{np.max(omega):.6g}",
        "piston_speed_max": f"{np.max(np.hypot(run['piston_vx'], run['piston_vz'])):.6g}",
        "inertia_min": f"{np.min(run['reduced_inertia']):.6g}",
        "inertia_max": f"{np.max(run['reduced_inertia']):.6g}",
    }


@pytest.mark.slow
def test_a_slider_redraws_the_plots_and_the_numbers_equal_the_api(tab: Page) -> None:
    before = {g: tab.figure_data(g) for g in ("graph-speed", "graph-piston", "graph-inertia")}
    mechanism = tab.figure_data("graph-mechanism")
    assert tab.text("number-omega_mean") == api_numbers("paper", {})["omega_mean"]
    # the centre-of-mass offset from 0 to +12 mm (12 steps of 1 mm), the speed from 20 to
    # 26 rad/s and the stroke from 75 to 80 mm: J(phi) now varies, and so does the speed
    tab.press("ArrowRight", "slider-geometry-piston-com-offset", 12)
    tab.press("ArrowRight", "slider-initial-omega-block", 6)
    tab.press("ArrowRight", "slider-geometry-stroke", 5)
    assert tab.slider_value("slider-geometry-piston-com-offset") == 12.0
    assert tab.slider_value("slider-initial-omega-block") == 26.0
    assert tab.slider_value("slider-geometry-stroke") == 80.0
    expected = api_numbers(
        "paper",
        {"geometry.piston_com_offset": 0.012, "initial.omega_block": 26.0, "geometry.stroke": 0.08},
    )
    tab.wait_for_text("number-piston_speed_max", lambda text: text == expected["piston_speed_max"])
    tab.settled()
    for name, value in expected.items():
        assert tab.text(f"number-{name}") == value, name
    assert float(expected["inertia_max"]) > float(expected["inertia_min"])
    for graph, old in before.items():
        assert tab.figure_data(graph) != old, graph
    assert tab.figure_data("graph-mechanism") != mechanism


@pytest.mark.slow
def test_the_mechanism_plays_in_the_browser(tab: Page) -> None:
    """The play button moves the drawing through the frames without asking the server."""
    from rotcyl.app.sketch import PARTS

    joints = PARTS.index("joints")  # its trace holds O, E, A, B
    tab.settled()  # the first answer drawn, no loading overlay over the graphs
    start = tab.figure_data("graph-mechanism")[joints]
    requests: list[str] = []
    tab.page.on("request", lambda r: requests.append(r.url))
    tab.page.locator("#graph-mechanism .updatemenu-button").first.click(timeout=ANSWER)  # "play"
    tab.page.wait_for_function(
        "([id, k, first]) => { const y = document.getElementById(id)"
        ".querySelector('.js-plotly-plot').data[k].y; return y[2] !== first; }",
        arg=["graph-mechanism", joints, start[2]],
        timeout=ANSWER,
    )
    moved = tab.figure_data("graph-mechanism")[joints]
    assert moved[:2] == start[:2]  # O and E stay; A and B turn with the crank
    assert moved[2:] != start[2:]
    assert requests == []


@pytest.mark.slow
def test_a_hundred_rapid_slider_changes(tab: Page) -> None:
    """100 key presses as fast as the browser sends them: 60 up, 40 down, from 75 mm."""
    tab.press("ArrowRight", "slider-geometry-stroke", 60)
    tab.press("ArrowLeft", "slider-geometry-stroke", 40)
    assert tab.slider_value("slider-geometry-stroke") == 95.0
    expected = api_numbers("paper", {"geometry.stroke": 0.095})
    tab.wait_for_text("number-piston_speed_max", lambda text: text == expected["piston_speed_max"])
    tab.settled()
    assert tab.text("error") == ""
    for name, value in expected.items():
        assert tab.text(f"number-{name}") == value, name


@pytest.mark.slow
def test_an_invalid_combination_shows_the_config_error(tab: Page) -> None:
    tab.page.click("#base")
    tab.page.get_by_role("option", name="shop-air").click()
    # the air sliders turn on; the cut-off moved to its end, 330 deg, past the exhaust
    # opening at 170 deg (without waiting for the air run of the preset itself)
    tab.page.wait_for_selector("#slider-pneumatics-admission-end [role=slider]:not([data-disabled])")
    tab.press("End", "slider-pneumatics-admission-end")
    message = tab.wait_for_text("error", lambda text: text != "")
    tab.settled()  # the preset's own air run, superseded, does not overwrite the answer
    assert tab.text("error") == message
    with pytest.raises(rotcyl.ConfigError) as refused:
        rotcyl.preset("shop-air").with_values({"pneumatics.admission_end": math.radians(330.0)})
    # the library's line, its valve angles in the sliders' degrees
    from rotcyl.app.controls import in_slider_units

    assert message == in_slider_units(str(refused.value))
    assert "the admission window [0, 330] deg" in message and "[170, 350] deg" in message
    assert " rad" not in message and not re.search(r"\d\.\d{5,}", message), message
    assert "Traceback" not in tab.page.inner_text("body")
    assert tab.text("number-shaft_power") == ""


def entry_value(tab: Page, slider: str) -> str:
    return tab.page.input_value(f"#{slider}-entry")


@pytest.mark.slow
def test_a_typed_number_sets_its_slider_and_the_numbers_equal_the_api(tab: Page) -> None:
    """The entry beside the stroke slider takes 80.5 mm (between the slider's 1 mm steps):
    the slider moves there and the run is the API's for 0.0805 m exactly."""
    entry = tab.page.locator("#slider-geometry-stroke-entry")
    assert entry.input_value() == "75"
    entry.fill("80.5")
    entry.press("Enter")
    tab.page.wait_for_function(
        "() => { const t = document.querySelector('#slider-geometry-stroke [role=slider]');"
        " return t !== null && t.getAttribute('aria-valuenow') === '80.5'; }",
        timeout=ANSWER,
    )
    expected = api_numbers("paper", {"geometry.stroke": 0.0805})
    tab.wait_for_text("number-piston_speed_max", lambda text: text == expected["piston_speed_max"])
    tab.settled()
    for name, value in expected.items():
        assert tab.text(f"number-{name}") == value, name
    # a log slider's entry is in kg: 0.3 kg typed is 0.3 kg run
    mass = tab.page.locator("#slider-mass-piston-mass-entry")
    assert float(mass.input_value()) == 1.0
    mass.fill("0.3")
    mass.press("Enter")
    expected = api_numbers("paper", {"geometry.stroke": 0.0805, "mass.piston_mass": 0.3})
    tab.wait_for_text("number-inertia_min", lambda text: text == expected["inertia_min"])
    # out of range: the slider's end, in the entry too
    entry.fill("500")
    entry.press("Enter")
    tab.page.wait_for_function(
        "() => { const e = document.querySelector('#slider-geometry-stroke-entry');"
        " return e !== null && e.value === '200'; }",
        timeout=ANSWER,
    )
    tab.settled()


@pytest.mark.slow
def test_a_slider_value_is_readable_without_focus_and_covers_no_label(tab: Page) -> None:
    """Moved by the keyboard, then left: the entry beside it shows the value; nothing
    drawn over the slider's marks (no tooltip)."""
    tab.press("ArrowRight", "slider-initial-omega-block", 4)
    tab.page.locator("#base").focus()  # focus elsewhere
    tab.page.wait_for_function(
        "() => { const e = document.querySelector('#slider-initial-omega-block-entry');"
        " return e !== null && e.value === '24'; }",
        timeout=ANSWER,
    )
    assert tab.slider_value("slider-initial-omega-block") == 24.0
    tab.settled()
    overlaps = tab.page.evaluate(
        """() => {
        const boxes = s => Array.from(document.querySelectorAll(s))
            .filter(e => e.offsetParent !== null).map(e => e.getBoundingClientRect());
        const labels = boxes('.control label, .control .dash-slider-mark, .control [class*=mark]');
        const tips = boxes('[role=tooltip], [class*=tooltip]');
        const hit = (a, b) => a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom;
        return tips.filter(t => labels.some(l => hit(t, l))).length;
    }"""
    )
    assert overlaps == 0


@pytest.mark.parametrize("what", ["config.toml", "timeseries.csv"])
@pytest.mark.slow
def test_the_run_shown_downloads(tab: Page, tmp_path: Path, what: str) -> None:
    """The buttons save the run on the page: its config (which simulate runs again to the
    same numbers) and its time series (the same samples)."""
    import csv
    import io

    tab.press("ArrowRight", "slider-initial-omega-block", 10)  # 30 rad/s
    expected = api_numbers("paper", {"initial.omega_block": 30.0})
    tab.wait_for_text("number-omega_mean", lambda text: text == expected["omega_mean"])
    tab.settled()
    button = "#download-config-button" if what == "config.toml" else "#download-timeseries-button"
    with tab.page.expect_download(timeout=ANSWER) as info:
        tab.page.click(button)
    download = info.value
    assert download.suggested_filename == what
    path = tmp_path / what
    download.save_as(path)
    if what == "config.toml":
        run = rotcyl.simulate(rotcyl.load_config(path))
        assert f"{np.mean(run['omega_block']):.6g}" == expected["omega_mean"]
        assert f"{run.t[-1]:.6g}" == expected["t_end"]
    else:
        rows = list(csv.reader(io.StringIO(path.read_text(encoding="utf-8"))))
        assert rows[0][:3] == ["t", "phi_block", "omega_block"]
        omega = np.array([float(r[2]) for r in rows[1:]])
        assert f"{np.mean(omega):.6g}" == expected["omega_mean"]
        assert f"{float(rows[-1][0]):.6g}" == expected["t_end"]


def test_the_server_stops_on_sigterm_and_leaves_no_process() -> None:
    proc, url = start_server()
    assert url.startswith("http://127.0.0.1:")  # bound to this machine only by default
    assert stop_server(proc) == 128 + signal.SIGTERM


#: Folders whose report.html the browser opens: a compressed-air run (waveform plot,
#: pressure figures) and a sweep (tables, no time series), written by the API here.
REPORTS = {
    "simulate-shop-air": lambda: rotcyl.simulate(rotcyl.preset("shop-air", ["simulation.t_end=0.2"])),
    "sweep": lambda: rotcyl.sweep(
        rotcyl.preset("paper", ["simulation.t_end=0.2"]),
        {"mass.piston_mass": (0.5, 2.0, 3)},
        metrics=["signals.omega_block.max"],
    ),
}


def report_files(tmp: Path) -> list[Path]:
    """report.html files to open: ROTCYL_REPORT_HTML (os.pathsep-separated) too."""
    listed = os.environ.get("ROTCYL_REPORT_HTML")
    return [Path(p) for p in listed.split(os.pathsep) if p] if listed else []


@pytest.mark.parametrize("name", [*REPORTS, "listed"])
@pytest.mark.slow
def test_a_report_opens_offline_with_every_figure(browser, tmp_path: Path, name: str) -> None:
    if name == "listed":
        reports = report_files(tmp_path)
        if not reports:
            pytest.skip("no ROTCYL_REPORT_HTML given: the written reports are checked above")
    else:
        folder = REPORTS[name]().save(tmp_path / name)
        reports = [folder / "report.html"]
        figures = sorted((folder / "figures").glob("*.png"))
        assert figures, "the folder has figures to show"
    for report in reports:
        _check_report(browser, report, len(figures) if name != "listed" else None)


def _check_report(browser, report: Path, figure_count: int | None) -> None:
    page = browser.new_page()
    errors: list[str] = []
    outside: list[str] = []
    page.on("console", lambda m: errors.append(m.text) if m.type == "error" else None)
    page.on("pageerror", lambda e: errors.append(str(e)))
    page.on("request", lambda r: outside.append(r.url) if not r.url.startswith(("file:", "data:", "blob:")) else None)
    try:
        page.goto(report.resolve().as_uri())
        page.wait_for_load_state("load")
        broken = page.evaluate(
            # the zoom view's <img> has no src until a figure is clicked: not a figure
            "() => Array.from(document.images).filter(i => i.getAttribute('src'))"
            ".filter(i => !i.complete || i.naturalWidth === 0).map(i => i.src.slice(0, 80))"
        )
        shown = page.evaluate("() => Array.from(document.images).filter(i => i.naturalWidth > 0).length")
    finally:
        page.close()
    if figure_count is not None:
        assert shown >= figure_count, (shown, figure_count)
    assert errors == [] and outside == [] and broken == []


@pytest.mark.slow
def test_slider_moves_are_answered_and_the_times_printed(tab: Page, capsys) -> None:
    """One-step moves of a slider on the paper preset and on shop-air, each timed from the
    key press to the page showing its answer (benchmarks/sections/app.py, which ``make
    bench`` records against its targets); printed, never asserted (speed is a benchmark)."""
    import sys

    sys.path.insert(0, str(ROOT / "benchmarks"))
    from sections.app import CASES, answer_times, choose_base

    lines = []
    for base, slider, number, _ in CASES:
        choose_base(tab.page, base, number)
        times = answer_times(tab.page, slider, number, 3)
        assert tab.text("error") == ""
        assert tab.text(number) != ""
        lines.append(f"{base}: slider move answered in {np.median(times) * 1e3:.0f} ms "
                     f"(median of {len(times)}: {', '.join(f'{t * 1e3:.0f}' for t in times)} ms)")
    with capsys.disabled():
        print("\n" + "\n".join(lines))
