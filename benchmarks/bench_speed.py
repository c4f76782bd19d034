"""Where a drawing's time goes, and how it compares with the least an honest robot must do for it.

For each figure (a 12-line figure of 8-14 mm dashes, and the letters A X Y Z), in one process on a `SimRobot`:

- the least: the drawing's own strokes simulated bare plus one camera image before the first stroke and one
  after each, timed in a replay on a new `SimRobot` after the drawing (the same start joints and motor
  programs, the figure on its sheet, nothing else running: nothing the drawing does beside them, such as a
  cancelled rehearsal finishing its model stroke on a worker thread, is counted in the least);
- `draw_figure` with the defaults, no film: its total, and its stages (perception with its look, planning with
  rehearsal, the simulated drawing: strokes, camera looks after them, moves, pen up and down, the ink measured);
- the same with the film (480 x 360 panels, 30 fps, streamed to drawing.mp4 and drawing.gif), finish included.

It prints the table and the ratios issue 37 asks for: the drawing against 0.1 s + 2.5x the least, the film
against 3x the drawing. One run, machine as it is (the numbers move by 20-30% from run to run here).

    python benchmarks/bench_speed.py
    python benchmarks/bench_speed.py --figures A --repeats 1
    python benchmarks/bench_speed.py --figures --compare docs/film_samples.png   # a film frame made both ways
"""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.drawing.figure import draw_figure
from cpgdraw.drawing.seeing import Picture
from cpgdraw.perception.patterns import builtin_figure, random_dashes, render_pattern
from cpgdraw.robots.film import FilmConfig
from cpgdraw.robots.sim_robot import SimRobot

TWELVE = "12 lines"


def figure(name: str) -> tuple[np.ndarray, np.ndarray]:
    """(picture, true segments) of a figure of this benchmark."""
    if name == TWELVE:
        segs = random_dashes(np.random.default_rng(0), DEFAULT_SHEET_MM, lengths_mm=(8.0, 14.0), cell_mm=12.0)[:12]
        return render_pattern(segs), segs
    return builtin_figure(name, DEFAULT_SHEET_MM)


class Timed:
    """A SimRobot's stroke and camera_image, timed where they are called, and every stroke's start joints and
    program kept for the replay (the instance keeps its type)."""

    def __init__(self, robot: SimRobot):
        self.stroke_s, self.images_s, self.strokes = 0.0, [], []
        stroke, image = robot.stroke, robot.camera_image

        def timed_stroke(program):
            self.strokes.append((np.asarray(robot.joint_angles(), float), program))
            t = time.perf_counter()
            try:
                return stroke(program)
            finally:
                self.stroke_s += time.perf_counter() - t

        def timed_image():
            t = time.perf_counter()
            try:
                return image()
            finally:
                self.images_s.append(time.perf_counter() - t)

        robot.stroke, robot.camera_image = timed_stroke, timed_image


def one_drawing(name: str, film: bool) -> dict:
    picture, true = figure(name)
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        robot = SimRobot(DEFAULT_SHEET_MM, film=FilmConfig(folder=tmp) if film else None)
        timed = Timed(robot)
        drawing = draw_figure(Picture(picture), DEFAULT_SHEET_MM, robot=robot, reference=true)
        if film:
            robot.film.finish()
        total = time.perf_counter() - t0
        robot.close()
    strokes = len(drawing.strokes) + len(drawing.probes)
    looks = float(np.sum(timed.images_s))
    least = float("nan") if film else least_replayed(picture, timed.strokes)
    t = drawing.timing_s
    return {"total": total, "perceive": t["perceive"], "plan": t["plan"], "simulate": t["simulate"],
            "strokes_s": timed.stroke_s, "looks_s": looks, "looks": len(timed.images_s), "strokes": strokes,
            "least": least, "p95": drawing.metrics["p95_mm"], "max": drawing.metrics["max_mm"]}  # fmt: skip


def least_replayed(picture: np.ndarray, strokes: list) -> float:
    """The least an honest robot must do for a drawing (s): its strokes (start joints, program) simulated bare
    on a new SimRobot with its figure, one camera image before the first (which makes the camera's renderer)
    and one after each; moving to each start and the pen's ups and downs not counted."""
    robot = SimRobot(DEFAULT_SHEET_MM)
    robot.place_figure(picture)
    t = time.perf_counter()
    robot.camera_image()
    spent = time.perf_counter() - t
    for q_start, program in strokes:
        robot.pen_up()
        robot.move_to(q_start)
        robot.pen_down()
        t = time.perf_counter()
        robot.stroke(program)
        robot.camera_image()
        spent += time.perf_counter() - t
    robot.close()
    return spent


def compare_frames(path: Path) -> None:
    """One film frame (the pen over an inked sheet) as it was made (both panels rendered, 4x multisampled) above
    as it is made now (the wide shot rendered without multisampling, the close-up composed) below."""
    import imageio.v2 as imageio
    import mujoco

    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.simulator import StrokeSimulator
    from cpgdraw.envs.top_view import TopView

    sim = StrokeSimulator()
    data = mujoco.MjData(sim.model)
    picture, _ = figure("A")
    rows = []
    for samples in (4, 0):
        renderer = SceneRenderer(sim.model, sim.sheet, 480, 360, samples=samples)
        renderer.set_pattern(picture)
        renderer.paint_ink(np.array([[17.0, 12.0], [30.0, 48.0], [43.0, 12.0]]), np.ones(3, bool))
        renderer.physics.pose(data, sim.sheet.joints_for(np.array([43.0, 12.0])), 0.0)
        top = renderer.render(data, "top")
        if samples == 0:
            view = TopView(renderer)
            view.calibrate(data, top)
            top = view.compose(data)
        rows.append(np.concatenate([renderer.render(data, "front"), np.full((360, 8, 3), 40, np.uint8), top], 1))
        renderer.close()
    imageio.imwrite(path, np.concatenate(rows, axis=0))
    sim.close()
    print(f"wrote {path}: above as the film was made (rendered, 4 samples), below as it is made now")


def main() -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--figures", nargs="*", default=[TWELVE, "A", "X", "Y", "Z"])
    p.add_argument("--repeats", type=int, default=2, help="drawings per figure without film; the fastest counts")
    p.add_argument("--no-film", action="store_true", help="skip the filmed drawings")
    p.add_argument("--compare", type=Path, default=None, help="write a film frame made the old way and the new here")
    args = p.parse_args()
    if args.compare:
        compare_frames(args.compare)
    if not args.figures:
        return 0
    if args.repeats < 1:
        p.error("--repeats must be at least 1")
    one_drawing("A", film=False)  # warm: imports, the shipped map, the first renderer
    print(
        "| figure | strokes | least, s | drawing, s | perceive | plan | simulate | of it strokes | looks, all (n) | "
        "drawing / (0.1 + 2.5 least) | film, s | film / drawing | p95 / max mm |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for name in args.figures:
        bare = min((one_drawing(name, film=False) for _ in range(args.repeats)), key=lambda r: r["total"])
        filmed = None if args.no_film else one_drawing(name, film=True)
        bound = 0.1 + 2.5 * bare["least"]
        film_cells = ("-", "-")
        if filmed is not None:
            film_cells = (f"{filmed['total']:.1f}", f"{filmed['total'] / bare['total']:.1f}x")
        print(f"| {name} | {bare['strokes']} | {bare['least']:.2f} | {bare['total']:.2f} | {bare['perceive']:.2f} | "
              f"{bare['plan']:.2f} | {bare['simulate']:.2f} | {bare['strokes_s']:.2f} | {bare['looks_s']:.2f} "
              f"({bare['looks']}) | {bare['total'] / bound:.2f} | {film_cells[0]} | {film_cells[1]} | "
              f"{bare['p95']:.3f} / {bare['max']:.3f} |", flush=True)  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
