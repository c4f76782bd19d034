"""`cpgdraw`: the command line. Each command writes JSON and PNG artifacts under --out."""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

from envs.measure import PAPER_ANGLES_DEG

# the sheet centre and one near a corner (every 25 mm line from it stays in reach)
DEFAULT_STARTS = ((30.0, 30.0), (15.0, 45.0))


def run_dir(command: str, seed: int) -> Path:
    """CleanRL-style run folder {command}__{seed}__{time} under runs/."""
    return Path("runs") / f"{command}__{seed}__{time.strftime('%Y%m%d-%H%M%S')}"


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="cpgdraw", description="CPG-based robot drawing on a simulated NAO arm.")
    sub = parser.add_subparsers(dest="command", required=True)

    acq = sub.add_parser("acquire", help="learn signed alphas for lines from start points with NSGA-II (paper sec. 3)")
    acq.add_argument(
        "--start-mm",
        type=float,
        nargs=2,
        action="append",
        metavar=("X", "Y"),
        help="start point on the sheet in mm (repeatable; default: 30 30 and 15 45)",
    )
    acq.add_argument("--angles", type=float, nargs="+", default=list(PAPER_ANGLES_DEG), help="line angles, degrees")
    acq.add_argument("--lengths", type=float, nargs="+", default=[15.0, 25.0], help="line lengths, mm")
    acq.add_argument("--seed", type=int, default=0, help="GA seed (same seed, same result)")
    acq.add_argument("--max-generations", type=int, default=None, help="cap on GA generations per line")
    acq.add_argument("--pop-size", type=int, default=None, help="GA population (default 50, as gamultiobj)")
    acq.add_argument("--out", type=Path, default=None, help="output folder (default runs/acquire__SEED__TIME)")
    acq.add_argument("--quiet", action="store_true", help="no progress bar")

    learn = sub.add_parser("learn", help="transfer the coordination over the sheet: SOM + IDW (paper sec. 4)")
    learn.add_argument("--samples", type=int, default=100, help="number of start points (the first is the GA's)")
    learn.add_argument(
        "--method",
        choices=["paper", "angle+length"],
        default="paper",
        help="refine the angle only (paper) or the angle and the length",
    )
    learn.add_argument("--max-trials", type=int, default=10, help="refinement trials per line")
    learn.add_argument("--lengths", type=float, nargs="+", default=[15.0, 25.0], help="line lengths learned, mm")
    learn.add_argument(
        "--acquisition",
        default=None,
        help="acquisition.json for sample 1 (default: the shipped one; 'none' runs the GA)",
    )
    learn.add_argument("--seed", type=int, default=0)
    learn.add_argument("--resume", action="store_true", help="continue an interrupted run in --out")
    learn.add_argument("--out", type=Path, default=None, help="output folder (default runs/learn__SEED__TIME)")
    learn.add_argument("--quiet", action="store_true", help="no progress bar")

    cal = sub.add_parser("calibrate", help="image -> joint calibration: 2-6-2 MLP with trainbr (paper 5.3)")
    cal.add_argument("--samples", type=int, default=200, help="postures seen over the sheet")
    cal.add_argument("--seed", type=int, default=0)
    cal.add_argument("--out", type=Path, default=None, help="output folder (default runs/calibrate__SEED__TIME)")
    cal.add_argument("--quiet", action="store_true", help="no progress bar")

    per = sub.add_parser("perceive", help="straight lines from a camera image of the sheet (paper 5.1-5.2)")
    per.add_argument("image", nargs="?", type=Path, default=None, help="camera image of the sheet with 4 blue markers")
    per.add_argument("--pattern", type=Path, default=None, help="put this PNG on the sheet and render the camera")
    per.add_argument("--sheet-mm", type=float, nargs=2, default=[60.0, 60.0], metavar=("W", "H"))
    per.add_argument("--out", type=Path, default=None, help="output folder (default runs/perceive__0__TIME)")

    draw = sub.add_parser("draw", help="copy a figure: perceive its lines and draw each with one CPG stroke")
    draw.add_argument("pattern", nargs="?", type=Path, default=None, help="PNG covering the sheet (the figure)")
    draw.add_argument("--figure", default=None, help="a built-in figure instead of a PNG (A, X, Y, Z, ...)")
    draw.add_argument("--sheet-mm", type=float, nargs=2, default=[60.0, 60.0], metavar=("W", "H"))
    draw.add_argument("--fit", action="store_true", help="scale a sheet too large for the arm into its reach")
    draw.add_argument("--map", type=Path, default=None, help="map.json (default: the shipped map of --method)")
    draw.add_argument(
        "--method",
        choices=["paper", "angle+length"],
        default="angle+length",
        help="which shipped map: made by the paper's angle refinement or angle+length",
    )
    draw.add_argument("--calibration", type=Path, default=None, help="calibration.json (default: shipped)")
    draw.add_argument(
        "--controller",
        choices=["cpg", "ik"],
        default="cpg",
        help="one CPG action per line (the paper), or the IK point-to-point baseline",
    )
    draw.add_argument("--width", type=int, default=480, help="video width")
    draw.add_argument("--height", type=int, default=360, help="video height")
    draw.add_argument("--out", type=Path, default=Path("runs/draw"))

    bench = sub.add_parser("bench", help="speed and accuracy figures in one run; CPG vs IK drawing")
    bench.add_argument("--quick", action="store_true", help="a CI-sized run (under a minute)")
    bench.add_argument("--out", type=Path, default=Path("runs/bench"))

    figs = sub.add_parser("figures", help="the paper's Figures 2, 4, 5, 6 and 8 from our data")
    figs.add_argument("--acquisition", type=Path, default=None, help="acquisition.json (default: shipped)")
    figs.add_argument("--learning", type=Path, default=None, help="learning.json (default: the shipped map's)")
    figs.add_argument("--no-drawing", action="store_true", help="skip Figure 8 (it draws A, X, Y, Z)")
    figs.add_argument("--out", type=Path, default=Path("runs/figures"))

    demo = sub.add_parser("demo", help="the main job: draw the paper's letters A, X, Y, Z with the shipped map")
    demo.add_argument("--letters", nargs="+", default=["A", "X", "Y", "Z"], help="built-in figures to draw")
    demo.add_argument(
        "--directions",
        action="store_true",
        help="instead, draw the 8 paper directions from the sheet centre with the shipped GA alphas",
    )
    demo.add_argument("--acquisition", type=Path, default=None, help="acquisition.json (default: the shipped one)")
    demo.add_argument("--length", type=float, default=25.0, help="which learned length to draw, mm")
    demo.add_argument(
        "--start-mm",
        type=float,
        nargs=2,
        default=None,
        metavar=("X", "Y"),
        help="which start of the acquisition file (default: its first)",
    )
    demo.add_argument("--width", type=int, default=480)
    demo.add_argument("--height", type=int, default=360)
    demo.add_argument("--out", type=Path, default=Path("runs/demo"))
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        if args.command == "acquire":
            from scripts.acquire import run_acquire

            args.argv = list(argv if argv is not None else sys.argv[1:])
            return run_acquire(args)
        if args.command == "learn":
            from scripts.learn import run_learn

            args.argv = list(argv if argv is not None else sys.argv[1:])
            return run_learn(args)
        if args.command == "calibrate":
            from scripts.calibrate import run_calibrate

            args.argv = list(argv if argv is not None else sys.argv[1:])
            return run_calibrate(args)
        if args.command == "perceive":
            from scripts.perceive import run_perceive

            return run_perceive(args)
        if args.command == "draw":
            from scripts.draw import run_draw

            return run_draw(args)
        if args.command == "bench":
            from scripts.bench import run_bench

            return run_bench(args)
        if args.command == "figures":
            from scripts.figures import run_figures

            return run_figures(args)
        if args.command == "demo":
            from scripts.demo import run_demo

            return run_demo(args)
    except (ValueError, OSError) as e:  # bad input or a missing file: one line, no traceback
        print(f"cpgdraw {args.command}: error: {e}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"cpgdraw {args.command}: interrupted; finished work is saved", file=sys.stderr)
        return 130
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
