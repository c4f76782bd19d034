"""Peak memory of `cpgdraw draw` with its video, for 4, 40 and 200 lines: `python benchmarks/bench_memory.py`.

Each figure is an SVG of short lines in a grid over the middle of the 60 x 60 mm sheet (read straight into
lines: no perception), drawn by a fresh `cpgdraw draw` process with the default film (drawing.mp4 and
drawing.gif); its peak resident memory is the child's ru_maxrss. The film streams to disk, so the peak
should not grow with the number of lines (aim: <= 500 MB each).
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path


def grid_svg(n: int, path: Path) -> None:
    """n lines of 6 mm in a grid over x, y in [12, 48] mm (viewBox = the sheet, mm)."""
    cols = max(1, int(round(n**0.5)))
    rows = -(-n // cols)
    lines = []
    for k in range(n):
        r, c = divmod(k, cols)
        x = 12.0 + 30.0 * c / max(cols - 1, 1)
        y = 12.0 + 36.0 * r / max(rows - 1, 1)
        lines.append(f'<path d="M {x:.2f} {60 - y:.2f} L {x + 6:.2f} {60 - y:.2f}" stroke="black"/>')
    path.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60" width="60mm" height="60mm">'
                    + "".join(lines) + "</svg>")  # fmt: skip


def peak_of(command: list[str]) -> tuple[float, float, int]:
    """(peak MB, seconds, return code) of one process: run under a fresh parent, whose children's
    ru_maxrss is then that process's alone."""
    probe = ("import resource, subprocess, sys; rc = subprocess.run(sys.argv[1:], capture_output=True).returncode; "
             "print(resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss, rc)")  # fmt: skip
    t0 = time.perf_counter()
    kb, rc = subprocess.run([sys.executable, "-c", probe, *command], capture_output=True, text=True).stdout.split()
    return int(kb) / 1024.0, time.perf_counter() - t0, int(rc)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--lines", type=int, nargs="+", default=[4, 40, 200])
    args = p.parse_args(argv)
    print("| lines | peak memory | seconds | video |")
    print("|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for n in args.lines:
            svg = Path(tmp) / f"grid{n}.svg"
            grid_svg(n, svg)
            out = Path(tmp) / f"out{n}"
            draw = [sys.executable, "-m", "cpgdraw.scripts.cli", "draw", str(svg), "--quiet", "--out", str(out)]
            mb, seconds, rc = peak_of(draw)
            video = (out / "drawing.mp4").stat().st_size / 1e6 if (out / "drawing.mp4").exists() else 0.0
            print(f"| {n} | {mb:.0f} MB | {seconds:.0f} s | {video:.1f} MB mp4 (exit {rc}) |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
