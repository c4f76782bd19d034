"""The film of a drawing: a wide shot of the robot at the board beside a close-up of the sheet.

Frames come from recorded physics states during strokes and from kinematic poses during pen-up transfers
(the lifted pen cannot ink, so nothing is lost by not simulating them).
"""

from __future__ import annotations

import queue
import threading
from dataclasses import dataclass
from pathlib import Path

import cv2
import imageio.v2 as imageio
import numpy as np

from envs.render import SceneRenderer
from envs.simulator import StrokeSimulator


@dataclass(frozen=True)
class FilmConfig:
    """width x height is one panel; a frame puts the `cameras` side by side.

    front: the whole robot and the board from the front side (as the paper's Figure 8 photos);
    top: the sheet from above, the right way up (sheet x to the right, y away), the robot's shell hidden so
    that the pen and the ink are seen (SHELL_HIDDEN_CAMERAS in envs.render).
    """

    width: int = 480
    height: int = 360
    cameras: tuple[str, ...] = ("front", "top")
    fps: int = 30
    lift_mm: float = 12.0  # how far the pen is drawn up in the hand between lines (picture only)
    transfer_frames: int = 10
    folder: str | None = None  # stream drawing.mp4 and drawing.gif into this folder: no frame kept in memory
    # the offscreen buffer's multisampling: 0 renders 2.5x faster on Mesa's CPU rasteriser, its edges a
    # little harder (docs/results.md compares the two); 4 is the model's, as the robot's camera renders
    samples: int = 0


FULL_SWING_RAD = 0.5  # a lifted-pen move this long (or longer) is filmed in FilmConfig.transfer_frames frames
QUEUED_FRAMES = 16  # frames waiting for the encoder at most (a 968 x 360 frame is 1 MB)
GIF_FRAMES = 120  # the GIF keeps at most this many half-size frames (every k-th, k doubling as the film grows)


class VideoFiles:
    """drawing.mp4 written frame by frame (FFmpeg), drawing.gif from at most GIF_FRAMES half-size frames,
    final.png: memory stays flat however long the drawing is. The encoding runs on a thread of its own, behind
    a queue of at most QUEUED_FRAMES frames, so that rendering the next frames and encoding these overlap."""

    def __init__(self, folder: Path, fps: int):
        self.folder, self.fps = Path(folder), fps
        self._mp4 = imageio.get_writer(self.folder / "drawing.mp4", format="FFMPEG", fps=fps, macro_block_size=8)
        self._gif: list[np.ndarray] = []
        self._every, self._seen = 2, 0
        self.last: np.ndarray | None = None
        self._queue: queue.Queue = queue.Queue(maxsize=QUEUED_FRAMES)
        self._failed: BaseException | None = None
        self._thread = threading.Thread(target=self._encode, name="cpgdraw-film-encoder", daemon=True)
        self._thread.start()

    def append(self, frame: np.ndarray) -> None:
        if self._failed is not None:
            raise self._failed
        self.last = frame
        self._queue.put(frame)  # blocks while QUEUED_FRAMES wait: memory stays flat

    def _encode(self) -> None:
        while (frame := self._queue.get()) is not None:
            if self._failed is not None:
                continue  # drain: the drawing hears of the failure at its next frame
            try:
                self._mp4.append_data(frame)
                if self._seen % self._every == 0:
                    h, w = frame.shape[:2]
                    self._gif.append(cv2.resize(frame, (w // 2, h // 2), interpolation=cv2.INTER_AREA))
                    if len(self._gif) > GIF_FRAMES:
                        self._gif, self._every = self._gif[::2], self._every * 2
                self._seen += 1
            except BaseException as e:  # FFmpeg gone, the disk full: told to the drawing, not lost on a thread
                self._failed = e

    def _drain(self) -> None:
        if self._thread.is_alive():
            self._queue.put(None)
            self._thread.join()

    def abort(self) -> None:
        self._drain()
        self._mp4.close()
        self._gif = []

    def finish(self) -> list[str]:
        """Close the files; their names."""
        self._drain()
        self._mp4.close()
        if self._failed is not None:
            raise self._failed
        if not self._gif:
            (self.folder / "drawing.mp4").unlink(missing_ok=True)
            return []
        imageio.mimsave(self.folder / "drawing.gif", self._gif, format="GIF", duration=1000 * self._every / self.fps,
                        loop=0)  # fmt: skip
        imageio.imwrite(self.folder / "final.png", self.last, format="png")
        self._gif = []
        return ["drawing.gif", "drawing.mp4", "final.png"]


class Film:
    """Composed frames, kept in `frames` or streamed to `config.folder`; owns a renderer whose paper texture
    gets the same ink as the board."""

    def __init__(self, sim: StrokeSimulator, config: FilmConfig = FilmConfig()):
        self.config = config
        self.renderer = SceneRenderer(sim.model, sim.sheet, config.width, config.height, samples=config.samples)
        self.stride = max(1, int(round(1.0 / (config.fps * sim.model.opt.timestep))))
        self.frames: list[np.ndarray] = []
        self.video = VideoFiles(Path(config.folder), config.fps) if config.folder else None
        self.files: list[str] = []  # written into config.folder once finished

    def _add(self, frame: np.ndarray) -> None:
        if self.video is not None:
            self.video.append(frame)
        else:
            self.frames.append(frame)

    @property
    def last_frame(self) -> np.ndarray | None:
        """The newest frame (streamed or kept), or None before the first: what a live view shows."""
        if self.video is not None:
            return self.video.last
        return self.frames[-1] if self.frames else None

    def finish(self) -> list[str]:
        """Close a streamed film's files (once); their names in config.folder."""
        if self.video is not None:
            self.files, self.video = self.video.finish(), None
        return self.files

    def _compose(self, pictures: list[np.ndarray]) -> np.ndarray:
        if len(pictures) == 1:
            return pictures[0]
        gap = np.full((self.config.height, 8, 3), 40, np.uint8)  # 8: keeps the width a multiple of 8 for MP4
        out = [pictures[0]]
        for p in pictures[1:]:
            out += [gap, p]
        return np.concatenate(out, axis=1)

    def pose(self, q_roll, lifted: bool) -> None:
        lift = self.config.lift_mm if lifted else 0.0
        self._add(self._compose([self.renderer.render_pose(q_roll, c, lift) for c in self.config.cameras]))

    def transfer(self, q_from, q_to) -> None:
        """The lifted pen moving from q_from to q_to (joint-space interpolation), in frames as many as the move
        is long: transfer_frames for a swing of FULL_SWING_RAD or more, one for the few-milliradian moves that
        take up the gear play (a look at the board and the way back are two swings of every stroke)."""
        q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
        share = float(np.max(np.abs(q_to - q_from))) / FULL_SWING_RAD
        frames = int(np.clip(np.ceil(share * self.config.transfer_frames), 1, self.config.transfer_frames))
        for t in np.linspace(0, 1, frames + 1)[1:]:
            self.pose((1 - t) * q_from + t * q_to, lifted=True)

    def stroke(self, states: np.ndarray, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        for pictures in self.renderer.film_stroke(states, tip_mm, inked, self.stride, self.config.cameras):
            self._add(self._compose(pictures))

    def close(self) -> None:
        if self.video is not None:
            self.video.abort()  # an unfinished film: its files go with the staging folder
            self.video = None
        self.renderer.close()
