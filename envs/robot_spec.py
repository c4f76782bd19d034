"""RobotSpec: a NAO whose model nobody knows. The nominal robot, and seeded plausible variants of it.

Only the simulator sees a spec (it builds the variant's MJCF with `mujoco.MjSpec`); a learner never does.

| parameter | range of `sample` (scale 1) | why it is plausible for a NAO V5 |
|---|---|---|
| `link_scale` (upper arm, forearm + hand) | x (1 +- 3%) | plastic shells and the gripper's grasp point: the pen is held a few mm off the nominal l_gripper point |
| `joint_offset_rad` (LShoulderRoll, LElbowRoll) | +- 2 deg | magnetic rotary encoders are calibrated to about a degree; NAO joints drift with wear and re-assembly |
| `servo_gain_scale` (kp and kv, per joint) | x (1 +- 30%) | motor temperature, battery voltage and firmware stiffness settings change the effective servo gain |
| `armature_scale` (per joint) | x (1 +- 30%) | gear-train inertia and efficiency differ between units and with grease and wear |
| `friction_nm` (per joint) | 0 .. 0.03 N m | dry friction of the gearbox (MuJoCo has no gear play: backlash is not modelled, friction stands in) |
| `latency_s` | 0 .. 20 ms | NAOqi's DCM runs at 10 ms cycles; a command reaches the motor board one or two cycles late |
| `pen_length_mm` | +- 3 mm | where the hand grips the pen |
| `pen_tilt_rad` (about x, y) | +- 3 deg | a pen held in a three-finger hand is not vertical |
| `pen_friction` | 0.2 .. 0.45 | felt tips, board coatings |
| `board_height_mm`, `board_tilt_rad` | +- 2 mm, +- 1 deg | a table is not level and the robot's stance sets its height |
| `camera_shift_mm`, `camera_rot_rad` | +- 2 mm, +- 1 deg | the head's mechanical play and the camera's mounting |
| `image_noise` | 0 .. 4 grey levels (std) | sensor noise of the NAO's small CMOS camera in room light |
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from assets.errors import CpgdrawError

_PAIR = tuple[float, float]


@dataclass(frozen=True)
class RobotSpec:
    """The physical parameters of one NAO (all deviations from the nominal model). `nominal()` is today's model."""

    link_scale: _PAIR = (1.0, 1.0)
    joint_offset_rad: _PAIR = (0.0, 0.0)
    servo_gain_scale: _PAIR = (1.0, 1.0)
    armature_scale: _PAIR = (1.0, 1.0)
    friction_nm: _PAIR = (0.0, 0.0)
    latency_s: float = 0.0
    pen_length_mm: float = 0.0
    pen_tilt_rad: _PAIR = (0.0, 0.0)
    pen_friction: float = 0.3
    board_height_mm: float = 0.0
    board_tilt_rad: _PAIR = (0.0, 0.0)
    camera_shift_mm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    camera_rot_rad: tuple[float, float, float] = (0.0, 0.0, 0.0)
    image_noise: float = 0.0
    seed: int | None = None  # the seed it was sampled with (None: nominal or hand-made)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name != "seed" and not np.all(np.isfinite(np.asarray(v, dtype=float))):
                raise CpgdrawError(f"RobotSpec.{f.name} must be finite, got {v!r}")
        if min(self.link_scale) <= 0.5 or min(self.servo_gain_scale) <= 0 or min(self.armature_scale) <= 0:
            raise CpgdrawError("RobotSpec link, gain and armature scales must be > 0 (links > 0.5)")
        if not 0 <= self.latency_s <= 0.2:
            raise CpgdrawError(f"RobotSpec.latency_s must be in [0, 0.2] s, got {self.latency_s}")

    @classmethod
    def nominal(cls) -> RobotSpec:
        return cls()

    @property
    def is_nominal(self) -> bool:
        return self.to_dict() | {"seed": None} == RobotSpec().to_dict()

    @classmethod
    def sample(cls, seed: int, scale: float = 1.0) -> RobotSpec:
        """A plausible other NAO (ranges in the module docstring, times `scale`); same seed, same robot."""
        if not (np.isfinite(scale) and 0 <= scale <= 3):
            raise CpgdrawError(f"scale must be in [0, 3], got {scale}")
        rng = np.random.default_rng([20181044, int(seed)])

        def u(half: float, n: int = 2) -> tuple:
            return tuple(float(v) for v in rng.uniform(-half * scale, half * scale, n))

        one = lambda x: tuple(1.0 + v for v in x)  # noqa: E731
        return cls(
            link_scale=one(u(0.03)),
            joint_offset_rad=u(np.radians(2.0)),
            servo_gain_scale=one(u(0.30)),
            armature_scale=one(u(0.30)),
            friction_nm=tuple(float(v) for v in rng.uniform(0, 0.03 * scale, 2)),
            latency_s=float(rng.uniform(0, 0.020 * min(scale, 1.0))),
            pen_length_mm=u(3.0, 1)[0],
            pen_tilt_rad=u(np.radians(3.0)),
            pen_friction=float(np.clip(0.3 + u(0.1, 1)[0] + 0.025 * scale, 0.05, 1.0)),
            board_height_mm=u(2.0, 1)[0],
            board_tilt_rad=u(np.radians(1.0)),
            camera_shift_mm=u(2.0, 3),
            camera_rot_rad=u(np.radians(1.0), 3),
            image_noise=float(rng.uniform(0, 4.0 * scale)),
            seed=int(seed),
        )

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> RobotSpec:
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise CpgdrawError(f"unknown RobotSpec field(s) {sorted(unknown)}; known: {', '.join(sorted(names))}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def _quat(axis: str, angle: float) -> np.ndarray:
    half = angle / 2
    q = np.zeros(4)
    q[0] = np.cos(half)
    q["xyz".index(axis) + 1] = np.sin(half)
    return q


def _rotate(quat, axis: str, angle: float) -> np.ndarray:
    """quat * rotation(axis, angle): turn a frame about its own axis."""
    import mujoco

    out = np.zeros(4)
    mujoco.mju_mulQuat(out, np.asarray(quat, dtype=float), _quat(axis, angle))
    return out


def apply(spec, robot: RobotSpec) -> None:
    """Edit an MjSpec of scene.xml into the robot `robot` (in place)."""
    s1, s2 = robot.link_scale
    spec.body("LElbow").pos = np.asarray(spec.body("LElbow").pos) * [s1, s1, 1.0]
    spec.body("l_wrist").pos = np.asarray(spec.body("l_wrist").pos) * s2
    spec.body("pen").pos = np.asarray(spec.body("pen").pos) * [s2, 1.0, 1.0]
    # a joint zero offset: the link sits at (encoder reading + offset); turn the child frame about the joint axis
    for body, offset in zip(("LBicep", "LForeArm"), robot.joint_offset_rad):
        spec.body(body).quat = _rotate(spec.body(body).quat, "z", offset)
    for name, gain, arm, fric in zip(
        ("LShoulderRoll", "LElbowRoll"), robot.servo_gain_scale, robot.armature_scale, robot.friction_nm
    ):
        act = spec.actuator(name)
        kp, kv = act.gainprm[0] * gain, -act.biasprm[2] * gain
        act.gainprm[0], act.biasprm[1], act.biasprm[2] = kp, -kp, -kv
        joint = spec.joint(name)
        joint.armature = joint.armature * arm
        joint.frictionloss = fric
    pen = spec.body("pen")
    pen.quat = _rotate(_rotate(pen.quat, "x", robot.pen_tilt_rad[0]), "y", robot.pen_tilt_rad[1])
    dz = -robot.pen_length_mm / 1000.0  # a longer pen reaches lower
    for item in (spec.geom("pen_tip"), spec.site("pen_tip")):
        item.pos = np.asarray(item.pos) + [0.0, 0.0, dz]
    spec.geom("pen_tip").friction = [robot.pen_friction, *list(spec.geom("pen_tip").friction)[1:]]
    board = spec.body("board")
    board.pos = np.asarray(board.pos) + [0.0, 0.0, robot.board_height_mm / 1000.0]
    board.quat = _rotate(_rotate(board.quat, "x", robot.board_tilt_rad[0]), "y", robot.board_tilt_rad[1])
    cam = spec.body("CameraBottom")
    cam.pos = np.asarray(cam.pos) + np.asarray(robot.camera_shift_mm) / 1000.0
    for axis, angle in zip("xyz", robot.camera_rot_rad):
        cam.quat = _rotate(cam.quat, axis, angle)
