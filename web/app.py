"""The page and its HTTP API (Starlette): sketch or upload a figure, watch the robot copy it.

  GET    /                                  the page (web/static/index.html)
  GET    /api/info                          the robot, the sheets, the curve modes and controllers offered
  POST   /api/drawings                      multipart: image (PNG, JPEG photo, SVG), sheet_mm "W,H", curves,
                                            controller, kind (auto) -> 202 {"id", "status"}
  GET    /api/drawings                      the gallery: every drawing's summary, newest first
  GET    /api/drawings/{id}                 {"status": queued|running|done|failed|cancelled, "progress",
                                            "metrics", "warnings", "files", "error", ...}
  GET    /api/drawings/{id}/files/{name}    result.json, drawing.mp4, compare.png, camera.png, figure.png, ...
  GET    /api/drawings/{id}/events          server-sent events: running, perceived, stroke, frame, then one of
                                            done, failed, cancelled (the summary), after which the stream ends
  DELETE /api/drawings/{id}                 delete: its upload and files removed -> 200 {"id", "status": "deleted"};
                                            one being drawn is cancelled first -> {"status": "deleting"}
Every refusal is a 4xx with {"error": one line}, and no answer holds a path of the server's. With a token (a
server reachable from the network), every request must carry it: `Authorization: Bearer TOKEN`,
`?token=TOKEN` (the page's URL: it then sets a cookie for the page's own requests), or that cookie. Without one
(a server on loopback), a request must name the server's own address as its Host (a DNS-rebinding page names
its own), and a state-changing one that carries an Origin must come from the server's own page (403 if not:
a page elsewhere in the browser may POST a form cross-site without asking).
"""

from __future__ import annotations

import asyncio
import json
import re
import secrets
from contextlib import asynccontextmanager
from pathlib import Path
from urllib.parse import urlsplit

from starlette.applications import Starlette
from starlette.concurrency import run_in_threadpool
from starlette.exceptions import HTTPException
from starlette.requests import Request
from starlette.responses import FileResponse, JSONResponse, Response, StreamingResponse
from starlette.routing import Mount, Route
from starlette.staticfiles import StaticFiles

from cpgdraw.web.gallery import FINAL, without_paths
from cpgdraw.web.jobs import Jobs
from cpgdraw.web.uploads import CONTROLLERS, CURVES, LIMITS, MAX_UPLOAD_BYTES, SHEETS, UploadError, parse_request

__all__ = ["TOKEN_COOKIE", "create_app"]

STATIC = Path(__file__).resolve().parent / "static"
TOKEN_COOKIE = "cpgdraw_token"
FILE_NAME = re.compile(r"^[A-Za-z0-9_.-]{1,64}$")
MAX_BODY_BYTES = MAX_UPLOAD_BYTES + 64 * 1024  # the upload and the form's few fields
KEEPALIVE_S = 15.0  # a comment line on a quiet event stream, so that proxies keep it open


def create_app(jobs: Jobs, token: str | None = None, robot: str = "a simulated NAO", on_ready=None) -> Starlette:
    """The ASGI app over `jobs` (started with the app, stopped with it). token: required of every request
    (None: none, for a server on loopback). on_ready(): called once the app has started (writes --url-file)."""

    @asynccontextmanager
    async def lifespan(app):
        jobs.start(asyncio.get_running_loop())
        if on_ready is not None:
            on_ready()
        try:
            yield
        finally:
            await run_in_threadpool(jobs.stop)

    api = _Api(jobs, robot)
    routes = [
        Route("/", api.page),
        Route("/api/info", api.info),
        Route("/api/drawings", api.submit, methods=["POST"]),
        Route("/api/drawings", api.gallery),
        Route("/api/drawings/{id}", api.summary),
        Route("/api/drawings/{id}", api.delete, methods=["DELETE"]),
        Route("/api/drawings/{id}/files/{name}", api.file),
        Route("/api/drawings/{id}/events", api.events),
        Mount("/static", StaticFiles(directory=STATIC), name="static"),
    ]
    app = Starlette(routes=routes, lifespan=lifespan,
                    exception_handlers={HTTPException: _http_error, Exception: _server_error})  # fmt: skip
    app = _BodyLimit(app, MAX_BODY_BYTES)
    return _TokenGate(app, token) if token else _OwnOrigin(app)


def error(message: str, status: int) -> JSONResponse:
    return JSONResponse({"error": without_paths(message)}, status_code=status)


def too_large() -> JSONResponse:
    return error(f"the request is over {MAX_BODY_BYTES / 1e6:.1f} MB: uploads are at most "
                 f"{MAX_UPLOAD_BYTES / 1e6:.1f} MB", 413)  # fmt: skip


async def _http_error(request: Request, exc: HTTPException) -> JSONResponse:
    return error(str(exc.detail), exc.status_code)


async def _server_error(request: Request, exc: Exception) -> JSONResponse:
    return error(f"the server failed: {type(exc).__name__}: {exc}", 500)  # the traceback is in the server's log


class _Api:
    def __init__(self, jobs: Jobs, robot: str):
        self.jobs, self.robot = jobs, robot

    async def page(self, request: Request) -> Response:
        response = FileResponse(STATIC / "index.html", headers={"Cache-Control": "no-store"})
        token = request.query_params.get("token")
        if token:  # the gate let it in: the page's own requests (fetch, EventSource, <video>) carry the cookie
            response.set_cookie(TOKEN_COOKIE, token, httponly=True, samesite="strict")
        return response

    async def info(self, request: Request) -> JSONResponse:
        from cpgdraw.perception.hershey import font_names

        return JSONResponse({"robot": self.robot, "sheets": list(SHEETS), "curves": list(CURVES),
                             "controllers": list(CONTROLLERS), "fonts": list(font_names()),
                             "max_upload_bytes": MAX_UPLOAD_BYTES, "limits": LIMITS.to_dict(),
                             "worker_ready": self.jobs.ready.is_set()})  # fmt: skip

    async def submit(self, request: Request) -> JSONResponse:
        if not request.headers.get("content-type", "").startswith("multipart/form-data"):
            return error("the request is not a multipart form (multipart/form-data) with the field 'image'", 400)
        try:
            form = await request.form(max_files=1, max_fields=8, max_part_size=4096)
        except _BodyTooLarge:
            return too_large()
        except HTTPException:
            raise
        except Exception as e:  # noqa: BLE001  (python-multipart's errors: a body that is no form)
            return error(f"the request is not a multipart form with the field 'image': {e}", 400)
        try:
            upload = form.get("image")
            if upload is None or isinstance(upload, str):
                return error("the form has no file field 'image' (a PNG, a JPEG photo or an SVG)", 400)
            data = await upload.read(MAX_UPLOAD_BYTES + 1)
            fields = {k: form.get(k) for k in ("sheet_mm", "curves", "controller", "kind", "font")}
        finally:
            await form.close()
        try:
            draw = parse_request(*(v if isinstance(v, str) else None for v in fields.values()))
            job = await run_in_threadpool(self.jobs.submit, draw, data)  # perceives the upload: off the loop
        except UploadError as e:
            return error(str(e), e.status)
        return JSONResponse({"id": job.id, "status": job.status}, status_code=202,
                            headers={"Location": f"/api/drawings/{job.id}"})  # fmt: skip

    async def gallery(self, request: Request) -> JSONResponse:
        return JSONResponse({"drawings": [job.summary() for job in self.jobs.all()]})

    def _job(self, request: Request):
        job = self.jobs.get(request.path_params["id"])
        if job is None:
            raise HTTPException(404, f"no drawing {request.path_params['id']!r}")
        return job

    async def summary(self, request: Request) -> JSONResponse:
        return JSONResponse(self._job(request).summary())

    async def delete(self, request: Request) -> JSONResponse:
        job = self._job(request)
        return JSONResponse({"id": job.id, "status": await run_in_threadpool(self.jobs.delete, job)})

    async def file(self, request: Request) -> Response:
        job, name = self._job(request), request.path_params["name"]
        if not FILE_NAME.match(name) or name not in job.files():
            raise HTTPException(404, f"drawing {job.id} has no file {name!r} (it has: {', '.join(job.files())})")
        return FileResponse(job.folder / name)

    async def events(self, request: Request) -> StreamingResponse:
        job = self._job(request)
        return StreamingResponse(self._stream(job), media_type="text/event-stream",
                                 headers={"Cache-Control": "no-store", "X-Accel-Buffering": "no"})  # fmt: skip

    async def _stream(self, job):
        q = self.jobs.subscribe(job)
        try:
            yield "retry: 2000\n\n"
            while True:
                try:
                    event, data = await asyncio.wait_for(q.get(), KEEPALIVE_S)
                except TimeoutError:
                    yield ": keep-alive\n\n"
                    continue
                yield f"event: {event}\ndata: {json.dumps(data)}\n\n"
                if event in FINAL:
                    return
        finally:
            self.jobs.unsubscribe(job, q)


class _BodyTooLarge(Exception):
    """A request body that grew past the limit while it was read."""


class _BodyLimit:
    """Pure ASGI: a body over `limit` bytes is refused (413 {"error"}) by its Content-Length before it is read,
    or, sent in chunks, as soon as it passes the limit: memory and disk stay bounded whatever a client sends."""

    def __init__(self, app, limit: int):
        self.app, self.limit = app, limit

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        length = dict(scope["headers"]).get(b"content-length", b"")
        if length.isdigit() and int(length) > self.limit:
            await too_large()(scope, receive, send)
            return
        seen = 0

        async def limited():
            nonlocal seen
            message = await receive()
            seen += len(message.get("body", b""))
            if seen > self.limit:
                raise _BodyTooLarge
            return message

        await self.app(scope, limited, send)


class _TokenGate:
    """Pure ASGI: a request without the server's token gets 401 {"error"} (constant-time comparison)."""

    def __init__(self, app, token: str):
        self.app, self.token = app, token

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http" or self._carries_token(Request(scope)):
            await self.app(scope, receive, send)
            return
        await error("this cpgdraw server needs its token: open the URL it printed (…/?token=…) or send "
                    "'Authorization: Bearer TOKEN'", 401)(scope, receive, send)  # fmt: skip

    def _carries_token(self, request: Request) -> bool:
        auth = request.headers.get("authorization", "")
        given = [auth[7:] if auth.lower().startswith("bearer ") else "", request.query_params.get("token", ""),
                 request.cookies.get(TOKEN_COOKIE, "")]  # fmt: skip
        return any(secrets.compare_digest(g.encode(), self.token.encode()) for g in given if g)


LOOPBACK_NAMES = ("localhost", "127.0.0.1", "::1")
SAFE_METHODS = ("GET", "HEAD", "OPTIONS")


class _OwnOrigin:
    """Pure ASGI, for a server without a token (on loopback): a request whose Host is not this server's address
    (a loopback name or the address it is bound to, at its port) is refused, 403; so is a state-changing one
    whose Origin is another's (another site, or "null"). A client that sends no Origin (curl, a script) is
    not a browser's cross-site request and passes."""

    def __init__(self, app):
        self.app = app

    async def __call__(self, scope, receive, send):
        if scope["type"] == "http":
            refusal = self._refusal(scope)
            if refusal is not None:
                await error(refusal, 403)(scope, receive, send)
                return
        await self.app(scope, receive, send)

    @staticmethod
    def _refusal(scope) -> str | None:
        bound_host, port = scope.get("server") or ("127.0.0.1", 80)
        own = {*LOOPBACK_NAMES, str(bound_host).lower()}
        headers = dict(scope["headers"])
        host = headers.get(b"host", b"").decode("latin-1")
        if _address(f"//{host}", port) not in {(h, port) for h in own}:
            return f"this cpgdraw server answers requests to its own address only, not to Host {host!r}"
        origin = headers.get(b"origin")
        if origin is not None and scope["method"] not in SAFE_METHODS:
            text = origin.decode("latin-1")
            if not text.startswith("http://") or _address(text, port) not in {(h, port) for h in own}:
                return f"a {scope['method']} from another page ({text!r}) is refused: use this server's own page"
        return None


def _address(url: str, default_port: int) -> tuple[str, int] | None:
    """(host, port) of a URL (a Host header as //host:port); None if it is no address."""
    try:
        parts = urlsplit(url)
        return (parts.hostname or "").lower(), parts.port or (80 if url.startswith("http://") else default_port)
    except ValueError:
        return None
