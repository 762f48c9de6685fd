"""The page answering a slider: ``rotcyl app`` in headless Chromium, end to end.

A slider move is timed from the key press in the browser to the moment the page shows the
new numbers with no callback pending (every graph and number of that answer is then in
the page): the server's run, the figures, their JSON, the transfer and React's update,
polled at each animation frame. The slider moves one step back and forth
(:data:`MOVES` times), so every answer is a new run of a config one step from the last.
Bases: the rigid paper preset (the initial speed) and shop-air (the supply pressure).

The page is served in this process (``rotcyl.app_page(...).serve`` in a daemon thread);
Chromium is the system's, driven by Playwright; without either the section says so and
records nothing. ``tests/app/test_browser.py`` times the same moves with
:func:`answer_times` and prints them.
"""

from __future__ import annotations

import os
import shutil
import statistics
import threading
import time
from pathlib import Path
from typing import Any

from timing import Row, finish, print_row

from sections.common import Context

#: Slider moves timed per base [-].
MOVES = 7
#: The slider each base moves, and a number its answer changes: (base, slider, number, target [s]).
CASES = (
    ("paper", "slider-initial-omega-block", "number-omega_mean", 0.2),
    ("shop-air", "slider-pneumatics-supply-pressure", "number-shaft_power", 0.5),
)
#: The page shows a new answer: the number changed and no callback is pending.
ANSWERED = (
    "([id, old]) => { const n = document.getElementById(id);"
    " return n !== null && n.innerText !== '' && n.innerText !== old"
    " && !document.querySelector('[data-dash-is-loading=\"true\"]'); }"
)


def chromium() -> str | None:
    """The Chromium the browser tests use (``ROTCYL_CHROMIUM``, /usr/bin/chromium, PATH)."""
    for path in (os.environ.get("ROTCYL_CHROMIUM"), "/usr/bin/chromium", shutil.which("chromium")):
        if path and Path(path).exists():
            return path
    return None


def settled(page: Any, timeout_ms: float = 120_000) -> None:
    """Wait until no Dash callback is pending."""
    page.wait_for_function(
        "() => !document.querySelector('[data-dash-is-loading=\"true\"]')", timeout=timeout_ms
    )


def choose_base(page: Any, base: str, number: str) -> None:
    """Choose ``base`` in the page's dropdown and wait for its first answer."""
    page.click("#base")
    page.get_by_role("option", name=base).click()
    page.wait_for_function("id => document.getElementById(id).innerText !== ''", arg=number,
                           timeout=120_000)
    settled(page)


def answer_times(page: Any, slider: str, number: str, moves: int = MOVES) -> list[float]:
    """Wall times [s] of ``moves`` one-step moves of ``slider`` (right, left, ...), each
    from the key press to the page showing its answer (:data:`ANSWERED` on ``number``)."""
    thumb = page.locator(f"#{slider} [role=slider]")
    times = []
    for k in range(moves):
        settled(page)
        old = page.inner_text(f"#{number}")
        thumb.focus()
        start = time.perf_counter()
        page.keyboard.press("ArrowRight" if k % 2 == 0 else "ArrowLeft")
        page.wait_for_function(ANSWERED, arg=[number, old], polling="raf", timeout=120_000)
        times.append(time.perf_counter() - start)
    return times


def serve(base: str) -> str:
    """``rotcyl.app_page(base)`` on a free local port in a daemon thread; its URL."""
    import rotcyl

    page = rotcyl.app_page(base)
    ready: list[str] = []
    thread = threading.Thread(target=page.serve, kwargs={"port": 0, "ready": ready.append},
                              daemon=True)
    thread.start()
    deadline = time.monotonic() + 60.0
    while not ready and time.monotonic() < deadline:
        time.sleep(0.05)
    if not ready:
        raise RuntimeError("the app did not start within 60 s")
    return ready[0]


def run_app(ctx: Context) -> None:
    """A row per base: the median answer of a slider move against its target."""
    print("app: a slider move answered in headless Chromium", flush=True)
    path = chromium()
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        path = None
    if path is None:
        for base, _, _, target in CASES:
            row = Row("app", f"app slider move, {base} (Chromium)", "", target=f"<= {target} s",
                      note="skipped: no Playwright or no Chromium (apt-get install chromium)")
            print_row(finish(row))
            ctx.rows.append(row)
        return
    url = serve("paper")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=path, args=["--no-sandbox"], headless=True)
        try:
            page = browser.new_context(viewport={"width": 1500, "height": 1400}).new_page()
            page.goto(url)
            for base, slider, number, target in CASES:
                choose_base(page, base, number)
                answer_times(page, slider, number, 1)  # warm: the base's first runs
                times = answer_times(page, slider, number, max(ctx.repeats, MOVES))
                row = Row("app", f"app slider move, {base} (Chromium, end to end)",
                          f"slider move on {base}", timing="end to end",
                          target=f"<= {target} s")
                row.a_times = times
                row.met = statistics.median(times) <= target
                row.note = f"min {min(times) * 1e3:.0f} ms, max {max(times) * 1e3:.0f} ms"
                print_row(finish(row))
                ctx.rows.append(row)
        finally:
            browser.close()
