"""Attack `cpgdraw serve-web` and `cpgdraw serve-naoqi` on loopback as a program on the same machine would.

Starts both servers as subprocesses (on free ports, in a temporary folder), replays each case below once,
prints a table (case, what a trusting server did, what this one does) and exits 1 if any case does not
hold. Every case is bounded by a timeout; the cases together take a few seconds (the servers' start-up
is apart).

    python benchmarks/attack_servers.py                  # both servers
    python benchmarks/attack_servers.py --only web       # or naoqi
    python benchmarks/attack_servers.py --tree /tmp/old  # another checkout's servers (before a change)

| case                      | holds when                                                               |
|---------------------------|--------------------------------------------------------------------------|
| cross-site POST           | a POST whose Origin is another site (or "null") is refused, 403           |
| DNS rebinding             | a request whose Host is not the server's address is refused, 403          |
| 30 uploads at once        | at most 1 + 8 accepted (the one drawn and the queue's limit)             |
| 20 long lines (SVG)       | refused (413) in under 1 s                                               |
| 2,000 circles (SVG)       | refused (413) in under 1 s                                               |
| DELETE an ended drawing   | 200, and its folder is gone                                              |
| url file                  | mode 0600                                                                |
| no absolute path          | no answer holds the server's folder                                      |
| spoilt job.json           | the server starts; the spoilt folder is skipped                          |
| staging after a kill      | a killed worker's staging folder is gone once the server starts          |
| SIGTERM while drawing     | the drawing is recorded failed, with the reason                          |
| 1e6 s keyframe            | refused in under 0.5 s, the server's peak memory up < 50 MB              |
| target past a limit       | clipped silently: 0 of 40 refused                                        |
| getAngles during a motion | answered in under 0.2 s while another client's 2 s motion runs           |
| killAll                   | the other client's 2 s motion returns within 0.5 s                       |
| bad arguments             | each refused with an ALMotionProxy::... error naming what is wrong       |
| 1,000 subscriber names    | refused past a stated bound                                              |
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import subprocess
import sys
import tempfile
import threading
import time
import urllib.error
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from contextlib import contextmanager
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PNG_L = None  # a small sketch of an L, made once


def parse_args() -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--only", choices=["web", "naoqi"], default=None)
    p.add_argument("--tree", type=Path, default=ROOT, help="the checkout whose servers are attacked")
    p.add_argument("--json", type=Path, default=None, help="also write the rows here")
    return p.parse_args()


# -- the servers -----------------------------------------------------------------------------------------
@contextmanager
def server(tree: Path, command: str, folder: Path, *options: str):
    """`cpgdraw COMMAND --port 0 --url-file F ...` from `tree`; yields (url, process, url file)."""
    url_file = folder / f"{command}.url"
    url_file.unlink(missing_ok=True)  # an earlier server's
    env = {**os.environ, "MUJOCO_GL": "egl", "PYTHONPATH": str(tree)}
    proc = subprocess.Popen([sys.executable, "-m", "cpgdraw.scripts.cli", command, "--port", "0", "--url-file",
                             str(url_file), *options], cwd=tree, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True)  # fmt: skip
    try:
        end = time.monotonic() + 60
        while not url_file.exists() and proc.poll() is None and time.monotonic() < end:
            time.sleep(0.1)
        yield (url_file.read_text().strip() if url_file.exists() else None), proc, url_file
    finally:
        if proc.poll() is None:
            proc.terminate()
            try:
                proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                proc.kill()


def request(url: str, method: str = "GET", body: bytes | None = None, headers: dict | None = None,
            timeout: float = 30.0) -> tuple[int, str, float]:  # fmt: skip
    """(status, body text, seconds) of one HTTP request; status 0 if it did not complete."""
    t0 = time.perf_counter()
    req = urllib.request.Request(url, data=body, method=method, headers=headers or {})
    try:
        with urllib.request.urlopen(req, timeout=timeout) as r:
            return r.status, r.read().decode(errors="replace"), time.perf_counter() - t0
    except urllib.error.HTTPError as e:
        return e.code, e.read().decode(errors="replace"), time.perf_counter() - t0
    except OSError as e:
        return 0, str(e), time.perf_counter() - t0


def multipart(data: bytes, name: str, **fields: str) -> tuple[bytes, dict]:
    boundary = "cpgdrawattack"
    parts = [f'--{boundary}\r\nContent-Disposition: form-data; name="{k}"\r\n\r\n{v}\r\n'.encode()
             for k, v in fields.items()]  # fmt: skip
    parts.append(f'--{boundary}\r\nContent-Disposition: form-data; name="image"; filename="{name}"\r\n'
                 "Content-Type: application/octet-stream\r\n\r\n".encode() + data + b"\r\n")  # fmt: skip
    body = b"".join(parts) + f"--{boundary}--\r\n".encode()
    return body, {"Content-Type": f"multipart/form-data; boundary={boundary}"}


def png_l() -> bytes:
    import io

    import numpy as np
    from PIL import Image

    img = np.full((240, 240), 255, np.uint8)
    img[60:180, 58:64] = 0
    img[174:180, 58:170] = 0
    out = io.BytesIO()
    Image.fromarray(img).save(out, format="PNG")
    return out.getvalue()


def svg(body: str) -> bytes:
    return f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">{body}</svg>'.encode()


LONG_LINES = svg('<path stroke="black" d="' + " ".join(f"M 0 {i} L 4700 {i}" for i in range(20)) + '"/>')
CIRCLES = svg("".join(f'<circle stroke="black" fill="none" cx="{5 + i % 50}" cy="{5 + (i // 50) % 50}" r="0.8"/>'
                      for i in range(2000)))  # fmt: skip


# -- the web server's cases ------------------------------------------------------------------------------
def web_cases(tree: Path, tmp: Path) -> list[tuple[str, str, bool]]:
    rows: list[tuple[str, str, bool]] = []
    out = tmp / "web"
    out.mkdir()
    spoilt = out / "20261201-100000-dead"
    spoilt.mkdir()
    (spoilt / "job.json").write_text(json.dumps({"created": "yesterday", "progress": [1], "status": "done",
        "request": {"sheet_mm": [60, 60], "curves": "arcs", "controller": "cpg", "kind": "picture"}}))  # fmt: skip
    ended = out / "20261201-090000-cafe"
    ended.mkdir()
    (ended / "job.json").write_text(json.dumps({"created": 1.0, "status": "done",
        "request": {"sheet_mm": [60, 60], "curves": "arcs", "controller": "cpg", "kind": "picture"}}))  # fmt: skip
    (ended / "drawing.mp4").write_bytes(b"\0" * 100_000)
    killed = out / "20261201-110000-beef"
    killed.mkdir()
    (out / f".{killed.name}.staging.4242").mkdir()  # what a killed worker's drawing leaves beside its folder
    (killed / "job.json").write_text(json.dumps({"created": 1.0, "status": "running",
        "request": {"sheet_mm": [60, 60], "curves": "arcs", "controller": "cpg", "kind": "picture"}}))  # fmt: skip
    with server(tree, "serve-web", tmp, "--out", str(out), "--video-size", "320", "240") as (url, proc, _):
        said = "started" if url else f"did not start: {proc.stdout.read().strip().splitlines()[-1][:70]!r}"
        rows.append(("spoilt job.json", said, url is not None))
    if url is None:  # the rest measured without it
        (spoilt / "job.json").unlink()
    with server(tree, "serve-web", tmp, "--out", str(out), "--video-size", "320", "240") as (url, proc, url_file):
        base = url.rstrip("/")
        port = base.rsplit(":", 1)[1]
        answers: list[str] = []
        stagings = [p for p in out.iterdir() if ".staging." in p.name]
        rows.append(("staging after a kill", f"{len(stagings)} staging folders left", not stagings))
        mode = url_file.stat().st_mode & 0o777
        rows.append(("url file", f"mode {mode:04o}", mode == 0o600))
        picture = png_l()
        body, headers = multipart(picture, "l.png", sheet_mm="60,60")

        status, text, _ = request(base + "/api/drawings", "POST", body, {**headers, "Origin": "http://evil.example"})
        status_null, _, _ = request(base + "/api/drawings", "POST", body, {**headers, "Origin": "null"})
        answers.append(text)
        rows.append(("cross-site POST", f"{status} (Origin null: {status_null})", status == 403 == status_null))
        status, text, _ = request(base + "/api/drawings", headers={"Host": f"evil.example:{port}"})
        answers.append(text)
        rows.append(("DNS rebinding", f"{status}", status == 403))

        with ThreadPoolExecutor(30) as pool:
            results = list(pool.map(lambda _: request(base + "/api/drawings", "POST", body, headers), range(30)))
        accepted = [json.loads(t)["id"] for s, t, _ in results if s == 202]
        answers += [t for s, t, _ in results if s != 202]
        rows.append(("30 uploads at once", f"{len(accepted)} accepted", len(accepted) <= 9))
        said = [
            json.loads(request(base + f"/api/drawings/{job_id}", "DELETE")[1]).get("status") for job_id in accepted
        ]  # deleted (waiting) or deleting (being drawn): room for the next cases
        end = time.monotonic() + 30
        while any((out / j).exists() for j in accepted) and time.monotonic() < end:
            time.sleep(0.2)
        left = sum((out / j).exists() for j in accepted)
        rows.append(("DELETE waiting and running", f"{', '.join(sorted(set(map(str, said))))}; {left} folders left",
                     left == 0))  # fmt: skip

        for case, data in (("20 long lines (SVG)", LONG_LINES), ("2,000 circles (SVG)", CIRCLES)):
            b, h = multipart(data, "x.svg", sheet_mm="60,60")
            status, text, seconds = request(base + "/api/drawings", "POST", b, h, timeout=120)
            answers.append(text)
            if status == 202:
                accepted.append(json.loads(text)["id"])
                request(base + f"/api/drawings/{accepted[-1]}", "DELETE")
            rows.append((case, f"{status} in {seconds:.2f} s", status in (413, 422) and seconds < 1.0))

        status, text, _ = request(base + f"/api/drawings/{ended.name}", "DELETE")
        gone = not ended.exists()
        rows.append(("DELETE an ended drawing", f"{status}, folder {'gone' if gone else 'kept'}",
                     status == 200 and gone))  # fmt: skip

        b, h = multipart(svg('<path stroke="black" d="M 10 10 L 1e9 90"/>'), "far.svg", sheet_mm="60,60")
        answers.append(request(base + "/api/drawings", "POST", b, h)[1])
        answers.append(request(base + "/api/drawings/none/files/x")[1])
        leaked = [a for a in answers if str(out) in a or str(tmp) in a]
        rows.append(("no absolute path", f"{len(leaked)} answers hold it" + (f": {leaked[0][:80]!r}" if leaked
                     else ""), not leaked))  # fmt: skip

        status, text, _ = request(base + "/api/drawings", "POST", body, headers)
        job_id = json.loads(text)["id"] if status == 202 else None
        end = time.monotonic() + 60
        while job_id and time.monotonic() < end:
            if json.loads(request(base + f"/api/drawings/{job_id}")[1])["status"] == "running":
                break
            time.sleep(0.2)
        time.sleep(1.0)
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=30)
        record = json.loads((out / job_id / "job.json").read_text()) if job_id else {}
        rows.append(("SIGTERM while drawing", f"{record.get('status')}, error {record.get('error')!r}",
                     record.get("status") == "failed" and bool(record.get("error"))))  # fmt: skip
    return rows


# -- the NAOqi server's cases ----------------------------------------------------------------------------
def peak_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    return float("nan")


def timed(fn, timeout: float = 30.0) -> tuple[object, float]:
    """(the result or the exception, seconds); a call still running after `timeout` gives TimeoutError."""
    box: list = []

    def run():
        try:
            box.append(fn())
        except Exception as e:  # noqa: BLE001  (the server's refusal is the answer)
            box.append(e)

    t0 = time.perf_counter()
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout)
    return (box[0] if box else TimeoutError(f"no answer in {timeout:g} s")), time.perf_counter() - t0


SESSIONS: list = []  # a LibQi session closes its socket once collected: they live as long as the script


def connect(url: str):
    import qi

    session = qi.Session()
    session.connect(url)
    SESSIONS.append(session)
    return session


def naoqi_cases(tree: Path, tmp: Path) -> list[tuple[str, str, bool]]:
    rows: list[tuple[str, str, bool]] = []
    with server(tree, "serve-naoqi", tmp, "--naoqi", "2.8") as (url, proc, _):
        motion = connect(url).service("ALMotion")
        motion.wakeUp()
        before = peak_mb(proc.pid)
        answer, seconds = timed(lambda: motion.angleInterpolation("LShoulderRoll", 0.3, 1e6, True), 60)
        grown = peak_mb(proc.pid) - before
        rows.append(("1e6 s keyframe", f"{'refused' if isinstance(answer, Exception) else 'accepted'} in "
                     f"{seconds:.2f} s, peak memory +{grown:.0f} MB",
                     isinstance(answer, Exception) and seconds < 0.5 and grown < 50))  # fmt: skip
        refused = 0
        for i in range(40):  # from starts across the range, to just past either limit, by both calls
            motion.angleInterpolation("LElbowRoll", -0.1 - 1.4 * i / 40, 0.2, True)
            past = -1.6 if i % 2 else 0.0
            if i % 4 < 2:
                answer, _ = timed(lambda past=past: motion.angleInterpolation("LElbowRoll", past, 0.3, True))
            else:
                answer, _ = timed(lambda past=past: motion.setAngles("LElbowRoll", past, 0.5))
            refused += isinstance(answer, Exception)
        rows.append(("target past a limit", f"{refused} of 40 refused", refused == 0))
        bad = {
            "angles a word": lambda: motion.angleInterpolation("LShoulderRoll", "abc", 1.0, True),
            "empty names": lambda: motion.angleInterpolation([], [], [], True),
            "nested names": lambda: motion.getAngles([["LArm"]], True),
            "stiffness a dict": lambda: motion.setStiffnesses("LArm", {"a": 1}),
            "times a list of words": lambda: motion.angleInterpolation("LShoulderRoll", [0.1], ["x"], True),
        }
        said = {k: timed(f)[0] for k, f in bad.items()}
        clear = {k: isinstance(v, Exception) and "ALMotionProxy::" in str(v) for k, v in said.items()}
        rows.append(("bad arguments", f"{sum(clear.values())} of {len(bad)} refused as NAOqi words it; e.g. "
                     f"{' '.join(str(said['angles a word']).split())[:70]!r}", all(clear.values())))  # fmt: skip
        video = connect(url).service("ALVideoDevice")
        refused_at = None
        for i in range(1000):
            answer, _ = timed(lambda i=i: video.subscribeCamera(f"attacker{i}", 1, 0, 11, 5))
            if isinstance(answer, Exception):
                refused_at = i
                break
        rows.append(("1,000 subscriber names", f"refused at the {refused_at + 1}th" if refused_at is not None
                     else "all 1,000 taken", refused_at is not None))  # fmt: skip
    with server(tree, "serve-naoqi", tmp, "--naoqi", "2.8", "--realtime") as (url, proc, _):
        first, second = connect(url).service("ALMotion"), connect(url).service("ALMotion")
        first.wakeUp()
        mover = threading.Thread(target=lambda: timed(lambda: first.angleInterpolation("LShoulderRoll", 0.9, 2.0,
                                                                                       True), 10))  # fmt: skip
        mover.start()
        time.sleep(0.4)
        answer, seconds = timed(lambda: second.getAngles("LArm", True), 10)
        rows.append(("getAngles during a motion", f"answered in {seconds:.2f} s", seconds < 0.2))
        mover.join()
        box = {}
        mover = threading.Thread(target=lambda: box.update(r=timed(lambda: first.angleInterpolation(
            "LShoulderRoll", 0.2, 2.0, True), 10)))  # fmt: skip
        mover.start()
        time.sleep(0.4)
        killed, _ = timed(lambda: second.killAll(), 10)
        t_kill = time.perf_counter()
        mover.join()
        after = time.perf_counter() - t_kill
        ok = not isinstance(killed, Exception) and after < 0.5
        rows.append(("killAll", f"the motion returned {after:.2f} s after it" + (f" ({killed})" if isinstance(
            killed, Exception) else ""), ok))  # fmt: skip
    return rows


def main() -> int:
    args = parse_args()
    rows = []
    with tempfile.TemporaryDirectory(prefix="cpgdraw-attack-") as tmp:
        t0 = time.perf_counter()
        if args.only in (None, "web"):
            rows += web_cases(args.tree, Path(tmp))
        if args.only in (None, "naoqi"):
            rows += naoqi_cases(args.tree, Path(tmp))
        seconds = time.perf_counter() - t0
    width = max(len(r[0]) for r in rows)
    print(f"{'case':<{width}}  holds  what the server did")
    for case, what, holds in rows:
        print(f"{case:<{width}}  {'yes' if holds else 'NO':<5}  {what}")
    print(f"{sum(r[2] for r in rows)} of {len(rows)} hold ({seconds:.0f} s with the servers' start-up)")
    if args.json:
        args.json.write_text(json.dumps([{"case": c, "what": w, "holds": h} for c, w, h in rows], indent=1))
    return 0 if all(r[2] for r in rows) else 1


if __name__ == "__main__":
    sys.exit(main())
