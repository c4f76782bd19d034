"""`cpgdraw mismatch`: ten drawers on N sampled NAO variants (studies.mismatch); mismatch.json, table, plots.

Each variant is a Dask task (a LocalCluster of --workers processes, or --scheduler ADDRESS), as in `cpgdraw
study`. mismatch.json holds every robot, `summary[drawer][metric]` and `paired["A - B"][metric]`, each the mean
over the variants with its bootstrap 95% interval (studies.intervals.summarise). Resumable: robots already in
DIR/mismatch.json are kept and skipped; each finished robot is written at once.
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

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.robot_learning.dynamics import DynamicsConfig
from cpgdraw.scripts.runs import command_line, output_folder
from cpgdraw.studies.intervals import paired_on, slope_interval, summarise
from cpgdraw.studies.mismatch import CONTROLLERS, MismatchConfig, figure_of, mismatch_robot
from cpgdraw.studies.study import open_client, run_tasks

FORMAT = "cpgdraw.mismatch"


def run_mismatch(args: argparse.Namespace) -> int:
    with output_folder(args, "mismatch", args.seed, resumable=True, fresh=False) as (out, work):
        return mismatch_into(args, out, work)


def mismatch_into(args: argparse.Namespace, out: Path, work: Path) -> int:
    for name in args.figures:
        figure_of(name)  # an unknown figure fails before any work
    if args.fine_tune_wipes < 0:
        raise CpgdrawError(f"--fine-tune-wipes must be >= 0, got {args.fine_tune_wipes}")
    config = MismatchConfig(
        calibration_postures=args.postures, fine_tune_strokes=args.fine_tune_strokes,
        fine_tune_wipes=args.fine_tune_wipes, scratch_strokes=args.scratch_strokes,
        scratch_lengths_mm=tuple(sorted(args.scratch_lengths)), figures=args.figures,
        drawers=tuple(args.drawers), dynamics=DynamicsConfig(rounds=args.dynamics_rounds),
    )  # fmt: skip
    path = work / "mismatch.json"
    settings = json.loads(json.dumps(dataclasses.asdict(config)))  # as it reads back from the file
    settings["via_naoqi"] = bool(args.via_naoqi)
    doc = {"format": FORMAT, "version": 2, "command": command_line(args), "config": settings}
    if path.exists():
        old = assets.load_format(path, FORMAT, (2,), "cpgdraw mismatch")
        if old.get("config") != doc["config"]:
            raise CpgdrawError(f"{path} was made with other settings {old.get('config')}; use another --out")
        doc["robots"] = old.get("robots", [])
    else:
        doc["robots"] = []
    seeds = [args.seed + i for i in range(args.robots)]
    done = {r["seed"] for r in doc["robots"]}
    todo = {f"mismatch-robot-{s}": (s, config, args.via_naoqi) for s in seeds if s not in done}
    failures = []

    def finished(key, robot, error) -> None:
        if error is not None:
            failures.append({"key": key, "error": error})
            print(f"cpgdraw mismatch: {key} failed: {error}")
            return
        doc["robots"].append(robot)
        doc["robots"].sort(key=lambda r: r["seed"])
        _summarised(doc, seeds)
        assets.write_json(path, doc)  # an interrupted study resumes after the last finished robot

    with tqdm(total=len(todo), desc="mismatch robots", unit="robot", disable=args.quiet) as bar:
        if todo and args.workers == 1 and not args.scheduler:  # one worker: in this process, no cluster to start
            for key, task in todo.items():
                finished(key, mismatch_robot(*task), None)
                bar.update(1)
        elif todo:
            client, cluster = open_client(args.scheduler, args.workers, args.wait_workers)
            try:
                run_tasks(client, mismatch_robot, todo, finished, bar.update, retries=0)
            finally:
                client.close()
                if cluster is not None:
                    cluster.close()
    robots = _summarised(doc, seeds)
    assets.write_json(path, doc)
    print_table(robots)
    print_summary(doc["summary"], doc["paired"])
    if args.markdown:
        print_markdown(robots, doc["summary"], doc["paired"])
    plot_drawings(robots, work / "mismatch_drawings.png")
    plot_summary(robots, work / "mismatch_chamfer.png")
    print(f"wrote {out / 'mismatch.json'}, {out / 'mismatch_drawings.png'} and {out / 'mismatch_chamfer.png'}")
    return 1 if failures else 0


def _summarised(doc: dict, seeds: list[int]) -> list[dict]:
    """This run's robots; doc gains their summary and paired differences with 95% intervals."""
    robots = [r for r in doc["robots"] if r["seed"] in seeds]
    doc["summary"], doc["paired"] = summarise(robots)
    return robots


def drawn(robots: list[dict]) -> list[str]:
    """The drawers every robot of the run was drawn with, in CONTROLLERS' order."""
    return [c for c in CONTROLLERS if robots and all(c in r["results"] for r in robots)]


def print_summary(summary: dict, paired: dict) -> None:
    """Per drawer, then per comparison: chamfer, p95 and max, mean [95% interval] over the variants; a
    difference whose interval excludes 0 is starred."""

    def cell(v: dict, star: bool = False) -> str:
        lo, hi = v["ci95"]
        mark = "*" if star and np.isfinite(lo) and (lo > 0 or hi < 0) else " "
        return f"{v['mean']:+.3f} [{lo:+.3f}, {hi:+.3f}]{mark}" if star else f"{v['mean']:.3f} [{lo:.3f}, {hi:.3f}]"

    metrics = ("chamfer_mm", "p95_mm", "max_mm")
    print(f"\n{'drawer (mean [95% CI] over variants)':>40} " + " ".join(f"{m:>24}" for m in metrics))
    for c, row in summary.items():
        print(f"{c:>40} " + " ".join(f"{cell(row[m]):>24}" for m in metrics))
    print(f"\n{'paired difference (* : CI excludes 0)':>40} " + " ".join(f"{m:>24}" for m in metrics))
    for name, row in paired.items():
        print(f"{name:>40} " + " ".join(f"{cell(row[m], True):>25}" for m in metrics))


def print_markdown(robots: list[dict], summary: dict, paired: dict) -> None:
    """The tables of docs/robot-learning.md: per drawer (mean [95% CI] of chamfer, p95, max; strokes, wipes and
    robot-minutes, mean over the variants), per comparison (bold where the CI excludes 0), per variant."""
    metrics = ("chamfer_mm", "p95_mm", "max_mm")

    def ci(v: dict, signed: bool = False) -> str:
        lo, hi = v["ci95"]
        f = "{:+.3f}" if signed else "{:.3f}"
        text = f"{f.format(v['mean'])} [{f.format(lo)}, {f.format(hi)}]"
        return f"**{text}**" if signed and np.isfinite(lo) and (lo > 0 or hi < 0) else text

    print("\n| drawer | chamfer mm | p95 mm | max mm | strokes | wipes | robot-minutes |")
    print("|---|---|---|---|---|---|---|")
    for c, row in summary.items():
        cost = [np.mean([r["results"][c]["cost"][k] for r in robots]) for k in ("strokes", "wipes", "robot_minutes")]
        print(f"| {c} | " + " | ".join(ci(row[m]) for m in metrics)
              + f" | {cost[0]:,.0f} | {cost[1]:.0f} | {cost[2]:.1f} |")  # fmt: skip
    print("\n| A - B | chamfer mm | p95 mm | max mm |\n|---|---|---|---|")
    for name, row in paired.items():
        print(f"| {name} | " + " | ".join(ci(row[m], signed=True) for m in metrics) + " |")
    drawers = drawn(robots)
    print("\n| robot (nominal-FK shift) | " + " | ".join(drawers) + " |\n|---|" + "---|" * len(drawers))
    for r in robots:
        cells = [f"{r['results'][c]['chamfer_mm']:.2f} / {r['results'][c]['p95_mm']:.2f} / "
                 f"{r['results'][c]['max_mm']:.2f}" for c in drawers]  # fmt: skip
        print(f"| {r['seed']} ({r['fk_shift_mm']:.1f} mm) | " + " | ".join(cells) + " |")
    print_beyond_accuracy(robots, summary, paired, ci)
    print_learned(robots, ci)


def print_beyond_accuracy(robots: list[dict], summary: dict, paired: dict, ci) -> None:
    """Where the CPG drawers and identified IK differ beyond accuracy: jerk and commands sent (mean [95% CI]),
    and how their chamfer gap moves with the variant's friction and latency (slope [95% CI])."""
    print("\n| drawer | jerk mm^2/s^6 | commands per figure |\n|---|---|---|")
    for c, row in summary.items():
        if "jerk" in row:
            print(f"| {c} | {ci(row['jerk'])} | {ci(row['commands'])} |")
    print("\n| A - B | jerk | commands |\n|---|---|---|")
    for name, row in paired.items():
        if "jerk" in row:
            print(f"| {name} | {ci(row['jerk'], signed=True)} | {ci(row['commands'], signed=True)} |")
    drawers = drawn(robots)
    if len(robots) < 3 or "ik_identified" not in drawers:
        return
    print("\n| chamfer A - B per unit of | slope [95% CI] | variants' range |\n|---|---|---|")
    for a in ("draw_learned", "draw_default"):
        for factor, unit in (("friction_nm", "N m of friction (both joints)"), ("latency_s", "s of latency")):
            if a in drawers:
                v = slope_interval(robots, a, "ik_identified", factor)
                print(f"| {a} - ik_identified, {unit} | {ci({'mean': v['slope'], 'ci95': v['ci95']}, signed=True)} "
                      f"| {v['range'][0]:.3f} - {v['range'][1]:.3f} |")  # fmt: skip


KINDS = {"lines": "AXYZ", "curves": "OS"}  # the built-in figures made of straight lines, and of arcs


def print_learned(robots: list[dict], ci) -> None:
    """draw_learned: what its learning did on each variant (strokes, the gate's rounds, the held-out residual
    RMS of the nominal model and of the kept one), and its paired gains on lines and on curves apart."""
    drawers = drawn(robots)
    if "draw_learned" not in drawers or not all(r.get("dynamics") for r in robots):
        return
    print("\n| robot | learning strokes | rounds (kept fits) | held-out RMS: nominal -> kept | stopped | wipes | "
          "robot-minutes |\n|---|---|---|---|---|---|---|")  # fmt: skip
    for r in robots:
        rounds, cost = r["dynamics"]["rounds"], r["results"]["draw_learned"]["cost"]
        kept = sum(bool(x.get("kept_candidate")) for x in rounds)
        last = rounds[-1]["candidate_rms"] if rounds[-1].get("kept_candidate") else rounds[-1]["kept_rms"]
        print(f"| {r['seed']} | {r['dynamics']['strokes']} | {len(rounds)} ({kept}) | {rounds[0]['kept_rms']:.2f} -> "
              f"{last:.2f} | {rounds[-1].get('stopped', 'the round budget')} | {cost['wipes']} | "
              f"{cost['robot_minutes']:.1f} |")  # fmt: skip
    drawn_figures = robots[0]["results"]["draw_learned"]["figures"]
    kinds = {k: [f for f in figures if f in drawn_figures] for k, figures in KINDS.items()}
    kinds = {k: f for k, f in kinds.items() if f}
    print("\n| chamfer A - B | " + " | ".join(f"{k} ({' '.join(f)})" for k, f in kinds.items()) + " |\n|---|"
          + "---|" * len(kinds))  # fmt: skip
    for a, b in (("draw_learned", "draw_default"), ("draw_learned", "ik_identified"),
                 ("draw_learned", "draw_default_no_joins")):
        if b in drawers:
            print(f"| {a} - {b} | " + " | ".join(ci(paired_on(robots, a, b, f), signed=True) for f in kinds.values())
                  + " |")  # fmt: skip


def print_table(robots: list[dict]) -> None:
    """Per robot and drawer: chamfer, p95, jerk, and the cost on the robot (strokes, wipes, robot-minutes)."""
    print(f"{'robot':>5} {'drawer':>22} {'chamfer':>8} {'p95':>6} {'max':>6} {'cover':>6} {'jerk':>8} "
          f"{'strokes':>7} {'wipes':>5} {'minutes':>7}")  # fmt: skip
    for r in robots:
        for c in drawn(robots):
            m, cost = r["results"][c], r["results"][c]["cost"]
            print(f"{r['seed']:>5} {c:>22} {m['chamfer_mm']:6.2f}mm {m['p95_mm']:6.2f} {m['max_mm']:6.2f} "
                  f"{100 * m['coverage']:5.1f}% {m['jerk']:8.0f} {cost['strokes']:>7} {cost['wipes']:>5} "
                  f"{cost['robot_minutes']:7.1f}")  # fmt: skip


def plot_drawings(robots: list[dict], path: Path) -> None:
    """Per robot (rows) and controller (columns): the ink of all letters over their true lines."""
    drawers = drawn(robots)
    fig, axes = plt.subplots(len(robots), len(drawers), figsize=(3.2 * len(drawers), 3.0 * len(robots)))
    axes = np.atleast_2d(axes)
    for row, r in zip(axes, robots):
        for ax, c in zip(row, drawers):
            res = r["results"][c]
            for k, (name, lr) in enumerate(res["figures"].items()):
                for a, b in figure_of(name)[1]:  # the figures overlap on the sheet: each in its own colour
                    ax.plot([a[0], b[0]], [a[1], b[1]], color="0.8", lw=3)
                ink = np.array(lr["ink_mm"]).reshape(-1, 2)
                ax.plot(ink[:, 0], ink[:, 1], ".", ms=0.6, color=f"C{k}")
            ax.set(xlim=(8, 52), ylim=(8, 52), aspect="equal", xticks=[], yticks=[])
            ax.set_title(f"robot {r['seed']}: {c}\nchamfer {res['chamfer_mm']:.2f} mm", fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def plot_summary(robots: list[dict], path: Path) -> None:
    fig, ax = plt.subplots(figsize=(7, 3.4))
    drawers = drawn(robots)
    x = np.arange(len(robots))
    width = 0.8 / len(drawers)
    for k, c in enumerate(drawers):
        ax.bar(x + (k - (len(drawers) - 1) / 2) * width, [r["results"][c]["chamfer_mm"] for r in robots], width,
               label=c)  # fmt: skip
    ax.set(xticks=x, xticklabels=[f"robot {r['seed']}" for r in robots], ylabel="chamfer (mm)", yscale="log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
