"""The queue of drawings behind the page: one drawn at a time by the worker process, the rest waiting.

Each drawing has a folder under the server's --out (web.gallery); the folders of earlier runs are the gallery,
kept within a `Retention` (the oldest ended drawings go first). A slot in the queue is taken under the lock
before an upload is perceived, so the queue's limit holds however many uploads arrive at once.

Threads: the event loop (requests) and one pump thread (the worker's events, the queue, a worker that died)
share the jobs under one lock; subscribers (server-sent events) are asyncio queues fed with
`call_soon_threadsafe`.
"""

from __future__ import annotations

import asyncio
import multiprocessing as mp
import queue
import shutil
import threading
import time
from collections import deque
from pathlib import Path

from cpgdraw.assets.io import write_json
from cpgdraw.web import gallery
from cpgdraw.web.gallery import FINAL, ID_PATTERN, Job, Retention, without_paths
from cpgdraw.web.uploads import DrawRequest, UploadError, check_upload
from cpgdraw.web.worker import WorkerConfig, serve_jobs

__all__ = ["FINAL", "Job", "Jobs", "Retention"]

MAX_WAITING = 8  # drawings queued behind the one being drawn; more are refused (429) rather than piled up
CANCEL_GRACE_S = 20.0  # a drawing asked to stop that has not within this long: its worker is ended


class Jobs:
    """The drawings of one server: submit, look up, cancel, subscribe; `start()` the worker, `stop()` it."""

    def __init__(self, out: Path, worker: WorkerConfig = WorkerConfig(), max_waiting: int = MAX_WAITING,
                 retention: Retention = Retention(), log=print):  # fmt: skip
        self.out, self.worker_config, self.max_waiting = Path(out), worker, max_waiting
        self.retention, self.log = retention, log
        self.out.mkdir(parents=True, exist_ok=True)
        self._lock = threading.RLock()
        self._jobs: dict[str, Job] = {}
        self._waiting: deque[str] = deque()
        self._reserved = 0  # slots taken by uploads being checked: counted against max_waiting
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
            for job_id in self._waiting:
                self._finish(self._jobs[job_id], "failed", error="the server stopped before it was drawn")
            if self._running:  # SIGTERM or Ctrl-C: what the worker says after this (cancelled) is not heard
                self._finish(
                    self._jobs[self._running],
                    "failed",
                    error="the server was stopped (SIGTERM or Ctrl-C) while it was being drawn",
                )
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
        """Check the upload, give it a folder and queue it; UploadError (its status) if it cannot be drawn.
        The queue's slot is taken before the check (which perceives the upload, off the lock) and given back
        if the upload is refused."""
        with self._lock:
            if len(self._waiting) + self._reserved >= self.max_waiting:
                raise UploadError(f"{self.max_waiting} drawings are waiting already: try again later", 429)
            self._reserved += 1
        try:
            job_id, folder = gallery.new_folder(self.out)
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
        finally:
            with self._lock:
                self._reserved -= 1
        return job

    def get(self, job_id: str) -> Job | None:
        with self._lock:
            return self._jobs.get(job_id) if ID_PATTERN.match(job_id or "") else None

    def all(self) -> list[Job]:
        with self._lock:
            return sorted(self._jobs.values(), key=lambda j: j.created, reverse=True)

    def delete(self, job: Job) -> str:
        """DELETE: a drawing that has ended or waits is removed now (its upload and outputs with it): "deleted";
        one being drawn is cancelled and removed once it has stopped: "deleting"."""
        with self._lock:
            if job.status not in FINAL and job.id in self._waiting:
                self._waiting.remove(job.id)
                self._finish(job, "cancelled")
            if job.status in FINAL:
                self._remove(job)
                return "deleted"
            job.delete_asked = True
            if job.cancel_asked is None:
                job.cancel_asked = time.monotonic()
                self._cancel.set()
            return "deleting"

    def _remove(self, job: Job) -> None:
        self._jobs.pop(job.id, None)
        shutil.rmtree(job.folder, ignore_errors=True)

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
                elif job_id in self._jobs and self._jobs[job_id].status not in FINAL:  # ended: e.g. stopped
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
            self._finish(
                job, event, data.get("error"), data.get("metrics"), data.get("warnings", []), data.get("notes", [])
            )
            return
        self._tell(job, event, {**data, "progress": round(job.progress, 4)})

    def _finish(self, job: Job, status: str, error=None, metrics=None, warnings=(), notes=()) -> None:
        """End a job: its state written to job.json, subscribers told, the next waiting job started; a job
        whose DELETE came while it was drawn removed, and the oldest beyond the retention."""
        error = None if error is None else without_paths(error)
        job.status, job.error, job.metrics, job.warnings = status, error, metrics, list(warnings)
        job.notes = list(notes)
        job.progress = 1.0 if status == "done" else job.progress
        job.times_s["finished"] = round(time.time() - job.created, 3)
        write_json(job.folder / "job.json", job.record())
        self._tell(job, status, job.summary())
        if job.delete_asked:
            self._remove(job)
        self._retain()
        if self._running == job.id:
            self._running = None
            self._dispatch()

    def _retain(self) -> None:
        for old in gallery.over_retention([j for j in self._jobs.values() if j.status in FINAL], self.retention):
            self._remove(old)

    def _tell(self, job: Job, event: str, data: dict) -> None:
        job.history.append((event, data))
        for q in list(job.subscribers):
            if self._loop is not None:
                self._loop.call_soon_threadsafe(q.put_nowait, (event, data))

    def _dispatch(self) -> None:
        """Hand the next waiting job to the worker when it is idle (before `start()`, jobs wait)."""
        if self._running is not None or not self._waiting or self._stopping.is_set() or self._to_worker is None:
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
        """The drawings in --out from earlier runs (web.gallery), a killed worker's staging removed."""
        for name in gallery.clean_staging(self.out):
            self.log(f"removed {name}: a drawing's staging that a stopped worker left")
        for job in gallery.load_earlier(self.out, lambda message: self.log(f"warning: {message}")):
            self._jobs[job.id] = job
        self._retain()
