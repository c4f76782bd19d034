"""The page's server trusts no caller: other pages, rebinding hosts, floods, costly uploads, a spoilt --out.

These run without the drawing worker (Jobs not started: queued drawings wait), so each takes milliseconds.
"""

from __future__ import annotations

import json
import stat
import threading
import time

import pytest

pytest.importorskip("starlette", reason="the [web] extra is not installed")
from starlette.testclient import TestClient

from cpgdraw.assets.io import atomic_write
from cpgdraw.web import Jobs, Retention, create_app
from cpgdraw.web import jobs as web_jobs
from cpgdraw.web.gallery import ID_PATTERN, new_folder, without_paths
from cpgdraw.web.uploads import LIMITS, DrawRequest, UploadError

SQUARE = (b'<svg xmlns="http://www.w3.org/2000/svg" width="60mm" height="60mm" viewBox="0 0 60 60" fill="none" '
          b'stroke="black"><path d="M15 15 H45 V45 H15 Z"/></svg>')  # fmt: skip


def svg_post(client, data: bytes = SQUARE, **headers):
    return client.post("/api/drawings", files={"image": ("f.svg", data, "image/svg+xml")}, headers=headers)


@pytest.fixture
def client(tmp_path):
    return TestClient(create_app(Jobs(tmp_path)))  # Host "testserver", the address TestClient serves


def test_a_post_from_another_page_is_refused_and_one_from_its_own_passes(client):
    for origin in ("http://evil.example", "null", "http://localhost:9999", "https://testserver"):
        r = svg_post(client, Origin=origin)
        assert r.status_code == 403 and "another page" in r.json()["error"], origin
    assert client.get("/api/drawings").json()["drawings"] == []  # nothing was queued
    assert svg_post(client, Origin="http://testserver").status_code == 202  # the page's own
    assert svg_post(client).status_code == 202  # no Origin: curl or a script, not a browser's cross-site form
    assert client.get("/api/info", headers={"Origin": "http://evil.example"}).status_code == 200  # a read


def test_a_request_for_another_host_is_refused_as_dns_rebinding(client):
    for host in ("evil.example", "evil.example:80", "testserver:81", ""):
        r = client.get("/api/drawings", headers={"Host": host})
        assert r.status_code == 403 and "own address" in r.json()["error"], host
    for host in ("localhost", "127.0.0.1", "[::1]", "testserver"):
        assert client.get("/api/info", headers={"Host": host}).status_code == 200, host


def test_the_token_mode_is_unchanged_by_the_origin_gate(tmp_path):
    client = TestClient(create_app(Jobs(tmp_path), token="s3cret"))
    r = client.get("/api/info", headers={"Authorization": "Bearer s3cret", "Host": "nao-lab.local:8000"})
    assert r.status_code == 200  # on the network the Host is whatever name the lab uses


def test_the_queue_limit_holds_when_uploads_arrive_at_once(tmp_path, monkeypatch):
    slow = web_jobs.check_upload

    def check_slowly(*args):
        time.sleep(0.2)  # every upload in its check at the same time: the race a length check loses
        return slow(*args)

    monkeypatch.setattr(web_jobs, "check_upload", check_slowly)
    jobs = Jobs(tmp_path, max_waiting=3)
    outcomes, barrier = [], threading.Barrier(12)

    def submit():
        barrier.wait()
        try:
            outcomes.append(jobs.submit(DrawRequest((60.0, 60.0), kind="svg"), SQUARE).id)
        except UploadError as e:
            outcomes.append(e.status)

    threads = [threading.Thread(target=submit) for _ in range(12)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    accepted = [o for o in outcomes if isinstance(o, str)]
    assert len(accepted) == 3 and outcomes.count(429) == 9
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(accepted)  # the refused left no folder


@pytest.mark.parametrize(("body", "says"), [
    ("".join(f'<line x1="0" y1="{i}" x2="1e6" y2="{i}"/>' for i in range(20)), "mm of path"),
    ("".join(f'<circle cx="{i % 50 + 5}" cy="{i // 50 + 5}" r="0.4"/>' for i in range(2000)), "subpaths"),
    ('<path d="' + " ".join(f"M{i % 50 + 5} 5 l0.01 0" for i in range(400)) + '"/>', "lines, arcs and dots"),
])  # fmt: skip
def test_an_svg_that_would_hold_the_cpu_is_refused_before_it_is_sampled(client, body, says):
    data = ('<svg xmlns="http://www.w3.org/2000/svg" width="60mm" height="60mm" viewBox="0 0 60 60" '
            f'stroke="black" fill="none">{body}</svg>').encode()  # fmt: skip
    start = time.perf_counter()
    r = svg_post(client, data)
    assert r.status_code == 413 and says in r.json()["error"], r.text
    assert time.perf_counter() - start < 1.0
    assert client.get("/api/drawings").json()["drawings"] == []


def test_the_limits_are_published(client):
    limits = client.get("/api/info").json()["limits"]
    assert limits["primitives"] == LIMITS.primitives and limits["figure_mm"] == LIMITS.figure_mm


def test_ended_drawings_beyond_the_retention_are_removed_oldest_first(tmp_path):
    for i in range(5):
        write_job(tmp_path, f"20261201-10000{i}-aaaa", created=float(i), extra_bytes=1000)
    jobs = Jobs(tmp_path, retention=Retention(max_drawings=3), log=lambda m: None)
    assert sorted(j.id[-11:] for j in jobs.all()) == ["100002-aaaa", "100003-aaaa", "100004-aaaa"]
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"20261201-10000{i}-aaaa" for i in (2, 3, 4)]
    jobs = Jobs(tmp_path, retention=Retention(max_bytes=2500), log=lambda m: None)  # two of ~1.3 kB each
    assert [j.id for j in jobs.all()] == ["20261201-100004-aaaa", "20261201-100003-aaaa"]
    with pytest.raises(ValueError, match="at least 1"):
        Retention(max_drawings=0)


def test_a_spoilt_job_folder_is_skipped_with_a_warning_and_staging_is_cleaned(tmp_path):
    write_job(tmp_path, "20261201-100000-aaaa", created=1.0)
    write_job(tmp_path, "20261201-110000-bbbb", created="yesterday")
    write_job(tmp_path, "20261201-120000-cccc", created=2.0, progress=[1])
    (tmp_path / "20261201-130000-dddd").mkdir()
    (tmp_path / "20261201-130000-dddd" / "job.json").write_text("{not json")
    (tmp_path / ".20261201-140000-eeee.staging.x1").mkdir()
    said: list[str] = []
    jobs = Jobs(tmp_path, log=said.append)
    assert [j.id for j in jobs.all()] == ["20261201-100000-aaaa"]
    assert sum("spoilt" in s for s in said) == 3 and any("staging" in s for s in said)
    assert not (tmp_path / ".20261201-140000-eeee.staging.x1").exists()


def test_a_drawing_stopped_with_the_server_is_failed_with_the_reason(tmp_path):
    jobs = Jobs(tmp_path)
    job = jobs.submit(DrawRequest((60.0, 60.0), kind="svg"), SQUARE)
    jobs.stop()
    assert job.status == "failed" and "stopped" in job.error
    assert json.loads((job.folder / "job.json").read_text())["status"] == "failed"


def test_ids_do_not_collide_and_answers_hold_no_path(tmp_path):
    ids = {new_folder(tmp_path)[0] for _ in range(200)}  # 200 in the same second or two
    assert len(ids) == 200 and all(ID_PATTERN.match(i) for i in ids)
    message = f"cannot read {tmp_path}/x/figure.svg: no such file, nor /usr/lib/python3/site.py"
    assert without_paths(message) == "cannot read figure.svg: no such file, nor site.py"
    kept = "a ratio 3/4 and http://localhost:8000/api stay"
    assert without_paths(kept) == kept


def test_a_private_file_is_written_owner_only(tmp_path):
    atomic_write(tmp_path / "url", lambda p: p.write_text("http://127.0.0.1:1/?token=x"), private=True)
    assert stat.S_IMODE((tmp_path / "url").stat().st_mode) == 0o600


def write_job(out, name, created, progress=0.0, extra_bytes=0):
    folder = out / name
    folder.mkdir()
    (folder / "job.json").write_text(json.dumps({"status": "done", "created": created, "progress": progress,
        "request": {"sheet_mm": [60, 60], "curves": "arcs", "controller": "cpg", "kind": "svg"}}))  # fmt: skip
    if extra_bytes:
        (folder / "figure.svg").write_bytes(b" " * extra_bytes)


@pytest.mark.slow  # a drawing worker (a fresh interpreter) and a drawing begun: ~6 s; still run by make test
def test_a_drawing_being_drawn_when_the_server_stops_is_failed_with_the_reason(tmp_path):
    from cpgdraw.web import WorkerConfig

    jobs = Jobs(tmp_path, WorkerConfig(film_width=160, film_height=120), log=lambda m: None)
    jobs.start()
    try:
        assert jobs.ready.wait(60), "the drawing worker did not start"
        job = jobs.submit(DrawRequest((60.0, 60.0), kind="svg"), SQUARE)
        end = time.monotonic() + 60
        while job.status != "running" and time.monotonic() < end:
            time.sleep(0.05)
    finally:
        jobs.stop()  # what SIGTERM or Ctrl-C does through the app's lifespan
    assert job.status == "failed" and "SIGTERM" in job.error
    assert json.loads((job.folder / "job.json").read_text())["error"] == job.error
