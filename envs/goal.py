"""NaoDrawLineGoal-v0 and -v1: the line envs as the goal-conditioned task a reinforcement learner trains on.

One episode is one stroke, as in NaoDrawLine: the goal is any line anywhere on the sheet (a random start at least
10 mm inside it, an angle uniform in (-180, 180], a length uniform in `lengths_mm`, its end on the sheet and in
the arm's reach), not one of the paper's 8 directions. Observations and actions are scaled to about [-1, 1],
as Stable-Baselines3's algorithms expect; the reward is the line env's own, -(f1 + f2) (eq 9).

import gymnasium as gym, envs
env = gym.make("NaoDrawLineGoal-v1")                    # NaoDrawLine-v1 inside: 4 actions, straight strokes
obs, info = env.reset(seed=0)                           # a random line; info["start_mm"], info["target"]
obs, info = env.reset(options={"start_mm": (30, 30), "target": (45.0, 20.0)})   # a given one
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import ACTION_DIMS, ENV_ID, ENV_ID_V1, action_bounds
from cpgdraw.envs.scene import MARGIN_MM, SheetFrame

__all__ = ["GOAL_ENV_ID", "GOAL_ENV_ID_V1", "GOAL_LENGTHS_MM", "GoalConditionedLine", "line_errors", "random_lines",
           "sample_lines"]  # fmt: skip

GOAL_ENV_ID, GOAL_ENV_ID_V1 = "NaoDrawLineGoal-v0", "NaoDrawLineGoal-v1"
GOAL_OF = {GOAL_ENV_ID: ENV_ID, GOAL_ENV_ID_V1: ENV_ID_V1}
GOAL_LENGTHS_MM = (10.0, 40.0)  # the lines a figure is made of (shorter ones are skipped, longer ones bow)
# a residual policy's reach around a prior's action, as a share of the bounds: +-0.02 on an alpha, whose map values
# are 0.03-0.05 on average (0.17 at most); a quarter of the bounds let the untrained policy spoil the prior (17 deg)
RESIDUAL_SCALE = 0.05


def sample_lines(rng: np.random.Generator, n: int, sheet: SheetFrame, lengths_mm=GOAL_LENGTHS_MM):
    """n random lines on the sheet: (starts (n, 2) mm, targets (n, 2) = (angle_deg, length_mm)). A start is
    uniform >= MARGIN_MM inside the sheet, the angle uniform in (-180, 180], the length uniform in lengths_mm;
    a line whose end leaves the sheet or the arm's reach is drawn again."""
    size = np.array([sheet.width_mm, sheet.height_mm])
    starts, targets = [], []
    while len(starts) < n:
        s = rng.uniform(MARGIN_MM, size - MARGIN_MM)
        a, length = rng.uniform(-180.0, 180.0), rng.uniform(*lengths_mm)
        end = s + length * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
        if sheet.contains(end) and not np.isnan(sheet.joints_for(end)).any():
            starts.append(s)
            targets.append((a, length))
    return np.array(starts), np.array(targets)


def random_lines(n: int, seed: int, sheet: SheetFrame, lengths_mm=GOAL_LENGTHS_MM):
    """The fixed set of n lines of `seed` (`sample_lines`): the evaluation lines every learner is judged on."""
    return sample_lines(np.random.default_rng(seed), n, sheet, lengths_mm)


class GoalConditionedLine(gym.Wrapper):
    """
    ## Description
    A NaoDrawLine env (v0 or v1) whose every reset asks for a random line anywhere on the sheet (see the
    module), with observations and actions scaled for a neural policy. One step is one stroke.

    ## Action Space
    `Box(-1, 1, (d,), float32)`, d = 2 (v0) or 4 (v1): the line env's action divided by its bounds
    (alphas / 0.4; v1's rho / 1.0 and delta / 0.25 s). A component outside [-1, 1] is clipped.

    ## Observation Space
    `Box(-2, 2, (7,), float32)`:

    | Num | Observation                                           | Unit |
    |-----|-------------------------------------------------------|------|
    | 0   | start x scaled to the sheet: 2 x / width - 1          | none |
    | 1   | start y scaled to the sheet: 2 y / height - 1         | none |
    | 2   | cos of the target angle                               | none |
    | 3   | sin of the target angle                               | none |
    | 4   | target length scaled to lengths_mm: -1 at the shortest, 1 at the longest | none |
    | 5   | LShoulderRoll at the start                            | rad  |
    | 6   | LElbowRoll at the start                               | rad  |

    ## Rewards
    The line env's: -(f1 + f2) (eq 9); -20 for a stroke that hits a joint limit or lays no line.

    ## Episode End
    Every step terminates (one stroke); the observation after it repeats the goal's.

    ## Reset options
    `start_mm` and `target` (angle_deg, length_mm) give the line (both, or neither: a random one).

    ## Info
    The line env's (angle_error_deg, length_error_mm, straightness_mm, trace_mm, ...), and after reset
    start_mm and target.

    ## Version History
    * v0 wraps NaoDrawLine-v0, v1 wraps NaoDrawLine-v1.
    """

    def __init__(self, env: gym.Env, lengths_mm=GOAL_LENGTHS_MM, prior=None, residual_scale: float = RESIDUAL_SCALE):
        """prior(start_mm, angle_deg, length_mm) -> the line env's action (a map's plan, `CoordinationMap.plan`):
        with one, the policy's action is a residual, action = prior + residual_scale * bounds * policy's."""
        super().__init__(env)
        if not (np.isfinite(residual_scale) and 0 < residual_scale <= 2):
            raise CpgdrawError(f"residual_scale must be in (0, 2], got {residual_scale!r}")
        self.prior, self.residual_scale = prior, float(residual_scale)
        self._line: tuple[np.ndarray, np.ndarray] | None = None
        lo, hi = (float(v) for v in lengths_mm)
        if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi <= 80.0):
            raise CpgdrawError(f"lengths_mm must be (min, max) with 0 < min < max <= 80 mm, got {lengths_mm!r}")
        self.lengths_mm = (lo, hi)
        self.sheet: SheetFrame = env.unwrapped.sim.sheet
        self.bounds = action_bounds(env.unwrapped.ACTION_DIM)
        d = len(self.bounds)
        self.action_space = spaces.Box(-1.0, 1.0, (d,), np.float32)
        self.observation_space = spaces.Box(-2.0, 2.0, (7,), np.float32)
        self._goal = np.zeros(7, np.float32)

    def goal_observation(self, start_mm, target, q_start) -> np.ndarray:
        """The scaled observation of one line (see the class's table)."""
        x, y = np.asarray(start_mm, float)
        a, length = np.radians(target[0]), float(target[1])
        lo, hi = self.lengths_mm
        return np.array([2 * x / self.sheet.width_mm - 1, 2 * y / self.sheet.height_mm - 1, np.cos(a), np.sin(a),
                         2 * (length - lo) / (hi - lo) - 1, *np.asarray(q_start, float)], np.float32)  # fmt: skip

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        options = dict(options or {})
        if ("start_mm" in options) != ("target" in options):
            raise CpgdrawError("give both start_mm and target (a line), or neither (a random one)")
        if seed is not None:
            super().reset(seed=seed)  # seeds the inner env's np_random, which draws the lines
        if "start_mm" not in options:
            starts, targets = sample_lines(self.env.unwrapped.np_random, 1, self.sheet, self.lengths_mm)
            options.update(start_mm=starts[0], target=targets[0])
        obs, info = self.env.reset(options=options)
        start, target = np.asarray(options["start_mm"], float), np.asarray(options["target"], float)
        self._goal = self.goal_observation(start, target, obs[5:7])
        self._line = (start, target)
        return self._goal.copy(), {**info, "start_mm": start, "target": target}

    def line_action(self, action, start_mm=None, target=None) -> np.ndarray:
        """The line env's action for a policy's scaled one (with a prior, on top of its plan for the line)."""
        a = np.clip(np.asarray(action, dtype=np.float64).reshape(-1), -1.0, 1.0)
        if self.prior is None:
            return a * self.bounds
        start, target = (start_mm, target) if start_mm is not None else self._line
        base = np.asarray(self.prior(start, float(target[0]), float(target[1])), float)
        return np.clip(base + self.residual_scale * a * self.bounds, -self.bounds, self.bounds)

    def step(self, action):
        _, reward, terminated, truncated, info = self.env.step(self.line_action(action))
        return self._goal.copy(), float(reward), terminated, truncated, info


def make_goal_env(line_env_id: str, lengths_mm=GOAL_LENGTHS_MM, prior=None, residual_scale: float = RESIDUAL_SCALE,
                  **kwargs) -> GoalConditionedLine:  # fmt: skip
    """The entry point of NaoDrawLineGoal-v0 / -v1: the line env (kwargs go to it) inside the wrapper."""
    if line_env_id not in ACTION_DIMS:
        raise CpgdrawError(f"line_env_id must be one of {', '.join(ACTION_DIMS)}, got {line_env_id!r}")
    return GoalConditionedLine(gym.make(line_env_id, **kwargs).unwrapped, lengths_mm, prior, residual_scale)


def line_errors(line_env_id: str, sheet_mm, starts: np.ndarray, targets: np.ndarray, actions: np.ndarray) -> dict:
    """Execute one action per line in the line env's native vector env (one batch, both cores) and measure the
    ink: mean, p95 and max of |angle error| (deg), |length error| (mm) and straightness (mm), and joint-limit hits.
    The one measure every learner's evaluation lines are judged by."""
    venv = gym.make_vec(line_env_id, num_envs=len(starts), vectorization_mode="vector_entry_point",
                        sheet_mm=tuple(sheet_mm))  # fmt: skip
    try:
        venv.reset(options={"start_mm": np.asarray(starts, float), "target": np.asarray(targets, float)})
        _, _, _, _, infos = venv.step(np.asarray(actions, float))
    finally:
        venv.close()
    final = infos["final_info"]
    out = {}
    for name, values in (("angle", np.abs(final["angle_error_deg"])), ("length", np.abs(final["length_error_mm"])),
                         ("straight", np.asarray(final["straightness_mm"], float))):  # fmt: skip
        out.update({f"{name}_mean": float(values.mean()), f"{name}_p95": float(np.percentile(values, 95)),
                    f"{name}_max": float(values.max())})  # fmt: skip
    out["limit_hits"] = int(np.sum(final["joint_limit_hit"]))
    return out
