"""A page to sketch a figure and watch the robot copy it: `cpgdraw serve-web` (Starlette on uvicorn).

from cpgdraw.web import Jobs, WorkerConfig, create_app
app = create_app(Jobs("runs/web"))      # an ASGI app: uvicorn, or Starlette's TestClient
web.serve("runs/web", port=8000)        # what `cpgdraw serve-web` runs

The page (web/static, no build step) draws on a canvas in the sheet's aspect or uploads a PNG, a JPEG photo
or an SVG; the API under it (web.app) queues the drawing for a worker process (web.worker), which draws it
with drawing.draw_figure and tells each stroke as it is laid, over server-sent events.
"""

from cpgdraw.web.app import create_app
from cpgdraw.web.jobs import Job, Jobs, Retention
from cpgdraw.web.server import is_loopback, serve
from cpgdraw.web.uploads import DrawRequest, UploadError
from cpgdraw.web.worker import WorkerConfig

__all__ = ["DrawRequest", "Job", "Jobs", "Retention", "UploadError", "WorkerConfig", "create_app", "is_loopback",
           "serve"]  # fmt: skip
