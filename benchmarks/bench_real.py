"""Real stroke art nobody here drew: outline icons from two icon sets, words in Hershey fonts, circles and dots.

    python benchmarks/bench_real.py [--icons 120] [--workers 2] [--out runs/bench_real] [--icons-from DIR]
                                 [--short-strokes joints|cpg] [--no-pictures]

Icons: Tabler Icons' outline set (MIT) and Lucide (ISC), fetched from the npm registry by `npm pack` into
DIR/npm (once; their versions and licences recorded), `--icons` of them in all, every k-th file of each set
in name order, each drawn on the 60 x 60 mm sheet (the 24-unit viewBox covers it). `--icons-from DIR` reads
the SVGs of a folder instead (tests/data/icons: a sample of both sets, with their licences). Words: three words
in each of the Hershey fonts scripts, cursive, futural and gothiceng, on the 140 x 40 mm sheet. Circles of
3, 8, 15 and 25 mm radius and a smiley's dots on the 60 x 60 mm sheet.

Every figure is drawn by `draw_figure` with the shipped defaults on the nominal simulated NAO, each stroke
decided from what its camera saw, and measured from the physics' ink of every stroke and probe against the
figure as given (the SVG file's own geometry sampled by svgelements; the font's own glyph strokes): coverage
within 1 mm, p95 and max distance (both ways). Also each figure's widest gap where one stroke continues
another (a join), and for dots how far each landed from where it is.

Writes DIR/real.json (every row), DIR/real.md (the tables) and DIR/worst.png (the ten worst figures: the
file's geometry grey, the ink black, the worst place circled), and prints the tables.
"""

from __future__ import annotations

import argparse
import json
import shutil
import subprocess
import tarfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from multiprocessing import get_context
from pathlib import Path

import numpy as np
from tqdm import tqdm

ICON_SETS = {"tabler": ("@tabler/icons", "package/icons/outline"), "lucide": ("lucide-static", "package/icons")}
FONT_WORDS = {"scripts": ("Robots", "drawing", "Hamker"), "cursive": ("Nassour", "lines", "pattern"),
              "futural": ("Atoofi", "gait, 42", "CPG?"), "gothiceng": ("Chemnitz", "arm", "ink")}  # fmt: skip
CIRCLE_RADII_MM = (3.0, 8.0, 15.0, 25.0)
TOL_MM = 1.0
ICON_AIM = {"coverage": 0.99, "p95_mm": 0.5, "max_mm": 1.0}  # the aims
WORD_AIM = {"coverage": 0.98, "p95_mm": 0.5, "max_mm": 1.2}
CIRCLE_AIM_P95_MM, DOT_AIM_MM = 0.35, 0.5


@dataclass(frozen=True)
class Task:
    kind: str  # "icon", "word", "circle", "dots"
    name: str  # the icon's set/file stem, the font, the radius
    source: str  # the SVG's path, the word, ""
    short_strokes: str = "joints"


# -- fetching the icon sets ---------------------------------------------------------------------------------


def fetch_icon_set(name: str, cache: Path) -> tuple[list[Path], dict]:
    """The SVG files of one icon set, `npm pack`ed into cache (once), and {package, version, license}."""
    package, folder = ICON_SETS[name]
    root = cache / name
    if not (root / folder).is_dir():
        if shutil.which("npm") is None:
            raise SystemExit("bench_real: npm is needed to fetch the icon sets (apt install npm), or --icons-from")
        cache.mkdir(parents=True, exist_ok=True)
        packed = subprocess.run(["npm", "pack", package, "--silent", "--pack-destination", str(cache)],
                                capture_output=True, text=True, check=True)  # fmt: skip
        tarball = cache / packed.stdout.strip().splitlines()[-1]
        root.mkdir(parents=True, exist_ok=True)
        with tarfile.open(tarball) as tar:
            tar.extractall(root, filter="data")
    meta = json.loads((root / "package" / "package.json").read_text())
    files = sorted((root / folder).glob("*.svg"))
    return files, {"package": package, "version": meta.get("version"), "license": meta.get("license")}


def icon_tasks(count: int, cache: Path, short_strokes: str) -> tuple[list[Task], dict]:
    """count icons, half from each set, every k-th file in name order."""
    tasks, sources = [], {}
    for k, name in enumerate(ICON_SETS):
        files, sources[name] = fetch_icon_set(name, cache)
        n = count // 2 + (count % 2 if k == 0 else 0)
        step = max(1, len(files) // max(n, 1))
        tasks += [Task("icon", f"{name}/{f.stem}", str(f), short_strokes) for f in files[::step][:n]]
    return tasks, sources


# -- one figure ---------------------------------------------------------------------------------------------


def figure_of(task: Task):
    """(the figure to draw, its reference, its sheet)."""
    from cpgdraw.drawing import Primitives
    from cpgdraw.perception import Arc
    from cpgdraw.perception.hershey import hershey_primitives, hershey_reference, hershey_strokes
    from cpgdraw.perception.primitives import Dot
    from cpgdraw.perception.reference import Reference
    from cpgdraw.perception.svg import read_svg, svg_reference

    if task.kind == "icon":
        sheet = (60.0, 60.0)
        return Primitives(read_svg(task.source, sheet), reference=svg_reference(task.source, sheet)), sheet
    if task.kind == "word":
        sheet = (140.0, 40.0)
        strokes = hershey_strokes(task.source, task.name, sheet)
        return Primitives(hershey_primitives(strokes), reference=hershey_reference(strokes)), sheet
    sheet = (60.0, 60.0)
    if task.kind == "circle":
        r = float(task.name)
        t = np.linspace(0.0, 2 * np.pi, 2000)
        ref = Reference.from_polylines([np.c_[30 + r * np.cos(t), 30 + r * np.sin(t)]], "figure")
        return Primitives([Arc((30.0, 30.0), r, -90.0, 360.0)], reference=ref), sheet
    dots = [(22.0, 38.0), (38.0, 38.0), (30.0, 30.0), (24.0, 22.0), (36.0, 22.0)]
    return Primitives([Dot(d) for d in dots], reference=Reference.from_polylines([[d] for d in dots], "figure")), sheet


def run_task(task: Task) -> dict:
    """Draw one figure and measure it; a figure that cannot be read or drawn is a row with its reason."""
    import os

    os.environ.setdefault("MUJOCO_GL", "egl")
    from cpgdraw.drawing import DrawConfig, draw_figure

    t0 = time.perf_counter()
    row = {"kind": task.kind, "name": task.name, "source": task.source, "short_strokes": task.short_strokes}
    try:
        figure, sheet = figure_of(task)
        d = draw_figure(figure, sheet, config=DrawConfig(short_strokes=task.short_strokes))
    except ValueError as e:
        return {**row, "error": " ".join(str(e).split()), "seconds": time.perf_counter() - t0}
    laid = [np.reshape(s["truth"]["trace_mm"], (-1, 2)) for s in d.strokes + d.probes]
    m = d.reference.measure(laid, True, tol_mm=TOL_MM)
    worst = _worst_place(laid, d.reference)
    d.robot.close()
    return {**row, "coverage": m["coverage"], "precision": m["precision"], "p95_mm": m["p95_mm"],
            "max_mm": m["max_mm"], "strokes": len(d.strokes), "probes": len(d.probes),
            "join_gap_mm": _widest_join(d.strokes), "dot_error_mm": _dot_errors(d),
            "not_drawn": [w for w in d.warnings if "not drawn" in w], "worst_mm": worst,
            "ink": [t.tolist() for t in laid], "seconds": time.perf_counter() - t0}  # fmt: skip


def _ends(stroke: dict) -> tuple[np.ndarray, np.ndarray]:
    if stroke.get("kind") == "arc":
        return np.asarray(stroke["target_arc"]["start_mm"]), np.asarray(stroke["target_arc"]["end_mm"])
    return np.asarray(stroke["target_start_mm"]), np.asarray(stroke["target_end_mm"])


def _widest_join(strokes: list[dict]) -> float:
    """The widest gap between one stroke's ink end and the next one's start, where the next continues it."""
    gaps = []
    for before, after in zip(strokes[:-1], strokes[1:]):
        if np.linalg.norm(_ends(before)[1] - _ends(after)[0]) < 0.05 and before["truth"]["trace_mm"]:
            gaps.append(float(np.linalg.norm(np.subtract(before["truth"]["trace_mm"][-1],
                                                          after["truth"]["trace_mm"][0]))))  # fmt: skip
    return max(gaps) if gaps else 0.0


def _dot_errors(d) -> list[float]:  # a dot's own, or a line shorter than a dot drawn as one
    """How far each dot's ink (its middle) landed from the dot."""
    out = []
    for s in d.strokes:
        if s.get("kind") == "dot" and s["truth"]["trace_mm"]:
            where = np.mean(s["truth"]["trace_mm"], axis=0)
            out.append(float(np.linalg.norm(where - s["target_start_mm"])))
    return out


def _worst_place(laid: list, reference) -> list[float]:
    """Where the figure or the ink is farthest from the other (x, y mm)."""
    from scipy.spatial import cKDTree

    from cpgdraw.perception.evaluate import _segment_distances, resample_trace

    ink = np.concatenate([resample_trace(t, 0.25) for t in laid if len(t)])
    to_ink, _ = cKDTree(ink).query(reference.points)
    to_fig = _segment_distances(ink, reference.segments)
    return (reference.points[np.argmax(to_ink)] if to_ink.max() >= to_fig.max() else ink[np.argmax(to_fig)]).tolist()


# -- the report ---------------------------------------------------------------------------------------------


def meets(row: dict, aim: dict) -> bool:
    return "error" not in row and row["coverage"] >= aim["coverage"] and row["p95_mm"] <= aim["p95_mm"] and \
        row["max_mm"] <= aim["max_mm"]  # fmt: skip


def _stats(values) -> str:
    v = np.asarray(values, float)
    return f"{v.mean():.3f} / {np.percentile(v, 95):.3f} / {v.max():.3f}" if len(v) else "-"


def tables(rows: list[dict]) -> str:
    """The report in markdown: one line per group (icons of each set, words of each font, circles, dots)."""
    out = ["| group | figures | meet the aim | coverage mean / min | p95 mm mean / p95 / max | max mm mean / p95 / max "
           "| widest join mm | strokes (probes) | s each |", "|---|---|---|---|---|---|---|---|---|"]  # fmt: skip
    groups = {}
    for r in rows:
        key = f"{r['kind']} {r['name'].split('/')[0]}" if r["kind"] in ("icon", "word") else r["kind"]
        groups.setdefault(key, []).append(r)
    for key, group in groups.items():
        ok = [r for r in group if "error" not in r]
        aim = ICON_AIM if key.startswith("icon") else WORD_AIM
        met = sum(meets(r, aim) for r in group) if key.split()[0] in ("icon", "word") else "-"
        if not ok:
            out.append(f"| {key} | {len(group)} | 0 | - | - | - | - | - | - |")
            continue
        cov = np.array([r["coverage"] for r in ok])
        out.append(
            f"| {key} | {len(group)} | {met} | {cov.mean():.3f} / {cov.min():.3f} "
            f"| {_stats([r['p95_mm'] for r in ok])} | {_stats([r['max_mm'] for r in ok])} "
            f"| {max(r['join_gap_mm'] for r in ok):.2f} "
            f"| {np.mean([r['strokes'] for r in ok]):.0f} ({np.mean([r['probes'] for r in ok]):.0f}) "
            f"| {np.mean([r['seconds'] for r in ok]):.1f} |"
        )
    circles = [r for r in rows if r["kind"] == "circle" and "error" not in r]
    if circles:
        out += [
            "",
            "| circle radius mm | coverage | p95 mm | max mm | pieces | widest join mm |",
            "|---|---|---|---|---|---|",
        ]
        out += [f"| {r['name']} | {r['coverage']:.3f} | {r['p95_mm']:.3f} | {r['max_mm']:.3f} | {r['strokes']} | "
                f"{r['join_gap_mm']:.2f} |" for r in circles]  # fmt: skip
    dots = [e for r in rows if r["kind"] in ("dots", "icon", "word") and "error" not in r for e in r["dot_error_mm"]]
    if dots:
        out += ["", f"Dots: {len(dots)} drawn, landed {np.mean(dots):.2f} mm from where they are on average, "
                    f"{max(dots):.2f} mm at most (aim {DOT_AIM_MM} mm)."]  # fmt: skip
    return "\n".join(out)


def missed(rows: list[dict]) -> list[str]:
    """Each figure that misses its aim, named with its numbers (or why it was not drawn)."""
    out = []
    for r in rows:
        if r["kind"] not in ("icon", "word"):
            continue
        if "error" in r:
            out.append(f"{r['kind']} {r['name']}: not drawn: {r['error']}")
        elif not meets(r, ICON_AIM if r["kind"] == "icon" else WORD_AIM):
            out.append(f"{r['kind']} {r['name']}: coverage {r['coverage']:.3f}, p95 {r['p95_mm']:.2f} mm, max "
                       f"{r['max_mm']:.2f} mm near {np.round(r['worst_mm'], 1).tolist()}")  # fmt: skip
    return out


def picture_worst(rows: list[dict], path: Path, n: int = 10) -> None:
    """The n figures with the largest max distance: the file's geometry grey, the ink black, the worst circled."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    drawn = sorted((r for r in rows if "error" not in r and r["kind"] in ("icon", "word")),
                   key=lambda r: -r["max_mm"])[:n]  # fmt: skip
    if not drawn:
        return
    fig, axes = plt.subplots(2, (len(drawn) + 1) // 2, figsize=(3.2 * ((len(drawn) + 1) // 2), 6.8), squeeze=False)
    for ax in axes.ravel():
        ax.axis("off")
    for ax, r in zip(axes.ravel(), drawn):
        figure, _ = figure_of(Task(r["kind"], r["name"], r["source"]))
        for part in figure.reference.parts:
            ax.plot(part[:, 0], part[:, 1], color="0.7", lw=3, solid_capstyle="round")
        for t in r["ink"]:
            t = np.reshape(t, (-1, 2))
            ax.plot(t[:, 0], t[:, 1], color="k", lw=0.8) if len(t) > 1 else ax.plot(*t[0], "k.", ms=3)
        ax.add_patch(plt.Circle(r["worst_mm"], 1.5, color="r", fill=False, lw=1.2))
        ax.set_aspect("equal")
        title = r["name"] if r["kind"] == "icon" else f"{r['name']}: {r['source']}"
        ax.set_title(f"{title}\np95 {r['p95_mm']:.2f}, max {r['max_mm']:.2f} mm", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--icons", type=int, default=120, help="icons in all, half from each set")
    p.add_argument("--icons-from", type=Path, default=None, help="draw the SVGs of this folder instead of npm's")
    p.add_argument("--fonts", nargs="*", default=list(FONT_WORDS), choices=list(FONT_WORDS))
    p.add_argument(
        "--short-strokes", choices=["joints", "cpg"], default="joints", help="how strokes under 3 mm are drawn"
    )
    p.add_argument("--workers", type=int, default=2, help="processes (1: in this one)")
    p.add_argument("--out", type=Path, default=Path("runs/bench_real"))
    p.add_argument("--no-pictures", action="store_true")
    p.add_argument("--no-circles", action="store_true", help="no circles and dots")
    args = p.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)
    if args.icons_from is not None:
        files = sorted(Path(args.icons_from).rglob("*.svg"))[: args.icons]
        tasks = [Task("icon", f"{f.parent.name}/{f.stem}", str(f), args.short_strokes) for f in files]
        sources = {"folder": str(args.icons_from)}
    else:
        tasks, sources = icon_tasks(args.icons, args.out / "npm", args.short_strokes)
    tasks += [Task("word", font, word, args.short_strokes) for font in args.fonts for word in FONT_WORDS[font]]
    if not args.no_circles:
        tasks += [Task("circle", f"{r:g}", "", args.short_strokes) for r in CIRCLE_RADII_MM]
        tasks.append(Task("dots", "dots", ""))
    t0 = time.perf_counter()
    if args.workers == 1:  # in this process: no pool to start, and a loaded-by-path module needs none
        rows = list(tqdm(map(run_task, tasks), total=len(tasks), desc="figures", unit="figure"))
    else:
        with ProcessPoolExecutor(args.workers, mp_context=get_context("spawn")) as pool:
            rows = list(tqdm(pool.map(run_task, tasks), total=len(tasks), desc="figures", unit="figure"))
    report = tables(rows)
    names = missed(rows)
    icons = [r for r in rows if r["kind"] == "icon"]
    share = sum(meets(r, ICON_AIM) for r in icons) / max(1, len(icons))
    summary = (f"{len(icons)} icons: {100 * share:.1f}% meet coverage >= {ICON_AIM['coverage']}, p95 <= "
               f"{ICON_AIM['p95_mm']} mm, max <= {ICON_AIM['max_mm']} mm (within {TOL_MM:g} mm); "
               f"{time.perf_counter() - t0:.0f} s on {args.workers} workers")  # fmt: skip
    text = "\n".join([summary, "", report, "", "Figures that miss their aim:", *(f"- {n}" for n in names)])
    print(text)
    (args.out / "real.md").write_text(text + "\n")
    slim = [{k: v for k, v in r.items() if k != "ink"} for r in rows]
    (args.out / "real.json").write_text(json.dumps({"sources": sources, "rows": slim}, indent=1))
    if not args.no_pictures:
        picture_worst(rows, args.out / "worst.png")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
