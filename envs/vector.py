"""Native vector env of NaoDrawLine-v0: all strokes of a step in one multi-threaded mujoco.rollout call."""

from __future__ import annotations

from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from envs.measure import PAPER_ANGLES_DEG, wrap_deg
from envs.nao_draw_line_v0 import (
    DEFAULT_LENGTHS_MM,
    OPTION_KEYS,
    make_spaces,
    observation,
    start_joints_for,
    validate_start_joints,
    validate_target,
)
from envs.scene import DEFAULT_SHEET_MM, MARGIN_MM, make_sheet
from envs.simulator import StrokeConfig, StrokeSimulator


class NaoDrawLineVectorEnv(VectorEnv):
    """`num_envs` NaoDrawLine-v0 strokes per step, equal to the single env's stroke for stroke.

    Reset options are those of NaoDrawLine-v0 with one row per env: `start_mm` (n, 2) or
    `start_joint_rad` (n, 2), `target` (n, 2); missing ones are drawn at random. Every episode is one
    step, so autoreset is SAME_STEP: the step returns the next episodes' start observations, and the
    finished ones are in `infos["final_obs"]` / `infos["final_info"]` (no step is wasted on a reset).
    Info values are arrays over envs (trace_mm an object array of (k, 2) arrays).
    """

    metadata = {"autoreset_mode": AutoresetMode.SAME_STEP, "render_modes": []}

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
    ):
        if render_mode is not None:
            raise ValueError("the vector env does not render; render single NaoDrawLine-v0 envs")
        if int(num_envs) < 1:
            raise ValueError(f"num_envs must be >= 1, got {num_envs}")
        self.num_envs = int(num_envs)
        self.sim = StrokeSimulator(make_sheet(sheet_mm), StrokeConfig(duration_s, settle_s, pattern), nthread)
        self.sheet = self.sim.sheet
        self.lengths_mm = tuple(float(v) for v in lengths_mm)
        self.single_action_space, self.single_observation_space = make_spaces()
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self._states = np.zeros((self.num_envs, self.sim.nstate))
        self._q_start = np.zeros((self.num_envs, 2))
        self._targets = np.zeros((self.num_envs, 2))

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - set(OPTION_KEYS)
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; known: {', '.join(OPTION_KEYS)}")
        self._begin_episodes(options)
        return self._obs(), {"start_joint_rad": self._q_start.copy(), "target": self._targets.copy()}

    def _rows(self, value, name: str) -> np.ndarray:
        rows = np.asarray(value, dtype=float)
        if rows.shape != (self.num_envs, 2):
            raise ValueError(f"{name} must have shape ({self.num_envs}, 2), got {rows.shape}")
        return rows

    def _begin_episodes(self, options: dict[str, Any]) -> None:
        n = self.num_envs
        if "start_mm" in options and "start_joint_rad" in options:
            raise ValueError("give start_mm or start_joint_rad, not both")
        if "start_joint_rad" in options:
            q = np.array(
                [validate_start_joints(r, self.sim) for r in self._rows(options["start_joint_rad"], "start_joint_rad")]
            )
        else:
            if "start_mm" in options:
                starts = self._rows(options["start_mm"], "start_mm")
            else:
                lo, hi = MARGIN_MM, np.array([self.sheet.width_mm, self.sheet.height_mm]) - MARGIN_MM
                starts = self.np_random.uniform(lo, hi, size=(n, 2))
            q = np.array([start_joints_for(r, self.sheet) for r in starts])
        if "target" in options:
            targets = np.array([validate_target(r) for r in self._rows(options["target"], "target")])
        else:
            angles = np.asarray(PAPER_ANGLES_DEG)[self.np_random.integers(len(PAPER_ANGLES_DEG), size=n)]
            lengths = np.asarray(self.lengths_mm)[self.np_random.integers(len(self.lengths_mm), size=n)]
            targets = np.stack([angles, lengths], axis=1)
        self._q_start, self._targets = q, targets
        self._states, self._tip, self._qroll = self.sim.settle(q, readout=True)

    def step(self, actions):
        actions = np.asarray(actions, dtype=np.float64)
        if actions.shape != (self.num_envs, 2) or not np.all(np.isfinite(actions)):
            raise ValueError(f"actions must be finite with shape ({self.num_envs}, 2), got {actions.shape}")
        alpha = np.clip(actions, self.single_action_space.low, self.single_action_space.high)
        batch = self.sim.run(self._states, self._q_start, alpha, self._targets)
        rewards = -(batch.f1 + batch.f2)
        final_info = batch_info(batch, self._targets)
        final_info["action_clipped"] = np.any(alpha != actions, axis=1)
        final_info["alpha_star"] = alpha
        final_obs = observation(batch.final_tip_mm, batch.final_qroll, self._targets)
        self._begin_episodes({})  # SAME_STEP autoreset: the next episodes start now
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


def batch_info(batch, targets: np.ndarray) -> dict:
    """The single env's info keys as arrays over envs, built without a per-env loop."""
    m = batch.measure
    traces = np.empty(len(m.traces), dtype=object)
    traces[:] = m.traces
    return {
        "angle_deg": m.angle_deg,
        "length_mm": m.length_mm,
        "start_mm": m.start_mm,
        "end_mm": m.end_mm,
        "trace_mm": traces,
        "angle_error_deg": wrap_deg(m.angle_deg - targets[:, 0]),
        "length_error_mm": m.length_mm - targets[:, 1],
        "f1": batch.f1,
        "f2": batch.f2,
        "straightness_mm": m.straightness_mm,
        "joint_limit_hit": batch.joint_limit_hit,
        "sim_steps": np.full(len(targets), batch.sim_steps),
    }
