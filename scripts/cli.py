"""`cpgdraw`: the command line, a thin shell over the library. Each command writes JSON and PNG artifacts
under --out. Subcommand modules are imported only when run (so --help is fast) and never import this one."""

from __future__ import annotations

import argparse
import signal
import sys
import threading
from pathlib import Path

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import PAPER_ANGLES_DEG
from cpgdraw.envs.scene import DEFAULT_SHEET_MM
from cpgdraw.perception.calibration import TrainConfig
from cpgdraw.scripts.arguments import (
    command,
    model_free,
    number,
    out_path,
    positive_float,
    positive_int,
    run_folder,
    sheet_size,
    variant,
)
from cpgdraw.scripts.cli_robots import mismatch, naoqi, study, web
from cpgdraw.transfer.acquisition import DEFAULT_STARTS_MM, GAConfig
from cpgdraw.transfer.learning import METHODS, LearnConfig


def _acquire(sub) -> None:
    ga = GAConfig()
    p = sub.add_parser("acquire", help="learn signed alphas for lines from start points with NSGA-II (paper sec. 3)")
    p.add_argument(
        "--start-mm",
        type=number,
        nargs=2,
        action="append",
        metavar=("X", "Y"),
        help="start point on the sheet in mm (repeatable; default: "
        + " and ".join(f"{x:g} {y:g}" for x, y in DEFAULT_STARTS_MM)
        + ")",
    )
    p.add_argument("--angles", type=number, nargs="+", default=list(PAPER_ANGLES_DEG), help="line angles, degrees")
    p.add_argument("--lengths", type=number, nargs="+", default=list(LearnConfig().lengths_mm), help="line lengths, mm")
    p.add_argument("--seed", type=int, default=0, help="GA seed (same seed, same result)")
    p.add_argument(
        "--max-generations",
        type=positive_int,
        default=None,
        help=f"GA generations per line (default {ga.max_generations}; --paper {GAConfig.paper().max_generations})",
    )
    p.add_argument(
        "--paper",
        action="store_true",
        help="MATLAB gamultiobj's defaults as in the paper: random initial population, no IK bounds, up to 400 "
        "generations, stall 100, tolerance 1e-4, no stop at the goal",
    )
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    p.add_argument("--pop-size", type=positive_int, default=ga.pop_size, help="GA population (gamultiobj's 50)")
    run_folder(p, "acquire")
    variant(p)
    model_free(p, "the secant method instead of the GA,")
    p.set_defaults(func=command("cpgdraw.scripts.acquire", "run_acquire"))


def _learn(sub) -> None:
    cfg = LearnConfig()
    p = sub.add_parser("learn", help="transfer the coordination over the sheet: SOM + IDW (paper sec. 4)")
    p.add_argument("--samples", type=positive_int, default=100, help="start points (the first is the GA's)")
    p.add_argument(
        "--method",
        choices=METHODS,
        default=cfg.method,
        help="refine the angle only (paper), angle and length, or straight (NaoDrawLine-v1: + rho and delta)",
    )
    p.add_argument("--max-trials", type=positive_int, default=cfg.max_trials, help="refinement trials per line")
    p.add_argument("--angle-tol", type=positive_float, default=cfg.angle_tol_deg, help="refine until within, deg")
    p.add_argument("--length-tol", type=positive_float, default=cfg.length_tol_mm, help="refine until within, mm")
    p.add_argument("--lengths", type=number, nargs="+", default=list(cfg.lengths_mm), help="line lengths learned, mm")
    p.add_argument(
        "--angles", type=number, nargs="+", default=list(cfg.angles_deg), help="line directions learned, degrees"
    )
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    p.add_argument(
        "--som-grid",
        type=positive_int,
        nargs=2,
        default=[cfg.som.rows, cfg.som.cols],
        metavar=("ROWS", "COLS"),
        help="SOM neurons (the paper's 5 x 8; a wide sheet wants fewer rows, e.g. 3 x 13)",
    )
    p.add_argument(
        "--acquisition", default=None, help="acquisition.json for sample 1 (default: the shipped one; 'none': the GA)"
    )
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--no-figures", action="store_true",
                   help="write no Figures 4-6 (2-3 s of matplotlib); `cpgdraw figures --learning OUT/learning.json` "
                        "draws them later")  # fmt: skip
    run_folder(p, "learn")
    variant(p)
    model_free(p, "learn")
    on_robot = "learn on this NAO (tcp://IP:9559) through NAOqi; with --robot-seed alone: on that variant"
    p.add_argument("--robot", default=None, metavar="URL", help=on_robot)
    start = "on a robot: fine-tune this map (default: the shipped one), or 'none': learn from nothing"
    p.add_argument("--from", dest="from_map", default=None, metavar="MAP|none", help=start)
    p.add_argument("--max-strokes", type=int, default=None, help="on a robot: strokes (default 300; from none 2000)")
    p.add_argument("--max-wipes", type=int, default=5, help="on a robot: wipes it may ask for (then encoders alone)")
    p.add_argument(
        "--arc-strokes",
        type=int,
        default=0,
        help="on a robot: also fine-tune the shipped arc map with this many arcs (writes arc_map.json; "
        "measured not to help on variants, see docs/robot-learning.md)",
    )
    p.set_defaults(func=command("cpgdraw.scripts.learn", "run_learn"))


def _calibrate(sub) -> None:
    p = sub.add_parser("calibrate", help="image -> joint calibration: 2-6-2 MLP with trainbr (paper 5.3)")
    p.add_argument("--samples", type=int, default=200, help="postures seen over the sheet (>= 10)")
    p.add_argument("--seed", type=int, default=TrainConfig().seed)
    p.add_argument("--out", type=out_path, default=None, help="output folder (default runs/calibrate__SEED__TIME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--focus", action="store_true", help="draw later postures near those seen over the sheet")
    p.add_argument("--near-sheet-mm", type=float, default=None, metavar="MM",
                   help="visit only postures the datasheet NAO puts within MM of the sheet (15: a prior "
                        "that skips none a real NAO's few mm would show over it); default: every posture")  # fmt: skip
    p.add_argument("--robot", default=None, metavar="URL", help="calibrate a NAO over NAOqi (tcp://HOST:PORT)")
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    variant(p)
    p.set_defaults(func=command("cpgdraw.scripts.calibrate", "run_calibrate"))


def _perceive(sub) -> None:
    p = sub.add_parser(
        "perceive",
        help="straight lines and circular arcs from a camera image of the sheet (paper 5.1-5.2)",
        epilog="Limits: images of 16 to 8192 px a side; sheets up to 400 x 400 mm.",
    )
    p.add_argument("image", nargs="?", type=Path, default=None, help="camera image of the sheet with 4 blue markers")
    p.add_argument("--pattern", type=Path, default=None, help="put this PNG on the sheet and render the camera")
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    p.add_argument("--out", type=out_path, default=None, help="output folder (default runs/perceive__0__TIME)")
    p.set_defaults(func=command("cpgdraw.scripts.perceive", "run_perceive"))


def _learn_arcs(sub) -> None:
    from cpgdraw.transfer.arc_learning import ArcLearnConfig

    cfg = ArcLearnConfig()
    p = sub.add_parser("learn-arcs", help="learn the arc coordination (NaoDrawArc-v0): GA at two starts, IDW transfer")
    p.add_argument("--samples", type=positive_int, default=cfg.samples, help="sample starts after the two GA starts")
    p.add_argument("--arcs", type=positive_int, default=cfg.arcs_per_start, help="training arcs drawn per start")
    p.add_argument("--generations", type=positive_int, default=cfg.generations, help="NSGA-II generations")
    p.add_argument("--population", type=positive_int, default=cfg.population, help="NSGA-II population")
    p.add_argument("--refine-evals", type=positive_int, default=cfg.refine_evals, help="Nelder-Mead strokes sets")
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    p.add_argument("--calibration", type=Path, default=None, help="calibration.json (default: shipped)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--force", action="store_true", help="replace a finished run in --out")
    p.add_argument("--out", type=out_path, default=None, help="output folder (default runs/learn-arcs__SEED__TIME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    variant(p)
    p.set_defaults(func=command("cpgdraw.scripts.learn_arcs", "run_learn_arcs"))


def _draw(sub) -> None:
    p = sub.add_parser(
        "draw",
        help="copy a figure: perceive its lines and arcs and draw each with one CPG stroke",
        epilog="Limits: the sheet the map and calibration learned (60 x 60 and 140 x 40 mm shipped; --fit scales "
        "a larger "
        "figure into it); a picture must have the sheet's aspect ratio; lines under 3 mm are skipped and lines over "
        "45 mm are drawn with a warning in result.json (one stroke bows), as is a stroke that ends over 2 mm off. "
        "Each line's action is rehearsed in the nominal simulator first (--rehearse) and drawn in pieces where one "
        "action cannot draw it; each stroke's ink corrects the next starts (--fixed-starts: not). "
        "Arcs (perceived at radius 4.5-25 mm, up to a full circle) are one NaoDrawArc-v0 stroke each, planned "
        "by assets/arc_map.json (learned on the 60 x 60 mm sheet).",
    )
    p.add_argument(
        "pattern",
        nargs="?",
        type=Path,
        default=None,
        help="PNG covering the sheet (the figure), or an SVG whose viewBox covers it (paths read directly)",
    )
    p.add_argument(
        "--figure", default=None, help="a built-in figure instead (A, X, Y, Z, ...; with curves: O C S U D 8 smiley)"
    )
    p.add_argument(
        "--curves",
        choices=["arcs", "lines", "none"],
        default="arcs",
        help="an arc is one NaoDrawArc-v0 stroke, a polyline of straight strokes (the comparison), or none: "
        "no arcs perceived (the paper's line pipeline; curves come out as its straight pieces)",
    )
    p.add_argument("--photo", type=Path, default=None, help="a camera photo of a sheet with its 4 blue markers")
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(DEFAULT_SHEET_MM), metavar=("W", "H"))
    p.add_argument("--fit", action="store_true", help="scale a sheet too large for the arm into its reach")
    p.add_argument("--map", type=Path, default=None, help="map.json (default: the shipped map of --method)")
    p.add_argument(
        "--method",
        choices=METHODS,
        default="straight",
        help="which shipped map: straight (NaoDrawLine-v1 actions), angle+length, or the paper's angle refinement",
    )
    p.add_argument("--calibration", type=Path, default=None, help="calibration.json (default: shipped)")
    p.add_argument("--arc-map", type=Path, default=None, help="arc_map.json (default: shipped)")
    p.add_argument(
        "--controller",
        choices=["cpg", "ik"],
        default="cpg",
        help="one CPG action per line (the paper), or the IK point-to-point baseline",
    )
    _planning(p)
    p.add_argument("--width", type=positive_int, default=480, help="video panel width (two panels side by side)")
    p.add_argument("--height", type=positive_int, default=360, help="video panel height")
    p.add_argument("--out", type=out_path, default=Path("runs/draw"))
    p.add_argument("--robot", default=None, metavar="URL", help="draw on a NAO over NAOqi (tcp://HOST:PORT)")
    p.add_argument("--dry-run", action="store_true", help="with --robot: print the NAOqi calls, send none")
    p.add_argument("--no-video", action="store_true", help="no drawing.mp4, drawing.gif, final.png")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    variant(p)
    p.set_defaults(func=command("cpgdraw.scripts.draw", "run_draw"))


def _planning(p) -> None:
    p.add_argument(
        "--rehearse",
        choices=["auto", "on", "off"],
        default="auto",
        help="refine each line's action in the nominal simulator before drawing it (auto: unless the map was "
        "learned on the robot; off: the map alone, the paper's way)",
    )
    p.add_argument("--fixed-starts", action="store_true", help="starts from the calibration only, not corrected "
                   "by the ink of the strokes before")  # fmt: skip


def _write(sub) -> None:
    from cpgdraw.drawing.shipped import WIDE_SHEET_MM
    from cpgdraw.perception.hershey import font_names

    p = sub.add_parser(
        "write",
        help="write a text across the wide sheet, in a Hershey font or the built-in one",
        epilog="The text is as large as the sheet allows; a text that does not fit at the smallest height (10 mm "
        "built-in, 8 mm Hershey) is refused. The built-in font has A C D E F H I J K L M N O P R S T U V W X Y Z "
        "0 1 4 7 8; a Hershey font has upper and lower case, digits and punctuation.",
    )
    p.add_argument("text", help="the text (with --font builtin: its letters and spaces)")
    p.add_argument("--font", choices=["builtin", *font_names()], default="builtin", metavar="NAME",
                   help="builtin (lines and arcs, perceived by the camera), or a Hershey font, its strokes "
                        f"handed over: {', '.join(font_names())}")  # fmt: skip
    p.add_argument("--sheet-mm", type=sheet_size, nargs=2, default=list(WIDE_SHEET_MM), metavar=("W", "H"))
    p.add_argument(
        "--height-mm",
        type=positive_float,
        default=None,
        help="glyph height, a Hershey font's whole body (default: the largest the sheet allows: 28 mm on the "
        "140 x 40 sheet, less for long text)",
    )
    p.add_argument("--fit", action="store_true", help="with --height-mm: write a text too wide for it smaller")
    p.add_argument("--map", type=Path, default=None, help="map.json (default: the shipped map of --method)")
    p.add_argument("--method", choices=["straight", "paper"], default="straight", help="which shipped map")
    _planning(p)
    p.add_argument("--width", type=positive_int, default=480, help="video panel width (two panels side by side)")
    p.add_argument("--height", type=positive_int, default=360, help="video panel height")
    p.add_argument("--out", type=out_path, default=Path("runs/write"))
    p.add_argument("--no-video", action="store_true", help="no drawing.mp4, drawing.gif, final.png")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=command("cpgdraw.scripts.write", "run_write"))


def _others(sub) -> None:
    p = sub.add_parser("bench", help="speed and accuracy figures in one run; CPG vs IK drawing")
    p.add_argument("--quick", action="store_true", help="a CI-sized run (under a minute, no videos)")
    p.add_argument("--out", type=out_path, default=Path("runs/bench"))
    p.set_defaults(func=command("cpgdraw.scripts.bench", "run_bench"))

    p = sub.add_parser("figures", help="the paper's Figures 2, 4, 5, 6 and 8 from our data")
    p.add_argument("--acquisition", type=Path, default=None, help="acquisition.json (default: shipped)")
    p.add_argument("--learning", type=Path, default=None, help="learning.json (default: the shipped map's)")
    p.add_argument("--no-drawing", action="store_true", help="skip Figure 8 (it draws A, X, Y, Z)")
    p.add_argument("--out", type=out_path, default=Path("runs/figures"))
    p.set_defaults(func=command("cpgdraw.scripts.figures", "run_figures"))

    p = sub.add_parser("demo", help="the main job: draw A, X, Y, Z, an S and a smiley with the shipped maps")
    p.add_argument("--letters", nargs="+", default=["A", "X", "Y", "Z", "S", "smiley"], help="built-in figures to draw")
    p.add_argument(
        "--directions",
        action="store_true",
        help="instead, draw the 8 paper directions from the sheet centre with the shipped GA alphas",
    )
    p.add_argument("--acquisition", type=Path, default=None, help="acquisition.json (default: the shipped one)")
    p.add_argument("--length", type=number, default=25.0, help="which learned length to draw, mm")
    p.add_argument(
        "--start-mm",
        type=number,
        nargs=2,
        default=None,
        metavar=("X", "Y"),
        help="which start of the acquisition file (default: its first)",
    )
    p.add_argument("--width", type=positive_int, default=480)
    p.add_argument("--height", type=positive_int, default=360)
    p.add_argument("--out", type=out_path, default=Path("runs/demo"))
    p.set_defaults(func=command("cpgdraw.scripts.demo", "run_demo"))


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cpgdraw", description="CPG-based robot drawing on a simulated NAO arm.")
    sub = parser.add_subparsers(dest="command", required=True)
    commands = (_acquire, _learn, _learn_arcs, _calibrate, _perceive, _draw, _write, mismatch, study, naoqi, web)
    for add in (*commands, _others):
        add(sub)
    return parser


def _flat_memory() -> None:
    """After a large array is freed, glibc raises its mmap threshold, and the next frames' arrays (a film
    renders ~60 a line) fragment the heap instead: resident memory then grows ~0.4 MB a line. A fixed
    threshold (M_MMAP_THRESHOLD, glibc's default 128 kB) gives every large array back to the system."""
    try:
        import ctypes

        ctypes.CDLL("libc.so.6").mallopt(-3, 128 * 1024)
    except (OSError, AttributeError):  # not glibc: its allocator has its own policy
        pass


def _terminated(signum, frame):
    raise KeyboardInterrupt  # SIGTERM (kill, a scheduler, CI's timeout) stops a run as Ctrl-C does: cleanly


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = build_parser().parse_args(argv)
    args.argv = argv
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGTERM, _terminated)
    _flat_memory()
    try:
        return int(args.func(args) or 0)
    except (CpgdrawError, OSError) as e:  # bad input or a missing file: one line, no traceback
        print(f"cpgdraw {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(
            f"cpgdraw {args.command}: interrupted; the output folder is as it was "
            "(acquire, learn, mismatch and study keep their progress beside it: rerun with --resume or the same --out)",
            file=sys.stderr,
        )
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
