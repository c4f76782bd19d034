"""draw_figure: show a robot a figure; it perceives the lines and arcs and draws each with one CPG stroke.

figure -> lines and arcs (drawing.seeing: one way per kind of figure) -> planned strokes (drawing.planner for
lines: the map, rehearsal, ink-corrected starts; drawing.arcs for arcs) -> robot -> ink -> measurement
(figure_metrics). Between strokes the pen lifts and the arm moves to the next one's start, in a greedy tour.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.drawing.planner import stroke_end_errors
from cpgdraw.drawing.scoring import figure_metrics, ink_of, parts_not_drawn, reference_of
from cpgdraw.drawing.seeing import Picture, as_figure, camera_meter, see
from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.drawing.tour import StrokePlan, draw_all, order_strokes
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import DEFAULT_SHEET_MM
from cpgdraw.perception import ArcConfig, Line, Perception, check_lines
from cpgdraw.perception.patterns import builtin_figure
from cpgdraw.perception.reference import Reference
from cpgdraw.robots.film import FilmConfig
from cpgdraw.robots.protocol import REST_RAD, Robot, SimulatorTruth
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.transfer.arc_map import ArcMap
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.rehearse import Rehearsal

__all__ = ["DrawConfig", "Drawer", "Drawing", "draw_builtin", "draw_figure", "figure_metrics", "order_strokes",
           "stroke_end_errors"]  # fmt: skip

CONTROLLERS = ("cpg", "ik")
RESULT_FORMAT, RESULT_VERSION = "cpgdraw.drawing", 2  # result.json (docs/design.md, "File formats")
CURVES = ("arcs", "lines", "none")
SHORT_STROKES = ("joints", "cpg")
REHEARSE = ("auto", "on", "off")
REHEARSE_AIMS = ("joints", "displacement", "end")


@dataclass(frozen=True)
class DrawConfig:
    # shorter lines (and arcs) are drawn as short_strokes says: "joints", a short joint move with the pen down
    # along the calibration's joints (drawing.short); "cpg", one small CPG action like any line (the map
    # extrapolated below its shortest lines). A dot is always the pen put down and lifted where it is
    min_stroke_mm: float = 3.0
    short_strokes: str = "joints"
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
    # an arc of a larger sweep is drawn as equal pieces of at most this, each one action (one action bends a
    # large circle into a polygon); each piece sets off where the last one's ink ended (drawing.tour)
    arc_piece_deg: float = 90.0
    progress: bool = False  # a progress bar per stroke (the command line's)
    # "auto": each line's action refined in the nominal simulator before it is drawn (transfer.rehearse)
    # when the map was learned in simulation, not when it was learned on the robot; "on", "off"
    rehearse: str = "auto"
    # what the rehearsal aims at (drawing.planner): "joints", from the start joints to the joints the calibration
    # gives for the line's end (the calibration, learned on the robot, says where; the model only how);
    # "displacement", the line's own vector; "end", its end point, trusting the model's kinematics to place it
    # (exact on the nominal NAO, millimetres off on a robot unlike it: `cpgdraw mismatch`, docs/quality.md)
    rehearse_aim: str = "joints"
    # with rehearsal: a line the model draws farther off than this in one action is drawn in halves if
    # they draw it better
    split_above_mm: float = 0.15
    # a piece that the rehearsed action still draws farther off than this in the model (a corner of the sheet
    # where the map is poor) is drawn as a joint path along the calibration's joints (drawing.short), if no longer
    # than max_joint_path_mm; a note says so
    joint_path_above_mm: float = 0.3
    max_joint_path_mm: float = 25.0
    # each stroke's ink and encoders correct the calibration for the next starts (robot_learning.starts)
    correct_starts: bool = True
    # with correct_starts: a stroke that starts farther than this from all ink seen so far (and is no join) is
    # preceded by a probe, a dot at its start seen by the camera, so that it starts where the ink says (0: none)
    probe_mm: float = 8.0
    # a stroke that starts where the last one was to end starts from that one's end encoders (drawing.tour)
    join_strokes: bool = True
    # a sheet larger than the map and calibration learned is scaled into it (else CpgdrawError; `cpgdraw draw --fit`)
    fit: bool = False


@dataclass
class Drawing:
    """A finished drawing. strokes: one dict per drawn line (the keys of result.json's "strokes": the robot's
    own measures, and a simulated robot's physics ink under "truth"); ink_mm: every inked point (N, 2) sheet mm
    (the physics' trace where simulated, else the camera's pixels); metrics: against `reference`, the figure as
    given (never our reading of it); warnings: what went wrong or was not drawn; notes: how it was drawn;
    frames: the film, if recorded."""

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
    reference: Reference | None = field(default=None, repr=False)
    notes: list[str] = field(default_factory=list)
    frames: list[np.ndarray] | None = field(default=None, repr=False)
    robot: object = field(default=None, repr=False)  # the robot that drew it (one made here is left open)
    probes: list[dict] = field(default_factory=list)  # dots put down to see where the pen lands (their ink counts)

    def to_dict(self) -> dict:
        """The result.json document (docs/design.md, "File formats")."""
        d = {
            "format": RESULT_FORMAT,
            "version": RESULT_VERSION,
            "sheet_mm": list(self.sheet_mm),
            "lines_detected": [ln.to_dict() for ln in self.lines],
            "arcs_detected": [a.to_dict() for a in self.perception.arcs],
            "dots_detected": [d.to_dict() for d in self.perception.dots],
            "strokes": self.strokes,
            "probes": self.probes,
            "reference": None if self.reference is None else self.reference.to_dict(),
            "metrics": self.metrics,
            "timing_s": self.timing_s,
            "controller": self.controller,
            "method": self.method,
            "warnings": self.warnings,
            "notes": self.notes,
        }
        return d

    @property
    def metrics_vs_figure(self) -> dict | None:
        """The metrics when the reference is a built-in figure's true lines and arcs (else None)."""
        return self.metrics if self.reference is not None and self.reference.kind == "figure" else None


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


@dataclass(frozen=True)
class Drawer:
    """Who plans the strokes. controller "cpg": one action per line from `cmap` (a CoordinationMap) and per
    arc from `arc_map`; "ik": the IK baseline (arcs as polylines), through `ik_model` (anything with
    `joints_for(p_mm)`, e.g. robot_learning.identify's ArmModel, which then places the starts too; default the nominal
    kinematics, starts from the calibration). calibration: places the starts (anything with `joints_for` and
    `meta`). None: the shipped map, arc map and calibration of the smallest shipped sheet holding the figure."""

    controller: str = "cpg"
    cmap: CoordinationMap | None = None
    calibration: object | None = None
    ik_model: object | None = None
    arc_map: ArcMap | None = None
    # the simulator the lines are rehearsed in: the nominal NAO (None), or this robot's learned dynamics
    # (robot_learning.dynamics.learn_dynamics(...).spec: nominal kinematics, the robot's servos, friction and play)
    rehearsal_robot: RobotSpec | None = None


def draw_figure(
    figure,
    sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
    robot: Robot | None = None,
    *,
    drawer: Drawer = Drawer(),
    config: DrawConfig = DrawConfig(),
    record: bool | FilmConfig = False,
    reference: Reference | np.ndarray | None = None,
    watch: Callable[[str, dict], None] | None = None,
) -> Drawing:
    """Copy a figure of lines and arcs, one CPG action per line or arc (or the IK baseline: `drawer`).

    figure: a `drawing.seeing` kind: Picture(image) covering the sheet, Photo(image) of a sheet with its 4
    markers, Primitives(lines and arcs), OnSheet(); an image array is a Picture, None is OnSheet.
    robot: a `Robot` (default: a new SimRobot, filmed when record is True or a FilmConfig).
    reference: the figure as given, scored against: a `perception.reference.Reference` (an SVG file's own
    geometry) or true segments (n, 2, 2) mm (a built-in figure's); None: a Primitives' own reference or its
    items, a Picture's dark strokes thinned, a Photo's or the sheet's as the camera saw them.
    watch(event, info), told as the drawing goes (a page showing it live): "perceived" {lines, arcs (their
    to_dict()), primitives: how many will be drawn}, then "stroke" {done, of, stroke: its result.json record}
    after each stroke; an exception it raises (a cancel) stops the drawing, and a robot made here is closed.
    """
    if config.curves not in CURVES:
        raise CpgdrawError(f"curves must be one of {', '.join(CURVES)}, got {config.curves!r}")
    if config.short_strokes not in SHORT_STROKES:
        raise CpgdrawError(f"short_strokes must be one of {', '.join(SHORT_STROKES)}, got {config.short_strokes!r}")
    if not 0 < config.arc_piece_deg <= 360:
        raise CpgdrawError(f"arc_piece_deg must be in (0, 360], got {config.arc_piece_deg!r}")
    if drawer.controller not in CONTROLLERS:
        raise CpgdrawError(f"unknown controller {drawer.controller!r}; valid: {', '.join(CONTROLLERS)}")
    t_all = time.perf_counter()
    figure = as_figure(figure)
    cmap = drawer.cmap or default_map(sheet_mm)
    calibration = drawer.calibration or default_calibration(sheet_mm)
    cal_sheet = tuple(calibration.meta.get("sheet_mm", DEFAULT_SHEET_MM))
    sheet_mm, reference, warnings = _fitted(sheet_mm, config.fit, np.minimum(cmap.sheet_mm, cal_sheet), reference)
    plan = StrokePlan(drawer, cmap, calibration, sheet_mm, config, watch, _rehearsal(drawer, cmap, config))
    own_robot = robot is None
    try:
        robot = robot or SimRobot(sheet_mm, film=record or None)
        if tuple(np.round(robot.sheet_mm, 6)) != tuple(np.round(sheet_mm, 6)):
            raise CpgdrawError(f"the robot's sheet is {robot.sheet_mm} mm, the figure's {sheet_mm} mm")
        t0 = time.perf_counter()
        camera, seen = see(robot, figure, sheet_mm, None if config.curves == "none" else ArcConfig())
        check_lines(seen, sheet_mm)
        meter = camera_meter(robot, camera, figure)
        perceive_s = time.perf_counter() - t0
        reference = reference or reference_of(figure, seen, sheet_mm)
        warnings += parts_not_drawn(reference, seen)
        strokes, probes, more, timing = draw_all(robot, seen, plan, meter)
        robot.pen_up()
        robot.move_to(REST_RAD)
    except BaseException:
        if own_robot and robot is not None:
            robot.close()
        raise
    finally:
        plan.close()
    timing = {"perceive": perceive_s, **timing, "total": time.perf_counter() - t_all}
    messages = (warnings + more[0], more[1])
    return _drawing(robot, seen, camera, (strokes, probes), messages, timing, cmap, drawer, reference, record)


def draw_builtin(name: str, sheet_mm=DEFAULT_SHEET_MM, *, film: FilmConfig | None = None, **kwargs) -> Drawing:
    """A built-in figure (lines or curves, `perception.patterns.builtin_figure`) drawn and measured against its
    true strokes; kwargs go to draw_figure (robot, drawer, config)."""
    picture, true = builtin_figure(name, sheet_mm)
    return draw_figure(Picture(picture), sheet_mm, reference=true, record=film or False, **kwargs)


def _fitted(sheet_mm, fit: bool, learned_mm, reference):
    """(the sheet to draw on, the reference as a Reference scaled with it, warnings): `resolve_sheet`."""
    given_mm = sheet_mm
    sheet_mm, message = resolve_sheet(sheet_mm, fit, learned_mm)
    if reference is not None and not isinstance(reference, Reference):
        reference = Reference.from_segments(reference, "figure")
    if message and reference is not None:  # the picture covers the sheet: its figure shrinks with it
        reference = reference.scaled(sheet_mm[0] / float(given_mm[0]))
    return sheet_mm, reference, [message] if message else []


def _drawing(robot, seen, camera, strokes, messages, timing, cmap, drawer, reference, record) -> Drawing:
    """The finished Drawing with its metrics against the reference (the figure as given)."""
    warnings, notes = messages
    strokes, probes = strokes
    film = robot.film if isinstance(robot, SimulatorTruth) else None
    traces = [np.reshape(ink_of(s)[0], (-1, 2)) for s in strokes + probes]
    return Drawing(
        sheet_mm=tuple(robot.sheet_mm),
        lines=seen.lines,
        strokes=strokes,
        ink_mm=np.concatenate(traces) if traces else np.zeros((0, 2)),
        metrics=figure_metrics(strokes, reference, probes),
        warnings=warnings,
        timing_s=timing,
        controller=drawer.controller,
        method=cmap.method,
        camera=camera,
        perception=seen,
        reference=reference,
        notes=notes,
        frames=list(film.frames) if (record and film and film.video is None and film.frames) else None,
        robot=robot,
        probes=probes,
    )


def _rehearsal(drawer: Drawer, cmap: CoordinationMap, config: DrawConfig) -> Rehearsal | None:
    """The nominal simulator to rehearse the map's lines in, or None: the IK baseline, "off", or "auto"
    with a map learned on the robot (the model would pull its actions back to the simulation's)."""
    if config.rehearse not in REHEARSE:
        raise CpgdrawError(f"rehearse must be one of {', '.join(REHEARSE)}, got {config.rehearse!r}")
    if config.rehearse_aim not in REHEARSE_AIMS:
        raise CpgdrawError(f"rehearse_aim must be one of {', '.join(REHEARSE_AIMS)}, got {config.rehearse_aim!r}")
    learned_on_robot = cmap.corrections is not None or bool(cmap.meta.get("fine_tuned")) or "from" in cmap.meta
    if drawer.controller != "cpg" or config.rehearse == "off" or (config.rehearse == "auto" and learned_on_robot):
        return None
    return Rehearsal(cmap.sheet_mm, robot=drawer.rehearsal_robot)
