"""Studies at scale: the grid seed x method x robot variant, each learning run a Dask task.

`learning_run` is one task (pure inputs, a JSON-able result; single-threaded inside so that workers use
the cores). `run_study` submits the grid to a `distributed.Client` (a LocalCluster or any cluster),
keeps finished runs (resumable), retries a failing run and reports it without stopping the study.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import numpy as np

from cpgdraw import assets
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.acquisition import DEFAULT_STARTS_MM, acquired_at
from cpgdraw.transfer.learning import METHODS, LearnConfig, Learner, SimulatorExecutor
from cpgdraw.transfer.secant import acquire_secant


@dataclass(frozen=True)
class RunSpec:
    """One learning run of a study. robot: None for the nominal NAO, else a RobotSpec.sample seed."""

    seed: int
    method: str
    robot: int | None
    samples: int
    lengths_mm: tuple[float, ...] = (15.0, 25.0)

    @property
    def key(self) -> str:
        return f"learn-{self.method}-robot{'nominal' if self.robot is None else self.robot}-seed{self.seed}"


def shipped_first_alphas(targets: np.ndarray) -> np.ndarray | None:
    """Sample 1's alphas from the shipped GA acquisition at the first start, or None if it lacks a line."""
    by = acquired_at(assets.path("acquisition.json"), DEFAULT_STARTS_MM[0])
    rows = [by.get((float(a), float(length))) for a, length in targets]
    return None if any(r is None for r in rows) else np.array(rows)


def learning_run(spec: RunSpec) -> dict:
    """Learn one map (the transfer loop of paper sec. 4) and return the study's record of it.

    Sample 1: on the nominal robot the shipped GA acquisition (as `cpgdraw learn`); on a variant, the secant
    acquisition on that robot. Lines are measured in physics and starts placed by the nominal model's IK
    (the known-model setting; `cpgdraw mismatch` is the model-free one).
    """
    if spec.method not in METHODS:
        raise CpgdrawError(f"unknown method {spec.method!r}; valid: {', '.join(METHODS)}")
    t0 = time.perf_counter()
    robot = None if spec.robot is None else RobotSpec.sample(spec.robot)
    sim = StrokeSimulator(nthread=1, robot=robot)
    executor = SimulatorExecutor(sim)
    config = LearnConfig(method=spec.method, lengths_mm=tuple(spec.lengths_mm))
    learner = Learner(None, config, seed=spec.seed, executor=executor)
    first = np.array(DEFAULT_STARTS_MM[0])
    alphas = shipped_first_alphas(learner.targets) if robot is None else None
    how = "ga"
    if alphas is None:
        alphas, how = acquire_secant(executor, first, learner.targets).alpha_star, "secant"
    learner.learn_map(spec.samples, (first, alphas, how))
    sim.close()
    return {
        **asdict(spec),
        "key": spec.key,
        "worker": _worker_name(),
        "seconds": time.perf_counter() - t0,
        "strokes": executor.strokes,
        "initial_error_deg": [_mean_abs(r["initial_angle_error_deg"], r["reachable"]) for r in learner.records],
        "final": final_figures(learner.records),
    }


def _worker_name() -> str:
    try:
        from distributed import get_worker

        return str(get_worker().name)
    except (ImportError, ValueError):
        return "local"


def _mean_abs(errors, reachable) -> float:
    e = np.abs(np.asarray(errors, float))[np.asarray(reachable, bool)]
    return float(e.mean()) if e.size else float("nan")


def final_figures(records: list[dict]) -> dict:
    """The README's learning figures for one run: mean |initial angle error| early (samples 2-11) and late
    (the last 20 samples), trials per line, and lines left outside 1 deg."""
    late = records[-min(20, max(1, len(records) - 1)) :]
    early = records[1:11] or records[:1]
    trials = np.concatenate([np.asarray(r["trials"])[np.asarray(r["reachable"])] for r in records[1:]] or [[0]])
    fails = sum(int(np.sum((np.abs(r["final_angle_error_deg"]) > 1.0) & np.asarray(r["reachable"]))) for r in records)
    return {
        "early_error_deg": float(np.nanmean([_mean_abs(r["initial_angle_error_deg"], r["reachable"]) for r in early])),
        "late_error_deg": float(np.nanmean([_mean_abs(r["initial_angle_error_deg"], r["reachable"]) for r in late])),
        "trials_median": float(np.median(trials)),
        "trials_p95": float(np.percentile(trials, 95)),
        "lines_left_above_1deg": fails,
    }


def summarise(runs: list[dict]) -> dict:
    """Per method: mean and std over runs of the final figures, seconds and strokes."""
    out = {}
    for method in sorted({r["method"] for r in runs}):
        mine = [r for r in runs if r["method"] == method]
        row = {"runs": len(mine)}
        for key in ("early_error_deg", "late_error_deg", "trials_median"):
            v = np.array([r["final"][key] for r in mine])
            row[key] = {"mean": float(v.mean()), "std": float(v.std())}
        for key in ("seconds", "strokes"):
            v = np.array([r[key] for r in mine], float)
            row[key] = {"mean": float(v.mean()), "std": float(v.std())}
        out[method] = row
    return out


def run_study(client, specs: list[RunSpec], done: list[dict], on_result=None, progress=None, retries: int = 2):
    """Submit the runs not yet `done` to a distributed Client; returns (runs, failures).

    on_result(runs, failures) is called after each finished run (e.g. to write a checkpoint); progress(n) ticks a
    bar. A run that raises is retried `retries` times by Dask, then reported in failures; the others go on.
    KeyboardInterrupt cancels what is still pending and re-raises.
    """
    runs, failures = list(done), []
    finished = {r["key"] for r in runs}
    todo = {s.key: s for s in specs if s.key not in finished}

    def finished_one(key, result, error) -> None:
        if error is None:
            runs.append(result)
        else:
            failures.append({"key": key, **asdict(todo[key]), "error": error})
        if on_result:
            on_result(runs, failures)

    run_tasks(client, learning_run, {k: (s,) for k, s in todo.items()}, finished_one, progress, retries)
    return runs, failures


def run_tasks(client, fn, todo: dict, on_done, progress=None, retries: int = 2) -> None:
    """fn(*args) for each key: args of `todo` as Dask tasks on `client`; on_done(key, result, None) as each
    finishes, on_done(key, None, "Type: message") for one that raised on every retry (the others go on);
    progress(1) ticks a bar. KeyboardInterrupt cancels what is still pending and re-raises."""
    from distributed import as_completed

    keys = list(todo)
    futures = [client.submit(fn, *todo[k], key=k, retries=retries, pure=False) for k in keys]
    try:
        for future in as_completed(futures):
            key = keys[futures.index(future)]
            try:
                on_done(key, future.result(), None)
            except Exception as e:  # the task failed every retry: report it, keep the rest going
                on_done(key, None, f"{type(e).__name__}: {e}")
            if progress:
                progress(1)
    except KeyboardInterrupt:
        client.cancel(futures)
        raise


CONNECT_S = 10  # a scheduler that does not answer within this is refused


def open_client(scheduler: str | None, workers: int | None, wait_workers_s: float = 60.0):
    """(a distributed Client, its LocalCluster or None): the scheduler at `scheduler` (waiting up to
    wait_workers_s for a worker), or a LocalCluster of `workers` single-threaded processes (default: the cores)."""
    import os

    from distributed import Client, LocalCluster

    if scheduler:
        try:
            client = Client(scheduler, timeout=f"{CONNECT_S}s")
        except (ValueError, OSError, TimeoutError) as e:  # a malformed address, no scheduler there
            why = str(e).splitlines()[0] if str(e) else type(e).__name__
            raise CpgdrawError(f"cannot reach the Dask scheduler {scheduler!r}: {why}") from None
        try:
            client.wait_for_workers(1, timeout=wait_workers_s)
        except (TimeoutError, OSError):
            client.close()
            raise CpgdrawError(f"the Dask scheduler {scheduler} has no workers after {wait_workers_s:g} s: "
                               f"start some (`dask worker {scheduler}`) or raise --wait-workers") from None
        return client, None
    cluster = LocalCluster(n_workers=workers or os.cpu_count() or 1, threads_per_worker=1, processes=True,
                           dashboard_address=None)  # fmt: skip
    return Client(cluster), cluster
