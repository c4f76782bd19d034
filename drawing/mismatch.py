"""Why the coordination is learned: four drawers on robots whose model nobody knows.

For one robot variant (envs.RobotSpec, seen only by the simulator):
(a) ik_nominal: IK point-to-point with the nominal kinematic model (the datasheet NAO);
(b) cpg_nominal: the shipped CPG map and calibration, learned on the nominal robot, unchanged;
(c) cpg_learned: the CPG pipeline learned on the variant, model-free: calibration (paper 5.3) from camera
    images and encoders, the first start's lines by the secant acquisition, the SOM + IDW transfer, every
    line measured by the camera, every stroke counted;
(d) ik_identified: IK with a planar kinematic model identified on the variant by least squares from the
    calibration's own observations (what a roboticist would do).
Each draws the same letters; accuracy is measured from the ink the simulated pen laid (physics truth).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from drawing.calibrate import calibrate
from drawing.figure import draw_figure
from drawing.identify import ArmModel, identify_arm
from drawing.model_free import CameraExecutor
from drawing.shipped import default_map
from drawing.sim_robot import SimRobot
from envs.measure import PAPER_ANGLES_DEG
from envs.robot_spec import RobotSpec
from envs.scene import make_sheet
from envs.simulator import StrokeSimulator
from perception.calibration import Calibration
from perception.patterns import figure_lines, render_pattern
from transfer.acquisition import DEFAULT_STARTS_MM
from transfer.coordination_map import CoordinationMap
from transfer.learning import LearnConfig, Learner
from transfer.secant import acquire_secant

CONTROLLERS = ("ik_nominal", "cpg_nominal", "cpg_learned", "ik_identified")


@dataclass(frozen=True)
class MismatchConfig:
    samples: int = 40  # transfer samples (the first is the secant acquisition's start)
    calibration_postures: int = 120
    lengths_mm: tuple[float, ...] = (15.0, 25.0, 40.0)  # as the shipped map: letters have lines of up to 40 mm
    letters: str = "AXYZ"


@dataclass
class Learned:
    cmap: CoordinationMap
    calibration: Calibration
    arm: ArmModel
    strokes: dict  # the learning's cost, by stage
    seconds: float
    identification: dict
    acquisition: dict


def learn_model_free(spec: RobotSpec, config: MismatchConfig = MismatchConfig(), seed: int = 0) -> Learned:
    """Calibrate, acquire and transfer on a variant using only its encoders and camera."""
    t0 = time.perf_counter()
    robot = SimRobot(robot=spec)
    try:
        run = calibrate(robot, config.calibration_postures, seed, focus=True)
    finally:
        robot.close()
    executor = CameraExecutor(StrokeSimulator(robot=spec), run.calibration)
    first = np.array(DEFAULT_STARTS_MM[0])
    learn = LearnConfig(method="angle+length", lengths_mm=config.lengths_mm)
    learner = Learner(None, learn, seed=seed, executor=executor)
    acquired = acquire_secant(executor, first, learner.targets)
    acquisition_strokes = executor.strokes
    learner.records.append(learner.refine(first, acquired.alpha_star, "secant"))
    for index in range(1, config.samples):
        learner.learn_sample(index)
    executor.close()
    arm, fit = identify_arm(run.positions_mm, run.joints_rad, make_sheet())
    strokes = {
        "calibration_postures": run.postures_tried,
        "acquisition": acquisition_strokes,
        "transfer": executor.strokes - acquisition_strokes,
    }
    strokes["total"] = sum(strokes.values())
    return Learned(
        cmap=learner.coordination_map({"robot_seed": spec.seed, "model_free": True}),
        calibration=run.calibration,
        arm=arm,
        strokes=strokes,
        seconds=time.perf_counter() - t0,
        identification=fit,
        acquisition={
            "strokes": acquired.strokes,
            "strokes_per_line_median": float(np.median(acquired.strokes_per_line)),
            "converged": int(acquired.converged.sum()),
            "lines": len(acquired.converged),
        },
    )


def fk_shift_mm(spec: RobotSpec, n: int = 25) -> float:
    """Median distance between where the nominal model puts the pen and where it lands on the variant."""
    sim = StrokeSimulator(robot=spec, nthread=1)
    u = np.linspace(12.0, 48.0, int(np.sqrt(n)))
    wanted = np.stack(np.meshgrid(u, u), -1).reshape(-1, 2)
    _, tip, _ = sim.settle(sim.sheet.joints_for(wanted), readout=True)
    sim.close()
    return float(np.median(np.linalg.norm(tip - wanted, axis=1)))


def draw_letters(spec: RobotSpec, controller: str, learned: Learned | None, letters: str) -> dict:
    """The letters drawn on the variant by one of the four controllers; metrics against the true figures."""
    rows = {}
    for letter in letters:
        true = figure_lines(letter)
        options: dict = {"figure_lines": true, "robot": SimRobot(robot=spec)}
        if controller == "ik_nominal":
            options.update(controller="ik", ik_model=make_sheet())
        elif controller == "ik_identified":
            options.update(controller="ik", ik_model=learned.arm)
        elif controller == "cpg_learned":
            options.update(cmap=learned.cmap, calibration=learned.calibration)
        else:  # cpg_nominal: the nominal NAO's map of the same method and env the variant learns (v0 angle+length)
            options.update(cmap=default_map((60.0, 60.0), "angle+length"))
        drawing = draw_figure(render_pattern(true), (60.0, 60.0), **options)
        drawing.robot.close()
        m = drawing.metrics_vs_figure
        rows[letter] = {
            "coverage": m["coverage"],
            "precision": m["precision"],
            "chamfer_mm": m["chamfer_mm"],
            "jerk_m2_s6": float(np.nanmean([s["jerk_m2_s6"] for s in drawing.strokes])),
            "ink_mm": drawing.ink_mm[::4].round(2).tolist(),
        }
    summary = {k: float(np.mean([r[k] for r in rows.values()])) for k in ("coverage", "precision", "chamfer_mm")}
    summary["jerk_m2_s6"] = float(np.mean([r["jerk_m2_s6"] for r in rows.values()]))
    summary["coverage_min"] = float(min(r["coverage"] for r in rows.values()))
    return {**summary, "letters": rows}


def mismatch_robot(seed: int, config: MismatchConfig = MismatchConfig()) -> dict:
    """One variant's record for mismatch.json."""
    spec = RobotSpec.sample(seed)
    learned = learn_model_free(spec, config, seed)
    results = {c: draw_letters(spec, c, learned, config.letters) for c in CONTROLLERS}
    return {
        "seed": seed,
        "spec": spec.to_dict(),
        "fk_shift_mm": fk_shift_mm(spec),
        "results": results,
        "learning_strokes": learned.strokes,
        "learning_seconds": learned.seconds,
        "identification": learned.identification,
        "acquisition": learned.acquisition,
        "angles_deg": list(PAPER_ANGLES_DEG),
    }
