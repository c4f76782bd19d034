"""The baseline the paper argues against: inverse-kinematics point-to-point drawing on the same robot.

A line becomes waypoints every `spacing_mm`; the NAO arm's analytic planar IK (the nominal kinematic
model) gives each waypoint's roll angles; the commands step from waypoint to waypoint at equal intervals
over the first `move_share` of the stroke (each held until the next; the last held to the end, as the CPG's
plateau holds), streamed to the same position servos the CPG drives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.scene import SheetFrame
from cpgdraw.robots.protocol import JointTrajectory


@dataclass(frozen=True)
class IKPlan:
    program: JointTrajectory
    waypoints_mm: np.ndarray  # (k + 1, 2), start included

    @property
    def commands(self) -> int:
        return self.program.commands


def ik_line(
    sheet: SheetFrame,  # or any kinematic model with joints_for(p_mm), e.g. robot_learning.identify.ArmModel
    start_mm,
    end_mm,
    duration_s: float = 1.0,
    spacing_mm: float = 2.0,
    move_share: float = 0.6,
    grid_s: float = 0.002,
) -> IKPlan:
    """The point-to-point program for start -> end; CpgdrawError if the line leaves the arm's reach.

    Command times are whole multiples of grid_s (the physics step), so the simulator samples them exactly.
    """
    start, end = np.asarray(start_mm, float), np.asarray(end_mm, float)
    length = float(np.linalg.norm(end - start))
    k = max(1, int(np.ceil(length / spacing_mm)))
    waypoints = start + np.linspace(0.0, 1.0, k + 1)[:, None] * (end - start)
    q = sheet.joints_for(waypoints)
    if np.isnan(q).any():
        raise CpgdrawError(f"the line {start.tolist()} -> {end.tolist()} mm leaves the arm's reach")
    # command i (of k: waypoints 1..k) is sent at step round(i * move_steps / k)
    move_steps = move_share * int(round(duration_s / grid_s))
    switch = np.round(np.arange(0, k) * move_steps / k).astype(int)
    return IKPlan(JointTrajectory(switch * grid_s, q[1:], duration_s, k), waypoints)
