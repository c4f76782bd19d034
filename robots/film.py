"""The film of a drawing: a wide shot of the robot at the board beside a close-up of the sheet.

Frames come from recorded physics states during strokes and from kinematic poses during pen-up transfers
(the lifted pen cannot ink, so nothing is lost by not simulating them).
"""

from __future__ import annotations

import queue
import threading
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.layered import LayeredCamera
from cpgdraw.envs.render import Kept, SceneRenderer, frame_steps, pinhole, scene_key
from cpgdraw.envs.scene import PAPER_PX, load_model
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.envs.top_view import TopView
from cpgdraw.robots.video import VideoFiles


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
    # the close-up composed from the paper texture and the pen's pose (envs.top_view: 0.7 ms against 2.4 ms a
    # render and 2 ms a texture upload; docs/results.md shows both), not rendered
    compose_top: bool = True
    wide_every: int = 2  # the wide shot is rendered every this many frames (at 15 fps), the close-up every frame
    # ... unless nothing in it moved by this many pixels since it was last rendered (a slow stretch of a stroke,
    # the pen at rest): then the one before (the ink in it laid by that render; all of it once the pen is up)
    still_px: float = 1.0
    # the wide shot's paper texture (its ink, 60 px wide there) is uploaded with its renders, at most every this
    # many frames while a stroke lays ink, and once the pen is up (1-5 ms an upload)
    upload_every: int = 4
    # the arm swung out of the camera's view for a look at the board, and back: this many frames each way
    # (a look and its way back are two swings of every stroke: at transfer_frames they were half the film)
    look_frames: int = 3
    # the wide shot's paper texture, square, in texels: it sees the 160 mm board at ~150 px, so 320 texels look as
    # the scene's 640 do there (mipmapped; docs/results.md) and upload in 0.9 ms against 3.2 (a divisor of 640
    # shrinks the painted paper by a box average: 0.07 ms, 1.5 ms for 256)
    wide_paper_px: int = 320
    # the wide shot's still geoms (the robot's body, the table: what no joint moves) rendered once with their
    # depth, each wide picture then only the arm, the pen and the board over them (envs.layered): the same
    # pixels, 3.4 against 5.6 ms a picture (needs samples = 0; else each is rendered whole)
    layered: bool = True

    def __post_init__(self):
        if not 16 <= self.wide_paper_px <= PAPER_PX:
            raise CpgdrawError(f"wide_paper_px must be in [16, {PAPER_PX}], got {self.wide_paper_px}")


FULL_SWING_RAD = 0.5  # a lifted-pen move this long (or longer) is filmed in FilmConfig.transfer_frames frames
STILL_QPOS = 1e-4  # rad (and m for the pen's slide): a stroke's frame that moved less than this, and whose tip
STILL_TIP_MM = 0.05  # moved less than this, shows nothing new
QUEUED_JOBS = 32  # film jobs waiting for the film's thread at most (a stroke's recorded states are ~0.3 MB)


class _Studio:
    """A film's renderer on a thread of its own, serving queued jobs; kept between the films of one scene
    (`KEPT_STUDIOS`): making the renderer (its GL context) and calibrating the close-up costs 0.3-0.5 s on Mesa,
    most of a web drawing's first stroke. A kept studio is handed over with its sheet blank and no ink."""

    def __init__(self, model, sheet, config: FilmConfig):
        self.jobs: queue.Queue = queue.Queue(maxsize=QUEUED_JOBS)
        self.renderer: SceneRenderer | None = None
        self.top: TopView | None = None
        self.layered: dict[str, LayeredCamera] = {}  # the wide shots, their still geoms rendered once
        self.failed: BaseException | None = None
        made = threading.Event()
        self.thread = threading.Thread(target=self._serve, args=(model, sheet, config, made), daemon=True,
                                       name="cpgdraw-film")  # fmt: skip
        self.thread.start()
        made.wait()

    def _serve(self, model, sheet, config: FilmConfig, made: threading.Event) -> None:
        try:
            self.renderer = SceneRenderer(model, sheet, config.width, config.height, samples=config.samples,
                                          paint_px=PAPER_PX)  # fmt: skip
            if config.layered:
                self.layered = {c: LayeredCamera(self.renderer, c) for c in config.cameras if c != "top"}
            if config.compose_top and "top" in config.cameras:
                self.top = TopView(self.renderer)  # its light and the pen's colours from one render
                off_centre = np.array([0.75 * sheet.width_mm, 0.25 * sheet.height_mm])  # the pen's side seen
                self.renderer.physics.pose(self.renderer.data, sheet.joints_for(off_centre), 0.0)
                self.top.calibrate(self.renderer.data, self.renderer.render(self.renderer.data, "top"))
        except BaseException as e:
            self.failed = e
            return
        finally:
            made.set()
        while (job := self.jobs.get()) is not None:
            try:
                job()
            finally:
                self.jobs.task_done()
        self.jobs.task_done()
        self.renderer.close()

    def stop(self) -> None:
        if self.thread.is_alive():
            self.jobs.put(None)
            self.thread.join()


KEPT_STUDIOS = Kept(2, _Studio.stop)


def _scene_key(sim: StrokeSimulator, config: FilmConfig) -> tuple:
    """What a kept studio must share with a film to render it: the scene (sheet, variant) and the panels."""
    return (
        *scene_key(sim),
        config.width,
        config.height,
        config.samples,
        config.compose_top,
        tuple(config.cameras),
        config.wide_paper_px,
        config.layered,
    )


class Film:
    """Composed frames, kept in `frames` or streamed to `config.folder`. Its renderer (with a copy of the model, so
    that its paper texture is its own) lives on a thread of its own: pose, transfer, stroke, paint_ink and
    set_pattern queue their frames' work there (at most QUEUED_JOBS jobs wait: memory stays flat) and return, so
    the drawing goes on while its film is rendered on the other core. `finish` and `frames` wait for the queue;
    an error on the film's thread is raised at the next call. A closed film's renderer and thread serve the next
    film of the same scene (`_Studio`)."""

    def __init__(self, sim: StrokeSimulator, config: FilmConfig = FilmConfig()):
        self.config = config
        self.stride = max(1, int(round(1.0 / (config.fps * sim.model.opt.timestep))))
        self._frames: list[np.ndarray] = []
        self.video = VideoFiles(Path(config.folder), config.fps) if config.folder else None
        self.files: list[str] = []  # written into config.folder once finished
        self._last: np.ndarray | None = None
        self._failed: BaseException | None = None
        self._broken = False  # a job failed: its studio is not kept
        self._wide: dict[str, np.ndarray] = {}
        self._wide_at: dict[str, np.ndarray] = {}  # where the geoms were in each wide shot last rendered
        self._frame_index, self._dirty, self._uploaded_at, self._in_stroke = 0, False, 0, False
        self._key = _scene_key(sim, config)
        studio = KEPT_STUDIOS.take(self._key)
        if studio is None:  # its own model and paper texture (the robot's camera uploads from sim.model's), the
            # texture the size the wide shot sees it at: the close-up is composed from the paper at full size
            model = load_model(sim.sheet, sim.robot, paper_px=config.wide_paper_px)
            # its offscreen buffer the panels' size, not the scene's 1280 x 960: Mesa clears and reads less (the
            # same pixels, 0.7 ms less a render)
            model.vis.global_.offwidth, model.vis.global_.offheight = config.width, config.height
            studio = _Studio(model, sim.sheet, config)
        self._studio, self._jobs = studio, studio.jobs
        self.renderer, self._top = studio.renderer, studio.top
        self._thread = studio.thread
        if studio.failed is not None:
            raise studio.failed

    def _queue(self, job) -> None:
        self._raise()

        def run() -> None:
            if self._failed is None:
                try:
                    job()
                except BaseException as e:  # told to the drawing at its next call
                    self._failed, self._broken = e, True

        self._jobs.put(run)

    def _raise(self) -> None:
        if self._failed is not None:
            failed, self._failed = self._failed, None
            raise failed

    def wait(self) -> None:
        """Until every queued frame is made."""
        if self._thread.is_alive():
            self._jobs.join()
        self._raise()

    def _add(self, frame: np.ndarray) -> None:
        self._last = frame
        if self.video is not None:
            self.video.append(frame)
        else:
            self._frames.append(frame)

    @property
    def frames(self) -> list[np.ndarray]:
        self.wait()
        return self._frames

    @property
    def last_frame(self) -> np.ndarray | None:
        """The newest frame made, or None before the first: what a live view shows."""
        return self._last

    def finish(self) -> list[str]:
        """Close a streamed film's files (once); their names in config.folder."""
        self.wait()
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

    def _pictures(self) -> list[np.ndarray]:
        """One frame's pictures of the renderer's data as it is: the close-up composed (or rendered), the wide
        shot rendered every `wide_every` frames where a geom moved by `still_px` in it, and where the pen is up
        over new ink (the texture uploaded first if ink was laid since and an upload is due)."""
        data, out = self.renderer.data, []
        wide_now = self._frame_index % max(1, self.config.wide_every) == 0
        due = self._frame_index - self._uploaded_at >= self.config.upload_every or not self._in_stroke
        for camera in self.config.cameras:
            if camera == "top" and self._top is not None:
                out.append(self._top.compose(data))
            elif (
                camera not in self._wide
                or (self._dirty and not self._in_stroke)
                or (wide_now and self._moved(data, camera))
            ):
                if self._dirty and due:
                    self.renderer.upload()
                    self._dirty, self._uploaded_at = False, self._frame_index
                layered = self._studio.layered.get(camera)
                self._wide[camera] = self.renderer.render(data, camera) if layered is None else layered.render(data)
                self._wide_at[camera] = self._seen(data, camera)
                out.append(self._wide[camera])
            else:  # at its own rate, and not while nothing in it moved by a pixel (the ink it shows laid by a move)
                out.append(self._wide[camera])
        self._frame_index += 1
        return out

    def _seen(self, data: mujoco.MjData, camera: str) -> np.ndarray:
        """Where the scene's geoms are in a camera's picture (n, 2) px: what its frame shows moves with them."""
        model = self.renderer.model
        return pinhole(model, data, model.camera(camera).id, self.config.width, self.config.height, data.geom_xpos)[0]

    def _moved(self, data: mujoco.MjData, camera: str) -> bool:
        """Whether a geom moved by `still_px` or more in this camera's picture since it was last rendered."""
        return float(np.max(np.abs(self._seen(data, camera) - self._wide_at[camera]))) >= self.config.still_px

    def _ink(self, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        if tip_mm.size:
            self.renderer.paint_ink(tip_mm, inked, upload=False)
            self._dirty = True
            rect = self.renderer.ink_rect(tip_mm, inked)
            if self._top is not None and rect is not None:
                self._top.changed(rect)

    # -- what the robot does (queued) -----------------------------------------------------------------------
    def pose(self, q_roll, lifted: bool) -> None:
        q, lift = np.array(q_roll, float), self.config.lift_mm if lifted else 0.0

        def film() -> None:
            self.renderer.physics.pose(self.renderer.data, q, lift)
            self._add(self._compose(self._pictures()))

        self._queue(film)

    def transfer(self, q_from, q_to, look: bool = False) -> None:
        """The lifted pen moving from q_from to q_to (joint-space interpolation), in frames as many as the move
        is long: transfer_frames for a swing of FULL_SWING_RAD or more, one for the few-milliradian moves that
        take up the gear play; look: a swing out of the camera's view for a look at the board, or back, in at
        most look_frames."""
        q_from, q_to = np.array(q_from, float), np.array(q_to, float)
        most = self.config.look_frames if look else self.config.transfer_frames
        share = float(np.max(np.abs(q_to - q_from))) / FULL_SWING_RAD
        frames = int(np.clip(np.ceil(share * most), 1, max(1, most)))
        for t in np.linspace(0, 1, frames + 1)[1:]:
            self.pose((1 - t) * q_from + t * q_to, lifted=True)

    def stroke(self, states: np.ndarray, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        states, tip_mm, inked = np.array(states), np.array(tip_mm), np.array(inked)

        def film() -> None:  # the ink laid as the pen reaches it; a frame every `stride` physics steps
            r, painted, shown = self.renderer, 0, None
            last = len(states) - 1
            for k in frame_steps(len(states), self.stride):
                self._in_stroke = k < last
                if inked[painted : k + 1].any():
                    self._ink(tip_mm[painted : k + 1], inked[painted : k + 1])
                painted = k
                mujoco.mj_setState(r.model, r.data, states[k], mujoco.mjtState.mjSTATE_FULLPHYSICS)
                # nothing moved (the arm, the pen in the hand, the tip on the sheet: where it stands its ink is
                # laid already): the frame before, not rendered again
                still = shown is not None and np.max(np.abs(r.data.qpos - shown[0])) < STILL_QPOS
                if still and np.linalg.norm(tip_mm[k] - shown[1]) < STILL_TIP_MM and self._last is not None:
                    self._add(self._last)
                    self._frame_index += 1
                    continue
                shown = (r.data.qpos.copy(), tip_mm[k].copy())
                mujoco.mj_forward(r.model, r.data)
                self._add(self._compose(self._pictures()))

        self._queue(film)

    def paint_ink(self, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        """Ink laid without a filmed stroke (a dot where the pen landed): on the film's paper too."""
        tip_mm, inked = np.array(tip_mm), np.array(inked)
        self._queue(lambda: self._ink(tip_mm, inked))

    def set_pattern(self, pattern: np.ndarray | None) -> None:
        """A fresh sheet with this figure printed on it (None: blank), its ink gone."""
        pattern = None if pattern is None else np.array(pattern)

        def fresh() -> None:
            self.renderer.set_pattern(pattern)  # uploads
            if self._top is not None:
                self._top.changed()
            self._dirty = False
            self._wide.clear()

        self._queue(fresh)

    def close(self) -> None:
        if self._studio is None:
            return
        studio, self._studio = self._studio, None
        if studio.thread.is_alive():
            studio.jobs.join()
        if self.video is not None:
            self.video.abort()  # an unfinished film: its files go with the staging folder
            self.video = None
        if self._broken or not studio.thread.is_alive():
            studio.stop()
            return
        _keep(self._key, studio)


def _keep(key: tuple, studio: _Studio) -> None:
    """A closed film's studio kept for the next film of its scene, its sheet blank again."""

    def blank() -> None:
        studio.renderer.set_pattern(None)
        if studio.top is not None:
            studio.top.changed()

    studio.jobs.put(blank)
    studio.jobs.join()
    KEPT_STUDIOS.keep(key, studio)
