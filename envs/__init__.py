"""NaoDrawLine-v0 and -v1 and the simulation core. `import envs` registers the environment with Gymnasium.

import gymnasium as gym, envs
env = gym.make("NaoDrawLine-v0")
env1 = gym.make("NaoDrawLine-v1")  # + rho and delta, the joints' relative timing: straight lines
arc = gym.make("NaoDrawArc-v0")  # one circular arc per action
goal = gym.make("NaoDrawLineGoal-v1")  # any line anywhere, scaled for RL (envs.goal)
venv = gym.make_vec("NaoDrawLine-v0", num_envs=64, vectorization_mode="vector_entry_point")
"""

import warnings

import gymnasium as gym

from cpgdraw.envs.episode import ACTION_DIMS, ARC_ENV_ID, ENV_ID, ENV_ID_V1, action_bounds
from cpgdraw.envs.goal import GOAL_ENV_ID, GOAL_ENV_ID_V1, GOAL_OF, GoalConditionedLine
from cpgdraw.envs.measure import PAPER_ANGLES_DEG, PENALTY, LineMeasure, measure_lines, objectives, wrap_deg
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import DEFAULT_SHEET_MM, MARGIN_MM, SheetFrame, load_model, make_sheet
from cpgdraw.envs.simulator import ALPHA_MAX, DELTA_MAX_S, RHO_MAX, StrokeBatch, StrokeConfig, StrokeSimulator

_ENTRY_POINTS = {
    ENV_ID: ("cpgdraw.envs.nao_draw_line_v0:NaoDrawLineEnv", "cpgdraw.envs.vector:NaoDrawLineVectorEnv"),
    ENV_ID_V1: ("cpgdraw.envs.nao_draw_line_v1:NaoDrawLineV1Env", "cpgdraw.envs.vector:NaoDrawLineV1VectorEnv"),
}
# v0 is the paper's action and stays current beside v1; Gymnasium would call it out of date on every make
warnings.filterwarnings("ignore", message=r".*NaoDrawLine(Goal)?-v0 is out of date", category=DeprecationWarning)
for _id, (_entry, _vector) in _ENTRY_POINTS.items():
    if _id not in gym.registry:
        gym.register(id=_id, entry_point=_entry, vector_entry_point=_vector)
if ARC_ENV_ID not in gym.registry:
    gym.register(id=ARC_ENV_ID, entry_point="cpgdraw.envs.nao_draw_arc_v0:NaoDrawArcEnv")
for _goal_id, _line_id in GOAL_OF.items():  # the goal-conditioned views (envs.goal), for reinforcement learning
    if _goal_id not in gym.registry:
        gym.register(id=_goal_id, entry_point="cpgdraw.envs.goal:make_goal_env", kwargs={"line_env_id": _line_id})

__all__ = [
    "ACTION_DIMS",
    "ALPHA_MAX",
    "DELTA_MAX_S",
    "RHO_MAX",
    "ENV_ID_V1",
    "GOAL_ENV_ID",
    "GOAL_ENV_ID_V1",
    "GoalConditionedLine",
    "action_bounds",
    "DEFAULT_SHEET_MM",
    "ENV_ID",
    "MARGIN_MM",
    "PAPER_ANGLES_DEG",
    "PENALTY",
    "RobotSpec",
    "LineMeasure",
    "SheetFrame",
    "StrokeBatch",
    "StrokeConfig",
    "StrokeSimulator",
    "load_model",
    "make_sheet",
    "measure_lines",
    "objectives",
    "wrap_deg",
]
