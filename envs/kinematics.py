"""NAO left-arm kinematics in the torso frame (metres, radians), pure numpy.

Numbers from the NAO H25 V5 description (docs/design.md). In the drawing posture (LShoulderPitch 0,
LElbowYaw 0, LWristYaw -90 deg) both roll axes are vertical and the l_gripper point moves in the plane
z = 0.100 as a planar two-link arm whose links carry fixed angular offsets:
link 1 = shoulder -> elbow (0.105, 0.015), link 2 = elbow -> l_gripper (0.05595 + 0.05775, -0.01231)
(the gripper's -z offset turns into -y under the -90 deg wrist yaw).
"""

from __future__ import annotations

import numpy as np

SHOULDER_POS = np.array([0.0, 0.098, 0.100])
ELBOW_OFFSET = np.array([0.105, 0.015, 0.0])
WRIST_OFFSET = np.array([0.05595, 0.0, 0.0])
GRIPPER_OFFSET = np.array([0.05775, 0.0, -0.01231])

JOINT_LIMITS = {
    "LShoulderPitch": (-2.0857, 2.0857),
    "LShoulderRoll": (-0.3142, 1.3265),
    "LElbowYaw": (-2.0857, 2.0857),
    "LElbowRoll": (-1.5446, -0.0349),
    "LWristYaw": (-1.8238, 1.8238),
}
ROLL_JOINTS = ("LShoulderRoll", "LElbowRoll")
ROLL_LOW = np.array([JOINT_LIMITS[j][0] for j in ROLL_JOINTS])
ROLL_HIGH = np.array([JOINT_LIMITS[j][1] for j in ROLL_JOINTS])
HOME_ROLL_RAD = (np.radians(20.0), np.radians(-55.0))  # the authors' start posture (LShoulderRoll, LElbowRoll)
DRAWING_POSTURE = {"LShoulderPitch": 0.0, "LElbowYaw": 0.0, "LWristYaw": -np.pi / 2}

_LINK1 = ELBOW_OFFSET[:2]
_LINK2 = np.array([WRIST_OFFSET[0] + GRIPPER_OFFSET[0], GRIPPER_OFFSET[2]])
L1, L2 = float(np.hypot(*_LINK1)), float(np.hypot(*_LINK2))
PHI1, PHI2 = float(np.arctan2(_LINK1[1], _LINK1[0])), float(np.arctan2(_LINK2[1], _LINK2[0]))


def _rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def gripper_position(q: dict[str, float]) -> np.ndarray:
    """Full 5-joint forward kinematics of the l_gripper point (torso frame, metres)."""
    R = _rot("y", q["LShoulderPitch"]) @ _rot("z", q["LShoulderRoll"])
    p = SHOULDER_POS + R @ ELBOW_OFFSET
    R = R @ _rot("x", q["LElbowYaw"]) @ _rot("z", q["LElbowRoll"])
    p = p + R @ WRIST_OFFSET
    R = R @ _rot("x", q["LWristYaw"])
    return p + R @ GRIPPER_OFFSET


def planar_fk(q_roll: np.ndarray) -> np.ndarray:
    """(x, y) of l_gripper in the drawing posture; q_roll[..., 0] = LShoulderRoll, [..., 1] = LElbowRoll."""
    q_roll = np.asarray(q_roll, dtype=float)
    a1 = q_roll[..., 0] + PHI1
    a2 = q_roll[..., 0] + q_roll[..., 1] + PHI2
    x = SHOULDER_POS[0] + L1 * np.cos(a1) + L2 * np.cos(a2)
    y = SHOULDER_POS[1] + L1 * np.sin(a1) + L2 * np.sin(a2)
    return np.stack([x, y], axis=-1)


def planar_ik(xy: np.ndarray) -> np.ndarray:
    """Roll angles that put l_gripper at torso (x, y), elbow-roll negative branch (the NAO's only one).

    Returns NaN where the point is out of the arm's reach or the angles leave the joint limits.
    """
    xy = np.asarray(xy, dtype=float)
    dx = xy[..., 0] - SHOULDER_POS[0]
    dy = xy[..., 1] - SHOULDER_POS[1]
    cos_t2 = (dx**2 + dy**2 - L1**2 - L2**2) / (2 * L1 * L2)
    with np.errstate(invalid="ignore"):
        t2 = -np.arccos(cos_t2)  # relative angle of link 2, negative for LElbowRoll < 0
        t1 = np.arctan2(dy, dx) - np.arctan2(L2 * np.sin(t2), L1 + L2 * np.cos(t2))
    q = np.stack([t1 - PHI1, t2 - PHI2 + PHI1], axis=-1)
    q[..., 0] = (q[..., 0] + np.pi) % (2 * np.pi) - np.pi
    ok = (np.abs(cos_t2) <= 1) & np.all((q >= ROLL_LOW) & (q <= ROLL_HIGH), axis=-1)
    return np.where(ok[..., None], q, np.nan)


def reachable(xy: np.ndarray) -> np.ndarray:
    """True where the drawing-posture arm can put l_gripper at torso (x, y) within the joint limits."""
    return ~np.isnan(planar_ik(xy)[..., 0])
