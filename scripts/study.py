"""`cpgdraw study`: seeds x methods x robots, each learning run a Dask task; study.json and plots.

Without --scheduler a distributed.LocalCluster of --workers single-threaded worker processes on this
machine; with --scheduler ADDRESS the runs go to that cluster (`dask scheduler` + `dask worker` processes
started with cpgdraw installed). Resumable: runs already in DIR/study.json are kept and skipped.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
from tqdm import tqdm

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.scripts.runs import command_line, output_folder
from cpgdraw.studies.study import RunSpec, open_client, run_study, summarise
from cpgdraw.transfer.learning import METHODS

FORMAT = "cpgdraw.study"


def grid(args: argparse.Namespace) -> list[RunSpec]:
    for m in args.methods:
        if m not in METHODS:
            raise CpgdrawError(f"unknown method {m!r}; valid: {', '.join(METHODS)}")
    robots = [None] + list(range(args.robots))
    lengths = tuple(sorted(args.lengths))
    return [RunSpec(s, m, r, args.samples, lengths) for r in robots for m in args.methods for s in range(args.seeds)]


def run_study_command(args: argparse.Namespace) -> int:
    specs = grid(args)
    with output_folder(args, "study", resumable=True, fresh=False) as (out, work):
        return study_into(args, specs, out, work)


def study_into(args: argparse.Namespace, specs: list[RunSpec], out: Path, work: Path) -> int:
    path = work / "study.json"
    settings = {"samples": args.samples, "lengths_mm": sorted(args.lengths)}
    done = []
    if path.exists():
        old = assets.load_format(path, FORMAT, (1,), "cpgdraw study")
        if old.get("settings") != settings:
            raise CpgdrawError(f"{path} was made with other settings {old.get('settings')}; use another --out")
        done = old.get("runs", [])
    client, cluster = open_client(args.scheduler, args.workers, args.wait_workers)
    workers = len(client.scheduler_info().get("workers", {}))
    doc = {"format": FORMAT, "version": 1, "command": command_line(args), "settings": settings, "workers": workers}

    def save(runs, failures) -> None:
        assets.write_json(path, {**doc, "runs": runs, "failures": failures, "summary": summarise(runs)})

    t0 = time.perf_counter()
    keys = {s.key for s in specs}
    todo = sum(1 for s in specs if s.key not in {r["key"] for r in done})
    try:
        with tqdm(total=todo, desc=f"study ({workers} workers)", unit="run", disable=args.quiet) as bar:
            runs, failures = run_study(client, specs, done, on_result=save, progress=bar.update, retries=args.retries)
    except KeyboardInterrupt:
        print(f"cpgdraw study: cancelled; finished runs are kept (rerun with --out {out} to continue)")
        raise
    finally:
        client.close()
        if cluster is not None:
            cluster.close()
    wall = time.perf_counter() - t0
    doc["wall_s"] = wall
    save(runs, failures)
    mine = [r for r in runs if r["key"] in keys]
    print_summary(summarise(mine), wall, workers, len(failures))
    plot_figure6(mine, work / "fig6_spread.png")
    plot_strokes(mine, work / "strokes.png")
    print(f"wrote {out / 'study.json'}, {out / 'fig6_spread.png'}, {out / 'strokes.png'}")
    return 1 if failures else 0


def print_summary(summary: dict, wall: float, workers: int, failed: int) -> None:
    print(f"{'method':14}{'runs':>5}{'early err':>16}{'late err':>16}{'strokes':>16}{'s per run':>12}")
    for method, row in summary.items():
        e, late, st, sec = row["early_error_deg"], row["late_error_deg"], row["strokes"], row["seconds"]
        print(
            f"{method:14}{row['runs']:>5}{e['mean']:9.2f} +- {e['std']:.2f}{late['mean']:9.2f} +- {late['std']:.2f}"
            f"{st['mean']:10.0f} +- {st['std']:.0f}{sec['mean']:12.1f}"
        )
    print(f"wall time {wall:.1f} s on {workers} workers; {failed} runs failed")


def plot_figure6(runs: list[dict], path: Path) -> None:
    """Figure 6 with spread: mean |initial angle error| per sample, the mean across seeds and the band of
    their 10th-90th percentiles (a +-std band is meaningless on the log scale the errors need), per method."""
    fig, ax = plt.subplots(figsize=(7.5, 3.8))
    for k, method in enumerate(sorted({r["method"] for r in runs})):
        curves = np.array([r["initial_error_deg"] for r in runs if r["method"] == method and r["robot"] is None])
        if curves.size == 0:
            continue
        x = np.arange(1, curves.shape[1] + 1)
        mean = np.nanmean(curves, axis=0)
        lo, hi = np.nanpercentile(curves, [10, 90], axis=0)
        ax.plot(x, mean, color=f"C{k}", label=f"{method}: mean of {len(curves)} seeds, 10-90% band")
        ax.fill_between(x, lo, hi, color=f"C{k}", alpha=0.2, lw=0)
    ax.set(xlabel="sample", ylabel="mean |initial angle error| (deg)", yscale="log", title="Figure 6 across seeds")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_strokes(runs: list[dict], path: Path) -> None:
    methods = sorted({r["method"] for r in runs})
    fig, ax = plt.subplots(figsize=(5, 3.2))
    values = [[r["strokes"] for r in runs if r["method"] == m] for m in methods]
    ax.boxplot(values, tick_labels=methods)
    ax.set(ylabel="strokes per learning run", title="learning cost per method")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
