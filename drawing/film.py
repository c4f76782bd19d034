"""The film of a drawing: a wide shot of the robot at the board beside a close-up of the sheet.

Frames come from recorded physics states during strokes and from kinematic poses during pen-up transfers
(the lifted pen cannot ink, so nothing is lost by not simulating them).
"""

from __future__ import annotations

from dataclasses import dataclass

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


class Film:
    """Collects composed frames; owns a renderer whose paper texture gets the same ink as the board."""

    def __init__(self, sim: StrokeSimulator, config: FilmConfig = FilmConfig()):
        self.config = config
        self.renderer = SceneRenderer(sim.model, sim.sheet, config.width, config.height)
        self.stride = max(1, int(round(1.0 / (config.fps * sim.model.opt.timestep))))
        self.frames: list[np.ndarray] = []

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
        self.frames.append(self._compose([self.renderer.render_pose(q_roll, c, lift) for c in self.config.cameras]))

    def transfer(self, q_from, q_to) -> None:
        """The lifted pen moving from q_from to q_to (joint-space interpolation)."""
        q_from, q_to = np.asarray(q_from, float), np.asarray(q_to, float)
        for t in np.linspace(0, 1, self.config.transfer_frames):
            self.pose((1 - t) * q_from + t * q_to, lifted=True)

    def stroke(self, states: np.ndarray, tip_mm: np.ndarray, inked: np.ndarray) -> None:
        for pictures in self.renderer.film_stroke(states, tip_mm, inked, self.stride, self.config.cameras):
            self.frames.append(self._compose(pictures))

    def close(self) -> None:
        self.renderer.close()
