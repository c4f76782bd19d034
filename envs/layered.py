"""A fixed camera's pictures with the scene's still part rendered once: the same pixels, for the moving part's cost.

A film's wide shot sees the whole robot, the table and the board, and only the arm, the pen and the paper's ink
change. Mesa's CPU rasteriser spends most of a 480 x 360 picture on the geoms' triangles (the torso's and the
head's spheres and capsules as many as the arm's), so here the geoms that cannot move (on bodies fixed to the
world, the board apart: its paper gets ink) are rendered once with their depth, and every picture renders only the
others and lays them over it where they are nearer. Without multisampling a pixel is its nearest surface's colour
(no shadows, no reflections, nothing transparent in the scene), so the pictures are the ones rendering everything
gives, to the pixel (a test holds them so): 3.4 against 5.6 ms a picture here.
"""

from __future__ import annotations

import cv2
import mujoco
import numpy as np

from cpgdraw.envs.render import SHELL_HIDDEN_CAMERAS, SceneRenderer


def still_geoms(model: mujoco.MjModel, moving_bodies: tuple[str, ...] = ("board",)) -> np.ndarray:
    """(ngeom,) bool: the geoms on bodies that no joint moves, bar those of `moving_bodies` (and their children)."""
    world_fixed = np.zeros(model.nbody, bool)
    world_fixed[0] = True
    named = {model.body(name).id for name in moving_bodies}
    for b in range(1, model.nbody):  # a body's parent comes before it
        world_fixed[b] = world_fixed[model.body_parentid[b]] and model.body_jntnum[b] == 0 and b not in named
    return world_fixed[model.geom_bodyid]


class LayeredCamera:
    """`render(data)`: the picture `renderer.render(data, camera)` gives, its still geoms' layer rendered once.

    Only for a camera fixed in the world, a renderer without multisampling and a scene whose geoms are opaque
    (`usable` says; else every picture is rendered whole). The still layer is kept for the renderer's life: its
    geoms never move and their looks never change in a film."""

    def __init__(self, renderer: SceneRenderer, camera: str):
        self.renderer, self.camera = renderer, camera
        model = renderer.model
        self._still = still_geoms(model)
        self._alpha = model.geom_rgba[:, 3].copy()
        cam = model.camera(camera)
        self.usable = bool(
            int(model.cam_bodyid[cam.id]) == 0
            and camera not in SHELL_HIDDEN_CAMERAS
            and int(renderer.renderer._mjr_context.offSamples) == 0
            and np.all(self._alpha == 1.0)
            and np.all(model.mat_rgba[:, 3] == 1.0)
            and self._still.any()
        )
        self._back: tuple[np.ndarray, np.ndarray] | None = None
        self._nearer: int | None = None  # the depth comparison that says nearer (MuJoCo >= 3.2 reverses depth)

    def render(self, data: mujoco.MjData) -> np.ndarray:
        if not self.usable:
            return self.renderer.render(data, self.camera)
        if self._nearer is None:  # what an empty picture's depth is cleared to: the farthest
            far = self._layer(data, np.zeros_like(self._still))[1][0, 0]
            self._nearer = cv2.CMP_GT if far == 0.0 else cv2.CMP_LT
        if self._back is None:
            self._back = self._layer(data, self._still)
        rgb, depth = self._layer(data, ~self._still)
        back_rgb, back_depth = self._back
        out = back_rgb.copy()
        cv2.copyTo(rgb, cv2.compare(depth, back_depth, self._nearer), out)
        return cv2.flip(out, 0)  # OpenGL's rows run bottom up

    def _layer(self, data: mujoco.MjData, shown: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The colour and depth (bottom row first) of the geoms `shown` alone: the others made transparent, which
        the scene leaves out."""
        model, r = self.renderer.model, self.renderer.renderer
        model.geom_rgba[:, 3] = np.where(shown, self._alpha, 0.0)
        try:
            r.update_scene(data, self.camera)
        finally:
            model.geom_rgba[:, 3] = self._alpha
        h, w = r.height, r.width
        rgb, depth = np.empty((h, w, 3), np.uint8), np.empty((h, w), np.float32)
        if r._gl_context is not None:
            r._gl_context.make_current()
        mujoco.mjr_render(r._rect, r._scene, r._mjr_context)
        mujoco.mjr_readPixels(rgb, depth, r._rect, r._mjr_context)
        return rgb, depth
