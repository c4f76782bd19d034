"""Perception accuracy and speed (prints its figures; not a test).

    python scripts/bench_perception.py [--photos 24] [--seed 0]

Rendered nao_bottom views (640x480) of the paper's letters A, X, Y, Z, and synthetic photos of every
built-in figure (random perspective, noise, blur, uneven light): true lines found, spurious lines,
endpoint error (mm) and angle error (deg) over matched lines, and ms per 640x480 image.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from drawing import camera_view
from perception import extract_lines
from perception.evaluate import match_lines
from perception.patterns import FIGURES, figure_lines, render_pattern, synthetic_photo


def run(cases) -> dict:
    found = total = spurious = 0
    endpoint, angle, times = [], [], []
    for true, image in cases:
        t0 = time.perf_counter()
        lines = extract_lines(image)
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
    for label, cases in (("rendered A X Y Z", rendered), (f"{args.photos} synthetic photos", photos)):
        r = run(cases)
        print(
            f"{label}: lines found {r['found']}, spurious {r['spurious']}; endpoint error mean "
            f"{r['endpoint_mean']:.2f} max {r['endpoint_max']:.2f} mm; angle error mean {r['angle_mean']:.2f} "
            f"max {r['angle_max']:.2f} deg; {r['ms']:.0f} ms per image (median)"
        )


if __name__ == "__main__":
    main()
