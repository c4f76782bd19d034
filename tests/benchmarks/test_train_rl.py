"""benchmarks/train_rl.py with tiny budgets: SOM + IDW always; RL only with the [rl] extra (Stable-Baselines3)."""

import json
import subprocess
import sys

import pytest
from helpers import ENV, benchmark


def train(*args):
    return subprocess.run([sys.executable, "benchmarks/train_rl.py", *args], capture_output=True, text=True, env=ENV,
                          timeout=300)  # fmt: skip


def test_the_paper_method_gives_a_curve_in_strokes_and_the_report_its_table(tmp_path):
    r = train("--algo", "paper", "--total-strokes", "10", "--eval-lines", "6", "--out", str(tmp_path))
    assert r.returncode == 0, r.stderr
    doc = json.loads((tmp_path / "som_idw_paper_seed0.json").read_text())
    assert doc["format"] == "cpgdraw.rl_curve" and doc["method"] == "som_idw_paper"
    (point,) = doc["curve"]  # sample 1 only: the budget is spent by the first start's GA
    assert point["strokes"] > 10_000 and point["angle_mean"] < 20 and {"length_p95", "straight_max"} <= set(point)
    assert "som_idw_paper" in r.stdout and (tmp_path / "learning_curves.png").exists()
    comparison = json.loads((tmp_path / "comparison.json").read_text())
    assert comparison["methods"][0]["seeds"] == 1 and comparison["thresholds"] == {"angle_mean": 1.0,
                                                                                  "length_mean": 0.5}  # fmt: skip


@pytest.mark.parametrize(
    "argv, says",
    [
        (["--total-strokes", "0"], "--total-strokes must be at least 1"),
        (["--algo", "paper", "--prior"], "--prior is for an RL algorithm"),
        (["--updates-per-stroke", "9"], "--updates-per-stroke must be in (0, 4]"),
    ],
)
def test_bad_budgets_are_refused_in_one_line(monkeypatch, capsys, argv, says):
    train_rl = benchmark("train_rl")  # its argument parser, in this process

    monkeypatch.setattr(sys, "argv", ["train_rl.py", *argv])
    with pytest.raises(SystemExit) as exit_:
        train_rl.parse()
    assert exit_.value.code == 2 and says in capsys.readouterr().err


def test_sac_trains_on_the_goal_env_and_is_evaluated_in_strokes(tmp_path):
    pytest.importorskip("stable_baselines3", reason="the [rl] extra is not installed (pip install -e '.[rl]')")
    import gymnasium as gym
    from stable_baselines3.common.env_checker import check_env
    from stable_baselines3.common.env_util import make_vec_env

    from cpgdraw import envs  # noqa: F401

    check_env(gym.make("NaoDrawLineGoal-v1"))
    assert make_vec_env("NaoDrawLineGoal-v0", n_envs=2, seed=0).reset().shape == (2, 7)
    r = train("--algo", "sac", "--env", "v1", "--total-strokes", "64", "--eval-every", "32", "--eval-lines", "4",
              "--n-envs", "2", "--out", str(tmp_path))  # fmt: skip
    assert r.returncode == 0, r.stderr
    curve = json.loads((tmp_path / "sac_v1_seed0.json").read_text())["curve"]
    assert [p["strokes"] for p in curve] == [0, 32, 64]
