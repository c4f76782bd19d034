"""`cpgdraw serve-web`'s server: the app (web.app) on uvicorn, on loopback unless told otherwise, with a token then.

A robot arm must not be driven by whoever is on the network: on any address but loopback every request needs
the token printed at start (and written into --url-file), part of the URL to open.
"""

from __future__ import annotations

import ipaddress
import secrets
import socket
from pathlib import Path

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.assets.io import atomic_write
from cpgdraw.web.app import create_app
from cpgdraw.web.jobs import Jobs, Retention
from cpgdraw.web.uploads import warm_up
from cpgdraw.web.worker import WorkerConfig

__all__ = ["is_loopback", "serve"]


def is_loopback(host: str) -> bool:
    """True for localhost and the loopback addresses (127.0.0.0/8, ::1): only this machine can connect."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def _bound(host: str, port: int) -> socket.socket:
    """A listening socket (port 0: a free one); CpgdrawError with the reason if it cannot be had."""
    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind((host, port))
    except OSError as e:
        raise CpgdrawError(f"cannot listen on {host}:{port}: {e.strerror or e}") from None
    sock.listen(64)
    sock.set_inheritable(True)
    return sock


def serve(out: Path, host: str = "127.0.0.1", port: int = 8000, url_file: Path | None = None,
          worker: WorkerConfig = WorkerConfig(), log=print, retention: Retention = Retention()) -> None:  # fmt: skip
    """Serve the page until Ctrl-C or SIGTERM; the drawings go into folders under `out`, the oldest ended ones
    removed beyond `retention`."""
    import uvicorn

    token = None if is_loopback(host) else secrets.token_urlsafe(18)
    sock = _bound(host, port)
    port = sock.getsockname()[1]
    shown = socket.gethostname() if host in ("0.0.0.0", "::") else host
    shown = f"[{shown}]" if ":" in shown else shown
    url = f"http://{shown}:{port}/" + (f"?token={token}" if token else "")
    robot = f"the NAO at {worker.robot_url}" if worker.robot_url else "a simulated NAO"

    def ready() -> None:
        log(f"serving the drawing page for {robot} at {url}  (drawings in {out}; Ctrl-C stops)", flush=True)
        if token:
            log(f"listening on {host}: every request needs the token above (in the URL, or "
                "'Authorization: Bearer TOKEN')", flush=True)  # fmt: skip
        if url_file is not None:
            atomic_write(url_file, lambda p: p.write_text(url + "\n"), private=True)  # the token is in it

    jobs = Jobs(out, worker, retention=retention, log=lambda message: log(message, flush=True))
    warm_up()  # the first upload's check as quick as the next (the worker's process warms up meanwhile)
    app = create_app(jobs, token, robot, on_ready=ready)
    config = uvicorn.Config(app, log_level="warning", lifespan="on", timeout_graceful_shutdown=2)
    uvicorn.Server(config).run(sockets=[sock])
