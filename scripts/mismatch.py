"""`cpgdraw mismatch`: four drawers on N sampled NAO variants (drawing.mismatch); mismatch.json, table, plots.

Resumable: robots already in DIR/mismatch.json are kept and skipped; each finished robot is written at once.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

import assets
from assets.errors import CpgdrawError
from drawing.mismatch import CONTROLLERS, MismatchConfig, mismatch_robot
from perception.patterns import figure_lines
from scripts.runs import command_line, output_folder

FORMAT = "cpgdraw.mismatch"


def run_mismatch(args: argparse.Namespace) -> int:
    with output_folder(args, "mismatch", args.seed, resumable=True, fresh=False) as (out, work):
        return mismatch_into(args, out, work)


def mismatch_into(args: argparse.Namespace, out: Path, work: Path) -> int:
    for letter in args.letters:
        figure_lines(letter)  # an unknown figure fails before any work
    config = MismatchConfig(
        samples=args.samples, calibration_postures=args.postures, lengths_mm=tuple(sorted(args.lengths)),
        letters=args.letters,
    )  # fmt: skip
    path = work / "mismatch.json"
    settings = json.loads(json.dumps(dataclasses.asdict(config)))  # as it reads back from the file
    doc = {"format": FORMAT, "version": 1, "command": command_line(args), "config": settings}
    if path.exists():
        old = assets.load_format(path, FORMAT, (1,), "cpgdraw mismatch")
        if old.get("config") != doc["config"]:
            raise CpgdrawError(f"{path} was made with other settings {old.get('config')}; use another --out")
        doc["robots"] = old.get("robots", [])
    else:
        doc["robots"] = []
    seeds = [args.seed + i for i in range(args.robots)]
    done = {r["seed"] for r in doc["robots"]}
    for seed in tqdm([s for s in seeds if s not in done], desc="mismatch robots", unit="robot", disable=args.quiet):
        doc["robots"].append(mismatch_robot(seed, config))
        doc["robots"].sort(key=lambda r: r["seed"])
        assets.write_json(path, doc)  # an interrupted study resumes after the last finished robot
    robots = [r for r in doc["robots"] if r["seed"] in seeds]
    assets.write_json(path, doc)
    print_table(robots)
    plot_drawings(robots, work / "mismatch_drawings.png")
    plot_summary(robots, work / "mismatch_chamfer.png")
    print(f"wrote {out / 'mismatch.json'}, {out / 'mismatch_drawings.png'} and {out / 'mismatch_chamfer.png'}")
    return 0


def print_table(robots: list[dict]) -> None:
    head = f"{'robot':>5} {'fk shift':>9} {'strokes':>8}  " + "  ".join(f"{c:>22}" for c in CONTROLLERS)
    print(head + "\n" + " " * 26 + "  ".join(f"{'chamfer / cover / jerk':>22}" for _ in CONTROLLERS))
    for r in robots:
        cells = []
        for c in CONTROLLERS:
            m = r["results"][c]
            cells.append(f"{m['chamfer_mm']:6.2f} mm {100 * m['coverage']:5.1f}% {m['jerk_m2_s6']:6.0f}")
        total = r["learning_strokes"]["total"]
        print(f"{r['seed']:>5} {r['fk_shift_mm']:7.2f}mm {total:>8}  " + "  ".join(f"{x:>22}" for x in cells))


def plot_drawings(robots: list[dict], path: Path) -> None:
    """Per robot (rows) and controller (columns): the ink of all letters over their true lines."""
    fig, axes = plt.subplots(len(robots), len(CONTROLLERS), figsize=(3.2 * len(CONTROLLERS), 3.0 * len(robots)))
    axes = np.atleast_2d(axes)
    for row, r in zip(axes, robots):
        for ax, c in zip(row, CONTROLLERS):
            res = r["results"][c]
            for k, (letter, lr) in enumerate(res["letters"].items()):
                dx = 0.0  # the letters overlap on the sheet: draw each in its own colour
                for a, b in figure_lines(letter):
                    ax.plot([a[0] + dx, b[0] + dx], [a[1], b[1]], color="0.8", lw=3)
                ink = np.array(lr["ink_mm"]).reshape(-1, 2)
                ax.plot(ink[:, 0] + dx, ink[:, 1], ".", ms=0.6, color=f"C{k}")
            ax.set(xlim=(8, 52), ylim=(8, 52), aspect="equal", xticks=[], yticks=[])
            ax.set_title(f"robot {r['seed']}: {c}\nchamfer {res['chamfer_mm']:.2f} mm", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_summary(robots: list[dict], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.4))
    x = np.arange(len(robots))
    for k, c in enumerate(CONTROLLERS):
        ax.bar(x + (k - 1.5) * 0.2, [r["results"][c]["chamfer_mm"] for r in robots], 0.2, label=c)
    ax.set(xticks=x, xticklabels=[f"robot {r['seed']}" for r in robots], ylabel="chamfer (mm)", yscale="log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
