"""RobotSpec: a NAO whose model nobody knows. The nominal robot, and seeded plausible variants of it.

Only the simulator sees a spec (it builds the variant's MJCF with `mujoco.MjSpec`); a learner never does.

| parameter | range of `sample` (scale 1) | why it is plausible for a NAO V5 |
|---|---|---|
| `link_scale` (upper arm, forearm + hand) | x (1 +- 3%) | plastic shells and the gripper's grasp point: the pen is held a few mm off the nominal l_gripper point |
| `joint_offset_rad` (LShoulderRoll, LElbowRoll) | +- 2 deg | magnetic rotary encoders are calibrated to about a degree; NAO joints drift with wear and re-assembly |
| `servo_gain_scale` (kp and kv, per joint) | x (1 +- 30%) | motor temperature, battery voltage and firmware stiffness settings change the effective servo gain |
| `armature_scale` (per joint) | x (1 +- 30%) | gear-train inertia and efficiency differ between units and with grease and wear |
| `friction_nm` (per joint) | 0 .. 0.03 N m | dry friction of the gearbox, on the motor side of the gear play |
| `backlash_rad` (per joint) | 0.05 .. 0.3 deg of play | the NAO's plastic spur-gear trains: the output turns a few tenths of a degree before the teeth meet (0.15-0.8 mm at the pen) |
| `encoder_steps` | 4096 per turn | the NAO's 12-bit magnetic rotary encoders on the joint output: 0.088 deg, ~0.3 mm at the pen |
| `latency_s` | 0 .. 20 ms | NAOqi's DCM runs at 10 ms cycles; a command reaches the motor board one or two cycles late |
| `pen_length_mm` | +- 3 mm | where the hand grips the pen |
| `pen_tilt_rad` (about x, y) | +- 3 deg | a pen held in a three-finger hand is not vertical |
| `pen_friction` | 0.2 .. 0.45 | felt tips, board coatings |
| `board_height_mm`, `board_tilt_rad` | +- 2 mm, +- 1 deg | a table is not level and the robot's stance sets its height |
| `camera_shift_mm`, `camera_rot_rad` | +- 2 mm, +- 1 deg | the head's mechanical play and the camera's mounting |
| `image_noise` | 0 .. 4 grey levels (std) | sensor noise of the NAO's small CMOS camera in room light |
| `lens_k1`, `lens_k2` | -0.05 .. -0.01, 0 .. 0.02 | the bottom camera's barrel distortion (Brown model, normalised image coordinates); a wide small lens bends straight lines by a few pixels at the image's edges |

Gear play is not a MuJoCo feature. `apply` builds it: each roll actuator drives a rotor (a hinge coaxial with
the joint, carrying the gear train's reflected inertia and friction), and a fixed tendon `link - rotor` with
range [-b/2, b/2] couples the two; inside that dead band the link turns freely, at its ends the stiff tendon
limit transmits the torque. The encoder reads the link (the NAO's sensors sit on the joint's output).
`nominal()` has none of the three: the paper's numbers stay those of the exact robot.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, fields

import numpy as np

from cpgdraw.assets.errors import CpgdrawError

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
    backlash_rad: _PAIR = (0.0, 0.0)
    encoder_steps: int = 0  # encoder counts per turn (0: exact readings)
    lens_k1: float = 0.0
    lens_k2: float = 0.0
    seed: int | None = None  # the seed it was sampled with (None: nominal or hand-made)

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if f.name != "seed" and not np.all(np.isfinite(np.asarray(v, dtype=float))):
                raise CpgdrawError(f"RobotSpec.{f.name} must be finite, got {v!r}")
        if min(self.link_scale) <= 0.5 or min(self.servo_gain_scale) <= 0 or min(self.armature_scale) <= 0:
            raise CpgdrawError("RobotSpec link, gain and armature scales must be > 0 (links > 0.5)")
        if min(self.backlash_rad) < 0 or max(self.backlash_rad) > np.radians(3.0):
            raise CpgdrawError(f"RobotSpec.backlash_rad must be in [0, 0.052] rad (3 deg), got {self.backlash_rad}")
        if self.encoder_steps != 0 and not 256 <= self.encoder_steps <= 2**20:
            raise CpgdrawError(f"RobotSpec.encoder_steps must be 0 (exact) or in [256, 2^20], got {self.encoder_steps}")
        if not (abs(self.lens_k1) <= 0.5 and abs(self.lens_k2) <= 0.5):
            raise CpgdrawError(f"RobotSpec lens_k1, lens_k2 must be in [-0.5, 0.5], got {self.lens_k1}, {self.lens_k2}")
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
            # drawn after the older fields, so that a seed's older parameters stay what they were
            backlash_rad=tuple(float(v) for v in np.radians(rng.uniform(0.05, 0.3, 2) * scale)),
            encoder_steps=4096 if scale > 0 else 0,
            lens_k1=float(rng.uniform(-0.05, -0.01) * scale),
            lens_k2=float(rng.uniform(0.0, 0.02) * scale),
            seed=int(seed),
        )

    def quantise(self, q: np.ndarray) -> np.ndarray:
        """What the joint encoders read of the true angles q (rad): rounded to whole counts."""
        if not self.encoder_steps:
            return np.asarray(q, dtype=float)
        step = 2 * np.pi / self.encoder_steps
        return np.round(np.asarray(q, dtype=float) / step) * step

    def to_dict(self) -> dict:
        return {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(self).items()}

    @classmethod
    def from_dict(cls, d: dict) -> RobotSpec:
        names = {f.name for f in fields(cls)}
        unknown = set(d) - names
        if unknown:
            raise CpgdrawError(f"unknown RobotSpec field(s) {sorted(unknown)}; known: {', '.join(sorted(names))}")
        return cls(**{k: tuple(v) if isinstance(v, list) else v for k, v in d.items()})


def rotor_name(joint: str) -> str:
    """The motor-side joint of a roll joint with gear play (see the module docstring)."""
    return f"{joint}_rotor"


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
    if max(robot.backlash_rad) > 0:
        _add_gear_play(spec, robot.backlash_rad)


# the roll joints, the bodies they turn, and the stiffness of the gear teeth meeting (a tendon limit's solref)
_ROLL_BODIES = (("LShoulderRoll", "LBicep"), ("LElbowRoll", "LForeArm"))
_TEETH_SOLREF = (0.004, 1.0)


def _add_gear_play(spec, backlash_rad) -> None:
    """Gear play: each roll actuator drives a coaxial rotor that carries the gear train's inertia and
    friction; a fixed tendon (link - rotor) limited to [-b/2, b/2] is the dead band between the teeth."""
    import mujoco

    home = spec.keys[0]
    values = dict(zip(("LShoulderPitch", "LShoulderRoll", "LElbowYaw", "LElbowRoll", "LWristYaw", "pen_slide"),
                      list(home.qpos)))  # fmt: skip
    ctrl = list(home.ctrl)
    for (joint_name, body_name), play in zip(_ROLL_BODIES, backlash_rad):
        link, joint = spec.body(body_name), spec.joint(joint_name)
        rotor = link.parent.add_body(name=f"{body_name}_rotor", pos=link.pos, quat=link.quat)
        rotor.add_geom(type=mujoco.mjtGeom.mjGEOM_SPHERE, size=[0.001, 0, 0], contype=0, conaffinity=0,
                       group=4, density=0)  # fmt: skip
        rotor.mass, rotor.inertia, rotor.explicitinertial = 1e-4, [1e-9, 1e-9, 1e-9], True
        motor = rotor.add_joint(name=rotor_name(joint_name), type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 0, 1],
                                range=joint.range, armature=joint.armature, frictionloss=joint.frictionloss,
                                damping=joint.damping)  # fmt: skip
        joint.armature, joint.frictionloss = 1e-4, 0.0  # the link keeps its own inertia and bearing damping
        spec.actuator(joint_name).target = motor.name
        teeth = spec.add_tendon(name=f"{joint_name}_play", limited=True, range=[-play / 2, play / 2],
                                solref_limit=list(_TEETH_SOLREF))  # fmt: skip
        teeth.wrap_joint(joint_name, 1.0)
        teeth.wrap_joint(motor.name, -1.0)
        values[motor.name] = values[joint_name]
    spec.delete(home)
    model = spec.compile()  # the joints' qpos order once the rotors are in the tree
    qpos = [values[model.joint(j).name] for j in range(model.njnt)]
    spec.add_key(name="home", qpos=qpos, ctrl=ctrl)
