"""What a NAO owner can choose, on robots whose model nobody knows: ten drawers per variant.

For one robot variant (envs.RobotSpec, seen only by the simulator), everything learned goes through the
`Robot` protocol (a `CountingRobot` around a `SimRobot`), on a board that keeps its ink:
- ik_nominal: IK point-to-point with the datasheet NAO's kinematics; it learns nothing;
- paper_recipe: the paper's own real-robot recipe: the simulation's v1 map and arc map, the calibration
  (paper 5.3, the 2-6-2 MLP) learned on the robot;
- fine_tuned: paper_recipe, then the map fine-tuned on the robot (transfer.fine_tune: strokes measured by
  the encoders through the arm model fitted to the calibration's observations, and by the camera);
- scratch: the v1 map learned on the robot from nothing (secant acquisition, SOM + IDW transfer, every line
  refined for straightness), curves as polylines (no arc map learned from nothing);
- ik_identified: IK with the planar arm model fitted to the calibration's observations;
- cpg_identified_starts: fine_tuned with its starts placed by that arm model (the ablation that splits the
  start error from the map error);
- draw_default: what `cpgdraw draw` does with the robot's calibration: the simulation's map, each line rehearsed
  in the nominal simulator (drawing.planner) and each start corrected from the ink of the strokes before
  (robot_learning.starts); it learns nothing beyond the calibration;
- fine_tuned_ink_starts: fine_tuned with the starts corrected from the ink (a map learned on the robot is not
  rehearsed);
- draw_default_no_joins: draw_default with every start where the (ink-corrected) calibration says, none from
  the last stroke's end encoders (a join carries that stroke's end error into the next);
- draw_learned: draw_default_no_joins with its lines rehearsed in a simulator of the robot's own dynamics and
  its calibration corrected by the ends of the learning lines the robot drew and sensed
  (robot_learning.dynamics: gated rounds, encoders and camera only).
Accuracy is measured from the ink the simulated pen laid (physics truth), never from the learner's record.
"""

from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.figure import DrawConfig, Drawer, draw_figure
from cpgdraw.drawing.planner import LinePlanner
from cpgdraw.drawing.shipped import default_map
from cpgdraw.envs.measure import mean_squared_jerk
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.perception.calibration import Calibration
from cpgdraw.perception.patterns import CURVED_FIGURES, curve_figure, figure_lines, render_pattern, render_primitives
from cpgdraw.perception.primitives import primitive_segments
from cpgdraw.perception.reference import Reference
from cpgdraw.robot_learning.board import BoardExecutor, BudgetSpent, CountingRobot, RobotCost
from cpgdraw.robot_learning.calibrate import calibrate
from cpgdraw.robot_learning.dynamics import DynamicsConfig, LearnedDynamics, learn_dynamics
from cpgdraw.robot_learning.identify import ArmModel, identify_arm
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.transfer.acquisition import DEFAULT_STARTS_MM
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.fine_tune import FineTuneConfig, fine_tune
from cpgdraw.transfer.learning import LearnConfig, Learner
from cpgdraw.transfer.rehearse import Rehearsal
from cpgdraw.transfer.secant import acquire_secant

METRICS = ("coverage", "precision", "chamfer_mm", "p95_mm", "max_mm")
SUMMARISED = (*METRICS, "jerk", "commands")  # jerk: mean squared jerk of the ink (mm^2/s^6); commands: as sent
CONTROLLERS = ("ik_nominal", "paper_recipe", "fine_tuned", "scratch", "ik_identified", "cpg_identified_starts",
               "draw_default", "fine_tuned_ink_starts", "draw_default_no_joins", "draw_learned")  # fmt: skip


@dataclass(frozen=True)
class MismatchConfig:
    calibration_postures: int = 120
    # the calibration visits only postures the datasheet NAO puts within this of the sheet (robot_learning.calibrate;
    # a prior, not the variant's truth: it spares the robot the postures it would only have looked at)
    near_sheet_mm: float | None = 15.0
    fine_tune_strokes: int = 300
    fine_tune_wipes: int = 5  # wipes the fine-tuning may ask for beyond the calibration's
    scratch_strokes: int = 2000
    scratch_wipes: int = 20
    scratch_lengths_mm: tuple[float, ...] = (15.0, 25.0, 40.0)  # the lines the learning from nothing learns
    figures: str = "AXYZOS"
    robots: int = 10  # variants in a study (`cpgdraw mismatch --robots`)
    drawers: tuple[str, ...] = CONTROLLERS  # the drawers compared; only the learning they need is done
    dynamics: DynamicsConfig = DynamicsConfig()

    def __post_init__(self):
        unknown = sorted(set(self.drawers) - set(CONTROLLERS))
        if unknown or not self.drawers:
            raise CpgdrawError(f"unknown drawer(s) {unknown}; valid: {', '.join(CONTROLLERS)}")
        LearnConfig(lengths_mm=self.scratch_lengths_mm)  # lengths it cannot learn are refused before any work


class ArmCalibration:
    """An identified arm model where a calibration is expected: starts placed by its inverse kinematics."""

    def __init__(self, model: ArmModel, sheet_mm):
        self.model, self.meta = model, {"sheet_mm": list(sheet_mm)}

    def joints_for(self, p_mm, extrapolate: bool = False) -> np.ndarray:
        return self.model.joints_for(np.asarray(p_mm, float))


@dataclass
class Learned:
    calibration: Calibration
    arm: ArmModel
    fine_map: CoordinationMap | None
    scratch_map: CoordinationMap | None
    cost: dict  # RobotCost per stage: calibration, fine_tune, scratch
    fine_tune_log: dict
    identification: dict
    seconds: float
    dynamics: LearnedDynamics | None = None


def learn_scratch(executor: BoardExecutor, max_strokes: int, seed: int,
                  lengths_mm: tuple[float, ...] = MismatchConfig.scratch_lengths_mm) -> CoordinationMap:  # fmt: skip
    """The v1 map learned from nothing through the executor (secant acquisition at the first start, then the
    SOM + IDW transfer with straightness refinement), until max_strokes are spent (the acquisition always
    finishes): a sample cut short is dropped, and if the first was, the map holds the secant's lines (timing
    0) at the first start."""
    learner = Learner(None, LearnConfig(method="straight", lengths_mm=tuple(lengths_mm)), seed=seed, executor=executor)
    first = np.array(DEFAULT_STARTS_MM[0])
    budget_end = executor.strokes + max_strokes
    acquired = acquire_secant(executor, first, learner.targets).alpha_star  # finished whatever it costs
    executor.max_strokes = budget_end
    try:
        learner.learn_map(100_000, (first, acquired, "secant"))
    except BudgetSpent:
        if not learner.starts:  # the first start's refinement was cut short: its acquired lines, timing 0
            learner.add_sample(first, np.column_stack([acquired, np.zeros((len(acquired), 2))]))
    finally:
        executor.max_strokes = None
    return learner.coordination_map({"model_free": True, "scratch": True, "samples": len(learner.starts)})


@contextmanager
def variant_robot(spec: RobotSpec, via_naoqi: bool = False):
    """(the Robot a learner or drawer drives, the simulated NAO behind it): a SimRobot itself, or with
    via_naoqi a NaoqiRobot talking to it served as a real NAO would be (`serve-naoqi --no-truth`). The second
    is simulator truth, for evaluation only."""
    if not via_naoqi:
        sim = SimRobot(robot=spec)
        try:
            yield sim, sim
        finally:
            sim.close()
        return
    from cpgdraw.robots.naoqi_robot import NaoqiRobot
    from cpgdraw.robots.naoqi_server import serve

    session, url, truth = serve(lambda: SimRobot(robot=spec), truth=False)
    nao = NaoqiRobot(url, log=lambda *_: None)
    try:
        yield nao, truth
    finally:
        nao.close()
        session.close()
        truth.close()


def learn_on_robot(
    spec: RobotSpec, config: MismatchConfig = MismatchConfig(), seed: int = 0, via_naoqi: bool = False
) -> Learned:
    """Calibrate, then fine-tune, learn from scratch and learn the dynamics on one variant (those of the stages
    that config.drawers need), through the Robot protocol only."""
    t0 = time.perf_counter()
    costs = {stage: RobotCost() for stage in ("fine_tune", "scratch", "dynamics")}
    needs = {stage for d in config.drawers for stage in COST_OF[d]}
    fine_map = scratch_map = dynamics = None
    log: dict = {}
    with variant_robot(spec, via_naoqi) as (base, _):
        robot = CountingRobot(base)
        run = calibrate(robot, config.calibration_postures, seed, focus=True, near_sheet_mm=config.near_sheet_mm)
        robot.request_wipe()  # the calibration's dots (one per posture) would hide the sheet's markers
        costs["calibration"] = robot.cost
        costs["calibration"].postures = run.postures_tried
        arm, fit = identify_arm(run.positions_mm, run.joints_rad, make_sheet())
        if "fine_tune" in needs:
            robot.cost = RobotCost()  # the calibration's wipe left the board clean
            executor = BoardExecutor(robot, run.calibration, arm=arm, wipe_budget=config.fine_tune_wipes)
            tune = FineTuneConfig(max_strokes=config.fine_tune_strokes)
            fine_map, log = fine_tune(default_map(), executor, tune, seed)
            costs["fine_tune"] = robot.cost
        if "scratch" in needs:
            robot.cost = _next_stage(base, fine_map is not None)
            executor = BoardExecutor(robot, run.calibration, arm=arm, wipe_budget=config.scratch_wipes)
            scratch_map = learn_scratch(executor, config.scratch_strokes, seed, config.scratch_lengths_mm)
            costs["scratch"] = robot.cost
        if "dynamics" in needs:
            robot.cost = _next_stage(base, fine_map is not None or scratch_map is not None)
            executor = BoardExecutor(robot, run.calibration, arm=arm, wipe_budget=config.dynamics.wipes)
            planner_of = lambda spec: default_planner(run.calibration, spec)  # noqa: E731
            dynamics = learn_dynamics(executor, planner_of, config.dynamics, seed)
            costs["dynamics"] = robot.cost
    return Learned(run.calibration, arm, fine_map, scratch_map, costs, log, fit, time.perf_counter() - t0, dynamics)


def _next_stage(base, after_another: bool) -> RobotCost:
    """A new stage's cost, from nothing. The study runs several learnings on one robot; each begins on a clean
    board, as it would on a robot of its own: the ink a stage before left is wiped on the robot itself,
    uncounted, so that no drawer pays for another's cleaning (before, scratch and draw_learned each paid
    for one wipe of the ink of the stage before theirs)."""
    if after_another:
        base.request_wipe()
    return RobotCost()


def default_planner(calibration, spec: RobotSpec | None = None) -> LinePlanner:
    """draw_default's line planner on the default sheet, its rehearsal in a simulator of `spec`."""
    cmap = default_map()
    rehearsal = Rehearsal(cmap.sheet_mm, robot=spec)
    sheet = make_sheet(DEFAULT_SHEET_MM)
    return LinePlanner("cpg", cmap, calibration, DEFAULT_SHEET_MM, DrawConfig(), model=sheet, rehearsal=rehearsal)


def fk_shift_mm(spec: RobotSpec, n: int = 25) -> float:
    """Median distance between where the nominal model puts the pen and where it lands on the variant."""
    sim = StrokeSimulator(robot=spec, nthread=1)
    u = np.linspace(12.0, 48.0, int(np.sqrt(n)))
    wanted = np.stack(np.meshgrid(u, u), -1).reshape(-1, 2)
    _, tip, _ = sim.settle(sim.sheet.joints_for(wanted), readout=True)
    sim.close()
    return float(np.median(np.linalg.norm(tip - wanted, axis=1)))


def figure_of(name: str):
    """(picture, true segments (n, 2, 2)) of a built-in figure: lines, or a curved one sampled finely."""
    if name in CURVED_FIGURES:
        prims = curve_figure(name)
        return render_primitives(prims), primitive_segments(prims)
    true = figure_lines(name)
    return render_pattern(true), true


# the drawers as the study defines them: each map or model on its own, without the drawing's later aids
# (rehearsal in the nominal simulator, starts corrected from the ink: drawing.planner, robot_learning.starts)
AS_DEFINED = DrawConfig(rehearse="off", correct_starts=False, join_strokes=False)
NO_JOINS = DrawConfig(join_strokes=False)  # every start from the calibration, none from the last stroke's end


def drawer_options(controller: str, learned: Learned) -> dict:
    """draw_figure's drawer and config for one of the study's drawers."""
    sheet = DEFAULT_SHEET_MM
    fine, cal, ink_starts = learned.fine_map, learned.calibration, DrawConfig(rehearse="off")
    drawer, config = {
        "ik_nominal": (Drawer("ik", ik_model=make_sheet()), AS_DEFINED),
        "paper_recipe": (Drawer(cmap=default_map(), calibration=cal), AS_DEFINED),
        "fine_tuned": (Drawer(cmap=fine, calibration=cal), AS_DEFINED),
        "scratch": (Drawer(cmap=learned.scratch_map, calibration=cal),
                    DrawConfig(curves="lines", rehearse="off", correct_starts=False, join_strokes=False)),
        "ik_identified": (Drawer("ik", ik_model=learned.arm), AS_DEFINED),
        "cpg_identified_starts": (Drawer(cmap=fine, calibration=ArmCalibration(learned.arm, sheet)), AS_DEFINED),
        "draw_default": (Drawer(cmap=default_map(), calibration=cal), DrawConfig()),
        "fine_tuned_ink_starts": (Drawer(cmap=fine, calibration=cal), ink_starts),
        "draw_default_no_joins": (Drawer(cmap=default_map(), calibration=cal), NO_JOINS),
        "draw_learned": (None, NO_JOINS),  # made only when asked: it needs the dynamics' stage
    }[controller]  # fmt: skip
    return {"drawer": drawer or _learned_drawer(learned), "config": config}


def _learned_drawer(learned: Learned) -> Drawer:
    """draw_default with what the learning lines taught: lines rehearsed in a simulator of the robot's own
    dynamics, and the calibration corrected by the lines' ends (the camera's ink, the encoders)."""
    dynamics = learned.dynamics
    if dynamics is None:
        raise CpgdrawError("draw_learned needs the dynamics learned on the robot (MismatchConfig.drawers)")
    cal = dynamics.self_calibrated(learned.calibration)
    return Drawer(cmap=default_map(), calibration=cal, rehearsal_robot=dynamics.spec)


def draw_figures(spec: RobotSpec, controller: str, learned: Learned, figures: str, via_naoqi: bool = False) -> dict:
    """The figures drawn on the variant by one drawer; metrics against the true figures from the ink the
    simulated pen laid (every stroke's trace, physics truth, resampled along it: `perception.evaluate.ink_metrics`,
    the measure of every report), the same way whichever robot drove it."""
    rows = {}
    for name in figures:
        picture, true = figure_of(name)
        with variant_robot(spec, via_naoqi) as (robot, truth):
            drawing = draw_figure(picture, DEFAULT_SHEET_MM, robot=robot, **drawer_options(controller, learned))
            traces = truth.ink_traces()
            dt = truth.sim.model.opt.timestep
        ink = np.concatenate(traces) if traces else np.zeros((0, 2))
        m = Reference.from_segments(true).measure(traces)
        jerk = [mean_squared_jerk(t, dt) for t in traces if len(t) >= 4]
        rows[name] = {
            **{k: m[k] for k in METRICS if k in m}, "jerk": float(np.nanmean(jerk)) if jerk else float("nan"),
            "commands": int(sum(s["commands"] for s in drawing.strokes)), "ink_mm": ink[::4].round(2).tolist(),
        }  # fmt: skip
    summary = {k: float(np.mean([r[k] for r in rows.values()])) for k in (*METRICS, "jerk")}
    summary["max_mm"] = float(max(r["max_mm"] for r in rows.values()))
    summary["coverage_min"] = float(min(r["coverage"] for r in rows.values()))
    return {**summary, "figures": rows}


COST_OF = {  # which learning stages each drawer needed on the robot
    "ik_nominal": (),
    "paper_recipe": ("calibration",),
    "fine_tuned": ("calibration", "fine_tune"),
    "scratch": ("calibration", "scratch"),
    "ik_identified": ("calibration",),
    "cpg_identified_starts": ("calibration", "fine_tune"),
    "draw_default": ("calibration",),
    "fine_tuned_ink_starts": ("calibration", "fine_tune"),
    "draw_default_no_joins": ("calibration",),
    "draw_learned": ("calibration", "dynamics"),
}


def drawer_cost(controller: str, learned: Learned) -> dict:
    total = RobotCost()
    for stage in COST_OF[controller]:
        total = total + learned.cost[stage]
    d = total.to_dict()
    keys = ("strokes", "postures", "wipes", "robot_minutes", "moves", "looks")
    return {k: d[k] for k in keys}


def mismatch_robot(seed: int, config: MismatchConfig = MismatchConfig(), via_naoqi: bool = False) -> dict:
    """One variant's record for mismatch.json; via_naoqi: every robot call goes over NAOqi (LibQi)."""
    spec = RobotSpec.sample(seed)
    learned = learn_on_robot(spec, config, seed, via_naoqi)
    results = {}
    for c in config.drawers:
        results[c] = {**draw_figures(spec, c, learned, config.figures, via_naoqi), "cost": drawer_cost(c, learned)}
    return {
        "seed": seed,
        "spec": spec.to_dict(),
        "fk_shift_mm": fk_shift_mm(spec),
        "results": results,
        "learning_seconds": learned.seconds,
        "identification": learned.identification,
        "fine_tune": learned.fine_tune_log,
        "dynamics": learned.dynamics.to_dict() if learned.dynamics else None,
    }
