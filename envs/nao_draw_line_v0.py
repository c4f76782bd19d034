"""NaoDrawLine-v0: one episode = one straight-line stroke drawn by one MLMP-CPG action."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces

from envs.measure import PAPER_ANGLES_DEG
from envs.scene import DEFAULT_SHEET_MM, MARGIN_MM, make_sheet
from envs.simulator import ALPHA_MAX, FULL, StrokeBatch, StrokeConfig, StrokeSimulator

OPTION_KEYS = ("start_mm", "start_joint_rad", "target", "keep_ink")
DEFAULT_LENGTHS_MM = (15.0, 25.0)
CAMERAS = ("overview", "nao_bottom", "top")


class NaoDrawLineEnv(gym.Env):
    """
    ## Description
    A NAO humanoid's left arm holds a pen on a horizontal whiteboard (MuJoCo). The pen is driven by
    the Multi-Layered Multi-Pattern CPG of Atoofi, Hamker & Nassour (2018): one CPG per roll joint, the
    plateau pattern, and one *signed alpha* per joint (eq 8) coordinating the pair. One action is one
    whole stroke; the ink the simulated pen tip lays on the board is measured as a line.

    ## Action Space
    `Box(-0.4, 0.4, (2,), float64)`: the signed alphas alpha* = (alpha*_SR, alpha*_ER).

    | Num | Action                                   | Min  | Max | Joint         | Unit |
    |-----|------------------------------------------|------|-----|---------------|------|
    | 0   | signed alpha of LShoulderRoll's CPG      | -0.4 | 0.4 | LShoulderRoll | none |
    | 1   | signed alpha of LElbowRoll's CPG         | -0.4 | 0.4 | LElbowRoll    | none |

    |alpha*| is the PF slope, sgn(alpha*) the injected current's sign: alpha* > 0 moves the joint in its
    positive direction. An action outside the box is clipped and `info["action_clipped"]` is True; a
    non-finite action raises ValueError.

    ## Observation Space
    `Box(7,) float64` (bounds: +-1000 mm, +-1, 0..1000 mm, +-pi rad); after reset it describes the
    start, after step the end of the stroke.

    | Num | Observation                          | Unit |
    |-----|--------------------------------------|------|
    | 0   | pen tip x on the sheet               | mm   |
    | 1   | pen tip y on the sheet               | mm   |
    | 2   | cos of the target angle              | none |
    | 3   | sin of the target angle              | none |
    | 4   | target length                        | mm   |
    | 5   | LShoulderRoll angle                  | rad  |
    | 6   | LElbowRoll angle                     | rad  |

    Sheet frame: origin at the sheet's bottom-left corner seen from above with the robot at the bottom,
    +x to the robot's right, +y away from it; angles in degrees counter-clockwise from +x, in (-180, 180].

    ## Rewards
    reward = -(f1 + f2) (eq 9), f1 = |theta - theta_d| / 180, f2 = |l - l_d| / 100 (degrees, mm), where
    theta and l run from the first to the last inked point. A roll joint that reaches its limit (or is
    commanded past it) before the stroke ends, or a stroke that lays no line, gets f1 = f2 = 10.

    ## Starting State
    `reset` poses the arm at the start (analytic planar inverse kinematics of the NAO arm for
    `start_mm`, or the given `start_joint_rad`) and lets the pen settle on the board (`settle_s`).
    Without options: a uniform random start at least 10 mm inside the sheet and a random target among
    the paper's 8 directions x `lengths_mm`.

    ## Episode End
    Every step terminates: one action, one stroke (`duration_s` seconds of physics, 1.0 by default).

    ## Reset options
    | key               | value                                    | meaning                          |
    |-------------------|------------------------------------------|----------------------------------|
    | `start_mm`        | (x, y) on the sheet                      | where the pen starts             |
    | `start_joint_rad` | (LShoulderRoll, LElbowRoll)              | start posture, instead of start_mm |
    | `target`          | (angle_deg, length_mm)                   | the desired line                 |
    | `keep_ink`        | bool (default False)                     | keep earlier strokes' ink        |

    ## Info (after step)
    angle_deg, length_mm, start_mm, end_mm, trace_mm (N x 2 inked points, sheet mm), angle_error_deg,
    length_error_mm, f1, f2, straightness_mm (max distance of the ink from its start-end chord),
    joint_limit_hit, action_clipped, sim_steps (physics steps of the stroke), alpha_star.

    ## Arguments
    | argument      | default        | meaning                                              |
    |---------------|----------------|------------------------------------------------------|
    | `render_mode` | None           | "rgb_array" or "rgb_array_list" (frames across the stroke) |
    | `sheet_mm`    | (60.0, 60.0)   | sheet size, centred on the board, must be reachable  |
    | `duration_s`  | 1.0            | stroke duration in seconds                           |
    | `settle_s`    | 0.05           | pen settling time at reset in seconds                |
    | `pattern`     | "plateau"      | RG pattern (plateau, quiescent, almost-oscillation, oscillation) |
    | `lengths_mm`  | (15.0, 25.0)   | target lengths of random episodes                    |
    | `camera`      | "overview"     | "overview", "nao_bottom" or "top"                    |
    | `width`       | 480            | render width in pixels                               |
    | `height`      | 360            | render height in pixels                              |

    ## Version History
    * v0: initial version.
    """

    metadata = {"render_modes": ["rgb_array", "rgb_array_list"], "render_fps": 30}

    def __init__(
        self,
        render_mode: str | None = None,
        sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
        duration_s: float = 1.0,
        settle_s: float = 0.05,
        pattern: str = "plateau",
        lengths_mm: tuple[float, ...] = DEFAULT_LENGTHS_MM,
        camera: str = "overview",
        width: int = 480,
        height: int = 360,
    ):
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r} not in {self.metadata['render_modes']}")
        if duration_s <= 0 or settle_s <= 0:
            raise ValueError("duration_s and settle_s must be > 0 seconds")
        self.render_mode, self.camera = render_mode, camera
        self.lengths_mm = tuple(float(v) for v in lengths_mm)
        self.sim = StrokeSimulator(make_sheet(sheet_mm), StrokeConfig(duration_s, settle_s, pattern), nthread=1)
        self.sheet = self.sim.sheet
        if camera not in CAMERAS:
            raise ValueError(f"camera {camera!r} not in {CAMERAS}")
        self.action_space, self.observation_space = make_spaces()
        self._width, self._height = width, height
        self._renderer = None
        self._frames: list[np.ndarray] = []
        self._data = mujoco.MjData(self.model)
        self._state = self.sim.posed_states(self.sheet.joints_for(np.array([30.0, 30.0])))[0]
        self._tip, self._qroll = np.array([30.0, 30.0]), self.sheet.joints_for(np.array([30.0, 30.0]))
        self._q_start = np.zeros(2)
        self._target = np.array([0.0, self.lengths_mm[0]])

    # -- MujocoEnv-like access ----------------------------------------------------------------------
    @property
    def model(self) -> mujoco.MjModel:
        return self.sim.model

    @property
    def data(self) -> mujoco.MjData:
        mujoco.mj_setState(self.model, self._data, self._state, FULL)
        mujoco.mj_forward(self.model, self._data)
        return self._data

    # -- episode ------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(OPTION_KEYS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {', '.join(OPTION_KEYS)}")
        q_start = self._start_joints(options)
        self._target = self._parse_target(options.get("target"))
        self._q_start = q_start
        states, tip, q = self.sim.settle(q_start[None], readout=True)
        self._state, self._tip, self._qroll = states[0], tip[0], q[0]
        self._frames = []
        if self._renderer is not None and not options.get("keep_ink", False):
            self._renderer.clear_ink()
        if self.render_mode == "rgb_array_list":
            self._frames.append(self._render_state(self._state))
        return self._obs(), {"start_joint_rad": q_start.copy(), "target": self._target.copy()}

    def step(self, action):
        action = np.asarray(action, dtype=np.float64).reshape(-1)
        if action.shape != (2,) or not np.all(np.isfinite(action)):
            raise ValueError(f"action must be 2 finite signed alphas, got {action!r}")
        alpha = np.clip(action, self.action_space.low, self.action_space.high)
        record = self.render_mode is not None
        batch = self.sim.run(self._state[None], self._q_start[None], alpha[None], self._target[None], record=record)
        info = self._finish(batch)
        info["action_clipped"] = bool(np.any(alpha != action))
        info["alpha_star"] = alpha.copy()
        reward = -(info["f1"] + info["f2"])
        return self._obs(), float(reward), True, False, info

    def stroke_targets(self, joint_targets: np.ndarray):
        """Like `step`, but the stroke follows given joint targets (n_steps, 2) rad instead of the CPG's:
        for baseline controllers (e.g. envs.ik_baseline), measured and rendered the same way."""
        batch = self.sim.run_targets(
            self._state[None],
            np.asarray(joint_targets, float)[None],
            self._target[None],
            record=self.render_mode is not None,
        )
        info = self._finish(batch)
        return self._obs(), float(-(info["f1"] + info["f2"])), True, False, info

    def _finish(self, batch: StrokeBatch) -> dict[str, Any]:
        info = stroke_info(batch, 0, self._target)
        if self.render_mode is not None:
            self._paint_stroke(batch)
        self._state = batch.final_state[0].copy()
        self._q_start = batch.final_qroll[0].copy()  # a further step strokes on from where the pen stopped
        self._tip, self._qroll = batch.final_tip_mm[0].copy(), batch.final_qroll[0].copy()
        self._state[0] = 0.0
        return info

    def _start_joints(self, options: dict[str, Any]) -> np.ndarray:
        if "start_mm" in options and "start_joint_rad" in options:
            raise ValueError("give start_mm or start_joint_rad, not both")
        if "start_joint_rad" in options:
            return validate_start_joints(options["start_joint_rad"], self.sim)
        if "start_mm" in options:
            return start_joints_for(options["start_mm"], self.sheet)
        lo, hi = MARGIN_MM, np.array([self.sheet.width_mm, self.sheet.height_mm]) - MARGIN_MM
        return start_joints_for(self.np_random.uniform(lo, hi), self.sheet)

    def _parse_target(self, target) -> np.ndarray:
        if target is None:
            angle = PAPER_ANGLES_DEG[int(self.np_random.integers(len(PAPER_ANGLES_DEG)))]
            length = self.lengths_mm[int(self.np_random.integers(len(self.lengths_mm)))]
            return np.array([angle, length])
        return validate_target(target)

    def _obs(self) -> np.ndarray:
        return observation(self._tip[None], self._qroll[None], self._target[None])[0]

    # -- rendering ----------------------------------------------------------------------------------
    @property
    def renderer(self):
        if self._renderer is None:
            from envs.render import SceneRenderer

            self._renderer = SceneRenderer(self.model, self.sheet, self._width, self._height)
        return self._renderer

    def _render_state(self, state: np.ndarray) -> np.ndarray:
        mujoco.mj_setState(self.model, self._data, state, FULL)
        mujoco.mj_forward(self.model, self._data)
        return self.renderer.render(self._data, self.camera)

    def _paint_stroke(self, batch: StrokeBatch) -> None:
        tip, inked, states = batch.tip_mm[0], batch.inked[0], batch.states[0]
        if self.render_mode != "rgb_array_list":
            self.renderer.paint_ink(tip, inked)
            return
        stride = max(1, int(round(1.0 / (self.metadata["render_fps"] * self.model.opt.timestep))))
        painted = 0
        for k in list(range(stride - 1, len(states), stride)) + [len(states) - 1]:
            self.renderer.paint_ink(tip[painted : k + 1], inked[painted : k + 1])
            painted = k
            self._frames.append(self._render_state(states[k]))

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "rgb_array":
            return self._render_state(self._state)
        frames, self._frames = self._frames, []
        return frames

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.sim.close()


# -- shared helpers (also used by the vector env) -----------------------------------------------------
def observation(tip_mm: np.ndarray, q_roll: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Observations (n, 7) from the pen-tip and joint sensors' readings and the targets (angle_deg, length_mm)."""
    a = np.radians(target[:, 0])
    return np.column_stack([tip_mm, np.cos(a), np.sin(a), target[:, 1], q_roll])


def make_spaces() -> tuple[spaces.Box, spaces.Box]:
    """(action_space, observation_space) of one stroke, as tabled in NaoDrawLineEnv's docstring."""
    action = spaces.Box(-ALPHA_MAX, ALPHA_MAX, (2,), np.float64)
    low = np.array([-1000.0, -1000.0, -1.0, -1.0, 0.0, -np.pi, -np.pi])
    high = np.array([1000.0, 1000.0, 1.0, 1.0, 1000.0, np.pi, np.pi])
    return action, spaces.Box(low, high, dtype=np.float64)


def start_joints_for(start_mm, sheet) -> np.ndarray:
    start = np.asarray(start_mm, dtype=float).reshape(-1)
    if start.shape != (2,) or not np.all(np.isfinite(start)):
        raise ValueError(f"start_mm must be two finite numbers (x, y) in mm, got {start_mm!r}")
    if not sheet.contains(start):
        raise ValueError(f"start_mm {start.tolist()} is outside {sheet.region()}; the pen can only start on the sheet")
    q = sheet.joints_for(start)
    if np.any(np.isnan(q)):
        raise ValueError(f"start_mm {start.tolist()} is out of the pen's reach; reachable: {sheet.region()}")
    return q


def validate_start_joints(q, sim: StrokeSimulator) -> np.ndarray:
    q = np.asarray(q, dtype=float).reshape(-1)
    low, high = sim.physics.ctrl_low, sim.physics.ctrl_high
    if q.shape != (2,) or not np.all(np.isfinite(q)) or np.any(q < low) or np.any(q > high):
        raise ValueError(
            f"start_joint_rad must be (LShoulderRoll, LElbowRoll) within [{low[0]}, {high[0]}] x "
            f"[{low[1]}, {high[1]}] rad, got {q!r}"
        )
    tip = sim.sheet.pen_mm(q)
    if not sim.sheet.contains(tip):
        raise ValueError(
            f"start_joint_rad {q.tolist()} puts the pen at {tip.round(1).tolist()} mm, outside {sim.sheet.region()}"
        )
    return q


def validate_target(target) -> np.ndarray:
    t = np.asarray(target, dtype=float).reshape(-1)
    if t.shape != (2,) or not np.all(np.isfinite(t)) or t[1] <= 0:
        raise ValueError(f"target must be (angle_deg, length_mm) with length_mm > 0, got {target!r}")
    from envs.measure import wrap_deg

    return np.array([float(wrap_deg(t[0])), t[1]])


def stroke_info(batch: StrokeBatch, i: int, target: np.ndarray) -> dict[str, Any]:
    """The documented info dict of stroke i of a batch."""
    m = batch.measure
    from envs.measure import wrap_deg

    return {
        "angle_deg": float(m.angle_deg[i]),
        "length_mm": float(m.length_mm[i]),
        "start_mm": m.start_mm[i].copy(),
        "end_mm": m.end_mm[i].copy(),
        "trace_mm": m.traces[i],
        "angle_error_deg": float(wrap_deg(m.angle_deg[i] - target[0])),
        "length_error_mm": float(m.length_mm[i] - target[1]),
        "f1": float(batch.f1[i]),
        "f2": float(batch.f2[i]),
        "straightness_mm": float(m.straightness_mm[i]),
        "joint_limit_hit": bool(batch.joint_limit_hit[i]),
        "sim_steps": int(batch.sim_steps),
    }
