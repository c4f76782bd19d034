"""Learning on a robot through the `Robot` protocol: its calibration, its arm, its dynamics, its start errors.

from cpgdraw.robot_learning import calibrate, BoardExecutor, CountingRobot, learn_dynamics
run = calibrate(robot, postures=120)                       # image -> joints, the paper's 2-6-2 MLP (sec. 5.3)
board = BoardExecutor(CountingRobot(robot), run.calibration)  # strokes placed apart, seen, their cost counted
dynamics = learn_dynamics(board, planner_of)               # a simulator that draws the way this robot does

Beside `transfer` (the coordination learned in simulation and its transfer over the sheet), this room holds
what is learned on the robot itself; `transfer.fine_tune` drives a `BoardExecutor` as its executor.
"""

from cpgdraw.robot_learning.board import BoardExecutor, BudgetSpent, CountingRobot, PlacementConfig, RobotCost
from cpgdraw.robot_learning.calibrate import CalibrationRun, calibrate, calibration_accuracy
from cpgdraw.robot_learning.dynamics import DynamicsConfig, LearnedDynamics, learn_dynamics
from cpgdraw.robot_learning.identify import ArmModel, identify_arm
from cpgdraw.robot_learning.starts import InkCorrectedCalibration, StartCorrectionConfig

__all__ = [
    "ArmModel",
    "BoardExecutor",
    "BudgetSpent",
    "CalibrationRun",
    "CountingRobot",
    "DynamicsConfig",
    "InkCorrectedCalibration",
    "LearnedDynamics",
    "PlacementConfig",
    "RobotCost",
    "StartCorrectionConfig",
    "calibrate",
    "calibration_accuracy",
    "identify_arm",
    "learn_dynamics",
]
