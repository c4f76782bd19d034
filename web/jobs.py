"""The queue of drawings behind the page: one drawn at a time by the worker process, the rest waiting.

Each drawing has a folder under the server's --out (its id), holding the figure as sent, job.json (its state,
written when it is queued and when it ends) and, once drawn, the files of `cpgdraw draw` (result.json,
drawing.mp4, compare.png, ...). The folders of earlier runs are the gallery.

Threads: the event loop (requests) and one pump thread (the worker's events, the queue, a worker that died)
share the jobs under one lock; subscribers (server-sent events) are asyncio queues fed with
`call_soon_threadsafe`.
"""

from __future__ import annotations

import asyncio
import multiprocessing as mp
import queue
import re
import secrets
import shutil
import threading
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path

from assets.io import read_json, write_json
from web.uploads import DrawRequest, UploadError, check_upload
from web.worker import WorkerConfig, serve_jobs

__all__ = ["FINAL", "Job", "Jobs"]

FINAL = ("done", "failed", "cancelled")
ID_PATTERN = re.compile(r"^[0-9]{8}-[0-9]{6}-[0-9a-f]{4}$")
MAX_WAITING = 8  # drawings queued behind the one being drawn; more are refused (429) rather than piled up
CANCEL_GRACE_S = 20.0  # a drawing asked to stop that has not within this long: its worker is ended
JOB_FORMAT, JOB_VERSION = "cpgdraw.web.job", 1


@dataclass
class Job:
    id: str
    folder: Path
    request: DrawRequest
    created: float
    status: str = "queued"
    progress: float = 0.0
    metrics: dict | None = None
    warnings: list[str] = field(default_factory=list)
    error: str | None = None
    times_s: dict = field(default_factory=dict)  # from submission: started, first_stroke, finished
    notes: list[str] = field(default_factory=list)  # how it was drawn (a line in pieces), apart from warnings
    history: list[tuple[str, dict]] = field(default_factory=list)  # events for a late subscriber
    subscribers: set = field(default_factory=set)
    cancel_asked: float | None = None

    def files(self) -> list[str]:
        if not self.folder.is_dir():
            return []
        return sorted(p.name for p in self.folder.iterdir() if p.is_file() and not p.name.startswith("."))

    def summary(self) -> dict:
        """GET /api/drawings/{id}."""
        return {"id": self.id, "status": self.status, "progress": round(self.progress, 4), "metrics": self.metrics,
                "warnings": self.warnings, "notes": self.notes, "error": self.error, "files": self.files(),
                "request": self.request.to_dict(), "created": self.created, "times_s": self.times_s}  # fmt: skip

    def record(self) -> dict:
        """job.json."""
        doc = {"format": JOB_FORMAT, "version": JOB_VERSION, **self.summary()}
        doc.pop("files")
        return doc


class Jobs:
    """The drawings of one server: submit, look up, cancel, subscribe; `start()` the worker, `stop()` it."""

    def __init__(self, out: Path, worker: WorkerConfig = WorkerConfig(), max_waiting: int = MAX_WAITING):
        self.out, self.worker_config, self.max_waiting = Path(out), worker, max_waiting
        self.out.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._jobs: dict[str, Job] = {}
        self._waiting: deque[str] = deque()
        self._running: str | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stopping = threading.Event()  # the server is stopping: no job handed out, no worker restarted
        self._pump_done = threading.Event()
        self._ctx = mp.get_context("spawn")  # a fresh interpreter: no threads or sockets of the server inherited
        self._process = self._to_worker = self._events = self._cancel = None
        self._pump: threading.Thread | None = None
        self.ready = threading.Event()
        self._load_earlier()

    # -- the worker ------------------------------------------------------------------------------------

    def start(self, loop: asyncio.AbstractEventLoop | None = None) -> None:
        self._loop = loop
        self._start_worker()
        self._pump = threading.Thread(target=self._pump_events, name="cpgdraw-web-pump", daemon=True)
        self._pump.start()

    def _start_worker(self) -> None:
        self.ready.clear()
        self._to_worker, self._events, self._cancel = self._ctx.Queue(), self._ctx.Queue(), self._ctx.Event()
        queues = (self._to_worker, self._events, self._cancel, self.worker_config)
        self._process = self._ctx.Process(target=serve_jobs, name="cpgdraw-web-worker", daemon=True, args=queues)
        self._process.start()

    def stop(self) -> None:
        """Fail what waits or runs, let the worker finish (the pump still reading its last events, so that no
        pipe stays full), then stop the pump and release the queues."""
        self._stopping.set()  # no job is handed out, no worker restarted
        with self._lock:
            for job_id in [*self._waiting, *([self._running] if self._running else [])]:
                self._finish(self._jobs[job_id], "failed", error="the server stopped before it was drawn")
            self._waiting.clear()
        if self._process is not None:
            self._cancel.set()
            self._to_worker.put(None)
            self._process.join(timeout=10)
            if self._process.is_alive():
                self._process.terminate()
                self._process.join(timeout=5)
        self._pump_done.set()
        if self._pump is not None:
            self._pump.join(timeout=5)
        self._release_queues()

    def _release_queues(self) -> None:
        """Close the worker's queues and drop its event: their semaphores go now, not as leaks at exit."""
        for q in (self._to_worker, self._events):
            if q is not None:
                q.close()
                q.join_thread()
        self._to_worker = self._events = self._cancel = None

    # -- the requests ----------------------------------------------------------------------------------

    def submit(self, request: DrawRequest, data: bytes) -> Job:
        """Check the upload, give it a folder and queue it; UploadError (its status) if it cannot be drawn."""
        with self._lock:
            if len(self._waiting) >= self.max_waiting:
                raise UploadError(f"{len(self._waiting)} drawings are waiting already: try again later", 429)
        job_id = f"{time.strftime('%Y%m%d-%H%M%S')}-{secrets.token_hex(2)}"
        folder = self.out / job_id
        folder.mkdir()
        try:
            resolved, _ = check_upload(data, request, folder)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        job = Job(job_id, folder, resolved, time.time())
        with self._lock:
            self._jobs[job_id] = job
            self._waiting.append(job_id)
            write_json(folder / "job.json", job.record())
            self._dispatch()
        return job

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id) if ID_PATTERN.match(job_id or "") else None

    def all(self) -> list[Job]:
        with self._lock:
            return sorted(self._jobs.values(), key=lambda j: j.created, reverse=True)

    def cancel(self, job: Job) -> bool:
        """Cancel a queued or running drawing; False if it has ended already."""
        with self._lock:
            if job.status in FINAL:
                return False
            if job.id in self._waiting:
                self._waiting.remove(job.id)
                self._finish(job, "cancelled")
            elif job.cancel_asked is None:
                job.cancel_asked = time.monotonic()
                self._cancel.set()
            return True

    def subscribe(self, job: Job) -> asyncio.Queue:
        """An asyncio queue of (event, data): the job's events so far, then each new one."""
        q: asyncio.Queue = asyncio.Queue()
        with self._lock:
            for item in job.history:
                q.put_nowait(item)
            if job.status in FINAL and not any(e in FINAL for e, _ in job.history):
                q.put_nowait((job.status, job.summary()))  # an earlier run's drawing: its end only
            job.subscribers.add(q)
        return q

    def unsubscribe(self, job: Job, q: asyncio.Queue) -> None:
        with self._lock:
            job.subscribers.discard(q)

    # -- the pump thread -------------------------------------------------------------------------------

    def _pump_events(self) -> None:
        while not self._pump_done.is_set():
            try:
                job_id, event, data = self._events.get(timeout=0.25)
            except queue.Empty:
                self._check_worker()
                continue
            except (EOFError, OSError):  # the queue's pipe broke with the worker
                self._check_worker()
                continue
            with self._lock:
                if event == "ready":
                    self.ready.set()
                elif job_id in self._jobs:
                    self._on_event(self._jobs[job_id], event, data)

    def _on_event(self, job: Job, event: str, data: dict) -> None:
        now = time.time() - job.created
        if event == "running":
            job.status, job.times_s["started"] = "running", round(now, 3)
        elif event == "stroke":
            job.progress = data["done"] / max(data["of"], 1)
            job.times_s.setdefault("first_stroke", round(now, 3))
        elif event == "frame":
            job.history = [h for h in job.history if h[0] != "frame"]  # the newest frame only
        elif event == "perceived":
            job.times_s["perceived"] = round(now, 3)
        if event in FINAL:
            self._finish(job, event, data.get("error"), data.get("metrics"), data.get("warnings", []),
                         data.get("notes", []))
            return
        self._tell(job, event, {**data, "progress": round(job.progress, 4)})

    def _finish(self, job: Job, status: str, error=None, metrics=None, warnings=(), notes=()) -> None:
        """End a job: its state written to job.json, subscribers told, the next waiting job started."""
        job.status, job.error, job.metrics, job.warnings = status, error, metrics, list(warnings)
        job.notes = list(notes)
        job.progress = 1.0 if status == "done" else job.progress
        job.times_s["finished"] = round(time.time() - job.created, 3)
        write_json(job.folder / "job.json", job.record())
        self._tell(job, status, job.summary())
        if self._running == job.id:
            self._running = None
            self._dispatch()

    def _tell(self, job: Job, event: str, data: dict) -> None:
        job.history.append((event, data))
        for q in list(job.subscribers):
            if self._loop is not None:
                self._loop.call_soon_threadsafe(q.put_nowait, (event, data))

    def _dispatch(self) -> None:
        """Hand the next waiting job to the worker when it is idle."""
        if self._running is not None or not self._waiting or self._stopping.is_set():
            return
        job = self._jobs[self._waiting.popleft()]
        self._running = job.id
        self._to_worker.put({"id": job.id, "folder": str(job.folder), "request": job.request.to_dict()})

    def _check_worker(self) -> None:
        """A worker that died fails its job and is restarted; one that will not cancel is ended."""
        with self._lock:
            running = self._jobs.get(self._running) if self._running else None
            if running is not None and running.cancel_asked is not None and self._process.is_alive():
                if time.monotonic() - running.cancel_asked > CANCEL_GRACE_S:
                    self._process.terminate()
            if self._process.is_alive() or self._stopping.is_set():
                return
            code = self._process.exitcode
            self._release_queues()
            self._start_worker()
            if running is not None:
                self._running = None
                if running.cancel_asked is not None:
                    self._finish(running, "cancelled")
                else:
                    self._finish(running, "failed", error=f"the drawing worker stopped (exit code {code})")
            self._dispatch()

    # -- the gallery -----------------------------------------------------------------------------------

    def _load_earlier(self) -> None:
        """The drawings in --out from earlier runs; one that had not ended then failed with the server."""
        for folder in sorted(self.out.iterdir()):
            if not (ID_PATTERN.match(folder.name) and (folder / "job.json").is_file()):
                continue
            try:
                doc = read_json(folder / "job.json")
                request = DrawRequest(tuple(doc["request"]["sheet_mm"]), doc["request"]["curves"],
                                      doc["request"]["controller"], doc["request"]["kind"],
                                      doc["request"].get("font", "futural"))  # fmt: skip
            except (ValueError, KeyError, TypeError, OSError):
                continue  # not one of ours, or spoilt: left alone
            job = Job(folder.name, folder, request, float(doc.get("created", 0.0)), doc.get("status", "failed"),
                      float(doc.get("progress", 0.0)), doc.get("metrics"), list(doc.get("warnings") or []),
                      doc.get("error"), dict(doc.get("times_s") or {}), list(doc.get("notes") or []))  # fmt: skip
            if job.status not in FINAL:
                job.status, job.error = "failed", "the server stopped before it was drawn"
            self._jobs[job.id] = job
