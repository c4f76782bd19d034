"""The distribution's headless Chromium, for the page's tests and its benchmark (Playwright drives it).

`make setup` installs Debian's chromium-headless-shell when no Chromium is on the machine, as it installs Mesa;
Playwright's own browser download is never used (it needs hosts this project does not rely on).
"""

from __future__ import annotations

import os
import shutil

__all__ = ["CHROMIUM_ARGS", "find_chromium", "launch", "sketch"]

CANDIDATES = ("chromium-headless-shell", "chromium", "chromium-browser", "google-chrome")
# no sandbox (tests may run as root), no GPU, and none of the background calls a closed network refuses
CHROMIUM_ARGS = ("--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-component-update",
                 "--disable-sync", "--no-first-run", "--disable-quic")  # fmt: skip


def find_chromium() -> str | None:
    """The Chromium to drive: $CPGDRAW_CHROMIUM, else the first of CANDIDATES on PATH (or /usr/bin); None if none."""
    given = os.environ.get("CPGDRAW_CHROMIUM")
    if given:
        return given if os.path.isfile(given) else None
    for name in CANDIDATES:
        found = shutil.which(name) or (f"/usr/bin/{name}" if os.path.isfile(f"/usr/bin/{name}") else None)
        if found:
            return found
    return None


def launch(playwright, executable: str | None = None):
    """A headless Chromium browser from a `sync_playwright()` context."""
    executable = executable or find_chromium()
    if executable is None:
        raise RuntimeError("no Chromium found: `make setup` installs Debian's chromium-headless-shell")
    return playwright.chromium.launch(executable_path=executable, headless=True, args=list(CHROMIUM_ARGS))


def sketch(page, strokes_mm, sheet_mm=(60.0, 60.0), steps: int = 15) -> None:
    """Draw polylines (each a list of (x, y) sheet mm; y away from the robot, up on the page) on the page's
    canvas with the mouse, as a person would: press, move in `steps` per segment, release."""
    box = page.locator("#sketch").bounding_box()

    def at(p):
        return box["x"] + box["width"] * p[0] / sheet_mm[0], box["y"] + box["height"] * (1 - p[1] / sheet_mm[1])

    for stroke in strokes_mm:
        page.mouse.move(*at(stroke[0]))
        page.mouse.down()
        for a, b in zip(stroke[:-1], stroke[1:]):
            for t in range(1, steps + 1):
                page.mouse.move(*at((a[0] + (b[0] - a[0]) * t / steps, a[1] + (b[1] - a[1]) * t / steps)))
        page.mouse.up()
