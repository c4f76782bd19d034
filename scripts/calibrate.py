"""`cpgdraw calibrate`: image -> joint calibration (paper 5.3) in the simulated scene.

1. The head camera sees the sheet's four markers: eq 13 homography and the camera pose (PnP, with the
   camera's known field of view).
2. The red band on the pen is "a marker at a known distance from the pen": that distance is measured by
   the robot itself, from a few ink dots the pen leaves on the board (seen on the board plane, exact)
   against the rays through the band (the visible band's centroid is not its geometric centre).
3. The arm visits random postures within the joint limits; each posture where the band is seen over the
   sheet gives (pen position on the sheet, joint angles): the training set of the 2-6-2 trainbr MLP.
4. Accuracy: the MLP's joints for 100 random sheet points are executed in the simulator and the pen tip
   is measured there (physics truth, not the MLP's own fit).
"""

from __future__ import annotations

import argparse
from pathlib import Path

import cv2
import mujoco
import numpy as np
from tqdm import tqdm

from envs.render import SceneRenderer
from envs.simulator import FULL, StrokeSimulator
from perception.binarize import ink_mask
from perception.calibration import Calibration, TrainConfig
from perception.camera import camera_pose, find_red_blob
from perception.homography import rectifier
from perception.markers import find_markers
from scripts.io import write_json
from scripts.views import REST_RAD

SIZE = (640, 480)


class Rig:
    """The simulated robot, camera and board, and what the camera stage can measure in it."""

    def __init__(self):
        self.sim = StrokeSimulator()
        self.model = self.sim.model
        self.data = mujoco.MjData(self.model)
        self.renderer = SceneRenderer(self.model, self.sim.sheet, *SIZE)
        self.fovy = float(self.model.cam_fovy[self.model.camera("nao_bottom").id])
        self.sheet_mm = (self.sim.sheet.width_mm, self.sim.sheet.height_mm)

    def pose_state(self, state: np.ndarray) -> None:
        mujoco.mj_setState(self.model, self.data, state, FULL)
        mujoco.mj_forward(self.model, self.data)

    def look(self, state: np.ndarray | None = None) -> np.ndarray:
        """Camera image with the arm at `state`, or at rest."""
        if state is None:
            mujoco.mj_resetDataKeyframe(self.model, self.data, self.sim.physics.home_key)
            self.data.qpos[self.sim.physics.roll_qpos] = REST_RAD
            mujoco.mj_forward(self.model, self.data)
        else:
            self.pose_state(state)
        return self.renderer.render(self.data, "nao_bottom")

    def tip_mm(self, state: np.ndarray) -> np.ndarray:
        """Physics truth: the pen tip's sheet position in a settled state."""
        self.pose_state(state)
        return self.sim.sheet.to_sheet(self.data.site("pen_tip").xpos[:2])

    def dab(self, state: np.ndarray) -> None:
        """Ink where the settled pen touches the board (a dot)."""
        self.pose_state(state)
        tip = self.data.site("pen_tip")
        height_mm = 1000 * (self.data.sensordata[self.sim.physics.sensor["pen_tip_sheet"]][2]) - self.sim.tip_radius_mm
        if height_mm <= self.sim.config.ink_gap_mm:
            self.renderer.paint_ink(self.sim.sheet.to_sheet(tip.xpos[:2])[None], np.array([True]))


def ink_dots_mm(image: np.ndarray, sheet_mm, px_per_mm: float = 8.0) -> np.ndarray:
    """Centroids (n, 2) in sheet mm of the ink dots seen on the board (via the homography, eq 13)."""
    rect = rectifier(find_markers(image), sheet_mm, px_per_mm)
    mask = ink_mask(rect.warp(image), px_per_mm).astype(np.uint8)
    n, _, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    return rect.pixel_to_mm(centroids[1:]) if n > 1 else np.zeros((0, 2))


def marker_height(rig: Rig, pose, rng: np.random.Generator, n_dots: int = 5) -> float:
    """Effective height (mm) of the band's image centroid above the board, from ink dots."""
    rows_a, rows_b = [], []
    qs = rig.sim.sheet.joints_for(rng.uniform(12, np.array(rig.sheet_mm) - 12, size=(n_dots, 2)))
    states = rig.sim.settle(qs)
    for state in states:
        rig.renderer.clear_ink()
        centroid = find_red_blob(rig.look(state))
        rig.dab(state)
        dots = ink_dots_mm(rig.look(), rig.sheet_mm)
        if centroid is None or len(dots) != 1:
            continue
        # the ray point at height h is linear in h: xy(h) = xy(0) + h (xy(1) - xy(0)); least squares in h
        p0, p1 = pose.ray_to_height(centroid, 0.0), pose.ray_to_height(centroid, 1.0)
        rows_a.append(p1 - p0)
        rows_b.append(dots[0] - p0)
    rig.renderer.clear_ink()
    if len(rows_a) < 2:
        raise ValueError("could not see the pen's ink dots and marker together; check the camera view")
    a, b = np.concatenate(rows_a), np.concatenate(rows_b)
    return float(a @ b / (a @ a))


def collect(rig: Rig, pose, height_mm: float, n: int, rng: np.random.Generator, quiet: bool):
    """(estimated pen position mm, measured joints rad) for random postures seen over the sheet."""
    low, high = rig.sim.physics.ctrl_low, rig.sim.physics.ctrl_high
    positions, joints = [], []
    bar = tqdm(total=n, desc="calibration postures", unit="pose", disable=quiet)
    tries = 0
    while len(positions) < n and tries < 50 * n:
        q = rng.uniform(low, high, size=(64, 2))
        tries += 64
        for state in rig.sim.settle(q):
            centroid = find_red_blob(rig.look(state))
            if centroid is None:
                continue
            p = pose.ray_to_height(centroid, height_mm)
            if not rig.sim.sheet.contains(p, margin_mm=-3.0):
                continue
            positions.append(p)
            joints.append(rig.data.qpos[rig.sim.physics.roll_qpos].copy())  # the joints' own sensors
            bar.update(1)
            if len(positions) == n:
                break
    bar.close()
    if len(positions) < 10:
        raise ValueError(f"only {len(positions)} postures showed the pen marker over the sheet")
    return np.array(positions), np.array(joints)


def accuracy(rig: Rig, cal: Calibration, n: int, rng: np.random.Generator) -> dict:
    """RMS distance between requested sheet points and where the simulated pen tip really settles."""
    targets = rng.uniform(0, np.array(rig.sheet_mm), size=(n, 2))
    states = rig.sim.settle(cal.joints_for(targets))
    reached = np.array([rig.tip_mm(s) for s in states])
    err = np.linalg.norm(reached - targets, axis=1)
    return {
        "points": n,
        "rms_mm": float(np.sqrt(np.mean(err**2))),
        "max_mm": float(err.max()),
        "mean_mm": float(err.mean()),
    }


def run_calibrate(args: argparse.Namespace) -> int:
    from scripts.cli import run_dir

    if args.samples < 10:
        raise ValueError(f"--samples must be >= 10, got {args.samples}")
    out: Path = args.out or run_dir("calibrate", args.seed)
    rng = np.random.default_rng(args.seed)
    rig = Rig()
    corners = find_markers(rig.look())
    pose = camera_pose(corners, rig.sheet_mm, SIZE, rig.fovy)
    height = marker_height(rig, pose, rng)
    positions, joints = collect(rig, pose, height, args.samples, rng, args.quiet)
    meta = {
        "command": "cpgdraw " + " ".join(args.argv),
        "seed": args.seed,
        "marker_height_mm": height,
        "camera_centre_mm": pose.centre_mm.tolist(),
    }
    cal, result = Calibration.fit(positions, joints, TrainConfig(seed=args.seed), meta)
    acc = accuracy(rig, cal, 100, np.random.default_rng(args.seed + 1))
    cal.meta["accuracy"] = acc
    cal.save(out / "calibration.json")
    write_json(out / "calibration_data.json", {"positions_mm": positions, "joints_rad": joints})
    print(
        f"marker height {height:.2f} mm; {len(positions)} postures; trainbr: {result.epochs} epochs, "
        f"effective parameters {result.gamma:.1f} of {cal.meta['n_params']}"
    )
    print(
        f"pen tip vs requested point over {acc['points']} random points (simulator): RMS {acc['rms_mm']:.3f} mm, "
        f"max {acc['max_mm']:.3f} mm"
    )
    print(f"wrote {out / 'calibration.json'}")
    return 0
