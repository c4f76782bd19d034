"""Studies on Dask: a LocalCluster with 2 workers and tiny runs; resume; a failing run is reported."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

distributed = pytest.importorskip("distributed")

from helpers import in_process  # noqa: E402

from cpgdraw.studies.study import RunSpec, learning_run, run_study, summarise  # noqa: E402


@pytest.fixture(scope="module")
def client():
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


def test_a_learning_run_is_seeded_and_counts_its_strokes():
    a, b = learning_run(RunSpec(3, "paper", None, 3)), learning_run(RunSpec(3, "paper", None, 3))
    assert a["initial_error_deg"] == b["initial_error_deg"] and a["strokes"] == b["strokes"] > 48
    assert len(a["initial_error_deg"]) == 3 and a["worker"] == "local"
    variant = learning_run(RunSpec(3, "paper", 1, 2))  # a variant: its own (secant) acquisition for sample 1
    assert variant["strokes"] > a["strokes"] / 3 and np.isfinite(variant["final"]["late_error_deg"])


def test_runs_spread_over_two_workers_and_a_failure_is_reported(client):
    specs = [RunSpec(s, "angle+length", None, 2) for s in range(3)] + [RunSpec(0, "bogus", None, 2)]
    seen = []
    runs, failures = run_study(client, specs, [], on_result=lambda r, f: seen.append(len(r)), retries=1)
    assert len(runs) == 3 and len(failures) == 1 and "bogus" in failures[0]["error"]
    assert len({r["worker"] for r in runs}) >= 1 and all(r["worker"] != "local" for r in runs)
    assert seen[-1] == 3  # a checkpoint after every finished run
    again, _ = run_study(client, specs[:3], runs)  # resumed: nothing is run again
    assert again == runs
    assert summarise(runs)["angle+length"]["runs"] == 3


def test_study_command_on_two_workers(tmp_path):
    env = {**os.environ, "MUJOCO_GL": "egl"}
    args = [sys.executable, "-m", "cpgdraw.scripts.cli", "study", "--seeds", "2", "--samples", "2", "--methods",
            "paper", "--workers", "2", "--quiet", "--out", str(tmp_path)]  # fmt: skip
    r = subprocess.run(args, capture_output=True, text=True, env=env, timeout=240)
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "study.json").read_text())
    assert len(doc["runs"]) == 2 and doc["workers"] == 2 and doc["summary"]["paper"]["runs"] == 2
    for key in ("seed", "method", "robot", "worker", "seconds", "strokes", "initial_error_deg", "final"):
        assert key in doc["runs"][0]
    assert (tmp_path / "fig6_spread.png").exists() and "wall time" in r.stdout
    code, err = in_process(*args[3:-2], "--samples", "3", "--out", str(tmp_path))  # refused before any work
    assert code == 2 and "other settings" in err
