"""Perception accuracy and speed (prints its figures; not a test).

    python scripts/bench_perception.py [--photos 24] [--seed 0]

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

from assets.errors import CpgdrawError
from drawing import camera_view
from perception import extract_lines
from perception.evaluate import match_lines
from perception.patterns import FIGURES, figure_lines, hard_photo, render_pattern, synthetic_photo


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--photos", type=int, default=24)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rendered = [(figure_lines(n), camera_view(render_pattern(figure_lines(n)))) for n in "AXYZ"]
    rng = np.random.default_rng(args.seed)
    names = sorted(FIGURES)
    photos = [
        (figure_lines(n), synthetic_photo(render_pattern(figure_lines(n)), (60, 60), rng)[0])
        for n in (names[i % len(names)] for i in range(args.photos))
    ]
    hard = [
        (figure_lines(n), hard_photo(render_pattern(figure_lines(n)), (60, 60), rng, size)[0])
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
