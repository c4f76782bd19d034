"""draw_figure: show a robot a figure; it perceives the lines and arcs and draws each with one CPG stroke.

image -> lines and arcs (perception; or an SVG's paths) -> plan (CoordinationMap and ArcMap, Calibration) ->
motor program -> robot -> ink -> measurement. Between strokes the pen lifts and the arm moves to the next
one's start, in a greedy tour.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np
from tqdm import tqdm

from assets.errors import CpgdrawError
from drawing.arcs import draw_arc, given_primitives, mean_squared_jerk, oriented, to_frame
from drawing.film import FilmConfig
from drawing.planner import LinePlanner, PlannedLine, draw_planned
from drawing.robot import REST_RAD, Robot, look
from drawing.shipped import default_calibration, default_map
from drawing.sim_robot import SimRobot
from drawing.starts import InkCorrectedCalibration
from envs.kinematics import HOME_ROLL_RAD
from envs.measure import wrap_deg
from envs.scene import DEFAULT_SHEET_MM, make_sheet
from perception import Arc, ArcConfig, Line, Perception, check_lines, perceive, perceive_pattern, primitive_segments
from perception.calibration import Calibration
from perception.evaluate import drawing_metrics, worst_places
from perception.images import check_aspect
from perception.primitives import arc_as_chords
from perception.stroke_meter import StrokeMeter
from transfer.arc_map import ArcMap
from transfer.coordination_map import CoordinationMap
from transfer.rehearse import Rehearsal

CONTROLLERS = ("cpg", "ik")
CURVES = ("arcs", "lines", "none")
REHEARSE = ("auto", "on", "off")


@dataclass(frozen=True)
class DrawConfig:
    # shorter lines are skipped: the start's own error (~0.15 mm) tilts a 3 mm line by 3 deg, and the camera
    # sees little more than a dot (drawn lines of 5-10 mm: 0.7 deg mean angle error, scripts/quality.py)
    min_stroke_mm: float = 3.0
    min_piece_mm: float = 5.0  # a line is split into pieces no shorter than this
    max_stroke_mm: float = 45.0  # longer lines are drawn with a warning: one stroke bows by millimetres
    max_end_error_mm: float = 2.0  # a stroke whose end lands farther from the line's end is reported
    # a line that one action cannot draw straight (a joint would have to move out and back) is drawn as up
    # to this many equal strokes, each straight in one action (`drawing.planner`); 1: drawn in one, bent
    pieces_if_not_straight: int = 4
    # "arcs": each perceived arc is one NaoDrawArc-v0 stroke; "lines": arcs drawn as polylines of straight
    # CPG strokes of about chord_mm each (the comparison); "none": no arcs perceived, curves cut into the
    # line pipeline's straight pieces and those under min_stroke_mm skipped (cpgdraw before arcs, the paper)
    curves: str = "arcs"
    chord_mm: float = 6.0
    progress: bool = False  # a progress bar per stroke (the command line's)
    # "auto": each line's action refined in the nominal simulator before it is drawn (transfer.rehearse)
    # when the map was learned in simulation, not when it was learned on the robot; "on", "off"
    rehearse: str = "auto"
    # with rehearsal: a line the model draws farther off than this in one action is drawn in halves if
    # they draw it better
    split_above_mm: float = 0.15
    # each stroke's ink and encoders correct the calibration for the next starts (drawing.starts)
    correct_starts: bool = True


@dataclass
class Drawing:
    """A finished drawing. strokes: one dict per drawn line (the keys of result.json's "strokes");
    ink_mm: every inked point (N, 2) sheet mm, as the robot's pen laid it; frames: the film, if recorded."""

    sheet_mm: tuple[float, float]
    lines: list[Line]
    strokes: list[dict]
    ink_mm: np.ndarray
    metrics: dict
    warnings: list[str]
    timing_s: dict
    controller: str
    method: str
    camera: np.ndarray  # the image the lines were perceived from
    perception: Perception
    metrics_vs_figure: dict | None = None
    frames: list[np.ndarray] | None = field(default=None, repr=False)
    robot: object = field(default=None, repr=False)  # the robot that drew it (one made here is left open)

    def to_dict(self) -> dict:
        """The result.json document (docs/design.md, "File formats")."""
        d = {
            "sheet_mm": list(self.sheet_mm),
            "lines_detected": [ln.to_dict() for ln in self.lines],
            "arcs_detected": [a.to_dict() for a in self.perception.arcs],
            "strokes": self.strokes,
            "metrics": self.metrics,
            "timing_s": self.timing_s,
            "controller": self.controller,
            "method": self.method,
            "warnings": self.warnings,
        }
        if self.metrics_vs_figure is not None:
            d["metrics_vs_figure"] = self.metrics_vs_figure
        return d


def resolve_sheet(sheet_mm, fit: bool, learned_mm) -> tuple[tuple[float, float], str | None]:
    """The sheet to draw on. It must be inside the sheet the map and calibration were learned on; with
    fit, a larger one is scaled down (same aspect ratio) until it is. Returns (sheet, warning or None)."""
    w, h = (float(v) for v in sheet_mm)
    if not (np.isfinite(w) and np.isfinite(h) and w > 0 and h > 0):
        raise CpgdrawError(f"sheet_mm must be two positive numbers, got {w:g} x {h:g}")
    scale = min(1.0, learned_mm[0] / w, learned_mm[1] / h)
    if scale == 1.0:
        return (w, h), None
    if not fit:
        raise CpgdrawError(
            f"the {w:g} x {h:g} mm figure is larger than the sheet the robot learned to reach "
            f"({learned_mm[0]:g} x {learned_mm[1]:g} mm); pass --fit to scale it into that sheet"
        )
    fitted = (w * scale, h * scale)
    return fitted, f"the {w:g} x {h:g} mm figure was scaled by {scale:.3f} to {fitted[0]:.1f} x {fitted[1]:.1f} mm"


def order_strokes(lines: list, start_mm) -> list[tuple[int, np.ndarray, np.ndarray]]:
    """Greedy tour over lines and arcs: the next is the one with an end nearest the pen; it is drawn from
    that end. Returns (index, from, to) per primitive (an arc drawn from its end runs reversed)."""
    todo = list(range(len(lines)))
    pen, order = np.asarray(start_mm, float), []
    while todo:
        _, i, k = min(
            (
                (np.linalg.norm(np.subtract(end, pen)), i, k)
                for i in todo
                for k, end in enumerate((lines[i].start_mm, lines[i].end_mm))
            ),
            key=lambda t: t[0],
        )
        a, b = (lines[i].start_mm, lines[i].end_mm) if k == 0 else (lines[i].end_mm, lines[i].start_mm)
        order.append((i, np.array(a), np.array(b)))
        pen = np.array(b)
        todo.remove(i)
    return order


def tour_start_mm(sheet_mm) -> np.ndarray:
    """Where the tour of a figure starts: one fixed point of the sheet for every drawer and every robot,
    where the authors' home posture puts the datasheet NAO's pen (only the stroke order depends on it)."""
    return make_sheet(sheet_mm).pen_mm(np.array(HOME_ROLL_RAD))


def _see(robot: Robot, image, photo: bool, sheet_mm, arcs: ArcConfig | None) -> tuple[np.ndarray, Perception]:
    """What the robot sees of the figure and the perception of it (arcs=None: lines only, as the paper)."""
    if photo:
        if image is None:
            raise CpgdrawError("photo=True needs the photo")
        camera = np.asarray(image)
        return camera, perceive(camera, sheet_mm, arcs=arcs)
    if image is not None:
        check_aspect(image, sheet_mm)  # a picture covers the sheet: it is never stretched onto it
    if image is not None and not hasattr(robot, "place_figure"):
        # a robot nobody can hand a picture: perceive the flat picture itself (a page with its markers)
        p = perceive_pattern(np.asarray(image), sheet_mm, arcs)
        return p.sheet_rgb, p
    if image is not None:
        robot.place_figure(np.asarray(image))
    camera = look(robot)
    return camera, perceive(camera, sheet_mm, arcs=arcs)


def draw_figure(
    image: np.ndarray | None,
    sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
    robot: Robot | None = None,
    *,
    cmap: CoordinationMap | None = None,
    calibration: Calibration | None = None,
    controller: str = "cpg",
    record: bool | FilmConfig = False,
    photo: bool = False,
    fit: bool = False,
    figure_lines: np.ndarray | None = None,
    ik_model=None,
    arc_map: ArcMap | None = None,
    primitives: list | None = None,
    config: DrawConfig = DrawConfig(),
) -> Drawing:
    """Copy a figure of lines and arcs, one CPG action per line or arc (controller "ik": the IK baseline,
    arcs as polylines).

    image: a picture (h, w, 3 uint8) that covers the sheet (a flat PNG), or with photo=True a camera photo
    of a sheet with its 4 blue corner markers; None: the robot looks at what is on its sheet.
    robot: a `Robot` (default: a new SimRobot, filmed when record is True or a FilmConfig).
    cmap, calibration: default the shipped ones.
    figure_lines (n, 2, 2) mm, when the true figure is known: metrics_vs_figure.
    ik_model: the IK drawer's kinematic model (anything with `joints_for(p_mm)`, e.g. drawing.identify's
    ArmModel); it then places the starts too. Default: the nominal model, starts from the calibration.
    arc_map: plans each perceived arc as one NaoDrawArc-v0 stroke (default: the shipped one); with
    config.curves = "lines" or the IK controller, arcs are drawn as polylines of straight strokes.
    primitives: lines and arcs in sheet mm given directly (an SVG's): no perception; image must be None
    (the figure is rendered onto the sheet for the film).
    """
    if config.curves not in CURVES:
        raise CpgdrawError(f"curves must be one of {', '.join(CURVES)}, got {config.curves!r}")
    if controller not in CONTROLLERS:
        raise CpgdrawError(f"unknown controller {controller!r}; valid: {', '.join(CONTROLLERS)}")
    timing, warnings, t_all = {}, [], time.perf_counter()
    cmap = cmap or default_map(sheet_mm)  # the shipped map and calibration of the smallest sheet containing it
    calibration = calibration or default_calibration(sheet_mm)
    cal_sheet = tuple(calibration.meta.get("sheet_mm", DEFAULT_SHEET_MM))
    given_mm = sheet_mm
    sheet_mm, message = resolve_sheet(sheet_mm, fit, np.minimum(cmap.sheet_mm, cal_sheet))
    if message:
        warnings.append(message)
        if figure_lines is not None:  # the picture covers the sheet: its lines shrink with it
            figure_lines = np.asarray(figure_lines, float) * (sheet_mm[0] / float(given_mm[0]))
    own_robot = robot is None
    robot = robot or SimRobot(sheet_mm, film=record or None)
    if tuple(np.round(robot.sheet_mm, 6)) != tuple(np.round(sheet_mm, 6)):
        raise CpgdrawError(f"the robot's sheet is {robot.sheet_mm} mm, the figure's {sheet_mm} mm")
    planner = None
    try:
        t0 = time.perf_counter()
        if primitives is not None:
            camera, seen = given_primitives(robot, primitives, sheet_mm)
        else:
            camera, seen = _see(robot, image, photo, sheet_mm, None if config.curves == "none" else ArcConfig())
        check_lines(seen, sheet_mm)
        meter = _camera_meter(robot, camera, image is None and not photo and primitives is None)
        timing["perceive"] = time.perf_counter() - t0
        corrected = InkCorrectedCalibration(calibration) if config.correct_starts else None
        planner = LinePlanner(
            controller, cmap, corrected or calibration, sheet_mm, config, model=ik_model or make_sheet(sheet_mm),
            ik_model=ik_model, rehearsal=_rehearsal(controller, cmap, config),
        )  # fmt: skip
        strokes, timing["plan"], timing["simulate"] = [], 0.0, 0.0
        as_arcs = controller == "cpg" and config.curves == "arcs"
        if as_arcs and seen.arcs:
            arc_map = arc_map or ArcMap.load_default()
        chords = [] if as_arcs else [c for arc in seen.arcs for c in arc_as_chords(arc, config.chord_mm)]
        to_draw = [*seen.lines, *chords, *(seen.arcs if as_arcs else [])]
        tour = order_strokes(to_draw, tour_start_mm(sheet_mm))
        for i, a, b in tqdm(tour, desc="draw", unit="line", disable=not config.progress):
            if isinstance(to_draw[i], Arc):
                arc = oriented(to_draw[i], a)
                stroke = draw_arc(robot, arc_map, corrected or calibration, sheet_mm, cal_sheet, arc, timing,
                                  lambda start: _stroke_ink(robot, meter, start))  # fmt: skip
                strokes.append({"line": i, **stroke})
                _learn_starts(corrected, stroke, sheet_mm, cal_sheet)
                continue
            length = float(np.linalg.norm(b - a))
            if length < config.min_stroke_mm:
                warnings.append(
                    f"line {i} ({length:.1f} mm) is shorter than the shortest drawable stroke "
                    f"({config.min_stroke_mm:g} mm): skipped"
                )
                continue
            if length > config.max_stroke_mm:
                warnings.append(
                    f"line {i} ({length:.1f} mm) is longer than the longest stroke drawn well "
                    f"({config.max_stroke_mm:g} mm): drawn, but expect it to bow and miss its end"
                )
            planned, why = planner.plan(a, b)
            if why:
                warnings.append(f"line {i} {why}")
            for piece in planned:
                stroke = _draw_line(robot, piece, meter, timing)
                strokes.append({"line": i, **stroke})
                _learn_starts(corrected, stroke, sheet_mm, cal_sheet)
                off = _end_error_mm(stroke)
                if off > config.max_end_error_mm:
                    warnings.append(f"line {i} was drawn {off:.1f} mm off its end (see strokes[{len(strokes) - 1}])")
        t0 = time.perf_counter()
        robot.pen_up()
        robot.move_to(REST_RAD)
        timing["simulate"] += time.perf_counter() - t0
    except BaseException:
        if own_robot:
            robot.close()
        raise
    finally:
        if planner is not None and planner.rehearsal is not None:
            planner.rehearsal.close()
    ink = np.concatenate([np.reshape(s["trace_mm"], (-1, 2)) for s in strokes]) if strokes else np.zeros((0, 2))
    detected = primitive_segments([*seen.lines, *seen.arcs])
    traces = [np.reshape(s["trace_mm"], (-1, 2)) for s in strokes]
    film = getattr(robot, "film", None)
    drawing = Drawing(
        sheet_mm=sheet_mm,
        lines=seen.lines,
        strokes=strokes,
        ink_mm=ink,
        metrics=figure_metrics(ink, traces, detected, strokes),
        warnings=warnings,
        timing_s=timing,
        controller=controller,
        method=cmap.method,
        camera=camera,
        perception=seen,
        metrics_vs_figure=None if figure_lines is None else figure_metrics(ink, traces, figure_lines, strokes),
        frames=list(film.frames) if (record and film and film.video is None and film.frames) else None,
        robot=robot,
    )
    timing["total"] = time.perf_counter() - t_all
    return drawing


LANDS_OFF_MM = 1.0  # a stroke whose start or end lands farther off is named in the summary


def figure_metrics(ink: np.ndarray, traces: list, segments: np.ndarray, strokes: list[dict]) -> dict:
    """Coverage, precision and chamfer (perception.evaluate.drawing_metrics), the worst places (p95 and max of
    both directions, each stroke's ink resampled along it), and the strokes' start and end errors (mean, max,
    and how many land more than LANDS_OFF_MM off)."""
    ends = np.array([[s.get("start_error_mm", np.nan), s.get("end_error_mm", np.nan)] for s in strokes], float)
    ends = ends.reshape(-1, 2)
    out = {**drawing_metrics(ink, segments), **worst_places([t for t in traces if len(t)], segments)}
    for k, name in enumerate(("start", "end")):
        e = ends[np.isfinite(ends[:, k]), k]
        out[f"{name}_error_mm"] = {"mean": float(e.mean()) if len(e) else float("nan"),
                                   "max": float(e.max()) if len(e) else float("nan")}  # fmt: skip
    out["strokes_off"] = int(np.sum(np.nan_to_num(ends, nan=0.0).max(axis=1) > LANDS_OFF_MM)) if len(ends) else 0
    return out


def stroke_end_errors(trace_mm, start_mm, end_mm, ordered: bool) -> dict:
    """How far the ink's two ends are from where the stroke was meant to start and end (mm): the ink's points
    reaching least and farthest along the line (a pen that overshoots the end and comes back leaves ink past
    the end: that is its end, as a person sees it). Only for a time-ordered trace (the simulator's): a camera's
    ink is pixels, without an order."""
    t = np.reshape(trace_mm, (-1, 2))
    a, b = np.asarray(start_mm, float), np.asarray(end_mm, float)
    if not ordered or len(t) < 2:
        return {"start_error_mm": None, "end_error_mm": None}
    along = (t - a) @ (b - a)
    first, last = t[int(np.argmin(along))], t[int(np.argmax(along))]
    return {"start_error_mm": float(np.linalg.norm(first - a)), "end_error_mm": float(np.linalg.norm(last - b))}


def _rehearsal(controller: str, cmap: CoordinationMap, config: DrawConfig) -> Rehearsal | None:
    """The nominal simulator to rehearse the map's lines in, or None: the IK baseline, "off", or "auto"
    with a map learned on the robot (the model would pull its actions back to the simulation's)."""
    if config.rehearse not in REHEARSE:
        raise CpgdrawError(f"rehearse must be one of {', '.join(REHEARSE)}, got {config.rehearse!r}")
    learned_on_robot = cmap.corrections is not None or bool(cmap.meta.get("fine_tuned")) or "from" in cmap.meta
    if controller != "cpg" or config.rehearse == "off" or (config.rehearse == "auto" and learned_on_robot):
        return None
    return Rehearsal(cmap.sheet_mm)


def _learn_starts(corrected: InkCorrectedCalibration | None, stroke: dict, sheet_mm, cal_sheet) -> None:
    """Feed a drawn stroke's two (ink, encoders) pairs, at pen-down and at its end, to the start correction."""
    if corrected is None:
        return
    for ink, joints in (("ink_start_mm", "start_encoder_rad"), ("ink_end_mm", "end_encoder_rad")):
        if stroke.get(ink) is not None and stroke.get(joints) is not None:
            corrected.add(to_frame(stroke[ink], sheet_mm, cal_sheet), stroke[joints])


def _draw_line(robot, planned: PlannedLine, meter, timing) -> dict:
    """One planned line drawn by the robot, measured from its ink."""
    t0 = time.perf_counter()
    commands, q_down, q_end = draw_planned(robot, planned)
    timing["simulate"] += time.perf_counter() - t0
    timing["plan"] += planned.plan_s
    a, b = planned.start_mm, planned.end_mm
    seen = _stroke_ink(robot, meter, a)
    stroke = {
        "alpha_star": None if planned.action is None else planned.action.tolist(),
        "start_joint_rad": planned.q_start.tolist(),
        "trace_mm": np.asarray(seen["trace_mm"]).tolist(),
        "angle_deg": seen["angle_deg"],
        "length_mm": seen["length_mm"],
        "target_start_mm": a.tolist(),
        "target_end_mm": b.tolist(),
        "angle_error_deg": float(wrap_deg(seen["angle_deg"] - planned.angle_deg)),
        "length_error_mm": seen["length_mm"] - planned.length_mm,
        "straightness_mm": seen["straightness_mm"],
        "joint_limit_hit": seen["joint_limit_hit"],
        "commands": commands,
        "plan_s": planned.plan_s,
        "jerk_m2_s6": seen["jerk_m2_s6"],
        "start_encoder_rad": q_down.tolist(),
        "end_encoder_rad": q_end.tolist(),
        "ink_start_mm": seen["ink_start_mm"],
        "ink_end_mm": seen["ink_end_mm"],
        **stroke_end_errors(seen["trace_mm"], a, b, ordered=bool(np.isfinite(seen["jerk_m2_s6"]))),
    }
    if planned.rehearsal is not None:
        stroke["rehearsal"] = planned.rehearsal
    return stroke


def _end_error_mm(stroke: dict) -> float:
    """How far the drawn line's end is from the line's end (the drawn line from the target start, at the
    measured angle and length)."""
    if not np.isfinite(stroke["angle_deg"]):
        return 0.0
    a = np.radians(stroke["angle_deg"])
    end = np.asarray(stroke["target_start_mm"]) + stroke["length_mm"] * np.array([np.cos(a), np.sin(a)])
    return float(np.linalg.norm(end - np.asarray(stroke["target_end_mm"])))


def _camera_meter(robot, camera: np.ndarray, camera_is_the_sheet: bool) -> StrokeMeter | None:
    """For a robot that reports no ink (a real one): a meter of strokes seen by its camera; None in a dry run."""
    if hasattr(robot, "last_stroke") or getattr(robot, "dry_run", False):
        return None
    return StrokeMeter(camera if camera_is_the_sheet else look(robot), robot.sheet_mm, px_per_mm=8.0)


def _stroke_ink(robot, meter: StrokeMeter | None, aimed_start) -> dict:
    """The stroke's ink: the simulator's truth where the robot is simulated, else what its camera sees
    after the stroke (arm out of view; trace_mm = the new ink's pixels), else (a dry run) nothing."""
    truth = getattr(robot, "last_stroke", None)
    if truth is not None:
        dt = robot.sim.model.opt.timestep
        t = np.reshape(truth["trace_mm"], (-1, 2))
        ends = (t[0].tolist(), t[-1].tolist()) if len(t) >= 2 else (None, None)
        return {**truth, "jerk_m2_s6": mean_squared_jerk(t, dt), "ink_start_mm": ends[0], "ink_end_mm": ends[1]}
    nan = float("nan")
    if meter is None:
        return {"trace_mm": np.zeros((0, 2)), "angle_deg": nan, "length_mm": nan, "straightness_mm": nan,
                "joint_limit_hit": False, "jerk_m2_s6": nan, "ink_start_mm": None, "ink_end_mm": None}  # fmt: skip
    seen = meter.measure(look(robot), aimed_start)
    d = seen.end_mm - seen.start_mm
    rel = seen.points_mm - seen.start_mm
    off = np.abs(d[0] * rel[:, 1] - d[1] * rel[:, 0]) / max(seen.length_mm, 1e-9)
    return {
        "trace_mm": seen.points_mm,
        "angle_deg": seen.angle_deg,
        "length_mm": seen.length_mm,
        "straightness_mm": float(off.max()) if len(off) else nan,  # includes half the ink's width
        "joint_limit_hit": False,
        "jerk_m2_s6": nan,  # a camera sees no motion
        # the seen line's ends, the one nearer the aimed start first (the board's ink, through the markers)
        "ink_start_mm": seen.start_mm.tolist() if np.isfinite(seen.length_mm) else None,
        "ink_end_mm": seen.end_mm.tolist() if np.isfinite(seen.length_mm) else None,
    }
