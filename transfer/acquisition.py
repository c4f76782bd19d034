"""Motor-coordination acquisition (paper section 3): NSGA-II over the signed alphas of one line.

One generation is one batched rollout of the whole population (`StrokeSimulator.run`). The objectives
are f1, f2 of eq 9; a stroke that reaches a joint limit gets f1 = f2 = PENALTY (envs.measure). With the
straight-line action (NaoDrawLine-v1: alphas, rho and delta, `GAConfig(action_dim=4)`) a third objective
f3 = straightness / 100 (mm, the unit of f2) asks for the line to be straight as well.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from pymoo.core.problem import Problem
from pymoo.core.termination import TerminateIfAny, Termination
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.termination.default import DefaultMultiObjectiveTermination

from cpgdraw import cpg
from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import action_bounds
from cpgdraw.envs.kinematics import planar_ik
from cpgdraw.envs.measure import PENALTY
from cpgdraw.envs.simulator import ALPHA_MAX, StrokeSimulator

ACQUISITION_FORMAT = "cpgdraw.acquisition"


def load_acquisition(path) -> dict:
    """An acquisition file (`cpgdraw acquire`): format and version checked; "complete" is False for a run
    that was interrupted (its finished lines are all there)."""
    from cpgdraw.assets import load_format

    d = load_format(path, ACQUISITION_FORMAT, (1,), "cpgdraw acquire --out DIR")
    if not isinstance(d.get("entries"), list):
        raise CpgdrawError(f"{path} has no entries list")
    return d


def acquired_at(path, start_mm) -> dict[tuple[float, float], list]:
    """The acquired actions of an acquisition file at one start: {(angle_deg, length_mm): alpha_star} (empty
    when the file has no line from there). The one lookup sample 1 of every learning run uses."""
    start = [float(v) for v in start_mm]
    return {
        (float(e["angle_deg"]), float(e["length_mm"])): e["alpha_star"]
        for e in load_acquisition(path)["entries"]
        if isinstance(e, dict) and e.get("start_mm") == start
    }


# the sheet centre and one near a corner (every 25 mm line from it stays in reach); the first is sample 1
DEFAULT_STARTS_MM = ((30.0, 30.0), (15.0, 45.0))


def default_starts(sheet_mm) -> tuple[tuple[float, float], ...]:
    """Acquisition starts of a sheet: the 60 x 60 mm sheet's DEFAULT_STARTS_MM; any other sheet its centre and
    the point halfway from it to the near-left corner's 10 mm margin (sample 1 is the first)."""
    w, h = (float(v) for v in sheet_mm)
    if (w, h) == DEFAULT_SHEET_MM:
        return DEFAULT_STARTS_MM
    return ((w / 2, h / 2), ((w / 2 + 10.0) / 2, (h / 2 + 10.0) / 2))


@dataclass(frozen=True)
class GAConfig:
    """NSGA-II settings; defaults follow MATLAB gamultiobj (the paper's tool) where pymoo allows.

    pop_size 50 (gamultiobj's default for <= 5 variables); crossover_fraction 0.8 (SBX probability);
    pareto_fraction 0.35 caps the front we keep (pymoo's survival has no such cap, so it applies to the
    archived front). The run stops on the first of: a solution within goal_angle_deg and goal_length_mm,
    pymoo's multi-objective convergence test (f tolerance), or max_generations.
    """

    pop_size: int = 50
    crossover_fraction: float = 0.8
    pareto_fraction: float = 0.35
    max_generations: int = 80
    goal_angle_deg: float = 0.5
    goal_length_mm: float = 0.25
    max_line_mm: float = 40.0
    ik_seeded: bool = True
    ik_bounds: bool = True  # |alpha*| bounded by what inverse kinematics says lines need (else ALPHA_MAX)
    stop_at_goal: bool = True  # stop as soon as a line is within the goal (MATLAB's gamultiobj has no such stop)
    stall_generations: int = 50  # pymoo's convergence test looks back this many generations
    action_dim: int = 2  # 2: the paper's alphas (NaoDrawLine-v0); 4: + rho and delta (v1), and objective f3
    goal_straight_mm: float = 0.1  # v1: GoalReached also needs the ink within this of its chord

    @classmethod
    def paper(cls) -> GAConfig:
        """MATLAB gamultiobj's defaults as the paper ran them: a random initial population, no IK bounds,
        population 50, crossover fraction 0.8, Pareto fraction 0.35, up to 400 generations, stall 100
        generations at a tolerance of 1e-4, no early stop at a goal."""
        return cls(max_generations=400, ik_seeded=False, ik_bounds=False, stop_at_goal=False, stall_generations=100)

    def __post_init__(self):
        if self.action_dim not in (2, 4):
            raise CpgdrawError(f"action_dim must be 2 (NaoDrawLine-v0) or 4 (v1), got {self.action_dim}")
        if self.pop_size < 1 or self.max_generations < 1:
            raise CpgdrawError(
                f"pop_size and max_generations must be >= 1, got {self.pop_size}, {self.max_generations}"
            )


def ik_guess(sim: StrokeSimulator, q_start: np.ndarray, start_mm, angle_deg: float, length_mm: float) -> np.ndarray:
    """A first guess of alpha* from the arm's kinematics: the alphas whose final CPG offsets equal the
    joint change inverse kinematics asks for (it ignores the servo's lag and the path, so it is only
    a seed for the search). NaN where the end point is out of reach."""
    a = np.radians(angle_deg)
    end = np.asarray(start_mm, dtype=float) + length_mm * np.array([np.cos(a), np.sin(a)])
    dq = sim.sheet.joints_for(end) - q_start
    return np.sign(dq) * alpha_for_offset(sim, np.abs(dq))


def alpha_for_offset(sim: StrokeSimulator, offset_rad: np.ndarray) -> np.ndarray:
    """|alpha*| whose CPG offset at the stroke's end equals offset_rad (it grows monotonically with |alpha*|)."""
    grid = np.linspace(0.0, 1.0, 2001)
    final_offset = cpg.joint_offsets(grid, sim.times, sim.config.pattern, sim.config.cpg)[:, -1]
    return np.interp(offset_rad, final_offset, grid)


def initial_population(problem: LineProblem, guess: np.ndarray, config: GAConfig, rng: np.random.Generator):
    """Half the population scattered around the kinematic guess, half uniform over the bounds."""
    n_near = config.pop_size // 2 if config.ik_seeded and np.all(np.isfinite(guess)) else 0
    guess = np.concatenate([guess, np.zeros(problem.n_var - len(guess))])  # no bend to begin with
    spread = np.where(np.arange(problem.n_var) < 2, 0.25 * np.abs(guess) + 0.003, 0.01)
    near = guess + rng.normal(size=(n_near, problem.n_var)) * spread
    uniform = rng.uniform(problem.xl, problem.xu, size=(config.pop_size - n_near, problem.n_var))
    return np.clip(np.vstack([near, uniform]), problem.xl, problem.xu)


def alpha_bounds(sim: StrokeSimulator, max_line_mm: float = 40.0, margin: float = 1.5) -> np.ndarray:
    """Per-joint |alpha*| bound such that every line up to max_line_mm from anywhere on the sheet fits.

    How: for start points over the sheet and 16 directions, inverse kinematics gives the joint change
    each line needs; the largest per joint, times a margin for the servo's lag, is turned into the alpha
    whose CPG offset at the stroke's end equals it (the offset grows monotonically with |alpha*|).
    """
    u = np.linspace(0.0, 1.0, 7)
    starts = np.stack(np.meshgrid(u * sim.sheet.width_mm, u * sim.sheet.height_mm), -1).reshape(-1, 2)
    angles = np.radians(np.arange(0, 360, 22.5))
    ends = starts[:, None, :] + max_line_mm * np.stack([np.cos(angles), np.sin(angles)], -1)[None]
    q0 = planar_ik(sim.sheet.to_torso(starts))[:, None, :]
    q1 = planar_ik(sim.sheet.to_torso(ends))
    need = np.nanmax(np.abs(q1 - q0).reshape(-1, 2), axis=0) * margin
    return alpha_for_offset(sim, need)


class LineProblem(Problem):
    """Variables (alpha*_SR, alpha*_ER) and objectives (f1, f2), or with a bound of 4 (v1: + rho and delta)
    also f3 = straightness / 100; vectorised over the population."""

    def __init__(self, sim: StrokeSimulator, start_mm, angle_deg: float, length_mm: float, bound: np.ndarray):
        n_var = len(bound)
        super().__init__(n_var=n_var, n_obj=2 if n_var == 2 else 3, xl=-bound, xu=bound)
        self.sim = sim
        self.q_start = sim.sheet.joints_for(np.asarray(start_mm, dtype=float))
        if np.any(np.isnan(self.q_start)):
            raise CpgdrawError(f"start {tuple(start_mm)} mm is out of reach; valid: {sim.sheet.region()}")
        self.state = sim.settle(self.q_start[None])[0]  # every individual starts from the same settled pen
        self.target = np.array([angle_deg, length_mm], dtype=float)

    def _evaluate(self, X, out, *args, **kwargs):
        n = len(X)
        batch = self.sim.run(np.repeat(self.state[None], n, 0), np.repeat(self.q_start[None], n, 0), X, self.target)
        F = [batch.f1, batch.f2]
        if self.n_obj == 3:  # eq 9's units: 1 mm off the chord weighs as 1 mm of length
            F.append(np.where(batch.f1 >= PENALTY, PENALTY, batch.measure.straightness_mm / 100.0))
        out["F"] = np.column_stack(F)


@dataclass(frozen=True)
class Acquired:
    start_mm: tuple[float, float]
    angle_deg: float
    length_mm: float
    alpha_star: tuple[float, ...]  # the action: 2 alphas (v0) or alphas, rho and delta (v1)
    pareto: list[list[float]]  # [action..., f1, f2(, f3)] per kept front member
    evaluations: int
    generations: int
    seconds: float


class GoalReached(Termination):
    """Stops when a member of the current front has f1 <= goal[0] and f2 <= goal[1]: the line is good enough."""

    def __init__(self, goal_f: np.ndarray):
        super().__init__()
        self.goal_f = np.asarray(goal_f, dtype=float)

    def _update(self, algorithm) -> float:
        F = algorithm.opt.get("F")
        return 1.0 if np.any(np.all(F <= self.goal_f, axis=1)) else 0.0


def termination(config: GAConfig) -> Termination:
    """The first of: the goal (GoalReached), pymoo's multi-objective convergence test, max_generations."""
    goal = [config.goal_angle_deg / 180.0, config.goal_length_mm / 100.0]  # eq 9 units
    if config.action_dim == 4:
        goal.append(config.goal_straight_mm / 100.0)
    converged = DefaultMultiObjectiveTermination(
        ftol=1e-4, period=config.stall_generations, n_max_gen=config.max_generations
    )
    return TerminateIfAny(GoalReached(np.array(goal)), converged) if config.stop_at_goal else converged


def pick_final(F: np.ndarray) -> int:
    """The rule for the final solution: least f1 + f2 on the front (equal weight to 1 deg and 0.56 mm)."""
    return int(np.argmin(F.sum(axis=1)))


def acquire_line(
    sim: StrokeSimulator, start_mm, angle_deg: float, length_mm: float, config: GAConfig = GAConfig(), seed: int = 0
) -> Acquired:
    """Run NSGA-II for one desired line from one start; returns the chosen alphas and the kept front."""
    if length_mm <= 0 or length_mm > config.max_line_mm:
        raise CpgdrawError(f"length_mm must be in (0, {config.max_line_mm}] mm, got {length_mm}")
    t0 = time.perf_counter()
    bound = alpha_bounds(sim, config.max_line_mm) if config.ik_bounds else np.full(2, ALPHA_MAX)
    if config.action_dim == 4:
        bound = np.concatenate([bound, action_bounds(4)[2:]])
    from pymoo.algorithms.moo.nsga2 import NSGA2  # here: its survival metrics import scipy.spatial (0.25 s a start)

    problem = LineProblem(sim, start_mm, angle_deg, length_mm, bound)
    guess = ik_guess(sim, problem.q_start, start_mm, angle_deg, length_mm)
    sampling = initial_population(problem, guess, config, np.random.default_rng(seed))
    algorithm = NSGA2(
        pop_size=config.pop_size,
        sampling=sampling,
        crossover=SBX(prob=config.crossover_fraction, eta=15),
        mutation=PM(eta=20),
    )
    algorithm.setup(problem, termination=termination(config), seed=seed, verbose=False)
    while algorithm.has_next():
        algorithm.next()
    X, F = algorithm.opt.get("X"), algorithm.opt.get("F")
    order = np.argsort(F.sum(axis=1))[: max(1, int(round(config.pareto_fraction * config.pop_size)))]
    X, F = X[order], F[order]
    best = pick_final(F)
    return Acquired(
        start_mm=(float(start_mm[0]), float(start_mm[1])),
        angle_deg=float(angle_deg),
        length_mm=float(length_mm),
        alpha_star=tuple(float(v) for v in X[best]),
        pareto=np.column_stack([X, F]).tolist(),
        evaluations=int(algorithm.evaluator.n_eval),
        generations=int(algorithm.n_gen),
        seconds=time.perf_counter() - t0,
    )
