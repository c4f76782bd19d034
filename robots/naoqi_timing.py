"""How a NAO turns an ALMotion call into joint targets over time, and the clock the simulated NAO keeps.

ALMotion plans a keyframe motion as a smooth curve that starts and stops at rest, samples it at its own
cycle (20 ms in NAOqi 2.1 on a V5; 24 ms in NAOqi 2.8 on a V6, over LoLA's 12 ms), and hands the samples
to the DCM (LoLA on a V6), which interpolates linearly between them at its own cycle (10 ms / 12 ms) and
reaches the joints some cycles later. `joint_trajectory` does these steps for the simulated NAO:

| step | NAOqi 2.1 (V5) | NAOqi 2.8 (V6) | here |
|---|---|---|---|
| keyframes -> curve | smooth, zero speed at both ends | same | C1 cubic (PCHIP slopes, zero at the ends) |
| sampled at | ALMotion's 20 ms | ALMotion's 24 ms | `motion_cycle_s` |
| to the joints | DCM 10 ms, linear | LoLA 12 ms, linear | linear between samples |
| delay | 1-2 DCM cycles | 1-2 LoLA cycles | `delay_cycles` (2) x `dcm_cycle_s` |

`FAST` is the simulation the unit tests use: keyframes reached linearly, no delay.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass

import numpy as np

from cpgdraw.envs.kinematics import JOINT_LIMITS


@dataclass(frozen=True)
class NaoqiTimings:
    """One NAOqi version's motion timing (see the module's table); smooth=False: keyframes reached linearly."""

    version: str
    motion_cycle_s: float
    dcm_cycle_s: float
    delay_cycles: int
    smooth: bool = True

    @property
    def delay_s(self) -> float:
        return self.delay_cycles * self.dcm_cycle_s


TIMINGS = {
    "2.1": NaoqiTimings("2.1", motion_cycle_s=0.020, dcm_cycle_s=0.010, delay_cycles=2),
    "2.8": NaoqiTimings("2.8", motion_cycle_s=0.024, dcm_cycle_s=0.012, delay_cycles=2),
}
FAST = NaoqiTimings("fast", motion_cycle_s=0.020, dcm_cycle_s=0.0, delay_cycles=0, smooth=False)

# where the joints of the left arm are (rad): as `rest` leaves them (crouching, arms on the knees) and as
# `wakeUp` leaves them (StandInit); approximate, from the NAO's posture library
REST_POSTURE = {"LShoulderPitch": 1.45, "LShoulderRoll": 0.12, "LElbowYaw": -1.2, "LElbowRoll": -0.5,
                "LWristYaw": 0.1, "LHand": 0.3}  # fmt: skip
STAND_INIT = {"LShoulderPitch": 1.4, "LShoulderRoll": 0.3, "LElbowYaw": -1.39, "LElbowRoll": -1.0,
              "LWristYaw": 0.0, "LHand": 0.3}  # fmt: skip
LIMITS = {**JOINT_LIMITS, "LHand": (0.0, 1.0)}


def clip_to_limits(joint: str, angles: np.ndarray) -> np.ndarray:
    """What the DCM does with a target past a joint's limit: holds it at the limit, silently."""
    low, high = LIMITS[joint]
    return np.clip(angles, low, high)


def keyframe_curve(times_s: np.ndarray, angles: np.ndarray, start: float, smooth: bool):
    """The planned curve of one joint from `start` at t = 0 through its keyframes; held after the last."""
    t = np.concatenate([[0.0], np.asarray(times_s, float)])
    a = np.concatenate([[float(start)], np.asarray(angles, float)])
    if not smooth or len(t) < 3:
        if smooth:  # one keyframe: a smooth start and stop (minimum jerk), as ALMotion's single move
            return lambda x: start + (a[-1] - start) * _minimum_jerk(np.asarray(x, float) / t[-1])
        return lambda x: np.interp(x, t, a)
    from scipy.interpolate import CubicHermiteSpline, PchipInterpolator  # here: not a cost of every start

    slopes = PchipInterpolator(t, a).derivative()(t)
    slopes[0] = slopes[-1] = 0.0  # it sets off from rest and stops at the last keyframe
    curve = CubicHermiteSpline(t, a, slopes)
    return lambda x: np.where(np.asarray(x) >= t[-1], a[-1], curve(np.clip(x, 0.0, t[-1])))


def _minimum_jerk(x: np.ndarray) -> np.ndarray:
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def joint_trajectory(curves: list, end_s: float, timings: NaoqiTimings) -> tuple[np.ndarray, np.ndarray]:
    """(times (k,), targets (k, n)) the joints receive: each curve sampled every motion cycle up to end_s,
    then delayed by the DCM; between the times the DCM interpolates linearly. With no delay and no
    smoothing the keyframes themselves."""
    n = max(1, int(np.ceil(end_s / timings.motion_cycle_s - 1e-9)))
    samples = np.minimum(np.arange(1, n + 1) * timings.motion_cycle_s, end_s)
    q = np.column_stack([curve(samples) for curve in curves])
    if timings.delay_s <= 0:
        return samples, q
    start = np.array([[float(curve(0.0)) for curve in curves]])
    return np.concatenate([[timings.delay_s], samples + timings.delay_s]), np.vstack([start, q])


class Clock:
    """The simulated NAO's clock (s). realtime: the wall clock. Otherwise the wall clock plus the time
    motions spent: a call that blocks for a motion returns at once, and the clock jumps to the motion's end
    (so that camera frames and their timestamps stay consistent with the motions)."""

    def __init__(self, realtime: bool = False):
        self.realtime = realtime
        self._ahead = 0.0
        self._lock = threading.Lock()

    def now(self) -> float:
        return time.time() + self._ahead

    def wait_until(self, t: float) -> None:
        if self.realtime:
            time.sleep(max(0.0, t - self.now()))
            return
        with self._lock:
            self._ahead += max(0.0, t - self.now())
