"""The distribution's headless Chromium, for the page's tests and its benchmark (Playwright drives it).

`make setup` installs Debian's chromium-headless-shell when no Chromium is on the machine, as it installs Mesa;
Playwright's own browser download is never used (it needs hosts this project does not rely on).
"""

from __future__ import annotations

import os
import shutil

__all__ = ["CHROMIUM_ARGS", "find_chromium", "launch"]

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
