"""The robots: the `Robot` protocol, the simulated NAO, a real NAO over NAOqi, and the one stroke executor.

from cpgdraw.robots import SimRobot, CPGAction
robot = SimRobot((60, 60)); robot.move_to(q); robot.pen_down(); robot.stroke(CPGAction(alphas))

`SimRobot` is a NAO in MuJoCo (its camera, its ink, a film of it); `robots.naoqi_robot.NaoqiRobot` drives a
real one over LibQi (the [nao] extra), and `robots.naoqi_server` serves a simulated NAO as NAOqi would. Every
stroke of drawing and of learning is `execute_stroke`: what the robot senses of it, never the simulator's truth.
"""

from cpgdraw.robots.executor import Executed, execute_stroke
from cpgdraw.robots.film import Film, FilmConfig
from cpgdraw.robots.protocol import (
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
from cpgdraw.robots.sim_robot import SimRobot, camera_view

__all__ = [
    "REST_RAD",
    "CPGAction",
    "CPGArcAction",
    "Executed",
    "Film",
    "FilmConfig",
    "JointTrajectory",
    "MotorProgram",
    "Robot",
    "RobotFault",
    "SimRobot",
    "SimulatorTruth",
    "StrokeLog",
    "camera_view",
    "execute_stroke",
]
