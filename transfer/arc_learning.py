"""Learning the arc coordination (`cpgdraw learn-arcs`): the way lines are learned, on the arm's dynamics.

1. Acquisition: at two starts, NSGA-II (pymoo) searches the four dynamics numbers of `transfer.arc_map`
   (gain and accel per joint) over a set of arcs drawn from that start: f1 = the mean RMS distance of
   the ink from the target arc (at equal arc-length fractions), f2 = the mean gap at the arc's end.
2. Transfer: at each sample start in turn, the numbers are estimated by IDW (eq 11) from the starts
   learned so far, the arcs are drawn with them (the estimate's error is logged, as Figures 4-6 do for
   lines), then refined there by Nelder-Mead on f1 + f2; the start joins the learned ones.
Only drawn ink is used; the joint paths come from the learned calibration.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pymoo.core.problem import Problem
from tqdm import tqdm

from cpgdraw.cpg.arc import fit_arc_action
from cpgdraw.envs.arc_measure import arc_points
from cpgdraw.envs.scene import MARGIN_MM
from cpgdraw.transfer.arc_map import NOMINAL, ArcMap, arc_joint_path, compensated_offsets
from cpgdraw.transfer.arc_refine import arc_residual, draw_arcs

PARAM_LOW = np.array([0.9, 0.9, -0.001, -0.001])  # gain SR, ER; accel SR, ER (s^2)
PARAM_HIGH = np.array([1.15, 1.15, 0.004, 0.004])


@dataclass(frozen=True)
class ArcLearnConfig:
    """Sizes of the run. radii_mm, sweeps_deg: the training arcs (8 headings, both senses, inside the sheet)."""

    samples: int = 12
    arcs_per_start: int = 12
    radii_mm: tuple[float, ...] = (6.0, 10.0, 14.0)
    sweeps_deg: tuple[float, ...] = (120.0, 240.0, 360.0)
    population: int = 16
    generations: int = 10
    refine_evals: int = 30
    seed: int = 0


def training_arcs(start_mm, sheet_mm, rng: np.random.Generator, n: int, config: ArcLearnConfig) -> np.ndarray:
    """n target arcs (heading, radius, sweep) from start_mm that stay MARGIN_MM / 2 inside the sheet."""
    lo, hi = MARGIN_MM / 2, np.asarray(sheet_mm, float) - MARGIN_MM / 2
    out = []
    for _ in range(200 * n):
        t = (
            rng.choice(np.arange(8) * 45.0),
            rng.choice(config.radii_mm),
            rng.choice([-1, 1]) * rng.choice(config.sweeps_deg),
        )
        pts = arc_points(start_mm, *t, np.linspace(0, 1, 60))
        if np.all((pts >= lo) & (pts <= hi)):
            out.append(t)
        if len(out) == n:
            break
    return np.array(out, dtype=float).reshape(-1, 3)


class ArcDrawer:
    """Draws a start's training arcs with given dynamics numbers and scores them (f1, f2) in mm."""

    def __init__(self, sim, arc_map: ArcMap, joints_for, start_mm, targets):
        self.sim, self.map, self.joints_for = sim, arc_map, joints_for
        self.start_mm, self.targets = np.asarray(start_mm, float), np.asarray(targets, float)
        self.q0 = np.asarray(joints_for(self.start_mm[None]), float)[0]
        self.state = sim.settle(self.q0[None])[0]
        self.evaluations = 0
        # learned at the program's own speed (the numbers are physical: a slowed long arc uses them as they are);
        # the arcs' joint paths do not depend on the numbers: looked up in the calibration once
        self.times = arc_map.times(arc_map.program)
        move_s = arc_map.move_s_for(arc_map.program)
        self.paths = [arc_joint_path(self.start_mm, t, joints_for, self.times, move_s) for t in self.targets]

    def scores(self, params: np.ndarray) -> np.ndarray:
        """(k, 2): f1 (mean RMS ink-to-target, mm) and f2 (mean end gap, mm) for k parameter rows."""
        params = np.atleast_2d(params)
        k, n = len(params), len(self.targets)
        program = self.map.program
        actions = np.array(
            [
                fit_arc_action(compensated_offsets(q, self.times, p), self.times, program)
                for p in params
                for q in self.paths
            ]
        )
        states, q0 = np.repeat(self.state[None], k * n, 0), np.repeat(self.q0[None], k * n, 0)
        r = arc_residual(*draw_arcs(self.sim, states, q0, actions, self.map.program), np.tile(self.targets, (k, 1)))
        d = np.linalg.norm(r.reshape(k * n, -1, 2), axis=2)  # (k n, samples) mm
        self.evaluations += k
        f1 = np.sqrt(np.mean(d**2, axis=1)).reshape(k, n).mean(axis=1)
        f2 = d[:, -1].reshape(k, n).mean(axis=1)
        return np.stack([f1, f2], axis=1)


class _DynamicsProblem(Problem):
    def __init__(self, drawer: ArcDrawer):
        super().__init__(n_var=4, n_obj=2, xl=PARAM_LOW, xu=PARAM_HIGH)
        self.drawer = drawer

    def _evaluate(self, x, out, *args, **kwargs):
        out["F"] = self.drawer.scores(x)


def acquire(drawer: ArcDrawer, config: ArcLearnConfig) -> tuple[np.ndarray, np.ndarray]:
    """NSGA-II at one start: the Pareto solution with the least f1 + f2, and its (f1, f2)."""
    from pymoo.algorithms.moo.nsga2 import NSGA2  # here: NSGA-II and SciPy's optimisers import scipy.spatial, a
    from pymoo.optimize import minimize as pymoo_minimize  # quarter second of every `cpgdraw` start

    rng = np.random.default_rng(config.seed)
    # seeded around the nominal dynamics (the target is the path), as the line GA is seeded by IK bounds
    x0 = NOMINAL + rng.normal(scale=(PARAM_HIGH - PARAM_LOW) / 8, size=(config.population, 4))
    x0[0] = NOMINAL
    res = pymoo_minimize(
        _DynamicsProblem(drawer), NSGA2(pop_size=config.population, sampling=np.clip(x0, PARAM_LOW, PARAM_HIGH)),
        ("n_gen", config.generations),
        seed=config.seed, verbose=False,
    )  # fmt: skip
    X, F = np.atleast_2d(res.X), np.atleast_2d(res.F)
    best = int(np.argmin(F.sum(axis=1)))
    return X[best], F[best]


def refine(drawer: ArcDrawer, x0: np.ndarray, config: ArcLearnConfig) -> tuple[np.ndarray, np.ndarray]:
    """Nelder-Mead on f1 + f2 from x0 (steps of a tenth of the parameter box)."""
    from scipy.optimize import minimize

    def cost(x):
        return float(drawer.scores(np.clip(x, PARAM_LOW, PARAM_HIGH)).sum())

    simplex = np.vstack([x0, x0 + np.diag((PARAM_HIGH - PARAM_LOW) / 10)])
    res = minimize(cost, x0, method="Nelder-Mead",
                   options={"maxfev": config.refine_evals, "initial_simplex": simplex})  # fmt: skip
    x = np.clip(res.x, PARAM_LOW, PARAM_HIGH)
    return x, drawer.scores(x)[0]


def learn_arcs(sim, joints_for, sheet_mm, starts_mm, config: ArcLearnConfig = ArcLearnConfig(), progress=True):
    """Acquisition at starts_mm (two), then transfer over `config.samples` random starts. Returns the map
    and a log (per start: where, how, the estimate's scores before refinement and the learned ones)."""
    rng = np.random.default_rng(config.seed)
    base = ArcMap(np.zeros((1, 2)), NOMINAL[None], tuple(sheet_mm))
    nodes, params, log = [], [], []
    bar = tqdm(total=len(starts_mm) + config.samples, desc="learn-arcs", disable=not progress)
    for start in starts_mm:
        drawer = ArcDrawer(
            sim, base, joints_for, start, training_arcs(start, sheet_mm, rng, config.arcs_per_start, config)
        )
        nominal = drawer.scores(NOMINAL)[0]
        x, f = acquire(drawer, config)
        nodes.append(start), params.append(x)
        log.append({"start_mm": list(start), "how": "ga", "before": nominal.tolist(), "after": f.tolist(),
                    "params": x.tolist(), "evaluations": drawer.evaluations})  # fmt: skip
        bar.update()
    lo, hi = MARGIN_MM + 5.0, np.asarray(sheet_mm, float) - MARGIN_MM - 5.0
    for _ in range(config.samples):
        start = rng.uniform(lo, hi)
        drawer = ArcDrawer(
            sim, base, joints_for, start, training_arcs(start, sheet_mm, rng, config.arcs_per_start, config)
        )
        if len(drawer.targets) == 0:
            continue
        estimate = ArcMap(np.array(nodes), np.array(params), tuple(sheet_mm)).params_at(start)
        before = drawer.scores(estimate)[0]
        x, f = refine(drawer, estimate, config)
        if f.sum() > before.sum():
            x, f = estimate, before
        nodes.append(start), params.append(x)
        log.append({"start_mm": start.tolist(), "how": "idw+refine", "before": before.tolist(), "after": f.tolist(),
                    "params": x.tolist(), "evaluations": drawer.evaluations})  # fmt: skip
        bar.update()
    bar.close()
    meta = {"config": config.__dict__, "log": log}
    return ArcMap(np.array(nodes), np.array(params), tuple(sheet_mm), base.program, base.move_s, meta), log
