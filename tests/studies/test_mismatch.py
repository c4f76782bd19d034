"""The study of drawers over variants (studies.mismatch): what each stage of learning is charged."""

from cpgdraw.robot_learning.board import CountingRobot, RobotCost
from cpgdraw.studies.mismatch import _next_stage


class Board:
    """A robot's board: how often it was wiped."""

    sheet_mm, camera_fovy_deg, control_dt_s, dry_run = (60.0, 60.0), 47.6, 0.002, False

    def __init__(self):
        self.wipes = 0

    def request_wipe(self) -> None:
        self.wipes += 1


def test_a_stage_after_another_starts_on_a_clean_board_that_it_does_not_pay_for():
    base = Board()
    robot = CountingRobot(base)
    robot.request_wipe()  # a stage's own wipe is counted
    assert robot.cost.wipes == 1
    robot.cost = _next_stage(base, after_another=True)
    assert base.wipes == 2 and robot.cost == RobotCost()  # the board was wiped, on nobody's bill
    robot.cost = _next_stage(base, after_another=False)
    assert base.wipes == 2  # the first stage finds the calibration's clean board
