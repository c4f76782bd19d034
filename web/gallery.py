"""The drawings on disk under the server's --out: each one's record (`Job`), its id, and what a server finds
there when it starts (earlier drawings, a killed worker's staging, more than the retention keeps).

Each drawing has a folder named by its id, holding the figure as sent, job.json (its state, written when it
is queued and when it ends) and, once drawn, the files of `cpgdraw draw`. A drawing being published is
staged beside it in a hidden `.ID.staging.*` folder (`assets.new_staging`).
"""

from __future__ import annotations

import re
import secrets
import shutil
import time
from dataclasses import dataclass, field
from pathlib import Path

from cpgdraw.assets.io import read_json
from cpgdraw.web.uploads import DrawRequest

__all__ = ["FINAL", "ID_PATTERN", "Job", "Retention", "clean_staging", "load_earlier", "new_folder",
           "over_retention", "without_paths"]  # fmt: skip

FINAL = ("done", "failed", "cancelled")
ID_PATTERN = re.compile(r"^[0-9]{8}-[0-9]{6}-[0-9a-f]{4}(?:[0-9a-f]{8})?$")  # 4 hex digits: before 2026-12-19
ID_RANDOM_BYTES = 6  # 48 random bits after the second: two ids of one second collide once in 2.8e14 pairs
JOB_FORMAT, JOB_VERSION = "cpgdraw.web.job", 1
ABSOLUTE_PATH = re.compile(r"(?<![\w.:/])/(?:[^\s/'\"]+/)+([^\s/'\"]+)")


@dataclass(frozen=True)
class Retention:
    """How many ended drawings --out keeps (the oldest go first, never one queued or being drawn):
    max_drawings of them and max_bytes in all."""

    max_drawings: int = 500
    max_bytes: int = 5 * 1024**3

    def __post_init__(self):
        if self.max_drawings < 1 or self.max_bytes < 1:
            raise ValueError(f"retention must keep at least 1 drawing and 1 byte, got {self}")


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
    delete_asked: bool = False  # DELETE of a running drawing: its folder goes once it has stopped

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

    def size_bytes(self) -> int:
        return sum(p.stat().st_size for p in self.folder.rglob("*") if p.is_file()) if self.folder.is_dir() else 0


def new_folder(out: Path) -> tuple[str, Path]:
    """A new drawing's id and its folder, made (exclusively: an id is never given twice)."""
    while True:
        job_id = f"{time.strftime('%Y%m%d-%H%M%S')}-{secrets.token_hex(ID_RANDOM_BYTES)}"
        try:
            (out / job_id).mkdir()
        except FileExistsError:
            continue
        return job_id, out / job_id


def without_paths(message: str) -> str:
    """A message for a client: every absolute path in it cut to its file's name (the server's folders are
    nobody else's business), on one line."""
    return ABSOLUTE_PATH.sub(r"\1", " ".join(str(message).split()))


def clean_staging(out: Path) -> list[str]:
    """Remove the staging folders a killed worker left in `out`; their names."""
    left = [p for p in out.iterdir() if p.is_dir() and p.name.startswith(".") and ".staging." in p.name]
    for p in left:
        shutil.rmtree(p, ignore_errors=True)
    return [p.name for p in left]


def load_earlier(out: Path, warn) -> list[Job]:
    """The drawings in `out` from earlier runs (one that had not ended then failed with the server); a folder
    whose job.json is spoilt is skipped, and `warn(message)` says which and why."""
    jobs = []
    for folder in sorted(out.iterdir()):
        if not (ID_PATTERN.match(folder.name) and (folder / "job.json").is_file()):
            continue
        try:
            jobs.append(_loaded(folder))
        except (ValueError, KeyError, TypeError, OSError) as e:
            warn(f"skipping {folder.name}: its job.json is spoilt ({type(e).__name__}: {e})")
    return jobs


def _loaded(folder: Path) -> Job:
    doc = read_json(folder / "job.json")
    r = doc["request"]
    request = DrawRequest(tuple(float(v) for v in r["sheet_mm"]), str(r["curves"]), str(r["controller"]),
                          str(r["kind"]), str(r.get("font", "futural")))  # fmt: skip
    if len(request.sheet_mm) != 2:
        raise ValueError(f"sheet_mm {r['sheet_mm']!r} is not W, H")
    lists = {k: doc.get(k) or [] for k in ("warnings", "notes")}
    if not all(isinstance(v, list) for v in lists.values()) or not isinstance(doc.get("times_s") or {}, dict):
        raise TypeError("warnings and notes must be lists, times_s a dict")
    metrics = doc.get("metrics")
    if metrics is not None and not isinstance(metrics, dict):
        raise TypeError(f"metrics must be a dict, got {type(metrics).__name__}")
    status = doc.get("status", "failed")
    job = Job(folder.name, folder, request, float(doc.get("created", 0.0)), str(status),
              float(doc.get("progress", 0.0)), metrics, [str(w) for w in lists["warnings"]],
              None if doc.get("error") is None else str(doc["error"]), dict(doc.get("times_s") or {}),
              [str(n) for n in lists["notes"]])  # fmt: skip
    if job.status not in FINAL:
        job.status, job.error = "failed", "the server stopped before it was drawn"
    return job


def over_retention(ended: list[Job], retention: Retention) -> list[Job]:
    """The ended drawings to remove, oldest first, so that the newest ones fit `retention`."""
    newest_first = sorted(ended, key=lambda j: j.created, reverse=True)
    kept_bytes, remove = 0, []
    for i, job in enumerate(newest_first):
        kept_bytes += job.size_bytes()
        if i >= retention.max_drawings or kept_bytes > retention.max_bytes:
            remove.append(job)
    return remove[::-1]
