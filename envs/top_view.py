"""The film's close-up of the sheet composed, not rendered: the board's paper texture seen by the `top` camera,
and the pen drawn where its geoms are.

The top camera looks straight down on a flat board, so its view of the board is a homography of the paper
texture (the 4 corners of the texture projected through the camera: pinhole, MuJoCo's fovy), times the light
that falls on it (one gain per colour channel, measured once against a render). Over it the pen is drawn from
its visual geoms' poses, lowest part first: each cylinder the hull of its two end circles as the camera sees
them, in the colour a render gives it, its top face a lighter disc. Everything else of the robot is hidden in
this view (the shell, group 2). Rendering the view costs 3-7 ms a frame on Mesa's CPU rasteriser plus 2 ms to
upload the texture when ink was laid; this costs about 1 ms, and `benchmarks/bench_speed.py --compare` shows the two
side by side.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np

from cpgdraw.envs.render import pinhole

PEN_GEOM_GROUP = 1  # the pen's visual geoms (the board's paper is in it too, and is not a cylinder)


class TopView:
    """Compose the `camera` view of `renderer`'s board (a SceneRenderer: its paper texture, model and sheet)."""

    def __init__(self, renderer, camera: str = "top"):
        model = renderer.model
        self.renderer, self.camera = renderer, model.camera(camera).id
        self.width, self.height = renderer.renderer.width, renderer.renderer.height
        self.f = 0.5 * self.height / np.tan(np.radians(model.cam_fovy[self.camera]) / 2)
        paper = model.geom("paper").id
        self._paper = paper
        self._pen = [g for g in range(model.ngeom) if model.geom_group[g] == PEN_GEOM_GROUP
                     and model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER]  # fmt: skip
        self._colours: dict[int, tuple[np.ndarray, np.ndarray]] = {}
        self._gain = np.ones(3)
        self._H: np.ndarray | None = None
        self._lit: np.ndarray | None = None  # the board in its light as last composed
        self._stale: list[np.ndarray] | None = None  # texture rectangles changed since (None: all of it)

    # -- geometry -------------------------------------------------------------------------------------------
    def project(self, data: mujoco.MjData, world: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(pixels (n, 2) as (column, row) from the top left, depths (n,) m) of world points (n, 3)."""
        return pinhole(self.renderer.model, data, self.camera, self.width, self.height, world)

    def _homography(self, data: mujoco.MjData) -> np.ndarray:
        r = self.renderer
        corners_px = np.array([[0, 0], [r.tex_w, 0], [r.tex_w, r.tex_h], [0, r.tex_h]], float)
        sheet_mm = np.column_stack([corners_px[:, 0] / r.px_per_mm - r.board_half_mm[0] + r.sheet.width_mm / 2,
                                    r.sheet.height_mm / 2 + r.board_half_mm[1]
                                    - corners_px[:, 1] * 2 * r.board_half_mm[1] / r.tex_h])  # fmt: skip
        top_z = data.geom_xpos[self._paper][2] + self.renderer.model.geom_size[self._paper][2]
        world = np.column_stack([r.sheet.to_torso(sheet_mm), np.full(4, top_z)])
        image, _ = self.project(data, world)
        return cv2.getPerspectiveTransform(corners_px.astype(np.float32), image.astype(np.float32))

    # -- calibration against a render -----------------------------------------------------------------------
    def calibrate(self, data: mujoco.MjData, rendered: np.ndarray) -> None:
        """The board's light (per channel) and each pen part's colour, from a render of this view at `data`."""
        self._H = self._homography(data)
        board = self._board().astype(float)
        pen = np.zeros(rendered.shape[:2], bool)
        for g in self._pen:
            pen |= self._part_mask(data, g) > 0
        lit = rendered.astype(float)
        # the light's gain where the render is not clipped at white: clipping is applied again when composing
        fair = ~pen[..., None] & (lit < 250) & (board > 20)
        self._gain = np.array([np.median(lit[..., k][fair[..., k]] / board[..., k][fair[..., k]])
                               if fair[..., k].any() else 1.0 for k in range(3)])  # fmt: skip
        above = np.zeros(rendered.shape[:2], bool)
        for g in sorted(self._pen, key=lambda g: -data.geom_xpos[g][2]):  # highest first: what hides the rest
            cap = self._part_mask(data, g, cap=True) > 0
            side = (self._part_mask(data, g) > 0) & ~cap
            self._colours[g] = (_colour(rendered, side & ~above), _colour(rendered, cap & ~above))
            above |= side | cap
        levels = np.arange(256, dtype=float)[:, None] * self._gain[None]  # the light as one lookup per channel
        self._lut = np.clip(np.round(levels), 0, 255).astype(np.uint8).reshape(256, 1, 3)
        self._lit, self._stale = None, None

    # -- composing ------------------------------------------------------------------------------------------
    def _board(self, H: np.ndarray | None = None, size: tuple[int, int] | None = None) -> np.ndarray:
        return cv2.warpPerspective(self.renderer.paper, self._H if H is None else H, size or (self.width, self.height),
                                   flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)  # fmt: skip

    def changed(self, texture_rect: np.ndarray | None = None) -> None:
        """The paper texture changed inside texture_rect (column0, row0, column1, row1) pixels, or anywhere (None):
        the next compose warps that part of the board again, and only that part (a stroke's new ink is a few
        pixels of the 640 x 640 texture; warping and lighting all of it took 1.3 ms a frame)."""
        if texture_rect is None or self._stale is None:
            self._stale = None
        else:
            self._stale.append(np.asarray(texture_rect, float))

    def _lit_board(self) -> np.ndarray:
        """The board in its light, brought up to date where the texture changed."""
        if self._lit is None or self._stale is None:
            self._lit = cv2.LUT(self._board(), self._lut)
        else:
            for c0, r0, c1, r1 in self._stale:
                # bilinear sampling reads one texel beyond: the rectangle grown by 2, its image by 1 pixel
                corners = np.array(
                    [[[c0 - 2, r0 - 2], [c1 + 2, r0 - 2], [c1 + 2, r1 + 2], [c0 - 2, r1 + 2]]], np.float32
                )
                image = cv2.perspectiveTransform(corners, self._H)[0]
                x0, y0 = np.maximum(np.floor(image.min(axis=0)).astype(int) - 1, 0)
                x1, y1 = np.minimum(np.ceil(image.max(axis=0)).astype(int) + 2, (self.width, self.height))
                if x1 > x0 and y1 > y0:
                    shift = np.array([[1.0, 0.0, -x0], [0.0, 1.0, -y0], [0.0, 0.0, 1.0]])
                    part = self._board(shift @ self._H, (int(x1 - x0), int(y1 - y0)))
                    self._lit[y0:y1, x0:x1] = cv2.LUT(part, self._lut)
        self._stale = []
        return self._lit

    def compose(self, data: mujoco.MjData) -> np.ndarray:
        """The view at `data` (forward kinematics done): the board's texture in its light, the pen over it. Tell
        `changed` where the texture changed since the last compose (ink, a new pattern)."""
        if self._H is None:
            raise RuntimeError("TopView.calibrate first")
        image = self._lit_board().copy()
        for g in sorted(self._pen, key=lambda g: data.geom_xpos[g][2]):  # lowest first: higher parts hide them
            side, cap = self._colours.get(g, (DARK, DARK))
            ends, radii = self._ends(data, g)
            _hull(image, ends, radii, side)
            cv2.circle(image, _px(ends[1]), int(round(radii[1] * 16)), tuple(float(v) for v in cap), -1, cv2.LINE_AA, 4)
        return image

    def _ends(self, data: mujoco.MjData, g: int) -> tuple[np.ndarray, np.ndarray]:
        """The projected centres (2, 2) of a cylinder's lower and upper end faces, and their radii in pixels."""
        radius, half = self.renderer.model.geom_size[g][:2]
        axis = data.geom_xmat[g].reshape(3, 3)[:, 2]
        ends = data.geom_xpos[g] + np.outer([-half, half], axis)
        ends = ends[np.argsort(ends[:, 2])]  # lower end first
        px, depth = self.project(data, ends)
        return px, self.f * radius / depth

    def _part_mask(self, data: mujoco.MjData, g: int, cap: bool | None = None) -> np.ndarray:
        mask = np.zeros((self.height, self.width), np.uint8)
        ends, radii = self._ends(data, g)
        if cap:
            cv2.circle(mask, _px(ends[1]), int(round(radii[1] * 16)), 255, -1, cv2.LINE_AA, 4)
        else:
            _hull(mask, ends, radii, 255)
        return mask


DARK = np.array([30.0, 30.0, 35.0])


def _inner(mask: np.ndarray) -> np.ndarray:
    """The mask less its antialiased rim (one pixel)."""
    return cv2.erode(mask.astype(np.uint8), np.ones((3, 3), np.uint8)) > 0


def _colour(image: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """The median colour under the mask, its antialiased rim left out where enough is left (a band seen only as
    a thin ring keeps its rim)."""
    for m in (_inner(mask), mask):
        if m.sum() >= 4:
            return np.median(image[m].astype(float), axis=0)
    return DARK


def _px(p: np.ndarray) -> tuple[int, int]:
    return int(round(p[0] * 16)), int(round(p[1] * 16))  # 4 bits of sub-pixel position for cv2


_ANGLES = np.linspace(0.0, 2 * np.pi, 32, endpoint=False)
_RING = np.column_stack([np.cos(_ANGLES), np.sin(_ANGLES)])  # a circle's outline, 32 points


def _hull(image: np.ndarray, ends: np.ndarray, radii: np.ndarray, colour) -> None:
    """Fill the convex hull of two circles (a cylinder seen from its axis' side) in `colour`."""
    points = np.concatenate([ends[0] + radii[0] * _RING, ends[1] + radii[1] * _RING])
    hull = cv2.convexHull(np.round(points * 16).astype(np.int32))
    value = colour if np.isscalar(colour) else tuple(float(v) for v in colour)
    cv2.fillConvexPoly(image, hull, value, cv2.LINE_AA, 4)
