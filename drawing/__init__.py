"""The robot that copies figures: the `Robot` protocol, the simulated NAO, and draw_figure.

import drawing
result = drawing.draw_figure(image, (60, 60))           # a SimRobot copies the figure in `image`
result = drawing.draw_figure(drawing.Photo(photo), (60, 60))  # a camera photo of a sheet with its 4 markers
robot = drawing.SimRobot((60, 60)); robot.move_to(q); robot.pen_down(); robot.stroke(drawing.CPGAction(a))
"""

from drawing.calibrate import CalibrationRun, calibrate, calibration_accuracy
from drawing.executor import Executed, execute_stroke
from drawing.figure import DrawConfig, Drawer, Drawing, draw_builtin, draw_figure, order_strokes
from drawing.film import Film, FilmConfig
from drawing.ik_baseline import IKPlan, ik_line
from drawing.robot import (
    REST_RAD,
    CPGAction,
    CPGArcAction,
    JointTrajectory,
    MotorProgram,
    Robot,
    RobotFault,
    SimulatorTruth,
    StrokeLog,
)
from drawing.seeing import OnSheet, Photo, Picture, Primitives
from drawing.sim_robot import SimRobot, camera_view

__all__ = [
    "REST_RAD",
    "CPGAction",
    "CPGArcAction",
    "CalibrationRun",
    "DrawConfig",
    "Drawer",
    "Drawing",
    "Executed",
    "Film",
    "FilmConfig",
    "IKPlan",
    "JointTrajectory",
    "MotorProgram",
    "OnSheet",
    "Photo",
    "Picture",
    "Primitives",
    "Robot",
    "RobotFault",
    "SimRobot",
    "SimulatorTruth",
    "StrokeLog",
    "calibrate",
    "camera_view",
    "calibration_accuracy",
    "draw_builtin",
    "draw_figure",
    "execute_stroke",
    "ik_line",
    "order_strokes",
]
