"""The drawing worker: a process of its own that draws one queued figure at a time and tells how it goes.

The server (web.jobs) hands it one job at a time on `jobs` and reads what it says on `events`, as tuples
(job id, event, data):
  running    {}                                         the drawing has started
  perceived  {lines, arcs, primitives}                  what the robot saw (lines' and arcs' to_dict())
  stroke     {done, of, trace_mm, start_error_mm, ...}  one stroke's ink, as the pen laid it
  frame      {jpeg: base64}                             the film's newest frame, after each stroke
  message    {text}                                     what a NAO's client tells its user (a wipe asked)
  done       {metrics, warnings, timing}                the files are in the job's folder
  failed     {error}                                    one line
  cancelled  {}
A process (not a thread) keeps MuJoCo's and the planner's work off the server's interpreter, so the page
stays responsive while a figure is drawn, and a drawing that will not stop can be ended by the server.
"""

from __future__ import annotations

import base64
import os
import shutil
import signal
import traceback
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cpgdraw.web.uploads import DrawRequest

TRACE_POINTS = 200  # a stroke's ink sent to the page: every k-th point of the pen's trace, at most this many
FRAME_WIDTH = 480  # the live frame sent after each stroke (the film's two panels, scaled to this width)


class Cancelled(Exception):
    """Raised inside the drawing when the server asked to cancel it."""


@dataclass(frozen=True)
class WorkerConfig:
    """What every drawing of one server shares. robot_url: a NAO over NAOqi (None: a simulated NAO, filmed);
    map_path, arc_map_path, calibration_path: files learned on that robot (None: the shipped ones);
    film_width x film_height: one panel of the film (robots.FilmConfig)."""

    robot_url: str | None = None
    map_path: str | None = None
    arc_map_path: str | None = None
    calibration_path: str | None = None
    film_width: int = 480
    film_height: int = 360


def _warm_up(config: WorkerConfig) -> None:
    """One short line, from a picture, drawn and filmed on a simulated NAO before the first job: the shipped
    map and calibration, the CPG's response cache, the rehearsal's simulators, the renderers and the libraries
    perception loads when it first thins a picture (SciPy's ndimage, skimage) are made once here (1.5 s), not
    in the page's first drawing."""
    import tempfile

    from cpgdraw.drawing import DrawConfig, Picture, draw_figure
    from cpgdraw.perception.patterns import render_pattern
    from cpgdraw.robots import FilmConfig, SimRobot

    with tempfile.TemporaryDirectory(prefix="cpgdraw-warm-up-") as tmp:
        film = FilmConfig(width=config.film_width, height=config.film_height, folder=tmp)
        robot = SimRobot((60.0, 60.0), film=film)
        try:
            picture = render_pattern(np.array([[[20.0, 30.0], [40.0, 30.0]]]), (60.0, 60.0))
            draw_figure(Picture(picture), (60.0, 60.0), robot=robot, config=DrawConfig(probe_mm=0.0))
            robot.film.finish()
        finally:
            robot.close()


def serve_jobs(jobs, events, cancel, config: WorkerConfig) -> None:
    """The worker process's loop: draw each job from `jobs` until None arrives."""
    os.environ.setdefault("MUJOCO_GL", "egl")
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the whole group: the server stops us in order
    from cpgdraw import drawing  # noqa: F401  (the imports cost seconds: paid once, before the first job)

    if config.robot_url is None:
        _warm_up(config)
    events.put(("", "ready", {}))
    while True:
        job = jobs.get()
        if job is None:
            return
        cancel.clear()
        job_id = job["id"]

        def emit(event: str, data: dict, job_id=job_id) -> None:
            events.put((job_id, event, data))

        try:
            emit("running", {})
            emit("done", draw_job(Path(job["folder"]), DrawRequest(**job["request"]), config, emit, cancel))
        except Cancelled:
            emit("cancelled", {})
        except Exception as e:  # noqa: BLE001  (any failure is the job's, never the worker's)
            from cpgdraw.assets.errors import CpgdrawError

            message = " ".join(str(e).split()) if isinstance(e, CpgdrawError) else _unexpected(e)
            emit("failed", {"error": message})


def draw_job(folder: Path, request: DrawRequest, config: WorkerConfig, emit, cancel) -> dict:
    """Draw the figure file in `folder` as `request` asks, telling `emit` as it goes; the drawing's files are
    published into `folder` (drawing.output.save_drawing). Returns the "done" event's data."""
    from cpgdraw import assets
    from cpgdraw.drawing import DrawConfig, draw_figure
    from cpgdraw.drawing.output import VIDEO_FPS, save_drawing
    from cpgdraw.robots import FilmConfig, SimRobot

    figure, pattern = _figure(folder / request.figure_file, request)
    staging = assets.new_staging(folder)
    try:
        if config.robot_url:
            from cpgdraw.robots.naoqi_robot import NaoqiRobot

            def say(*parts, **_) -> None:  # what the client tells its user (a wipe asked aloud): to the page
                emit("message", {"text": " ".join(str(p) for p in parts)})

            robot = NaoqiRobot(config.robot_url, request.sheet_mm, log=say)
        else:
            film = FilmConfig(width=config.film_width, height=config.film_height, fps=VIDEO_FPS, folder=str(staging))
            robot = SimRobot(request.sheet_mm, film=film)
        try:
            watch = _watcher(robot, emit, cancel)
            drawing = draw_figure(figure, request.sheet_mm, robot, drawer=_drawer(request, config),
                                  config=DrawConfig(curves=request.curves), watch=watch)  # fmt: skip
        except BaseException:
            robot.close()
            raise
        if pattern is None:
            pattern = drawing.perception.sheet_rgb if request.kind == "photo" else drawing.camera
        save_drawing(folder, drawing, pattern, None, staging)
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    m = drawing.metrics
    return {"metrics": {k: m[k] for k in ("coverage", "precision", "chamfer_mm", "p95_mm", "max_mm") if k in m},
            "warnings": drawing.warnings, "notes": drawing.notes, "strokes": len(drawing.strokes),
            "lines": len(drawing.lines), "arcs": len(drawing.perception.arcs),
            "timing_s": drawing.timing_s}  # fmt: skip


def _figure(path: Path, request: DrawRequest):
    """(the figure kind to draw, the picture shown beside the ink in compare.png or None: known after)."""
    from cpgdraw.drawing import Photo, Picture, Primitives
    from cpgdraw.perception.images import read_image
    from cpgdraw.perception.svg import read_svg, svg_reference

    if request.kind == "svg":
        return Primitives(read_svg(path, request.sheet_mm), reference=svg_reference(path, request.sheet_mm)), None
    if request.kind == "text":
        from cpgdraw.perception.hershey import hershey_primitives, hershey_reference, hershey_strokes

        strokes = hershey_strokes(path.read_text(encoding="utf-8").strip(), request.font, request.sheet_mm, fit=True)
        return Primitives(hershey_primitives(strokes), reference=hershey_reference(strokes)), None
    image = read_image(path)
    return (Picture(image), image) if request.kind == "picture" else (Photo(image), None)


def _drawer(request: DrawRequest, config: WorkerConfig):
    from cpgdraw.drawing import Drawer
    from cpgdraw.drawing.shipped import map_for
    from cpgdraw.perception.calibration import Calibration
    from cpgdraw.transfer.arc_map import ArcMap

    return Drawer(
        request.controller,
        map_for(config.map_path, "straight", request.sheet_mm),
        Calibration.load(config.calibration_path) if config.calibration_path else None,
        arc_map=ArcMap.load(config.arc_map_path) if config.arc_map_path else None,
    )


def _watcher(robot, emit, cancel):
    """draw_figure's `watch`: each event passed on (a stroke as its decimated ink), the film's newest frame
    after each stroke, and Cancelled raised once the server asked."""
    from cpgdraw.robots import SimulatorTruth

    def watch(event: str, info: dict) -> None:
        if cancel.is_set():
            raise Cancelled
        if event == "perceived":
            emit("perceived", info)
            return
        stroke = info["stroke"]
        shown = stroke.get("truth", stroke)  # the simulated pen's ink where there is one, else the camera's
        trace = np.reshape(shown["trace_mm"], (-1, 2))
        trace = trace[:: max(1, int(np.ceil(len(trace) / TRACE_POINTS)))]
        emit("stroke", {"done": info["done"], "of": info["of"], "trace_mm": np.round(trace, 2).tolist(),
                        "ordered": "truth" in stroke,
                        **{k: shown.get(k) for k in ("start_error_mm", "end_error_mm")},
                        **{k: stroke.get(k) for k in ("line", "arc")}})  # fmt: skip
        film = robot.film if isinstance(robot, SimulatorTruth) else None
        if film is not None and film.last_frame is not None:
            emit("frame", {"jpeg": _jpeg(film.last_frame)})
        if cancel.is_set():
            raise Cancelled

    return watch


def _jpeg(frame: np.ndarray) -> str:
    import cv2

    h, w = frame.shape[:2]
    small = cv2.resize(frame, (FRAME_WIDTH, int(h * FRAME_WIDTH / w)), interpolation=cv2.INTER_AREA)
    ok, data = cv2.imencode(".jpg", cv2.cvtColor(small, cv2.COLOR_RGB2BGR), [cv2.IMWRITE_JPEG_QUALITY, 80])
    return base64.b64encode(data.tobytes()).decode() if ok else ""


def _unexpected(error: Exception) -> str:
    """A failure that is not a refused input: its type, message and where it happened, on one line."""
    where = traceback.extract_tb(error.__traceback__)[-1] if error.__traceback__ else None
    at = f" (at {Path(where.filename).name}:{where.lineno})" if where else ""
    return f"{type(error).__name__}: {' '.join(str(error).split())}{at}"
