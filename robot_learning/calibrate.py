"""The image -> joint calibration procedure (paper 5.3), driven through any `Robot`.

1. The camera sees the sheet's four markers: the camera pose (PnP with the camera's field of view).
2. The red band on the pen is "a marker at a known distance from the pen": that distance is measured by
   the robot itself, from ink dots the pen leaves on the board (seen on the board plane) against the rays
   through the band (the visible band's centroid is not its geometric centre).
3. The arm visits random postures within the joint limits (no kinematic model); each posture where the
   band is seen over the sheet gives (pen position on the sheet, encoder angles): the training set of the
   2-6-2 trainbr MLP. With `near_sheet_mm`, a posture the datasheet NAO's planar model puts farther than that
   off the sheet is not visited at all (a prior, not this robot's truth: a variant's kinematics move the pen a
   few mm, so a margin of 15 mm skips none that would have shown it over the sheet, and 19 in 20 of those that
   would not). The postures drawn are the same; the robot is spared the ones it would only have looked at.
Only joint encoders and camera images are used. `calibration_accuracy` checks the result in the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from tqdm import tqdm

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_LOW
from cpgdraw.envs.scene import make_sheet
from cpgdraw.perception.binarize import ink_mask
from cpgdraw.perception.calibration import Calibration, TrainConfig, TrainResult
from cpgdraw.perception.camera import CameraPose, camera_pose, find_red_blob
from cpgdraw.perception.homography import rectifier
from cpgdraw.perception.markers import find_markers
from cpgdraw.robots.protocol import Robot, look, move_to_start

DOT_SCREEN_HEIGHT_MM = 20.0  # rough band height of a lifted pen, only to pick dot postures over the sheet
DOT_MARGIN_MM = 12.0  # the dots are put down only over the sheet's inner part, this far inside its edges


@dataclass
class CalibrationRun:
    calibration: Calibration
    train: TrainResult
    marker_height_mm: float
    positions_mm: np.ndarray  # (n, 2) pen positions seen over the sheet
    joints_rad: np.ndarray  # (n, 2) encoder angles at those postures
    postures_tried: int
    pose: CameraPose


def ink_dots_mm(image: np.ndarray, sheet_mm, px_per_mm: float = 8.0) -> np.ndarray:
    """Centroids (n, 2) in sheet mm of the ink dots seen on the board (via the homography, eq 13)."""
    rect = rectifier(find_markers(image, sheet_mm=sheet_mm), sheet_mm, px_per_mm)
    mask = ink_mask(rect.warp(image), px_per_mm).astype(np.uint8)
    n, _, _, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return rect.pixel_to_mm(centroids[1:]) if n > 1 else np.zeros((0, 2))


def _new_dot(before: np.ndarray, after: np.ndarray, min_mm: float = 1.0) -> np.ndarray | None:
    """The one dot of `after` that is not in `before` (a dot laid since), or None."""
    new = [d for d in after if len(before) == 0 or np.min(np.linalg.norm(before - d, axis=1)) > min_mm]
    return new[0] if len(new) == 1 else None


def marker_height(robot: Robot, pose: CameraPose, rng: np.random.Generator, n_dots: int = 5,
                  near_sheet_mm: float | None = None) -> tuple[float, int]:  # fmt: skip
    """Effective height (mm) of the band's image centroid above the board, from ink dots; and the postures
    visited to find them (near_sheet_mm: see `collect`)."""
    sheet = np.array(robot.sheet_mm)
    prior = make_sheet(robot.sheet_mm) if near_sheet_mm is not None else None
    rows_a, rows_b = [], []
    dots = ink_dots_mm(look(robot), robot.sheet_mm)
    tries = drawn = 0
    while len(rows_a) < n_dots and tries < 40 * n_dots and drawn < 2000 * n_dots:
        drawn += 1
        q = rng.uniform(ROLL_LOW, ROLL_HIGH)
        if prior is not None and not _inside(prior.pen_mm(q), sheet, DOT_MARGIN_MM - near_sheet_mm):
            continue  # far from the sheet's inner part by the datasheet NAO: not visited
        tries += 1
        robot.move_to(q)
        seen = find_red_blob(robot.camera_image())  # pen up: is this posture over the sheet's inner part?
        if seen is None or not _inside(pose.ray_to_height(seen, DOT_SCREEN_HEIGHT_MM), sheet, DOT_MARGIN_MM):
            continue
        robot.pen_down()
        centroid = find_red_blob(robot.camera_image())
        after = ink_dots_mm(look(robot), robot.sheet_mm)
        dot, dots = _new_dot(dots, after), after
        if centroid is None or dot is None:
            continue
        # the ray point at height h is linear in h: xy(h) = xy(0) + h (xy(1) - xy(0)); least squares in h
        p0, p1 = pose.ray_to_height(centroid, 0.0), pose.ray_to_height(centroid, 1.0)
        rows_a.append(p1 - p0)
        rows_b.append(dot - p0)
    if len(rows_a) < 2:
        raise CpgdrawError("could not see the pen's ink dots and marker together; check the camera view")
    a, b = np.concatenate(rows_a), np.concatenate(rows_b)
    return float(a @ b / (a @ a)), tries


def _inside(p: np.ndarray, sheet: np.ndarray, margin_mm: float) -> bool:
    return bool(np.all(p >= margin_mm) and np.all(p <= sheet - margin_mm))


def _draw_posture(rng: np.random.Generator, joints: list, focus: bool) -> np.ndarray:
    """Uniform over the joint limits; with focus, once 10 postures were seen over the sheet, 4 in 5 draws are
    one of them moved by N(0, 0.08 rad) per joint (fewer wasted postures: each costs seconds on a NAO)."""
    if focus and len(joints) >= 10 and rng.uniform() < 0.8:
        near = joints[int(rng.integers(len(joints)))]
        return np.clip(near + rng.normal(0.0, 0.08, 2), ROLL_LOW, ROLL_HIGH)
    return rng.uniform(ROLL_LOW, ROLL_HIGH)


def collect(
    robot: Robot,
    pose: CameraPose,
    height_mm: float,
    n: int,
    rng: np.random.Generator,
    quiet: bool = True,
    focus: bool = False,
    near_sheet_mm: float | None = None,
):
    """(pen position mm seen by the camera, encoder angles rad) for random postures seen over the sheet; with
    near_sheet_mm, only postures the datasheet model puts within that of the sheet are visited (module doc)."""
    sheet = np.array(robot.sheet_mm)
    prior = make_sheet(robot.sheet_mm) if near_sheet_mm is not None else None
    positions, joints, tries, drawn = [], [], 0, 0
    with tqdm(total=n, desc="calibration postures", unit="pose", disable=quiet) as bar:
        while len(positions) < n and tries < 50 * n and drawn < 2000 * n:
            drawn += 1
            q = _draw_posture(rng, joints, focus)
            if prior is not None and not _inside(prior.pen_mm(q), sheet, -near_sheet_mm):
                continue  # the datasheet NAO's pen would be far off the sheet: not worth a move and a look
            tries += 1
            robot.pen_up()
            robot.move_to(q)
            robot.pen_down()
            centroid = find_red_blob(robot.camera_image())
            if centroid is None:
                continue
            p = pose.ray_to_height(centroid, height_mm)
            if not _inside(p, sheet, -3.0):
                continue
            positions.append(p)
            joints.append(robot.joint_angles())
            bar.update(1)
    robot.pen_up()
    if len(positions) < 10:
        raise CpgdrawError(f"only {len(positions)} postures showed the pen marker over the sheet")
    return np.array(positions), np.array(joints), tries


def calibrate(
    robot: Robot,
    samples: int = 200,
    seed: int = 0,
    *,
    quiet: bool = True,
    meta: dict | None = None,
    focus: bool = False,
    near_sheet_mm: float | None = None,
) -> CalibrationRun:
    """The whole procedure on `robot`; same seed, same result. focus: draw later postures near those seen
    over the sheet (see `_draw_posture`); near_sheet_mm: visit only postures the datasheet model puts within
    that of the sheet (see `collect`); `postures_tried` counts every posture visited."""
    if samples < 10:
        raise CpgdrawError(f"samples must be >= 10, got {samples}")
    if near_sheet_mm is not None and not (np.isfinite(near_sheet_mm) and 0 <= near_sheet_mm <= 100):
        raise CpgdrawError(f"near_sheet_mm must be in [0, 100] mm, got {near_sheet_mm}")
    rng = np.random.default_rng(seed)
    image = look(robot)
    size = (image.shape[1], image.shape[0])
    pose = camera_pose(find_markers(image, sheet_mm=robot.sheet_mm), robot.sheet_mm, size, robot.camera_fovy_deg)
    height, dot_tries = marker_height(robot, pose, rng, near_sheet_mm=near_sheet_mm)
    positions, joints, tries = collect(robot, pose, height, samples, rng, quiet, focus, near_sheet_mm)
    tries += dot_tries
    info = {
        **(meta or {}),
        "seed": seed,
        "sheet_mm": list(robot.sheet_mm),
        "marker_height_mm": height,
        "camera_centre_mm": pose.centre_mm.tolist(),
        "postures_tried": tries,
    }
    cal, result = Calibration.fit(positions, joints, TrainConfig(seed=seed), info)
    return CalibrationRun(cal, result, height, positions, joints, tries, pose)


def calibration_accuracy(robot, cal: Calibration, n: int = 100, seed: int = 1) -> dict:
    """Simulator check: RMS distance between requested sheet points and where the pen tip really settles
    (`robot.pen_tip_mm()`, physics truth) with the calibration's joints."""
    targets = np.random.default_rng(seed).uniform(0, np.array(robot.sheet_mm), size=(n, 2))
    lo, span = cal.x_range  # only where the calibration saw the pen (few postures may not cover the sheet)
    inside = np.all((targets >= lo - 0.05 * span) & (targets <= lo + 1.05 * span), axis=1)
    targets = targets[inside]
    if len(targets) == 0:
        raise CpgdrawError("the calibrated region holds none of the check's points; calibrate with more postures")
    reached = []
    for q in cal.joints_for(targets):
        robot.pen_up()
        move_to_start(robot, np.clip(q, ROLL_LOW, ROLL_HIGH))  # as a drawing places its starts
        robot.pen_down()
        reached.append(robot.pen_tip_mm())
    robot.pen_up()
    err = np.linalg.norm(np.array(reached) - targets, axis=1)
    rms = float(np.sqrt(np.mean(err**2)))
    out = {"points": len(targets), "rms_mm": rms, "max_mm": float(err.max()), "mean_mm": float(err.mean())}
    return out | ({"points_outside_region": int(n - len(targets))} if len(targets) < n else {})
