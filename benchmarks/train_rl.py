"""What a Gymnasium user would try first: RL on NaoDrawLineGoal against the paper's SOM + IDW, in strokes.

A learner is judged by how many strokes it executes (what a real robot pays) before it draws any line anywhere on
the sheet: every --eval-every strokes, its actions for a fixed set of random lines (envs.goal.random_lines: 10-40
mm, any angle, anywhere) are executed in the simulator and measured from the ink (angle, length, straightness).

  RL (Stable-Baselines3, the extra [rl]): SAC, TD3 or PPO on NaoDrawLineGoal-v0 (2 alphas) or -v1 (+ timing);
      --prior: the policy learns a residual on the shipped map's plan (RL fine-tuning from the SOM map); the
      strokes that map cost are counted first.
  SOM + IDW (this package): "paper" (NaoDrawLine-v0, sec. 4) and "straight" (v1, the shipped map's recipe),
      evaluated after each learned sample; the first sample's GA strokes are counted.

    python benchmarks/train_rl.py --algo sac --env v0 --total-strokes 100000 --eval-every 5000 --seeds 0 1 2
    python benchmarks/train_rl.py --algo paper --total-strokes 100000 --seeds 0 1 2
    python benchmarks/train_rl.py --report            # the table and learning_curves.png of every run in --out

Each run writes DIR/<method>_seed<k>.json (format cpgdraw.rl_curve: strokes against errors), rewritten after
every evaluation, so an interrupted run keeps its curve so far.
"""

from __future__ import annotations

import argparse
import json
import time
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

from cpgdraw import assets
from cpgdraw.envs.goal import GOAL_ENV_ID, GOAL_ENV_ID_V1, GOAL_OF, line_errors, random_lines
from cpgdraw.envs.scene import make_sheet
from cpgdraw.transfer.coordination_map import CoordinationMap

RL_ALGOS, MAP_METHODS = ("sac", "td3", "ppo"), ("paper", "straight")
GOAL_IDS = {"v0": GOAL_ENV_ID, "v1": GOAL_ENV_ID_V1}
PRIOR_MAPS = {"v0": "coordination_map_paper.json", "v1": "coordination_map.json"}  # shipped, of the same env
SHEET_MM = (60.0, 60.0)
CURVE_FORMAT, CURVE_VERSION = "cpgdraw.rl_curve", 1


@dataclass(frozen=True)
class Args:
    algo: str = "sac"  # sac | td3 | ppo (RL) or paper | straight (SOM + IDW)
    env: str = "v0"  # v0 | v1: the goal env of an RL run (paper draws v0, straight v1)
    total_strokes: int = 10_000
    eval_every: int = 1_000
    eval_lines: int = 100
    eval_seed: int = 2026  # the evaluation lines, the same for every learner
    seeds: tuple[int, ...] = (0,)
    n_envs: int = 8  # strokes per environment step
    updates_per_stroke: float = 0.25  # gradient steps per stroke (off-policy algorithms)
    prior: bool = False
    out: Path = Path("runs/rl")
    report: bool = False


def parse() -> Args:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--algo", choices=RL_ALGOS + MAP_METHODS, default=Args.algo)
    p.add_argument("--env", choices=tuple(GOAL_IDS), default=Args.env)
    p.add_argument("--total-strokes", type=int, default=Args.total_strokes)
    p.add_argument("--eval-every", type=int, default=Args.eval_every, help="strokes between evaluations")
    p.add_argument("--eval-lines", type=int, default=Args.eval_lines)
    p.add_argument("--eval-seed", type=int, default=Args.eval_seed)
    p.add_argument("--seeds", type=int, nargs="+", default=list(Args.seeds))
    p.add_argument("--n-envs", type=int, default=Args.n_envs)
    p.add_argument("--updates-per-stroke", type=float, default=Args.updates_per_stroke)
    p.add_argument("--prior", action="store_true", help="RL on a residual of the shipped map's plan")
    p.add_argument("--out", type=Path, default=Args.out)
    p.add_argument("--report", action="store_true", help="only the table and plot of the runs in --out")
    a = p.parse_args()
    for name in ("total_strokes", "eval_every", "eval_lines", "n_envs"):
        if getattr(a, name) < 1:
            p.error(f"--{name.replace('_', '-')} must be at least 1")
    if not 0 < a.updates_per_stroke <= 4:
        p.error("--updates-per-stroke must be in (0, 4]")
    if a.prior and a.algo in MAP_METHODS:
        p.error("--prior is for an RL algorithm")
    return Args(a.algo, a.env, a.total_strokes, a.eval_every, a.eval_lines, a.eval_seed, tuple(a.seeds), a.n_envs,
                a.updates_per_stroke, a.prior, a.out, a.report)  # fmt: skip


def label(args: Args) -> str:
    if args.algo in MAP_METHODS:
        return f"som_idw_{args.algo}"
    utd = "" if args.updates_per_stroke == Args.updates_per_stroke else f"_utd{args.updates_per_stroke:g}"
    return f"{args.algo}_{args.env}" + ("_prior" if args.prior else "") + utd


class Curve:
    """A run's learning curve, rewritten atomically after every evaluation."""

    def __init__(self, args: Args, seed: int, offset_strokes: int = 0):
        self.path = args.out / f"{label(args)}_seed{seed}.json"
        self.doc = {"format": CURVE_FORMAT, "version": CURVE_VERSION, "method": label(args), "seed": seed,
                    "args": {k: (str(v) if isinstance(v, Path) else v) for k, v in asdict(args).items()},
                    "offset_strokes": offset_strokes, "curve": []}  # fmt: skip
        self.t0 = time.perf_counter()

    def add(self, strokes: int, errors: dict) -> None:
        self.doc["curve"].append({"strokes": int(strokes), **errors})
        self.doc["seconds"] = time.perf_counter() - self.t0
        assets.write_json(self.path, self.doc)
        e = errors
        print(f"  {self.doc['method']} seed {self.doc['seed']}: {strokes:>7} strokes  angle {e['angle_mean']:.2f} "
              f"(p95 {e['angle_p95']:.2f}) deg  length {e['length_mean']:.2f} (p95 {e['length_p95']:.2f}) "
              f"mm  straight p95 {e['straight_p95']:.2f} mm", flush=True)  # fmt: skip


# -- reinforcement learning ---------------------------------------------------------------------------------


def train_rl(args: Args, seed: int, starts: np.ndarray, targets: np.ndarray) -> None:
    import torch
    from stable_baselines3 import PPO, SAC, TD3
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.env_util import make_vec_env

    torch.set_num_threads(1)  # one core per run: two runs share the machine
    prior_map = CoordinationMap.load(assets.path(PRIOR_MAPS[args.env])) if args.prior else None
    kwargs = {"render_mode": None, **({"prior": prior_map.plan} if prior_map is not None else {})}  # SB3 asks rgb_array
    venv = make_vec_env(GOAL_IDS[args.env], n_envs=args.n_envs, seed=seed, env_kwargs=kwargs)
    goal = _goal_wrapper(venv.envs[0])
    offset = _map_strokes(prior_map) if prior_map is not None else 0
    curve = Curve(args, seed, offset)
    net = {"net_arch": [128, 128]}
    if args.algo == "ppo":
        model = PPO("MlpPolicy", venv, seed=seed, n_steps=max(8, 1024 // args.n_envs), batch_size=128,
                    policy_kwargs=net, verbose=0)  # fmt: skip
    else:
        algo = SAC if args.algo == "sac" else TD3
        steps = max(1, round(args.updates_per_stroke * args.n_envs))
        model = algo("MlpPolicy", venv, seed=seed, learning_starts=200, train_freq=1, gradient_steps=steps,
                     policy_kwargs=net, verbose=0)  # fmt: skip
    if prior_map is not None and args.algo == "sac":  # residual RL starts at the prior: a zero mean action
        model.actor.mu.weight.data.zero_()
        model.actor.mu.bias.data.zero_()
    line_env = GOAL_OF[GOAL_IDS[args.env]]

    obs, _ = _eval_observations(goal, line_env, starts, targets)  # fixed lines: their observations are too

    def evaluate(strokes: int) -> None:
        scaled, _ = model.predict(obs, deterministic=True)
        actions = np.array([goal.line_action(a, s, t) for a, s, t in zip(scaled, starts, targets)])
        curve.add(offset + strokes, line_errors(line_env, SHEET_MM, starts, targets, actions))

    class Every(BaseCallback):
        def __init__(self):
            super().__init__()
            self.next = args.eval_every

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next:
                evaluate(self.num_timesteps)
                self.next += args.eval_every
            return True

    evaluate(0)
    model.learn(args.total_strokes, callback=Every())
    venv.close()


def _goal_wrapper(env):
    """The GoalConditionedLine inside SB3's Monitor and Gymnasium's checkers."""
    from cpgdraw.envs.goal import GoalConditionedLine

    while not isinstance(env, GoalConditionedLine):
        env = env.env
    return env


def _eval_observations(goal, line_env: str, starts, targets):
    """The policy's observations of the evaluation lines (the joints as the line env's reset settles them)."""
    import gymnasium as gym

    venv = gym.make_vec(line_env, num_envs=len(starts), vectorization_mode="vector_entry_point", sheet_mm=SHEET_MM)
    obs, info = venv.reset(options={"start_mm": starts, "target": targets})
    venv.close()
    return np.stack([goal.goal_observation(s, t, o[5:7]) for s, t, o in zip(starts, targets, obs)]), info


def _map_strokes(cmap: CoordinationMap) -> int:
    """What a shipped map cost: its learning's strokes, and the first sample's GA evaluations."""
    if "strokes" not in cmap.meta:
        print(f"note: the map ({cmap.meta.get('command', '?')}) does not record its learning's strokes: only the "
              "GA's are counted, a lower bound", flush=True)  # fmt: skip
    return int(cmap.meta.get("strokes", 0)) + _acquisition_strokes()


def _acquisition_strokes() -> int:
    doc = json.loads(assets.path("acquisition.json").read_text())
    return int(sum(e.get("evaluations", 0) for e in doc["entries"] if e.get("start_mm") == [30.0, 30.0]))


# -- SOM + IDW ----------------------------------------------------------------------------------------------


def train_map(args: Args, seed: int, starts: np.ndarray, targets: np.ndarray) -> None:
    from cpgdraw.envs.simulator import StrokeSimulator
    from cpgdraw.transfer.acquisition import GAConfig, acquire_line, acquired_at, default_starts
    from cpgdraw.transfer.learning import LearnConfig, Learner

    if args.algo == "paper":
        config = LearnConfig(method="paper")
    else:  # the shipped straight map's recipe (its meta.command)
        angles = tuple(float(a) for a in np.arange(-157.5, 180.1, 22.5))
        config = LearnConfig(method="straight", lengths_mm=(15.0, 25.0, 40.0), angles_deg=angles,
                             angle_tol_deg=0.5, length_tol_mm=0.25, max_trials=14)  # fmt: skip
    sim = StrokeSimulator(make_sheet(SHEET_MM))
    learner = Learner(sim, config, seed=seed)
    first = default_starts(SHEET_MM)[0]
    by_target = acquired_at(assets.path("acquisition.json"), first)
    ga_strokes = _acquisition_strokes()
    for i, (a, length) in enumerate(learner.targets):
        if (float(a), float(length)) not in by_target:
            line = acquire_line(sim, list(first), float(a), float(length), GAConfig(), seed=seed + i)
            by_target[(float(a), float(length))] = line.alpha_star
            ga_strokes += int(line.evaluations)
    alphas = np.array([by_target[(float(a), float(length))] for a, length in learner.targets])
    curve = Curve(args, seed)
    line_env = config.env_id
    checkpoints = set(np.unique(np.round(np.geomspace(1, 400, 30)).astype(int)).tolist())

    def after(lr) -> None:
        strokes = ga_strokes + lr.executor.strokes
        if len(lr.records) in checkpoints or strokes >= args.total_strokes:
            cmap = lr.coordination_map()
            actions = np.array([cmap.plan(s, a, length) for s, (a, length) in zip(starts, targets)])
            curve.add(strokes, line_errors(line_env, SHEET_MM, starts, targets, actions))

    learner.records.append(learner.refine(np.asarray(first, float), alphas, "ga"))
    after(learner)
    while ga_strokes + learner.executor.strokes < args.total_strokes and len(learner.records) < 400:
        learner.learn_sample(len(learner.records))
        after(learner)


# -- the comparison -----------------------------------------------------------------------------------------

THRESHOLDS = (("angle_mean", 1.0), ("length_mean", 0.5))  # mean |angle error| <= 1 deg, mean |length error| <= 0.5 mm


def first_reaching(curve: list[dict], keys=THRESHOLDS) -> float:
    """Strokes at the first evaluation where every key is at or under its threshold (nan: never)."""
    for point in curve:
        if all(point[k] <= v for k, v in keys):
            return float(point["strokes"])
    return float("nan")


def at_strokes(curve: list[dict], strokes: int) -> dict | None:
    """The last evaluation at or before `strokes`, if the run got that far (within 5 %)."""
    points = [p for p in curve if p["strokes"] <= strokes]
    if not points or curve[-1]["strokes"] < 0.95 * strokes:
        return None
    return points[-1]


def report(out: Path) -> None:
    runs: dict[str, list[dict]] = {}
    for path in sorted(out.glob("*_seed*.json")):
        doc = assets.read_json(path)
        if doc.get("format") == CURVE_FORMAT and doc["curve"]:
            runs.setdefault(doc["method"], []).append(doc)
    if not runs:
        raise SystemExit(f"no learning curves in {out}: run a method first")
    rows = []
    print(f"{'method':<18} {'seeds':>5} {'to 1 deg':>17} {'to 0.5 mm':>17} {'to both':>17}   "
          f"{'at 10k: angle / length / straight p95':>38}   {'at 100k':>30}   {'final (strokes)':>38}")  # fmt: skip
    for method, docs in sorted(runs.items()):
        row = {"method": method, "seeds": len(docs)}
        cells = []
        for name, keys in (("to_1deg", THRESHOLDS[:1]), ("to_0.5mm", THRESHOLDS[1:]), ("to_both", THRESHOLDS)):
            reached = np.array([first_reaching(d["curve"], keys) for d in docs])
            row[name] = {**_spread_of(reached), "reached": int(np.isfinite(reached).sum())}
            cells.append(_spread(row[name], len(docs)))
        for n in (10_000, 100_000):
            points = [p for p in (at_strokes(d["curve"], n) for d in docs) if p is not None]
            row[f"at_{n}"] = {k: float(np.mean([p[k] for p in points])) for k in
                              ("angle_mean", "length_mean", "straight_p95")} if points else None  # fmt: skip
            if points:
                row[f"at_{n}"]["seeds"] = len(points)
                some = "" if len(points) == len(docs) else f" ({len(points)}/{len(docs)})"
                cells.append(f"{row[f'at_{n}']['angle_mean']:.2f} deg / {row[f'at_{n}']['length_mean']:.2f} / "
                             f"{row[f'at_{n}']['straight_p95']:.2f} mm{some}")  # fmt: skip
            else:
                cells.append("-")
        finals = [d["curve"][-1] for d in docs]
        row["final"] = {k: float(np.mean([p[k] for p in finals])) for k in
                        ("strokes", "angle_mean", "length_mean", "straight_p95")}  # fmt: skip
        f = row["final"]
        cells.append(f"{f['angle_mean']:.2f} deg / {f['length_mean']:.2f} / {f['straight_p95']:.2f} mm "
                     f"({f['strokes'] / 1000:.1f}k)")  # fmt: skip
        rows.append(row)
        print(f"{method:<18} {len(docs):>5} {cells[0]:>17} {cells[1]:>17} {cells[2]:>17}   {cells[3]:>38}   "
              f"{cells[4]:>30}   {cells[5]:>38}")  # fmt: skip
    assets.write_json(out / "comparison.json", {"thresholds": dict(THRESHOLDS), "methods": rows})
    _plot(runs, out / "learning_curves.png")
    print(f"wrote {out / 'comparison.json'} and {out / 'learning_curves.png'}")


def _spread_of(values: np.ndarray) -> dict:
    """Mean, min and max of the finite values (None for each when none is: never reached)."""
    finite = values[np.isfinite(values)]
    if not len(finite):
        return {"mean": None, "min": None, "max": None}
    return {"mean": float(finite.mean()), "min": float(finite.min()), "max": float(finite.max())}


def _spread(cell: dict, n: int) -> str:
    if cell["mean"] is None:
        return "never"
    text = f"{cell['mean'] / 1000:.1f}k ({cell['min'] / 1000:.1f}-{cell['max'] / 1000:.1f})"
    return text + ("" if cell["reached"] == n else f" {cell['reached']}/{n}")


def _plot(runs: dict, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(15, 4.2))
    for (method, docs), colour in zip(sorted(runs.items()), plt.cm.tab10.colors):
        for ax, key, aim in zip(axes, ("angle_mean", "length_mean", "straight_p95"), (1.0, 0.5, None)):
            grid = np.unique(np.concatenate([[p["strokes"] for p in d["curve"]] for d in docs]))
            grid = grid[grid > 0]
            if len(grid) == 0:
                continue
            ys = np.array([np.interp(grid, [p["strokes"] for p in d["curve"]], [p[key] for p in d["curve"]],
                                     right=np.nan) for d in docs])  # fmt: skip
            ax.plot(grid, np.nanmean(ys, 0), color=colour, label=f"{method} ({len(docs)})")
            ax.fill_between(grid, np.nanmin(ys, 0), np.nanmax(ys, 0), color=colour, alpha=0.15)
            if aim is not None:
                ax.axhline(aim, color="grey", lw=0.8, ls="--")
    for ax, title in zip(axes, ("mean |angle error| (deg)", "mean |length error| (mm)", "p95 straightness (mm)")):
        ax.set(xscale="log", yscale="log", xlabel="strokes executed", title=title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=8)
    fig.suptitle("Learning to draw any line on the 60 x 60 mm sheet: RL against SOM + IDW, "
                 "same evaluation lines (mean and range over seeds)")  # fmt: skip
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> None:
    args = parse()
    args.out.mkdir(parents=True, exist_ok=True)
    if args.report:
        report(args.out)
        return
    if args.algo in RL_ALGOS:
        try:
            import stable_baselines3  # noqa: F401
        except ImportError:
            raise SystemExit("RL needs the rl extra: pip install -e '.[rl]' (see the README)") from None
    starts, targets = random_lines(args.eval_lines, args.eval_seed, make_sheet(SHEET_MM))
    for seed in args.seeds:
        (train_map if args.algo in MAP_METHODS else train_rl)(args, seed, starts, targets)
    report(args.out)


if __name__ == "__main__":
    main()
