"""ALVideoDevice of the simulated NAO: the bottom camera, buffered as NAOqi buffers it.

A subscriber's frames are taken at its fps on the robot's clock; `getImageRemote` returns the latest one
taken, stamped with when it was taken (so up to 1/fps old). A frame taken while the arm was still moving
does not show where the motion ended (here: it shows the scene of the frame before). One subscriber name
may be subscribed at most six times (name_0 .. name_5) and subscriptions outlive the client that made them,
as on a NAO. Without --realtime the robot's clock runs on the wall clock and jumps over a motion's time
(`naoqi_timing.Clock`), and over the time to the next frame when a subscriber asks again before it. With
`flaky` > 0 a share of the calls returns None, as a busy NAO's sometimes do (seeded).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np

from cpgdraw.robots.naoqi_motion import ALMotion

RESOLUTIONS = {0: (160, 120), 1: (320, 240), 2: (640, 480)}  # kQQVGA, kQVGA, kVGA
COLOR_SPACES = {11: "RGB", 13: "BGR"}  # kRGBColorSpace, kBGRColorSpace
MAX_SUBSCRIPTIONS = 6  # per subscriber name
MAX_NAMES = 16  # subscriber names at once (ours: NAOqi states none; a client uses one)
MAX_NAME_CHARS = 128
MAX_FPS = 30


@dataclass
class Subscriber:
    camera: int
    resolution: int
    space: int
    fps: int
    slot: int = -1  # the frame period of the buffered frame
    image: np.ndarray | None = None


class ALVideoDevice:
    """The bottom camera (index 1). buffered=False (the unit tests' fast robot): every call renders now."""

    def __init__(self, robot, motion: ALMotion, buffered: bool = True, flaky: float = 0.0, seed: int = 0):
        if not 0.0 <= flaky < 1.0:
            raise ValueError(f"flaky must be in [0, 1), got {flaky}")
        self.robot, self.motion, self.buffered, self.flaky = robot, motion, buffered, flaky
        self.rng = np.random.default_rng([seed, 2024])
        self.subscribers: dict[str, Subscriber] = {}

    def subscribeCamera(self, name: str, cameraIndex: int, resolution: int, colorSpace: int, fps: int) -> str:
        if cameraIndex != 1:
            raise RuntimeError(f"camera {cameraIndex} is not simulated: the bottom camera is 1")
        if resolution not in RESOLUTIONS or colorSpace not in COLOR_SPACES:
            raise RuntimeError(
                f"resolution must be one of {sorted(RESOLUTIONS)} and colorSpace one of {sorted(COLOR_SPACES)}"
            )
        if not 1 <= fps <= MAX_FPS:
            raise RuntimeError(f"fps must be in [1, {MAX_FPS}], got {fps}")
        if not 0 < len(name) <= MAX_NAME_CHARS:
            raise RuntimeError(f"a subscriber name has 1 to {MAX_NAME_CHARS} characters, got {len(name)}")
        with self.motion.lock:
            names = {handle.rsplit("_", 1)[0] for handle in self.subscribers}
            if name not in names and len(names) >= MAX_NAMES:
                raise RuntimeError(f"ALVideoDevice: {len(names)} subscriber names are subscribed, the most this "
                                   "robot keeps: unsubscribe one (getSubscribers lists them)")  # fmt: skip
            free = [f"{name}_{i}" for i in range(MAX_SUBSCRIPTIONS) if f"{name}_{i}" not in self.subscribers]
            if not free:
                raise RuntimeError(
                    f"ALVideoDevice: {name!r} is already subscribed {MAX_SUBSCRIPTIONS} times, the limit: "
                    "unsubscribe one (getSubscribers lists them)"
                )
            self.subscribers[free[0]] = Subscriber(cameraIndex, resolution, colorSpace, int(fps))
            return free[0]

    def getSubscribers(self) -> list[str]:
        with self.motion.lock:
            return sorted(self.subscribers)

    def unsubscribe(self, handle: str) -> bool:
        with self.motion.lock:
            return self.subscribers.pop(handle, None) is not None

    def getImageRemote(self, handle: str):
        """[width, height, layers, colorSpace, time_s, time_us, image bytes, cameraId, left, top, right,
        bottom angles (rad)] as NAOqi's ALImage; None when no frame could be had."""
        if handle not in self.subscribers:
            raise RuntimeError(f"{handle!r} is not subscribed (subscribeCamera first)")
        sub = self.subscribers[handle]
        if self.flaky and self.rng.random() < self.flaky:
            return None
        with self.motion.lock:
            image, stamp = self._frame(sub)
        w, h = RESOLUTIONS[sub.resolution]
        if image.shape[1] != w:
            image = cv2.resize(image, (w, h), interpolation=cv2.INTER_AREA)
        if COLOR_SPACES[sub.space] == "BGR":
            image = image[..., ::-1]
        fov_v = float(np.radians(self.robot.camera_fovy_deg) / 2)  # plain floats: LibQi's types
        fov_h = float(fov_v * w / h)
        data = np.ascontiguousarray(image).tobytes()
        seconds = int(stamp)
        micros = int(round((stamp - seconds) * 1e6))
        return [w, h, 3, sub.space, seconds, micros, data, sub.camera, -fov_h, -fov_v, fov_h, fov_v]

    def _frame(self, sub: Subscriber) -> tuple[np.ndarray, float]:
        now = self.motion.clock.now()
        if not self.buffered:
            return self.robot.camera_image(), now
        self.motion.finish_running(now)
        slot = int(np.floor(now * sub.fps))
        if slot <= sub.slot and not self.motion.clock.realtime:
            # asked again before the next frame: the caller waits for it, and on this clock waiting is a jump
            slot = sub.slot + 1
            self.motion.clock.wait_until(slot / sub.fps)
        if slot > sub.slot:
            taken = slot / sub.fps
            if sub.image is None or taken >= self.motion.busy_until:
                sub.image = self.robot.camera_image()
            sub.slot = slot  # a frame taken while the arm moved keeps the scene of the frame before
        return sub.image, sub.slot / sub.fps
