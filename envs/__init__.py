"""NaoDrawLine-v0 and the simulation core. `import envs` registers the environment with Gymnasium.

import gymnasium as gym, envs
env = gym.make("NaoDrawLine-v0")
venv = gym.make_vec("NaoDrawLine-v0", num_envs=64, vectorization_mode="vector_entry_point")
"""

import gymnasium as gym

from envs.measure import PAPER_ANGLES_DEG, PENALTY, LineMeasure, measure_lines, objectives, wrap_deg
from envs.robot_spec import RobotSpec
from envs.scene import DEFAULT_SHEET_MM, MARGIN_MM, SheetFrame, load_model, make_sheet
from envs.simulator import ALPHA_MAX, StrokeBatch, StrokeConfig, StrokeSimulator

ENV_ID = "NaoDrawLine-v0"

if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="envs.nao_draw_line_v0:NaoDrawLineEnv",
        vector_entry_point="envs.vector:NaoDrawLineVectorEnv",
    )

__all__ = [
    "ALPHA_MAX",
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
