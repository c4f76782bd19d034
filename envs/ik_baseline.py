"""The baseline the paper argues against: inverse-kinematics point-to-point drawing on the same robot.

A line becomes waypoints every `spacing_mm`; the NAO arm's analytic planar IK gives each waypoint's roll
angles; the targets step from waypoint to waypoint at equal intervals over the first `move_share` of the
stroke (each command held until the next; the last held to the end, as the CPG's plateau holds), streamed
to the same position servos the CPG drives.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from envs.scene import SheetFrame


@dataclass(frozen=True)
class IKPlan:
    targets: np.ndarray  # (n_steps, 2) rad
    waypoints_mm: np.ndarray  # (k, 2)
    commands: int  # joint commands sent for the line


def ik_line(
    sheet: SheetFrame, start_mm, end_mm, n_steps: int, spacing_mm: float = 2.0, move_share: float = 0.6
) -> IKPlan:
    """Joint-target trajectory (n_steps, 2) drawing start -> end point to point; ValueError if out of reach."""
    start, end = np.asarray(start_mm, float), np.asarray(end_mm, float)
    length = float(np.linalg.norm(end - start))
    k = max(1, int(np.ceil(length / spacing_mm)))
    waypoints = start + np.linspace(0.0, 1.0, k + 1)[:, None] * (end - start)
    q = sheet.joints_for(waypoints)
    if np.isnan(q).any():
        raise ValueError(f"the line {start.tolist()} -> {end.tolist()} mm leaves the arm's reach")
    # command i (of k: waypoints 1..k) is sent at step round(i * move_steps / k); before it, the start holds
    move_steps = move_share * n_steps
    switch = np.round(np.arange(0, k) * move_steps / k).astype(int)
    index = np.searchsorted(switch, np.arange(n_steps), side="right")
    return IKPlan(q[index], waypoints, k)
