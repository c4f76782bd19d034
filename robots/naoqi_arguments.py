"""The arguments of the simulated NAO's ALMotion calls, checked as NAOqi checks them: joint and chain names,
one value or list per joint, finite numbers, and a motion's keyframe times within our bounds (NAOqi states none;
ours are checked before anything is sampled, so that one call cannot hold the server's CPU or memory).

Each check raises RuntimeError naming the argument; the server prefixes NAOqi's `ALMotionProxy::method:`.
"""

from __future__ import annotations

import numpy as np

__all__ = ["GROUPS", "JOINTS", "MAX_KEYFRAMES", "MAX_MOTION_S", "finite", "joint_names", "per_joint", "shown",
           "timed_keyframes"]  # fmt: skip

JOINTS = ("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "LHand")
GROUPS = {"LArm": JOINTS, "Body": JOINTS, "Joints": JOINTS, "JointActuators": JOINTS}
MAX_MOTION_S = 600.0  # our bound on one motion's length (NAOqi documents none): a drawing's longest is ~10 s
MAX_KEYFRAMES = 10_000  # per joint and call: 4 min of keyframes at ALMotion's 24 ms


def joint_names(names) -> list[str]:
    if isinstance(names, str):
        names = [names]
    elif not isinstance(names, list | tuple) or not names or not all(isinstance(n, str) for n in names):
        raise RuntimeError(f"names must be a joint or chain name, or a non-empty list of them, got {names!r}")
    out = []
    for n in names:
        if n in GROUPS:
            out += list(GROUPS[n])
        elif n in JOINTS:
            out.append(n)
        else:
            raise RuntimeError(
                f"joint {n!r} is not simulated: this NAO is a left arm ({', '.join(JOINTS)}; groups LArm, Body)"
            )
    return out


def per_joint(values, n: int) -> list:
    """NAOqi accepts one value for one joint, or a list with one entry (a value or a list) per joint."""
    if n == 1 and not isinstance(values, list | tuple):
        return [values]
    if not isinstance(values, list | tuple):
        raise RuntimeError(f"{n} joints need a list of {n} values or value lists, got {shown(values)}")
    values = list(values)
    if n == 1 and values and not isinstance(values[0], list | tuple):
        return [values]
    if len(values) != n:
        raise RuntimeError(f"{len(values)} value lists for {n} joints")
    return values


def finite(values, what: str) -> np.ndarray:
    """values as a flat float array; RuntimeError naming `what` if they are not finite numbers."""
    if isinstance(values, bool | str | bytes | dict) or (isinstance(values, list | tuple) and any(
            isinstance(v, bool | str | bytes | dict | list | tuple) for v in values)):  # fmt: skip
        raise RuntimeError(f"{what} must be numbers, got {shown(values)}")
    try:
        a = np.atleast_1d(np.asarray(values, dtype=float))
    except (TypeError, ValueError):
        raise RuntimeError(f"{what} must be numbers, got {shown(values)}") from None
    if a.ndim != 1 or a.size == 0 or not np.all(np.isfinite(a)):
        raise RuntimeError(f"{what} must be finite numbers, got {shown(values)}")
    return a


def shown(values) -> str:
    text = repr(values)
    return text if len(text) <= 60 else text[:57] + "..."


def timed_keyframes(times: np.ndarray, joint: str) -> np.ndarray:
    """A joint's keyframe times within our bounds, checked before anything is sampled."""
    if times.size > MAX_KEYFRAMES or times[-1] > MAX_MOTION_S:
        raise RuntimeError(f"{joint}: a motion may have at most {MAX_KEYFRAMES} keyframes and last at most "
                           f"{MAX_MOTION_S:g} s, got {times.size} keyframes over {times[-1]:g} s")  # fmt: skip
    return times
