"""How long the page takes: from pressing Draw to the first stroke on screen, and to the finished drawing.

`cpgdraw serve-web` runs in a subprocess (its default film, 480 x 360 a panel) and the distribution's headless
Chromium, driven by Playwright, uses the page as a person would: it sketches an L with the mouse, or uploads a
built-in figure's PNG, presses Draw and waits. The times are the page's own (performance.now() at the click, at
the first stroke's ink drawn, at the end), so they include the upload, the queue, perception, planning,
simulation, the film and the events' way back. One screenshot of the page after the L goes to --screenshot.

    python benchmarks/bench_web.py --repeats 3 --screenshot docs/web_page.png
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import urlsplit

import imageio.v2 as imageio
import numpy as np

from cpgdraw.perception.patterns import builtin_figure
from cpgdraw.web.browser import launch, sketch

L_MM = [[(15, 45), (15, 15), (40, 15)]]  # an L: down 30 mm, right 25 mm


@dataclass(frozen=True)
class Args:
    repeats: int = 3
    figures: tuple[str, ...] = ("A", "S", "E")  # uploaded PNGs: straight lines, arcs, more lines
    screenshot: Path | None = None


def parse() -> Args:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--repeats", type=int, default=Args.repeats, help="times each figure is drawn (default 3)")
    p.add_argument("--figures", nargs="*", default=list(Args.figures), help="built-in figures uploaded as PNGs")
    p.add_argument("--screenshot", type=Path, default=None, help="the page after the first L, as PNG")
    a = p.parse_args()
    if a.repeats < 1:
        p.error("--repeats must be at least 1")
    return Args(a.repeats, tuple(a.figures), a.screenshot)


def serve(folder: Path) -> tuple[subprocess.Popen, str]:
    url_file = folder / "url"
    env = {**os.environ, "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl")}
    server = subprocess.Popen([sys.executable, "-m", "cpgdraw.scripts.cli", "serve-web", "--port", "0", "--url-file",
                               str(url_file), "--out", str(folder / "out")], env=env)  # fmt: skip
    for _ in range(300):
        if url_file.exists() or server.poll() is not None:
            break
        time.sleep(0.1)
    if not url_file.exists():
        server.terminate()
        raise SystemExit("serve-web did not start")
    url = urlsplit(url_file.read_text().strip())
    base = f"http://127.0.0.1:{url.port}/"
    # the drawing worker starts (imports, then one short line drawn to warm its caches) after the page is
    # served: the times below are from a ready worker, as a person sketching for a few seconds finds it
    t0 = time.monotonic()
    while time.monotonic() - t0 < 120:
        with urllib.request.urlopen(base + "api/info") as answer:
            ready = json.loads(answer.read()).get("worker_ready")
        if ready is None:  # a server from before issue 37 does not say: 10 s is more than its worker takes
            time.sleep(10.0)
            break
        if ready:
            break
        time.sleep(0.2)
    print(f"the drawing worker was ready {time.monotonic() - t0:.1f} s after the page was served")
    return server, base


def draw_once(page, url: str, figure: str | None, folder: Path) -> dict:
    """One drawing through the page: the sketched L (figure None) or the built-in figure's PNG."""
    page.goto(url)
    page.wait_for_selector("body[data-ready='1']")
    if figure is None:
        sketch(page, L_MM, steps=20)
    else:
        path = folder / f"{figure}.png"
        imageio.imwrite(path, builtin_figure(figure, (60, 60))[0])
        page.set_input_files("#upload", str(path))
    page.click("#draw")
    page.wait_for_selector("#timing[data-finished-s]", timeout=300_000)
    timing = page.locator("#timing")
    status = page.locator("#status").text_content()
    if status != "drawn.":
        raise SystemExit(f"{figure or 'L'}: {status} {page.locator('#error').text_content()}")
    return {
        "first": float(timing.get_attribute("data-first-stroke-s")),
        "finished": float(timing.get_attribute("data-finished-s")),
        "coverage": float(page.locator("#metric-coverage").text_content()),
        "p95": page.locator("#metric-p95").text_content(),
        "strokes": int(page.locator("#live").get_attribute("data-strokes")),
    }


def main() -> None:
    args = parse()
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        server, url = serve(folder)
        try:
            with sync_playwright() as p:
                browser = launch(p)
                page = browser.new_page(viewport={"width": 1280, "height": 1000})
                rows = []
                for figure in (None, *args.figures):
                    runs = [draw_once(page, url, figure, folder) for _ in range(args.repeats)]
                    if figure is None and args.screenshot is not None:
                        page.wait_for_timeout(300)
                        page.screenshot(path=str(args.screenshot), full_page=True)
                    rows.append((figure or "L (mouse)", runs))
                browser.close()
        finally:
            server.terminate()
            server.wait(timeout=15)
    print(f"{'figure':<12} {'strokes':>7} {'first stroke s (mean / max)':>28} {'finished s (mean / max)':>24} "
          f"{'coverage':>8}  p95 / max")  # fmt: skip
    for name, runs in rows:
        first, done = np.array([r["first"] for r in runs]), np.array([r["finished"] for r in runs])
        print(
            f"{name:<12} {runs[-1]['strokes']:>7} {first.mean():>19.1f} / {first.max():.1f} "
            f"{done.mean():>15.1f} / {done.max():.1f} {min(r['coverage'] for r in runs):>8.3f}  {runs[-1]['p95']}"
        )
    if args.screenshot is not None:
        print(f"wrote {args.screenshot}")


if __name__ == "__main__":
    main()
