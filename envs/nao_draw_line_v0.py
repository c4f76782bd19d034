"""NaoDrawLine-v0: one episode = one straight-line stroke drawn by one MLMP-CPG action."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import mujoco
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import (
    DEFAULT_LENGTHS_MM,
    batch_info,
    check_alphas,
    check_durations,
    check_lengths,
    make_spaces,
    observation,
    parse_options,
    real_array,
    row_info,
)
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import DEFAULT_SHEET_MM, make_sheet
from cpgdraw.envs.simulator import FULL, StrokeBatch, StrokeConfig, StrokeSimulator

CAMERAS = ("overview", "nao_bottom", "top")


class NaoDrawLineEnv(gym.Env, EzPickle):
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
    chord_deviation_mm (signed distance from the chord at 1/4, 1/2, 3/4 of it, + to the left), joint_limit_hit,
    action_clipped, sim_steps (physics steps of the stroke), alpha_star.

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
    | `robot`       | None           | an `envs.RobotSpec` variant (None: the nominal NAO) |

    With a variant `robot`, `start_mm` is placed by the nominal model's inverse kinematics (the pen lands near
    it); the model-free pipeline places starts with `start_joint_rad` from its own calibration.

    ## Version History
    * v0: initial version (the `robot` argument, a RobotSpec variant, added without changing nominal results).
    """

    metadata = {"render_modes": ["rgb_array", "rgb_array_list"], "render_fps": 30}
    ACTION_DIM = 2  # the paper's action: one signed alpha per joint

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
        robot: RobotSpec | None = None,
    ):
        # pickles as its arguments (the simulator's thread pool and GL context cannot be): rebuilt from them
        EzPickle.__init__(self, render_mode=render_mode, sheet_mm=sheet_mm, duration_s=duration_s, settle_s=settle_s,
                          pattern=pattern, lengths_mm=lengths_mm, camera=camera, width=width, height=height,
                          robot=robot)  # fmt: skip
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise CpgdrawError(f"render_mode {render_mode!r} not in {self.metadata['render_modes']}")
        check_durations(duration_s, settle_s)
        self.render_mode, self.camera = render_mode, camera
        self.lengths_mm = check_lengths(lengths_mm)
        config = StrokeConfig(duration_s, settle_s, pattern)
        self.sim = StrokeSimulator(make_sheet(sheet_mm), config, nthread=1, robot=robot)
        self.sheet = self.sim.sheet
        if camera not in CAMERAS:
            raise CpgdrawError(f"camera {camera!r} not in {CAMERAS}")
        self.action_space, self.observation_space = self._make_spaces()
        self._width, self._height = width, height
        self._renderer = None
        self._unpainted: list = []  # strokes' ink not yet painted into the renderer's paper
        self._renderer_inked = False  # the renderer's paper has ink (a reset must clear it)
        self._upload_due = False  # the paper has ink the texture on the GPU has not
        self._frames: list[np.ndarray] = []
        self._data = mujoco.MjData(self.model)
        centre = self.sheet.centre_mm  # until the first reset: the pen at the sheet's centre
        self._state = self.sim.posed_states(self.sheet.joints_for(centre))[0]
        self._tip, self._qroll = centre, self.sheet.joints_for(centre)
        self._q_start = np.zeros(2)
        self._target = np.array([0.0, self.lengths_mm[0]])
        self._awaiting_step = False  # True between reset and the episode's one step

    def _make_spaces(self) -> tuple[spaces.Box, spaces.Box]:
        return make_spaces(self.ACTION_DIM)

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
        episode = parse_options(options, None, self.sim, self.np_random, self.lengths_mm)
        self._q_start, self._target = episode.q_start[0], episode.targets[0]
        states, tip, q = self.sim.settle(self._q_start[None], readout=True)
        self._state, self._tip, self._qroll = states[0], tip[0], q[0]
        self._frames = []
        if not episode.keep_ink:
            self._unpainted = []
            if self._renderer is not None and self._renderer_inked:
                self._renderer.clear_ink()  # uploads the blank paper
                self._renderer_inked = self._upload_due = False
        if self.render_mode == "rgb_array_list":
            self._frames.append(self._render_state(self._state))
        self._awaiting_step = True
        return self._obs(), {"start_joint_rad": self._q_start.copy(), "target": self._target.copy()}

    def _begin_step(self) -> None:
        if not self._awaiting_step:
            raise CpgdrawError("call reset() first: every episode is one stroke, and this one has ended or not begun")
        self._awaiting_step = False

    def step(self, action):
        self._begin_step()
        shape = (self.ACTION_DIM,)
        act, clipped = check_alphas(real_array(action).reshape(-1), shape, self.action_space)
        record = self.render_mode is not None
        batch = self.sim.run(self._state[None], self._q_start[None], act[None], self._target[None], record=record)
        info = self._finish(batch)
        info["action_clipped"] = bool(clipped[0])
        info["alpha_star"] = act[:2].copy()
        if self.ACTION_DIM == 4:
            info["timing"] = act[2:].copy()
        reward = -(info["f1"] + info["f2"])
        return self._obs(), float(reward), True, False, info

    def stroke_targets(self, joint_targets: np.ndarray):
        """Like `step`, but the stroke follows given joint targets (n_steps, 2) rad instead of the CPG's:
        for baseline controllers (e.g. drawing.ik_baseline), measured and rendered the same way."""
        self._begin_step()
        batch = self.sim.run_targets(
            self._state[None],
            np.asarray(joint_targets, float)[None],
            self._target[None],
            record=self.render_mode is not None,
        )
        info = self._finish(batch)
        return self._obs(), float(-(info["f1"] + info["f2"])), True, False, info

    def _finish(self, batch: StrokeBatch) -> dict[str, Any]:
        info = row_info(batch_info(batch, self._target[None]), 0)
        if self.render_mode is not None:
            self._paint_stroke(batch)
        self._state = batch.final_state[0].copy()
        self._q_start = batch.final_qroll[0].copy()
        self._tip, self._qroll = batch.final_tip_mm[0].copy(), batch.final_qroll[0].copy()
        self._state[0] = 0.0
        return info

    def _obs(self) -> np.ndarray:
        return observation(self._tip[None], self._qroll[None], self._target[None])[0]

    # -- rendering ----------------------------------------------------------------------------------
    @property
    def renderer(self):
        if self._renderer is None:
            from cpgdraw.envs.render import SceneRenderer

            self._renderer = SceneRenderer(self.model, self.sheet, self._width, self._height)
        return self._renderer

    def _render_state(self, state: np.ndarray) -> np.ndarray:
        return self.renderer.render_state(state, self.camera)

    def _paint_stroke(self, batch: StrokeBatch) -> None:
        tip, inked, states = batch.tip_mm[0], batch.inked[0], batch.states[0]
        if self.render_mode != "rgb_array_list":  # painted when a frame is asked for (SB3's make_vec_env sets
            self._unpainted.append((tip, inked))  # rgb_array for video recorders: most steps are never seen)
            if len(self._unpainted) > 64:  # kept ink over many unrendered episodes: into the texture, memory flat
                for t, k in self._unpainted:
                    self.renderer.paint_ink(t, k, upload=False)
                self._unpainted, self._renderer_inked, self._upload_due = [], True, True
            return
        stride = max(1, int(round(1.0 / (self.metadata["render_fps"] * self.model.opt.timestep))))
        self._frames += [f[0] for f in self.renderer.film_stroke(states, tip, inked, stride, (self.camera,))]

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        if self.render_mode == "rgb_array":
            for tip, inked in self._unpainted:
                self.renderer.paint_ink(tip, inked, upload=False)
            if self._unpainted or self._upload_due:
                self.renderer.upload()
                self._renderer_inked = True
            self._unpainted, self._upload_due = [], False
            return self._render_state(self._state)
        frames, self._frames = self._frames, []
        return frames

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        self.sim.close()
