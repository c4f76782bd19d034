"""ALMotion and ALAutonomousLife of the simulated NAO, answering as NAOqi 2.x does.

The physics is a `SimRobot` (the drawing plane's two roll joints, pen on the board or lifted); the other
joints of the left arm are tracked here, and the pen touches the board only when the whole arm is in
the drawing posture (LElbowYaw 0, LWristYaw -pi/2, LShoulderPitch >= -0.02 rad) and the hand grips it.
What a NAO does and this one does too (faithful mode; `timings=FAST` keeps the unit tests' old robot):

- it starts as `rest` left it (stiffness 0, crouching); `wakeUp` stands it up (StandInit), not in the
  drawing posture; Autonomous Life is on ("solitary") and moves the arms while it is; turning it off sends
  the robot to rest; Smart Stiffness is on, and relaxes the hand's grip: the pen slides and lays no ink;
- a joint with stiffness 0 accepts a command and does not move; targets past a joint's limit are held at
  the limit, silently (every sample of the motion, so that rounding never puts one past it); a non-finite
  angle, stiffness, speed or time, a name that is no joint or chain, and an argument of the wrong type are
  refused with an error that names the argument (the server prefixes NAOqi's `ALMotionProxy::method`);
- a motion lasts at most `MAX_MOTION_S` and has at most `MAX_KEYFRAMES` keyframes per joint (NAOqi states
  no limit; ours is checked before anything is sampled);
- a blocking call waits for its motion off the robot's lock: another client's reads (getAngles,
  getStiffnesses, the camera) are answered meanwhile, and `killAll` / `killTasksUsingResources` stop it
  where it has got to (the blocked call then returns); `stopMove` stops the walk, which this NAO has not;
- keyframes are followed as `robots.naoqi_timing` says (smooth curve, ALMotion's cycle, the DCM's
  delay); `angleInterpolation` blocks for the motion's duration, `setAngles` returns at once and a later
  call on the same joints replaces its motion where it has got to (on the fast robot it blocks);
- `getAngles(names, True)` reads the encoders (one DCM cycle old during a motion), `False` the command.
"""

from __future__ import annotations

import threading

import numpy as np

from cpgdraw.envs.episode import MAX_DURATION_S
from cpgdraw.envs.kinematics import DRAWING_POSTURE
from cpgdraw.envs.simulator import StrokeConfig
from cpgdraw.robots.naoqi_arguments import JOINTS, finite, joint_names, per_joint, timed_keyframes
from cpgdraw.robots.naoqi_timing import (
    FAST,
    REST_POSTURE,
    STAND_INIT,
    Clock,
    NaoqiTimings,
    clip_to_limits,
    joint_trajectory,
    keyframe_curve,
)
from cpgdraw.robots.protocol import JointTrajectory

ROLL = ("LShoulderRoll", "LElbowRoll")
PEN_UP_BELOW_RAD = -0.02
PEN_ON_BOARD_UP_TO_RAD = 0.15  # LShoulderPitch beyond this lowers the arm past the board: the pen is off it
PEN_LIFT_RAD = -0.12
POSTURE_TOLERANCE_RAD = 0.05
LIMP_BELOW = 0.05  # stiffness under which a joint does not follow its command
MAX_SPEED_RAD_S = 7.19  # NAO V5 roll joints (URDF velocity limit)
HAND_S = 0.5  # opening or closing the hand
LINE_STROKE_S = StrokeConfig().duration_s  # the simulator's line stroke: the unit tests' robot runs it whole
LIFE_STATES = ("solitary", "interactive", "disabled", "safeguard")
LIFE_SWAY_RAD = 0.03  # how far Autonomous Life's idle motion moves an arm joint between two calls


def on_board_pitch(pitch: float) -> bool:
    return PEN_UP_BELOW_RAD <= pitch <= PEN_ON_BOARD_UP_TO_RAD


class ALMotion:
    """ALMotion on a SimRobot (see the module). `stiffness_drop_after`: the motion call after which every
    arm joint's stiffness falls to 0 (an overheated or fallen robot, for tests)."""

    def __init__(self, robot, timings: NaoqiTimings = FAST, clock: Clock | None = None, seed: int = 0,
                 stiffness_drop_after: int | None = None):  # fmt: skip
        self.robot, self.timings = robot, timings
        self.clock = clock or Clock()
        self.faithful = timings is not FAST
        self.lock = threading.RLock()
        self.rng = np.random.default_rng([seed, 2021])
        self.life = "solitary" if self.faithful else "disabled"
        self.smart_stiffness = self.faithful
        self.stiffness = dict.fromkeys(JOINTS, 0.0)
        q = robot.joint_angles()
        start = REST_POSTURE if self.faithful else {**DRAWING_POSTURE, "LShoulderPitch": PEN_LIFT_RAD, "LHand": 0.0}
        self.angles = {j: float(start[j]) for j in ("LShoulderPitch", "LElbowYaw", "LWristYaw", "LHand")}
        self.command = {**self.angles, "LShoulderRoll": float(q[0]), "LElbowRoll": float(q[1])}
        if self.faithful:  # the rolls as rest left them
            self.robot.move_to(np.array([REST_POSTURE[j] for j in ROLL]))
            self.command.update({j: REST_POSTURE[j] for j in ROLL})
        self.busy_until = 0.0  # when the last motion ends (clock s)
        self._pending = None  # the motion still running: (start_s, end_s, curves by joint)
        self._kills = 0  # killAll calls so far: a blocked call that sees it change returns
        self._changed = threading.Condition(self.lock)
        self.calls, self.stiffness_drop_after = 0, stiffness_drop_after

    # -- stiffness ----------------------------------------------------------------------------------
    def wakeUp(self) -> None:
        with self.lock:
            self._settle()
            self.stiffness = dict.fromkeys(JOINTS, 1.0)
            if not self.faithful:
                return
            self.smart_stiffness = True
            motion = self._run({j: ([2.0], [STAND_INIT[j]]) for j in JOINTS if j != "LHand"}, blocking=True)
        self._block(motion)

    def rest(self) -> None:
        with self.lock:
            self._settle()
            motion = self._run({j: ([2.0], [REST_POSTURE[j]]) for j in JOINTS if j != "LHand"}, blocking=True)
        self._block(motion)
        with self.lock:
            self.stiffness = dict.fromkeys(JOINTS, 0.0)
            self._sync_pen()

    def setStiffnesses(self, names, stiffnesses) -> None:
        joints = joint_names(names)
        values = finite(stiffnesses, "stiffnesses")
        values = np.broadcast_to(values, (len(joints),)) if values.size == 1 else values
        if len(values) != len(joints):
            raise RuntimeError(f"{len(values)} stiffnesses for {len(joints)} joints")
        with self.lock:
            for j, v in zip(joints, values):
                self.stiffness[j] = float(np.clip(v, 0.0, 1.0))
            self._sync_pen()

    def getStiffnesses(self, names) -> list[float]:
        return [self.stiffness[j] for j in joint_names(names)]

    def setSmartStiffnessEnabled(self, enabled: bool) -> None:
        with self.lock:
            self.smart_stiffness = bool(enabled)
            self._sync_pen()

    def getSmartStiffnessEnabled(self) -> bool:
        return self.smart_stiffness

    # -- angles -------------------------------------------------------------------------------------
    def getAngles(self, names, useSensors) -> list[float]:
        joints = joint_names(names)
        with self.lock:
            now = self.clock.now()
            self.finish_running(now)
            sensed = dict(zip(ROLL, self.robot.joint_angles()))
            out = []
            for j in joints:
                if self._pending is not None and j in self._pending[2]:
                    t0, _, curves = self._pending
                    delay = self.timings.dcm_cycle_s if useSensors else 0.0
                    out.append(float(curves[j](now - t0 - delay)))
                elif useSensors:
                    out.append(float(sensed[j]) if j in ROLL else self.angles[j])
                else:
                    out.append(float(self.command[j]))
            return out

    def setAngles(self, names, angles, fractionMaxSpeed) -> None:
        joints = joint_names(names)
        goal = [float(finite(a, "angles")[-1]) for a in per_joint(angles, len(joints))]
        speed = float(finite(fractionMaxSpeed, "fractionMaxSpeed")[0])
        if not 0.0 < speed <= 1.0:
            raise RuntimeError(f"fractionMaxSpeed must be in (0, 1], got {speed:g}")
        with self.lock:
            self._settle()
            goal = [float(clip_to_limits(j, g)) for j, g in zip(joints, goal)]
            distance = max(abs(g - self.command[j]) for j, g in zip(joints, goal))
            duration = max(0.02, distance / (speed * MAX_SPEED_RAD_S))
            timed_keyframes(np.array([duration]), joints[0])  # a tiny fraction of the speed: too long a motion
            motion = self._run({j: ([duration], [g]) for j, g in zip(joints, goal)}, blocking=not self.faithful)
        self._block(motion)

    def angleInterpolation(self, names, angleLists, timeLists, isAbsolute) -> None:
        joints = joint_names(names)
        angles = [finite(a, "angles") for a in per_joint(angleLists, len(joints))]
        times = [finite(t, "times") for t in per_joint(timeLists, len(joints))]
        for j, a, t in zip(joints, angles, times):
            if a.shape != t.shape or np.any(np.diff(t) <= 0) or t[0] <= 0:
                raise RuntimeError(f"{j}: angles and times must pair up, times rising from > 0 s")
            timed_keyframes(t, j)
        with self.lock:
            self._settle()
            if not isAbsolute:
                angles = [a + self.command[j] for j, a in zip(joints, angles)]
            motion = self._run({j: (t, a) for j, a, t in zip(joints, angles, times)}, blocking=True)
        self._block(motion)

    # -- stopping -----------------------------------------------------------------------------------
    def killAll(self) -> None:
        """Stop every motion where it has got to; a call blocked on one returns."""
        with self.lock:
            self.finish_running(self.clock.now(), cut=True)
            self._kills += 1
            self._changed.notify_all()

    def killTasksUsingResources(self, resourceNames) -> None:
        """Stop the motion if it moves one of these joints (names or chains)."""
        joints = set(joint_names(resourceNames))
        with self.lock:
            if self._pending is not None and joints & set(self._pending[2]):
                self.killAll()

    def stopMove(self) -> None:
        """NAOqi's stopMove stops the walk; this NAO (a left arm) does not walk, so there is nothing to stop."""

    # -- the hand -----------------------------------------------------------------------------------
    def openHand(self, handName: str) -> None:
        self._hand(handName, 1.0)

    def closeHand(self, handName: str) -> None:
        self._hand(handName, 0.0)

    def _hand(self, name: str, opening: float) -> None:
        if name != "LHand":
            raise RuntimeError(f"hand {name!r} is not simulated: this NAO has LHand")
        with self.lock:
            self._settle()
            motion = self._run({"LHand": ([HAND_S], [opening])}, blocking=True)
        self._block(motion)

    # -- the motion ---------------------------------------------------------------------------------
    def _settle(self) -> None:
        """Before a new command: the running background motion stops where it has got to; the faults and
        Autonomous Life's idle motion happen between calls."""
        self.calls += 1
        if self.stiffness_drop_after is not None and self.calls > self.stiffness_drop_after:
            self.stiffness = dict.fromkeys(JOINTS, 0.0)
            self._sync_pen()
        self.finish_running(self.clock.now(), cut=True)

    def _life_moves(self) -> None:
        """Once a motion is over, Autonomous Life (unless disabled) moves the idle arm on its own."""
        alive = self.life != "disabled" and self.stiffness["LShoulderRoll"] > LIMP_BELOW
        if alive and not self.robot.pen_is_down:
            q = np.array([self.command[j] for j in ROLL]) + self.rng.normal(0.0, LIFE_SWAY_RAD, 2)
            q = np.array([clip_to_limits(j, v) for j, v in zip(ROLL, q)])
            self.robot.move_to(q)  # an idle animation: ALMotion's command follows it
            self.command.update(zip(ROLL, q.tolist()))

    def _run(self, plan: dict, blocking: bool):
        """Start a motion now: plan = {joint: (times (k,), angles (k,))}; a limp joint keeps its place. Returns
        what `_block` waits for when blocking (after the caller lets go of the lock), else None."""
        t0 = self.clock.now()
        plan = {j: (np.asarray(t, float), clip_to_limits(j, np.asarray(a, float))) for j, (t, a) in plan.items()}
        asked_s = max(float(t[-1]) for t, _ in plan.values())
        plan = {j: v for j, v in plan.items() if self.stiffness[j] > LIMP_BELOW}  # accepted, and nothing moves
        if not plan:
            return (t0 + asked_s, None, self._kills) if blocking else None
        smooth = self.timings.smooth
        curves = {j: _held_to_limits(j, keyframe_curve(t, a, self.command[j], smooth)) for j, (t, a) in plan.items()}
        end_s = max(float(t[-1]) for t, _ in plan.values())
        self._check_pen_down_length(curves, end_s)
        self._pending = (t0, t0 + end_s, curves)
        self.busy_until = t0 + end_s + self.timings.delay_s
        return (self.busy_until, self._pending, self._kills) if blocking else None

    def _block(self, motion) -> None:
        """A blocking call's wait for its motion, off the lock (other clients' calls are answered meanwhile);
        then the motion's physics, unless a later command or killAll has cut it already."""
        if motion is None:
            return
        until, pending, kills = motion
        if not self.clock.realtime:  # the physics first, then the clock jumps to the motion's end: the time the
            with self.lock:  # physics took is part of the motion's, as on a NAO (a frame after it is fresh)
                if pending is not None and self._pending is pending:
                    self.finish_running(until)
                    self._life_moves()
            self.clock.wait_until(until)
            return
        with self._changed:
            while self._kills == kills and (left := until - self.clock.now()) > 0:
                self._changed.wait(left)
        with self.lock:
            if pending is not None and self._pending is pending:
                self.finish_running(self.clock.now())
                self._life_moves()

    def _check_pen_down_length(self, curves: dict, end_s: float) -> None:
        """A motion that keeps the pen on the board must fit in one simulated stroke: refused before it starts."""
        final_pitch = curves["LShoulderPitch"](end_s) if "LShoulderPitch" in curves else None
        lifts = final_pitch is not None and not on_board_pitch(float(final_pitch))
        moves_rolls = any(j in curves for j in ROLL)
        if self.robot.pen_is_down and moves_rolls and not lifts and end_s > MAX_DURATION_S:
            raise RuntimeError(f"a motion with the pen down may last up to {MAX_DURATION_S:g} s, got {end_s:g} s")

    def finish_running(self, now: float, cut: bool = False) -> None:
        """Run the background motion's part that has happened: all of it once it is over; with cut, up to
        now (a new command replaces it there)."""
        if self._pending is None:
            return
        t0, end, curves = self._pending
        if now >= end or cut:
            self._pending = None
            self._execute(curves, float(np.clip(now - t0, 0.02, end - t0)) if now < end else end - t0)

    def _execute(self, curves: dict, end_s: float) -> None:
        """The physics of a motion: the pen lifts first, the rolls move (in physics while the pen is on the
        board), then the other joints arrive and the pen lands."""
        final = {j: float(c(end_s)) for j, c in curves.items()}
        lifting = "LShoulderPitch" in final and not on_board_pitch(final["LShoulderPitch"])
        if lifting:
            self.angles["LShoulderPitch"] = final["LShoulderPitch"]
            self._sync_pen()
        rolls = [j for j in ROLL if j in curves]
        if rolls:
            held = {j: (lambda x, _v=self.command[j]: np.full(np.shape(x), _v)) for j in ROLL}
            self._move_rolls({**held, **{j: curves[j] for j in rolls}}, end_s)
        for j, v in final.items():
            self.command[j] = v
            if j not in ROLL:
                self.angles[j] = v
        self._sync_pen()

    def _move_rolls(self, curves: dict, end_s: float) -> None:
        times, q = joint_trajectory([curves[j] for j in ROLL], end_s, self.timings)
        if not self.robot.pen_is_down:
            self.robot.move_to(q[-1])  # a lifted pen inks nothing: kinematic, as in SimRobot
            return
        if self.faithful:  # the motion, then 40 ms for the servos to settle, in the simulator's 20 ms steps
            duration = float(np.ceil((times[-1] + 0.04) / 0.02 - 1e-9) * 0.02)
        else:  # a line's stroke is simulated for 1 s, a longer motion (an arc's) for its own length
            duration = max(LINE_STROKE_S, float(np.ceil(times[-1] / 0.02 - 1e-9) * 0.02))
        if duration > MAX_DURATION_S + 1e-9:
            raise RuntimeError(f"a motion with the pen down may last up to {MAX_DURATION_S:g} s, got {end_s:g} s")
        self.robot.stroke(JointTrajectory(times, q, duration, 1, hold=False))

    # -- the pen ------------------------------------------------------------------------------------
    def in_drawing_posture(self) -> bool:
        yaws = ("LElbowYaw", "LWristYaw")
        return all(abs(self.angles[j] - DRAWING_POSTURE[j]) <= POSTURE_TOLERANCE_RAD for j in yaws)

    def pen_held(self) -> bool:
        """The hand closed on the pen, stiff, and Smart Stiffness off (it relaxes a still hand's grip)."""
        return self.angles["LHand"] < 0.5 and self.stiffness["LHand"] >= 0.5 and not self.smart_stiffness

    def _pen_on_board(self) -> bool:
        down = on_board_pitch(self.angles["LShoulderPitch"]) and self.stiffness["LShoulderPitch"] > LIMP_BELOW
        return down and self.in_drawing_posture() and self.pen_held()

    def _sync_pen(self) -> None:
        if self._pen_on_board() and not self.robot.pen_is_down:
            self.robot.pen_down()
        elif not self._pen_on_board() and self.robot.pen_is_down:
            self.robot.pen_up()


def _held_to_limits(joint: str, curve):
    """The curve with every sample at the joint's limits: rounding in a smooth curve can put one an ulp past."""
    return lambda x: clip_to_limits(joint, curve(x))


class ALAutonomousLife:
    """getState / setState: "disabled" sends the robot to rest first, as NAOqi does."""

    def __init__(self, motion: ALMotion):
        self.motion = motion

    def getState(self) -> str:
        return self.motion.life

    def setState(self, state: str) -> None:
        if state not in LIFE_STATES:
            raise RuntimeError(f"ALAutonomousLife: state must be one of {', '.join(LIFE_STATES)}, got {state!r}")
        if state == "disabled" and self.motion.life != "disabled":
            self.motion.rest()  # blocks off the lock, as any motion
        with self.motion.lock:
            self.motion.life = state
