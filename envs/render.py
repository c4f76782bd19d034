"""Offscreen rendering of the scene with ink painted into the board's `paper` texture.

Painting ink into the texture keeps the render cost flat in stroke length (no geom per ink dot).
The texture covers the board; the sheet, an optional pattern picture and the blue corner markers
(also geoms, for viewers that do not run this code) are painted under the ink.
"""

from __future__ import annotations

import json
import os
import threading

from cpgdraw.assets.errors import CpgdrawError

os.environ.setdefault("MUJOCO_GL", "egl")

import cv2
import mujoco
import numpy as np

from cpgdraw.envs.scene import Physics, SheetFrame

FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS

BOARD_RGB = (232, 232, 228)
SHEET_RGB = (255, 255, 255)
INK_RGB = (20, 20, 110)
MARKER_RGB = (13, 38, 217)
MARKER_MM = 6.0
INK_WIDTH_MM = 1.0
_SUB = 4  # cv2 fixed-point bits for sub-pixel line ends
SHELL_GROUP = 2  # geom group of the robot's visual shell (the pen's visual geoms are in group 1)
SHELL_HIDDEN_CAMERAS = ("top",)  # cameras looking down on the sheet: the arm would hide the pen and the ink


class SceneRenderer:
    """Renders named cameras of a scene model; owns the paper texture (sheet, pattern, ink).

    Pixel (u, v) of the texture's sheet area follows the rule of docs/design.md: a w x h pattern covers the
    sheet exactly, pixel (u, v) is sheet point (u W / w, (1 - v / h) H).
    """

    def __init__(self, model: mujoco.MjModel, sheet: SheetFrame, width: int = 640, height: int = 480,
                 samples: int | None = None, paint_px: int | None = None):  # fmt: skip
        """samples: the multisampling of this renderer's offscreen buffer (None: the model's, 4); read when its
        GL context is made, so that the film may render without it and the robot's camera as before.
        paint_px: the side of the paper it paints (sheet, pattern, ink) in pixels (None: the model's texture);
        a model with a smaller texture gets the paper shrunk to it on upload (a film's wide shot)."""
        if width > model.vis.global_.offwidth or height > model.vis.global_.offheight:
            raise CpgdrawError(
                f"render size {width}x{height} exceeds the offscreen buffer "
                f"{model.vis.global_.offwidth}x{model.vis.global_.offheight}"
            )
        self.model, self.sheet = model, sheet
        self.physics = Physics(model)
        self._data = mujoco.MjData(model)
        kept = int(model.vis.quality.offsamples)
        if samples is not None:
            model.vis.quality.offsamples = int(samples)
        try:
            self.renderer = mujoco.Renderer(model, height, width)
        finally:
            model.vis.quality.offsamples = kept
        self._no_shell = mujoco.MjvOption()
        self._no_shell.geomgroup[SHELL_GROUP] = 0
        self.tex_id = model.texture("paper").id
        self._gpu_hw = int(model.tex_height[self.tex_id]), int(model.tex_width[self.tex_id])
        self.tex_h, self.tex_w = (int(paint_px), int(paint_px)) if paint_px else self._gpu_hw  # the painted paper
        geom = model.geom("paper").id
        self.board_half_mm = 1000.0 * model.geom_size[geom, :2]  # along sheet x, sheet y
        self.px_per_mm = self.tex_w / (2 * self.board_half_mm[0])
        self.pattern: np.ndarray | None = None
        self.show_pattern = True
        self._strokes: list[tuple[np.ndarray, np.ndarray]] = []  # every ink trajectory, to repaint
        self.base = self._paint_base()
        self.paper = self.base.copy()
        self.upload()

    # -- texture ------------------------------------------------------------------------------------
    def to_pixels(self, p_mm: np.ndarray) -> np.ndarray:
        """Sheet mm -> texture (column, row) as floats."""
        p_mm = np.asarray(p_mm, dtype=float)
        local_x = p_mm[..., 0] - self.sheet.width_mm / 2 + self.board_half_mm[0]
        local_y = self.board_half_mm[1] - (p_mm[..., 1] - self.sheet.height_mm / 2)
        return np.stack([local_x * self.px_per_mm, local_y * self.tex_h / (2 * self.board_half_mm[1])], axis=-1)

    def _paint_base(self) -> np.ndarray:
        img = np.empty((self.tex_h, self.tex_w, 3), np.uint8)
        img[:] = BOARD_RGB
        (c0, r1), (c1, r0) = self.to_pixels(np.array([[0.0, 0.0], [self.sheet.width_mm, self.sheet.height_mm]]))
        r0, r1, c0, c1 = (int(round(v)) for v in (r0, r1, c0, c1))
        if self.pattern is None or not self.show_pattern:
            img[r0:r1, c0:c1] = SHEET_RGB
        else:
            img[r0:r1, c0:c1] = cv2.resize(self.pattern, (c1 - c0, r1 - r0), interpolation=cv2.INTER_AREA)
        half = MARKER_MM / 2
        for corner in (
            (0, 0),
            (self.sheet.width_mm, 0),
            (self.sheet.width_mm, self.sheet.height_mm),
            (0, self.sheet.height_mm),
        ):
            (a0, b1), (a1, b0) = self.to_pixels(np.array(corner) + np.array([[-half, -half], [half, half]]))
            img[int(round(b0)) : int(round(b1)), int(round(a0)) : int(round(a1))] = MARKER_RGB
        return img

    def set_pattern(self, pattern_rgb: np.ndarray | None) -> None:
        """Put a picture (h, w, 3 uint8) on the sheet, or a blank sheet for None; clears the ink."""
        if pattern_rgb is not None:
            pattern_rgb = np.asarray(pattern_rgb)
            if pattern_rgb.ndim != 3 or pattern_rgb.shape[2] != 3 or pattern_rgb.dtype != np.uint8:
                raise CpgdrawError(
                    f"pattern must be an (h, w, 3) uint8 RGB image, got {pattern_rgb.shape} {pattern_rgb.dtype}"
                )
        self.pattern = pattern_rgb
        self.base = self._paint_base()
        self.clear_ink()

    def clear_ink(self) -> None:
        self._strokes = []
        self.paper = self.base.copy()
        self.upload()

    def set_pattern_visible(self, visible: bool) -> None:
        """Show or hide the pattern under the ink (the ink stays): e.g. a picture of the drawing alone."""
        self.show_pattern = visible
        self.base = self._paint_base()
        self.paper = self.base.copy()
        for tip, inked in self._strokes:
            self._paint(tip, inked)
        self.upload()

    def paint_ink(self, tip_mm: np.ndarray, inked: np.ndarray, upload: bool = True) -> None:
        """Lay ink along consecutive inked samples of one trajectory (T, 2) sheet mm, mask (T,)."""
        tip_mm, inked = np.asarray(tip_mm, dtype=float), np.asarray(inked, dtype=bool)
        if tip_mm.size == 0:
            return
        self._strokes.append((tip_mm.copy(), inked.copy()))
        self._paint(tip_mm, inked)
        if upload:
            self.upload()

    def ink_rect(self, tip_mm: np.ndarray, inked: np.ndarray) -> np.ndarray | None:
        """The texture rectangle (column0, row0, column1, row1) px that painting this ink changes (its width and
        antialiased edge included), or None if none of it is inked."""
        tip_mm, inked = np.asarray(tip_mm, dtype=float), np.asarray(inked, dtype=bool)
        if not inked.any():
            return None
        px = self.to_pixels(tip_mm[inked])
        pad = INK_WIDTH_MM * self.px_per_mm + 2
        return np.concatenate([px.min(axis=0) - pad, px.max(axis=0) + pad])

    def _paint(self, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        px = np.round(self.to_pixels(tip_mm) * (1 << _SUB)).astype(np.int32)
        width = max(1, int(round(INK_WIDTH_MM * self.px_per_mm)))
        both = inked[:-1] & inked[1:]
        for i in np.flatnonzero(both):
            cv2.line(self.paper, tuple(px[i]), tuple(px[i + 1]), INK_RGB, width, cv2.LINE_AA, _SUB)
        for i in np.flatnonzero(inked & ~np.r_[False, both] & ~np.r_[both, False]):  # isolated dots
            cv2.circle(self.paper, tuple(px[i]), width << (_SUB - 1), INK_RGB, -1, cv2.LINE_AA, _SUB)

    def sheet_scan(self) -> np.ndarray:
        """The sheet's part of the paper texture (sheet, pattern if shown, ink): a scan of the drawing."""
        (c0, r1), (c1, r0) = self.to_pixels(np.array([[0.0, 0.0], [self.sheet.width_mm, self.sheet.height_mm]]))
        return self.paper[int(round(r0)) : int(round(r1)), int(round(c0)) : int(round(c1))].copy()

    def upload(self) -> None:
        adr = self.model.tex_adr[self.tex_id]
        h, w = self._gpu_hw
        paper = (
            self.paper
            if (h, w) == self.paper.shape[:2]
            else cv2.resize(self.paper, (w, h), interpolation=cv2.INTER_AREA)
        )
        self.model.tex_data[adr : adr + h * w * 3] = paper.reshape(-1)
        # into this renderer's own GL context: with two renderers (the robot's camera and the film) the current
        # context may be the other's, whose texture would then get this one's paper
        if self.renderer._gl_context is not None:
            self.renderer._gl_context.make_current()
        mujoco.mjr_uploadTexture(self.model, self.renderer._mjr_context, self.tex_id)

    # -- frames ---------------------------------------------------------------------------------------
    def render(self, data: mujoco.MjData, camera: str = "overview") -> np.ndarray:
        option = self._no_shell if camera in SHELL_HIDDEN_CAMERAS else None
        self.renderer.update_scene(data, camera, scene_option=option)
        return self.renderer.render().copy()

    def render_state(self, state: np.ndarray, camera: str = "overview") -> np.ndarray:
        """A frame of a full physics state (e.g. one step of a recorded stroke)."""
        mujoco.mj_setState(self.model, self._data, state, FULL)
        mujoco.mj_forward(self.model, self._data)
        return self.render(self._data, camera)

    def render_pose(self, q_roll, camera: str = "overview", pen_lift_mm: float = 0.0) -> np.ndarray:
        """A frame with the arm at rest at roll angles q_roll and the pen lifted by pen_lift_mm in the hand."""
        self.physics.pose(self._data, q_roll, pen_lift_mm)
        return self.render(self._data, camera)

    @property
    def data(self) -> mujoco.MjData:
        """This renderer's own MjData: what `render(self.data, camera)` shows after a pose or a state is set."""
        return self._data

    def film_stroke(self, states, tip_mm, inked, stride: int, cameras: tuple[str, ...]):
        """Paint a recorded stroke's ink step by step and render every `stride`-th step (and the last):
        yields, frame by frame, one picture per camera (one frame in memory at a time). The ink is laid as
        the pen reaches it."""
        painted = 0
        for k in frame_steps(len(states), stride):
            # the texture is uploaded only when this frame laid ink (6 ms on Mesa: most of a frame's cost)
            self.paint_ink(tip_mm[painted : k + 1], inked[painted : k + 1], upload=bool(inked[painted : k + 1].any()))
            painted = k
            yield [self.render_state(states[k], c) for c in cameras]

    def close(self) -> None:
        self.renderer.close()


def frame_steps(steps: int, stride: int) -> list[int]:
    """The physics steps of a recorded stroke that are filmed: every `stride`-th, and the last."""
    return list(range(stride - 1, steps, stride)) + [steps - 1]


_LENS_MAPS: dict[tuple, tuple[np.ndarray, np.ndarray]] = {}


def distort(image: np.ndarray, k1: float, k2: float, fovy_deg: float) -> np.ndarray:
    """What a lens with radial (Brown) distortion k1, k2 makes of an ideal pinhole render: each output pixel
    at normalised radius r shows the ideal ray at r (1 + k1 r^2 + k2 r^4) inverted, so a pixel at
    normalised x_d sees the scene point x_u with x_d = x_u (1 + k1 r_u^2 + k2 r_u^4). Square pixels, centred
    principal point, focal length from the vertical field of view (as MuJoCo's camera)."""
    if k1 == 0.0 and k2 == 0.0:
        return image
    h, w = image.shape[:2]
    key = (h, w, round(k1, 9), round(k2, 9), round(fovy_deg, 6))
    if key not in _LENS_MAPS:
        f = 0.5 * h / np.tan(np.radians(fovy_deg) / 2)
        K = np.array([[f, 0, (w - 1) / 2], [0, f, (h - 1) / 2], [0, 0, 1]])
        v, u = np.mgrid[0:h, 0:w].astype(np.float32)
        pts = np.stack([u.ravel(), v.ravel()], -1)[:, None]
        ideal = cv2.undistortPoints(pts, K, np.array([k1, k2, 0.0, 0.0]), P=K).reshape(h, w, 2)
        _LENS_MAPS.clear() if len(_LENS_MAPS) > 8 else None
        _LENS_MAPS[key] = (ideal[..., 0].astype(np.float32), ideal[..., 1].astype(np.float32))
    mx, my = _LENS_MAPS[key]
    return cv2.remap(image, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)


def pinhole(model: mujoco.MjModel, data: mujoco.MjData, camera: int, width: int, height: int, world: np.ndarray):
    """(pixels (n, 2) as (column, row) from the top left, depths (n,) m) of world points (n, 3) seen by a camera
    of `width` x `height` pixels: MuJoCo's pinhole, its fovy spanning the height."""
    f = 0.5 * height / np.tan(np.radians(model.cam_fovy[camera]) / 2)
    pos, rot = data.cam_xpos[camera], data.cam_xmat[camera].reshape(3, 3)
    c = (np.asarray(world, float) - pos) @ rot  # camera frame: x right, y up, looking along -z
    depth = -c[:, 2]
    return np.column_stack([0.5 * width + f * c[:, 0] / depth, 0.5 * height - f * c[:, 1] / depth]), depth


def scene_key(sim) -> tuple:
    """What a kept renderer must share with a simulator (`StrokeSimulator`) to render its scene: the sheet and
    the robot variant (its camera, board and arm)."""
    return (sim.sheet.width_mm, sim.sheet.height_mm), json.dumps(sim.robot.to_dict(), sort_keys=True)


class Kept:
    """What is costly to make (a renderer's GL context: 0.3-0.5 s on Mesa), kept by key for the next user of
    the same key; at most `limit` kept, the oldest handed to `dispose` beyond it. Thread-safe."""

    def __init__(self, limit: int, dispose):
        self.limit, self.dispose = int(limit), dispose
        self._items: dict = {}
        self._lock = threading.Lock()

    def take(self, key):
        """The item kept under key (no longer kept), or None."""
        with self._lock:
            return self._items.pop(key, None)

    def keep(self, key, item) -> None:
        with self._lock:
            replaced = self._items.pop(key, None)
            self._items[key] = item
            surplus = max(0, len(self._items) - self.limit)
            gone = [self._items.pop(k) for k in list(self._items)[:surplus]]
        for other in (replaced, *gone):
            if other is not None:
                self.dispose(other)

    def values(self) -> list:
        with self._lock:
            return list(self._items.values())

    def clear(self) -> None:
        """Every kept item disposed of."""
        with self._lock:
            gone, self._items = list(self._items.values()), {}
        for item in gone:
            self.dispose(item)
