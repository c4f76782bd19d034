"""The HTTP API under the page, in this process (Starlette's TestClient), with a real drawing worker."""

from __future__ import annotations

import io
import json
import time

import numpy as np
import pytest
from PIL import Image

pytest.importorskip("starlette", reason="the [web] extra is not installed")
from starlette.testclient import TestClient

from cpgdraw.perception.patterns import render_pattern
from cpgdraw.web import Jobs, WorkerConfig, create_app
from cpgdraw.web.uploads import MAX_UPLOAD_BYTES

L_MM = np.array([[[15, 45], [15, 15]], [[15, 15], [42, 15]]], float)


def png(image: np.ndarray) -> bytes:
    out = io.BytesIO()
    Image.fromarray(image).save(out, format="PNG")
    return out.getvalue()


def post(client, data: bytes, name="figure.png", **fields):
    return client.post("/api/drawings", files={"image": (name, data, "image/png")}, data=fields)


def wait(client, job_id: str, statuses=("done", "failed", "cancelled"), timeout_s=90.0) -> dict:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        doc = client.get(f"/api/drawings/{job_id}").json()
        if doc["status"] in statuses:
            return doc
        time.sleep(0.1)
    raise AssertionError(f"drawing {job_id} still {doc['status']} after {timeout_s} s")


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """The app with its worker process (small film), and the folder the drawings go into."""
    out = tmp_path_factory.mktemp("web")
    jobs = Jobs(out, WorkerConfig(film_width=320, film_height=240))
    with TestClient(create_app(jobs)) as client:
        assert jobs.ready.wait(60), "the drawing worker did not start"
        yield client, jobs, out


def test_an_l_is_drawn_and_its_files_and_events_are_served(served):
    client, jobs, out = served
    r = post(client, png(render_pattern(L_MM)), sheet_mm="60,60", curves="arcs", controller="cpg")
    assert r.status_code == 202 and r.headers["location"] == f"/api/drawings/{r.json()['id']}"
    job_id = r.json()["id"]
    doc = wait(client, job_id)
    assert doc["status"] == "done", doc
    assert doc["metrics"]["coverage"] >= 0.9 and doc["metrics"]["p95_mm"] < 1.0
    assert {"result.json", "drawing.mp4", "compare.png", "camera.png", "figure.png", "job.json"} <= set(doc["files"])
    result = client.get(f"/api/drawings/{job_id}/files/result.json").json()
    assert result["format"] == "cpgdraw.drawing" and len(result["strokes"]) >= 2
    assert client.get(f"/api/drawings/{job_id}/files/drawing.mp4").content[4:8] == b"ftyp"  # an MP4
    # the events, replayed after the end: in order, each stroke's ink on the sheet, the summary last
    stream = client.get(f"/api/drawings/{job_id}/events")
    assert stream.headers["content-type"].startswith("text/event-stream")
    events = [line[7:] for line in stream.text.splitlines() if line.startswith("event: ")]
    assert events[:2] == ["running", "perceived"] and events[-1] == "done"
    assert events.count("stroke") == len(result["strokes"]) and "frame" in events
    data = [json.loads(line[6:]) for line in stream.text.splitlines() if line.startswith("data: ")]
    strokes = [d for e, d in zip(events, data) if e == "stroke"]
    assert strokes[-1]["done"] == strokes[-1]["of"] == 2 and strokes[-1]["progress"] == 1.0
    ink = np.concatenate([np.array(s["trace_mm"]) for s in strokes])
    assert ink.min() > 10 and ink.max() < 50  # the L's ink, in sheet mm
    gallery = client.get("/api/drawings").json()["drawings"]
    assert job_id in [d["id"] for d in gallery]
    assert json.loads((out / job_id / "job.json").read_text())["status"] == "done"
    assert client.delete(f"/api/drawings/{job_id}").json()["status"] == "deleted"  # ended: removed now
    assert client.get(f"/api/drawings/{job_id}").status_code == 404 and not (out / job_id).exists()


@pytest.mark.parametrize(
    "data, fields, status, says",
    [
        (b"", {}, 400, "empty"),
        (b"hello, not a picture", {}, 400, "not an image"),
        (b"<svg xmlns='http://www.w3.org/2000/svg'><broken", {}, 422, "svg"),
        (b"x" * (MAX_UPLOAD_BYTES + 10), {}, 413, "MB"),
        ("wide", {}, 422, "aspect"),
        ("blank", {}, 422, "no lines"),
        ("off", {}, 422, "runs off"),
        ("L", {"sheet_mm": "80,80"}, 400, "sheet_mm must be one of"),
        ("L", {"curves": "splines"}, 400, "curves must be one of"),
        ("L", {"controller": "rl"}, 400, "controller must be one of"),
    ],
)
def test_bad_uploads_get_a_4xx_with_one_line_and_nothing_is_queued(served, data, fields, status, says):
    client, jobs, out = served
    pictures = {"wide": np.full((100, 300, 3), 255, np.uint8), "blank": np.full((400, 400, 3), 255, np.uint8),
                "off": render_pattern(np.array([[[0.5, 30], [30, 30]]])), "L": render_pattern(L_MM)}  # fmt: skip
    before = set(p.name for p in out.iterdir())
    r = post(client, png(pictures[data]) if isinstance(data, str) else data, **fields)
    assert r.status_code == status, r.text
    message = r.json()["error"]
    assert says.lower() in message.lower() and "\n" not in message
    assert set(p.name for p in out.iterdir()) == before  # no folder left for a refused upload
    assert client.get("/api/info").status_code == 200  # the server is still up


def test_a_text_is_written_in_the_hershey_font_asked_for(served):
    client, jobs, out = served
    assert "scripts" in client.get("/api/info").json()["fonts"]
    r = post(client, b"i", name="text.txt", kind="text", font="scripts", sheet_mm="60,60")  # a stroke and a dot
    assert r.status_code == 202, r.text
    doc = wait(client, r.json()["id"])
    assert doc["status"] == "done", doc
    result = client.get(f"/api/drawings/{doc['id']}/files/result.json").json()
    assert result["reference"]["kind"] == "font" and result["metrics"]["coverage"] > 0.98
    for data, fields, says in ((b"Hi", {"kind": "text", "font": "comic"}, "font must be a Hershey font"),
                               ("x" * 61, {"kind": "text"}, "at most 60 characters"),
                               (b"\xff\xfe", {"kind": "text"}, "not UTF-8")):  # fmt: skip
        r = post(client, data.encode() if isinstance(data, str) else data, name="text.txt", **fields)
        assert r.status_code in (400, 413) and says in r.json()["error"], r.text


def test_requests_that_are_no_drawing_are_refused_in_one_line(served):
    client, _, _ = served
    assert client.post("/api/drawings", data={"sheet_mm": "60,60"}).status_code == 400  # no image field
    r = client.post("/api/drawings", content=b"{}", headers={"content-type": "application/json"})
    assert r.status_code == 400 and "multipart" in r.json()["error"]
    assert client.get("/api/drawings/20990101-000000-abcd").status_code == 404
    assert client.get("/api/drawings/../../etc/passwd").status_code == 404
    assert "error" in client.get("/api/nothing").json()
    r = client.post("/api/drawings", content=b"x" * (MAX_UPLOAD_BYTES + 200_000),
                    headers={"content-type": "multipart/form-data; boundary=b"})  # fmt: skip
    assert r.status_code == 413 and "MB" in r.json()["error"]


def gone(client, job_id: str, timeout_s=30.0) -> bool:
    end = time.monotonic() + timeout_s
    while time.monotonic() < end:
        if client.get(f"/api/drawings/{job_id}").status_code == 404:
            return True
        time.sleep(0.1)
    return False


def test_a_queued_drawing_and_a_running_one_are_deleted_with_their_files(served):
    client, jobs, out = served
    picture = png(render_pattern(L_MM))
    first, second = (post(client, picture).json()["id"] for _ in range(2))
    assert (out / second / "figure.png").is_file()
    r = client.delete(f"/api/drawings/{second}")
    assert r.status_code == 200 and r.json()["status"] == "deleted"  # it was waiting: removed at once
    assert client.get(f"/api/drawings/{second}").status_code == 404 and not (out / second).exists()
    wait(client, first, statuses=("running",))
    assert client.delete(f"/api/drawings/{first}").json()["status"] == "deleting"
    assert gone(client, first) and not (out / first).exists()  # cancelled at its next stroke, then removed
    third = post(client, picture).json()["id"]  # the worker is still up
    assert wait(client, third)["status"] == "done"


def test_a_token_is_required_of_every_request_when_one_is_set(tmp_path):
    client = TestClient(create_app(Jobs(tmp_path), token="s3cret"))  # no lifespan: no worker for these requests
    r = client.get("/api/info")
    assert r.status_code == 401 and "token" in r.json()["error"]
    assert client.get("/api/info", headers={"Authorization": "Bearer wrong"}).status_code == 401
    assert client.get("/api/info", headers={"Authorization": "Bearer s3cret"}).status_code == 200
    page = client.get("/?token=s3cret")
    assert page.status_code == 200 and "<canvas" in page.text and "cpgdraw_token" in page.headers["set-cookie"]
    assert client.get("/api/drawings").status_code == 200  # the cookie the page set


def test_earlier_drawings_are_the_gallery_and_an_unfinished_one_failed(tmp_path):
    for name, status in (("20261201-100000-aaaa", "done"), ("20261201-110000-bbbb", "running")):
        (tmp_path / name).mkdir()
        (tmp_path / name / "job.json").write_text(json.dumps({"status": status, "created": 1.0, "metrics": None,
            "request": {"sheet_mm": [60, 60], "curves": "arcs", "controller": "cpg", "kind": "picture"}}))  # fmt: skip
    (tmp_path / "not-a-drawing").mkdir()
    client = TestClient(create_app(Jobs(tmp_path)))
    gallery = {d["id"]: d for d in client.get("/api/drawings").json()["drawings"]}
    assert set(gallery) == {"20261201-100000-aaaa", "20261201-110000-bbbb"}
    unfinished = gallery["20261201-110000-bbbb"]
    assert unfinished["status"] == "failed" and "stopped" in unfinished["error"]


@pytest.mark.slow  # a served NAO, a worker and a drawing measured by the camera: ~10 s; still run by make test
def test_with_a_robot_url_the_worker_draws_on_that_nao_over_naoqi(tmp_path):
    pytest.importorskip("qi", reason="the [nao] extra is not installed")
    from helpers import served_cli

    with served_cli(tmp_path, "--fast", "--no-truth") as url:
        jobs = Jobs(tmp_path / "out", WorkerConfig(robot_url=url))
        with TestClient(create_app(jobs, robot=url)) as client:
            assert client.get("/api/info").json()["robot"] == url
            job_id = post(client, png(render_pattern(L_MM))).json()["id"]
            doc = wait(client, job_id, timeout_s=120)
    assert doc["status"] == "done", doc
    assert doc["metrics"]["coverage"] >= 0.9  # the ink as the NAO's camera saw it after each stroke
    assert "drawing.mp4" not in doc["files"] and "result.json" in doc["files"]  # nobody films a real NAO


def test_serve_web_refuses_bad_options_in_one_line(tmp_path):
    from helpers import cli

    r = cli("serve-web", "--video-size", "100", "101", "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "multiples of 8" in r.stderr
    r = cli("serve-web", "--map", str(tmp_path / "missing.json"), "--out", str(tmp_path / "o"))
    assert r.returncode == 2 and "is not a file" in r.stderr
    r = cli("serve-web", "--port", "70000")
    assert r.returncode == 2 and "port" in r.stderr
