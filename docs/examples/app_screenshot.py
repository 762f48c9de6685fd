"""Redraw docs/figures/app.png: ``rotcyl app shop-air`` in headless Chromium.

Run from the repository root: ``python docs/examples/app_screenshot.py`` (needs
``/usr/bin/chromium`` and Playwright, as the browser tests). The page starts at the
preset's values with the initial speed slider at 120 rad/s, so the p-V loops are those of
a running engine.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path

from playwright.sync_api import sync_playwright

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "docs" / "figures" / "app.png"


def main() -> None:
    proc = subprocess.Popen(
        [sys.executable, "-m", "rotcyl.cli", "app", "shop-air", "--port", "0",
         "--set", "initial.omega_block=120"],
        stdout=subprocess.PIPE, text=True, start_new_session=True, cwd=ROOT,
    )
    try:
        line = proc.stdout.readline() if proc.stdout else ""
        url = line.split("serving ", 1)[1].split()[0]
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=["--no-sandbox"])
            page = browser.new_page(viewport={"width": 1500, "height": 1250})
            page.goto(url)
            page.wait_for_function(
                "() => (document.getElementById('number-shaft_power') || {}).textContent",
                timeout=120_000,
            )
            page.wait_for_timeout(1000)
            page.screenshot(path=str(OUT), full_page=True)
            browser.close()
    finally:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=10)
    print(f"wrote {OUT.relative_to(ROOT)}")


if __name__ == "__main__":
    main()
