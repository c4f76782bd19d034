"""A finished drawing's files: result.json, the videos and the pictures, published into a folder together.

Used by `cpgdraw draw`, `write`, `demo`, `bench` and the web page's worker alike: one place knows what a
drawing folder holds (docs/design.md, "File formats").
"""

from __future__ import annotations

import time
from pathlib import Path

import cv2
import imageio.v2 as imageio
import numpy as np

from cpgdraw import assets
from cpgdraw.drawing.figure import Drawing
from cpgdraw.robots.protocol import SimulatorTruth

__all__ = ["VIDEO_FPS", "drawing_files", "result_document", "save_drawing"]

VIDEO_FPS = 30


def save_drawing(
    out: Path, drawing: Drawing, pattern: np.ndarray, figure: str | None = None, staging: Path | None = None
) -> None:
    """Publish result.json, the videos and pictures into `out` together (all new or none), then close
    the drawing's robot. result.json is written last: its timing includes writing the videos. staging: the
    folder a streamed film was written into (`filmed`)."""
    t0 = time.perf_counter()

    def result(path: Path) -> None:
        drawing.timing_s["render"] = time.perf_counter() - t0
        drawing.timing_s["total"] += drawing.timing_s["render"]
        assets.write_json(path, result_document(drawing, figure))

    try:
        assets.publish(out, {**drawing_files(drawing, pattern), "result.json": result}, staging=staging)
    finally:
        drawing.robot.close()


def result_document(drawing: Drawing, figure: str | None) -> dict:
    doc = drawing.to_dict()
    if figure is not None:
        doc["figure"] = figure
    return doc


def _png(image: np.ndarray):
    return lambda path: imageio.imwrite(path, image, format="png")


def drawing_files(drawing: Drawing, pattern: np.ndarray) -> dict:
    """Writers of camera.png, final.png, drawing.mp4, drawing.gif and compare.png (figure | ink | both); a
    streamed film's files are finished where they are."""
    frames = drawing.frames or []
    truth = drawing.robot if isinstance(drawing.robot, SimulatorTruth) else None
    if truth is not None and truth.film is not None:
        truth.film.finish()
    files = {"camera.png": _png(drawing.camera)}
    if frames:
        small = [
            cv2.resize(f, (f.shape[1] * 2 // 3, f.shape[0] * 2 // 3), interpolation=cv2.INTER_AREA) for f in frames[::2]
        ]
        files["final.png"] = _png(frames[-1])
        files["drawing.mp4"] = lambda p: imageio.mimsave(p, frames, format="FFMPEG", fps=VIDEO_FPS, macro_block_size=8)
        files["drawing.gif"] = lambda p: imageio.mimsave(p, small, format="GIF", duration=2000 / VIDEO_FPS, loop=0)
    if truth is not None:  # the simulator's board as a flat scan; a real robot has its camera
        overlay, ink = truth.sheet_scan(with_figure=True), truth.sheet_scan(with_figure=False)
        size = (ink.shape[1] * 2, ink.shape[0] * 2)
        panels = [cv2.resize(p, size, interpolation=cv2.INTER_AREA) for p in (pattern, ink, overlay)]
        gap = np.full((size[1], 8, 3), 160, np.uint8)
        files["compare.png"] = _png(np.concatenate([panels[0], gap, panels[1], gap, panels[2]], axis=1))
    return files
