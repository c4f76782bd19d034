"""Native vector envs of NaoDrawLine-v0 and -v1: all strokes of a step in one multi-threaded mujoco.rollout call."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.utils import EzPickle
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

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
)
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import DEFAULT_SHEET_MM, make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator


class NaoDrawLineVectorEnv(VectorEnv, EzPickle):
    """`num_envs` NaoDrawLine-v0 strokes per step, equal to the single env's stroke for stroke.

    Reset options are those of NaoDrawLine-v0 with one row per env: `start_mm` (n, 2) or
    `start_joint_rad` (n, 2), `target` (n, 2); missing ones are drawn at random. Every episode is one
    step, so autoreset is SAME_STEP: the step returns the next episodes' start observations, and the
    finished ones are in `infos["final_obs"]` / `infos["final_info"]` (no step is wasted on a reset).
    Info values are arrays over envs (trace_mm an object array of (k, 2) arrays).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}
    ACTION_DIM = 2

    def __init__(
        self,
        num_envs: int = 64,
        sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
        duration_s: float = 1.0,
        settle_s: float = 0.05,
        pattern: str = "plateau",
        lengths_mm: tuple[float, ...] = DEFAULT_LENGTHS_MM,
        nthread: int | None = None,
        render_mode: str | None = None,
        robot: RobotSpec | None = None,
    ):
        if render_mode is not None:
            raise CpgdrawError("the vector env does not render; render single NaoDrawLine-v0 envs")
        # pickles as its arguments (mujoco's Rollout, the thread pool, cannot be): rebuilt from them
        EzPickle.__init__(self, num_envs=num_envs, sheet_mm=sheet_mm, duration_s=duration_s, settle_s=settle_s,
                          pattern=pattern, lengths_mm=lengths_mm, nthread=nthread, robot=robot)  # fmt: skip
        check_durations(duration_s, settle_s)
        if int(num_envs) < 1:
            raise CpgdrawError(f"num_envs must be >= 1, got {num_envs}")
        self.num_envs = int(num_envs)
        config = StrokeConfig(duration_s, settle_s, pattern)
        self.sim = StrokeSimulator(make_sheet(sheet_mm), config, nthread, robot=robot)
        self.sheet = self.sim.sheet
        self.lengths_mm = check_lengths(lengths_mm)
        self.single_action_space, self.single_observation_space = make_spaces(self.ACTION_DIM)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._states = np.zeros((self.num_envs, self.sim.nstate))
        self._q_start = np.zeros((self.num_envs, 2))
        self._targets = np.zeros((self.num_envs, 2))
        self._started = False

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        self._begin_episodes(options)
        self._started = True
        return self._obs(), {"start_joint_rad": self._q_start.copy(), "target": self._targets.copy()}

    def _begin_episodes(self, options: dict[str, Any] | None) -> None:
        episodes = parse_options(options, self.num_envs, self.sim, self.np_random, self.lengths_mm)
        self._q_start, self._targets = episodes.q_start, episodes.targets
        self._states, self._tip, self._qroll = self.sim.settle(self._q_start, readout=True)

    def step(self, actions):
        if not self._started:
            raise CpgdrawError("call reset() first")
        alpha, clipped = check_alphas(actions, (self.num_envs, self.ACTION_DIM), self.single_action_space)
        batch = self.sim.run(self._states, self._q_start, alpha, self._targets)
        rewards = -(batch.f1 + batch.f2)
        final_info = batch_info(batch, self._targets)
        final_info["action_clipped"] = clipped
        final_info["alpha_star"] = alpha[:, :2]
        if self.ACTION_DIM == 4:
            final_info["timing"] = alpha[:, 2:]
        final_obs = observation(batch.final_tip_mm, batch.final_qroll, self._targets)
        self._begin_episodes(None)  # SAME_STEP autoreset: the next episodes start now
        infos = {
            "final_obs": final_obs,
            "final_info": final_info,
            "_final_obs": np.ones(self.num_envs, bool),
            "_final_info": np.ones(self.num_envs, bool),
        }
        terminated = np.ones(self.num_envs, dtype=bool)
        return self._obs(), rewards, terminated, np.zeros(self.num_envs, dtype=bool), infos

    def _obs(self) -> np.ndarray:
        return observation(self._tip, self._qroll, self._targets)

    def close_extras(self, **kwargs):
        self.sim.close()


class NaoDrawLineV1VectorEnv(NaoDrawLineVectorEnv):
    """Native vector env of NaoDrawLine-v1: actions (num_envs, 4) = alphas, rho and delta per env."""

    ACTION_DIM = 4
