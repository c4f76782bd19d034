"""The page in a real browser: `cpgdraw serve-web` in a subprocess, the distribution's headless Chromium driven by
Playwright. An L drawn with the mouse is copied by the robot; a bad upload shows its reason."""

from __future__ import annotations

from urllib.parse import urlsplit

import pytest

pytest.importorskip("starlette", reason="the [web] extra is not installed")
playwright = pytest.importorskip("playwright.sync_api", reason="playwright is not installed (the dev extra)")

from helpers import served_command

from cpgdraw.web.browser import find_chromium, launch, sketch

pytestmark = pytest.mark.slow  # a server, a worker and a browser: ~10 s; still run by make test


@pytest.fixture(scope="module", params=["0.0.0.0", "127.0.0.1"], ids=["token", "loopback"])
def page_url(request, tmp_path_factory):
    """serve-web on every address (so with its token) or on loopback (no token: the page's own Origin and Host
    are checked instead), small film; yields the page's URL on loopback."""
    if find_chromium() is None:
        pytest.skip("no Chromium on this machine: `make setup` installs Debian's chromium-headless-shell")
    tmp = tmp_path_factory.mktemp("page")
    options = ("--host", request.param, "--video-size", "320", "240", "--out", str(tmp / "out"))
    with served_command(tmp, "serve-web", *options) as url:
        url = urlsplit(url)
        yield f"http://127.0.0.1:{url.port}/" + (f"?{url.query}" if url.query else "")


@pytest.fixture(scope="module")
def browser():
    with playwright.sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


def test_an_l_sketched_with_the_mouse_is_drawn_and_measured_on_the_page(page_url, browser):
    page = browser.new_page(viewport={"width": 1280, "height": 1000})
    errors = []
    page.on("pageerror", lambda e: errors.append(str(e)))
    if "token=" in page_url:
        assert page.goto(page_url.split("?")[0]).status == 401  # without its token the server refuses the page
    else:  # no token: another page's form, sent cross-site by the browser without asking, is refused
        page.set_content(f'<form method="post" enctype="multipart/form-data" action="{page_url}api/drawings">'
                         '<input type="file" name="image"></form>')  # fmt: skip
        with page.expect_navigation() as sent:
            page.evaluate("document.forms[0].submit()")
        assert sent.value.status == 403 and "another page" in page.content()
    page.goto(page_url)
    page.wait_for_selector("body[data-ready='1']")
    sketch(page, [[(15, 45), (15, 15), (40, 15)]])  # an L: down 30 mm, right 25 mm
    page.click("#draw")
    page.wait_for_selector("#timing[data-first-stroke-s]", timeout=60_000)
    assert page.locator("#cancel").is_enabled()  # still drawing: the page answers while the worker draws
    page.wait_for_selector("#timing[data-finished-s]", timeout=90_000)
    assert page.locator("#status").text_content() == "drawn.", page.locator("#error").text_content()
    assert float(page.locator("#metric-coverage").text_content()) >= 0.9
    assert int(page.locator("#live").get_attribute("data-strokes")) >= 2  # each stroke's ink, as it was laid
    assert page.locator("#frame").is_visible() and page.locator("#video").get_attribute("src").endswith("drawing.mp4")
    assert page.locator("#gallery .card").count() == 1  # the refused form queued nothing
    timing = page.locator("#timing")
    first, finished = (float(timing.get_attribute(a)) for a in ("data-first-stroke-s", "data-finished-s"))
    assert 0 < first < finished
    assert not errors
    page.close()


def test_a_bad_upload_shows_its_reason_and_the_page_carries_on(page_url, browser):
    page = browser.new_page()
    page.goto(page_url)
    page.wait_for_selector("body[data-ready='1']")
    page.set_input_files("#upload", files=[{"name": "notes.png", "mimeType": "image/png", "buffer": b"not a png"}])
    page.click("#draw")
    page.wait_for_selector("#error:not([hidden])")
    assert "not an image" in page.locator("#error").text_content()
    assert page.locator("#draw").is_enabled()
    page.click("#clear")  # back to sketching: nothing was queued
    page.click("#draw")
    assert "sketch a figure first" in page.locator("#error").text_content()
    page.close()
