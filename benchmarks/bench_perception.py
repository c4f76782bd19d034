"""Perception accuracy and speed (prints its figures; not a test).

    python benchmarks/bench_perception.py [--photos 24] [--seed 0] [--low-res 48]

The robot's camera (SimRobot at the board, 640x480) on every built-in line figure on the 60 x 60 and the
140 x 40 mm sheets: endpoint error mean, p95 and max, angle error. Low-resolution photos (--low-res N per
set, 320x240 hard photos, the sheet 55-75% or 40-55% of the frame, lines 1.2 or 0.8 mm): how many are
perceived with coverage and precision >= 0.95 within 1.5 mm of the true figure, for the line figures, the
curved ones (arcs) and random chains of 4 lines.

Rendered nao_bottom views (640x480) of the paper's letters A, X, Y, Z, synthetic photos of every
built-in figure (random perspective, noise, blur, uneven light), and hard photos (rotation up to 25 deg,
strong perspective, strongly uneven light, JPEG quality 40; half at 640x480, half at 320x240):
images where the 4 markers were not found, true lines found, spurious lines,
endpoint error (mm) and angle error (deg) over matched lines, and ms per 640x480 image.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception import extract_lines
from cpgdraw.perception.evaluate import match_lines
from cpgdraw.perception.patterns import FIGURES, figure_lines, hard_photo, render_pattern, synthetic_photo
from cpgdraw.robots import camera_view


def run(cases) -> dict:
    found = total = spurious = marker_failures = 0
    endpoint, angle, times = [], [], []
    for true, image in cases:
        t0 = time.perf_counter()
        try:
            lines = extract_lines(image)
        except CpgdrawError:  # markers not found: every line of the image is missed
            marker_failures += 1
            lines = []
        times.append(time.perf_counter() - t0)
        m = match_lines(true, lines)
        total += len(true)
        found += len(true) - m["missed"]
        spurious += m["spurious"]
        endpoint += m["endpoint_mm"].tolist()
        angle += m["angle_deg"].tolist()
    e, a = np.array(endpoint), np.array(angle)
    return {
        "images": len(times),
        "marker_failures": marker_failures,
        "found": f"{found}/{total}",
        "spurious": spurious,
        "endpoint_mean": e.mean(),
        "endpoint_max": e.max(),
        "angle_mean": a.mean(),
        "angle_max": a.max(),
        "ms": 1000 * np.median(times),
    }


def robot_camera(sheet_mm) -> dict:
    """Every built-in line figure seen by the simulated robot's camera, matched to its true lines."""
    from cpgdraw.perception import perceive
    from cpgdraw.robots import SimRobot
    from cpgdraw.robots.protocol import look

    robot = SimRobot(sheet_mm)
    endpoint, angle, wrong = [], [], 0
    for name in FIGURES:
        true = figure_lines(name, sheet_mm)
        robot.place_figure(render_pattern(true, sheet_mm))
        m = match_lines(true, perceive(look(robot), sheet_mm).lines)
        wrong += m["missed"] + m["spurious"]
        endpoint += m["endpoint_mm"].tolist()
        angle += m["angle_deg"].tolist()
    robot.close()
    e, a = np.array(endpoint), np.array(angle)
    return {"missed_or_spurious": wrong, "endpoint_mean": e.mean(), "endpoint_p95": np.percentile(e, 95),
            "endpoint_max": e.max(), "angle_mean": a.mean(), "angle_max": a.max()}  # fmt: skip


def low_res(n: int, share, width_mm: float, seed: int) -> dict[str, tuple[int, int]]:
    """{kind: (photos perceived with coverage and precision >= 0.95 within 1.5 mm, photos)} at 320x240, for n
    photos of each kind: the line figures, the curved ones (arcs), and random chains of 4 lines."""
    from cpgdraw.perception import perceive, primitive_segments
    from cpgdraw.perception.evaluate import drawing_metrics, sample_lines
    from cpgdraw.perception.patterns import CURVED_FIGURES, curve_figure, random_figure, render_primitives

    rng, out = np.random.default_rng(seed), {}
    makers = {
        "lines": lambda i: (lambda t: (t, render_pattern(t, width_mm=width_mm)))(figure_lines(sorted(FIGURES)[i % 12])),
        "curves": lambda i: (lambda p: (primitive_segments(p), render_primitives(p, width_mm=width_mm)))(
            curve_figure(list(CURVED_FIGURES)[i % len(CURVED_FIGURES)])),
        "random": lambda i: (lambda t: (t, render_pattern(t, width_mm=width_mm)))(random_figure(rng)),
    }  # fmt: skip
    for kind, make in makers.items():
        good = 0
        for i in range(n):
            true, pattern = make(i)
            photo, _ = hard_photo(pattern, DEFAULT_SHEET_MM, rng, (320, 240), share=share)
            try:
                seg = primitive_segments(perceive(photo, DEFAULT_SHEET_MM).primitives)
            except CpgdrawError:
                continue
            m = drawing_metrics(sample_lines(seg, 0.25), true, tol_mm=1.5) if len(seg) else {"coverage": 0.0}
            good += m["coverage"] >= 0.95 and m["precision"] >= 0.95
        out[kind] = (good, n)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=24)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--low-res", type=int, default=48, help="photos per kind in each low-resolution set")
    parser.add_argument("--only-low-res", action="store_true", help="the low-resolution photos alone")
    args = parser.parse_args()
    for sheet in () if args.only_low_res else (DEFAULT_SHEET_MM, (140.0, 40.0)):
        r = robot_camera(sheet)
        print(f"robot camera, {sheet[0]:g} x {sheet[1]:g} mm, {len(FIGURES)} figures: missed or spurious "
              f"{r['missed_or_spurious']}; endpoint error mean {r['endpoint_mean']:.2f} p95 "
              f"{r['endpoint_p95']:.2f} max {r['endpoint_max']:.2f} mm; angle error mean {r['angle_mean']:.2f} "
              f"max {r['angle_max']:.2f} deg")  # fmt: skip
    for share in ((0.55, 0.75), (0.4, 0.55)):
        for width in (1.2, 0.8):
            counts = low_res(args.low_res, share, width, args.seed)
            print(
                f"320x240 hard photos, sheet {share[0]:.0%}-{share[1]:.0%} of the frame, {width} mm lines, "
                "with coverage and precision >= 0.95 within 1.5 mm: "
                + ", ".join(f"{kind} {good}/{n}" for kind, (good, n) in counts.items())
            )
    if args.only_low_res:
        return
    rendered = [(figure_lines(n), camera_view(render_pattern(figure_lines(n)))) for n in "AXYZ"]
    rng = np.random.default_rng(args.seed)
    names = sorted(FIGURES)
    photos = [
        (figure_lines(n), synthetic_photo(render_pattern(figure_lines(n)), DEFAULT_SHEET_MM, rng)[0])
        for n in (names[i % len(names)] for i in range(args.photos))
    ]
    hard = [
        (figure_lines(n), hard_photo(render_pattern(figure_lines(n)), DEFAULT_SHEET_MM, rng, size)[0])
        for i, n in enumerate(names[i % len(names)] for i in range(args.photos))
        for size in [((640, 480), (320, 240))[i % 2]]
    ]
    suites = (
        ("rendered A X Y Z", rendered),
        (f"{args.photos} synthetic photos", photos),
        (f"{args.photos} hard photos (25 deg, JPEG 40, 640x480 / 320x240)", hard),
    )
    for label, cases in suites:
        r = run(cases)
        print(
            f"{label}: marker failures {r['marker_failures']}/{r['images']}; "
            f"lines found {r['found']}, spurious {r['spurious']}; endpoint error mean "
            f"{r['endpoint_mean']:.2f} max {r['endpoint_max']:.2f} mm; angle error mean {r['angle_mean']:.2f} "
            f"max {r['angle_max']:.2f} deg; {r['ms']:.0f} ms per image (median)"
        )


if __name__ == "__main__":
    main()
