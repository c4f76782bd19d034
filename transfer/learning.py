"""The transfer loop (paper section 4): SOM over starts, IDW estimates, angle-IDW refinement."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Protocol

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import ENV_ID, ENV_ID_V1
from cpgdraw.envs.measure import PAPER_ANGLES_DEG, LineMeasure, wrap_deg
from cpgdraw.envs.scene import MARGIN_MM
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.coordination_map import CoordinationMap, from_moments, to_moments
from cpgdraw.transfer.idw import angle_idw
from cpgdraw.transfer.som import SOM, SOMConfig
from cpgdraw.transfer.straighten import StraightenConfig, straighten

METHODS = ("paper", "angle+length", "straight")
ENV_OF_METHOD = {"paper": ENV_ID, "angle+length": ENV_ID, "straight": ENV_ID_V1}


@dataclass(frozen=True)
class LearnConfig:
    """method "paper" refines the angle only (eq 12), exactly as the paper; "angle+length" also rescales
    the alpha magnitude by l_d / l_expected each trial, until both tolerances hold. "straight" learns
    NaoDrawLine-v1's action (alphas, rho, delta) and refines each line by Gauss-Newton on its end and its
    chord deviation (transfer.straighten) until angle, length and straightness (straight_tol_mm) hold."""

    method: str = "paper"
    max_trials: int = 10
    angle_tol_deg: float = 1.0
    length_tol_mm: float = 0.5
    straight_tol_mm: float = 0.1
    lengths_mm: tuple[float, ...] = (15.0, 25.0)
    angles_deg: tuple[float, ...] = PAPER_ANGLES_DEG
    som: SOMConfig = field(default_factory=SOMConfig)

    def __post_init__(self):
        if self.method not in METHODS:
            raise CpgdrawError(f"unknown method {self.method!r}; valid: {', '.join(METHODS)}")
        if self.max_trials < 1:
            raise CpgdrawError(f"max_trials must be >= 1, got {self.max_trials}")
        lengths = np.asarray(self.lengths_mm, dtype=float)
        if lengths.size == 0 or not np.all(np.isfinite(lengths) & (lengths > 0) & (lengths <= 45.0)):
            raise CpgdrawError(f"lengths_mm must be in (0, 45] mm, got {list(self.lengths_mm)}")
        if len(np.unique(lengths)) != len(lengths):
            raise CpgdrawError(f"lengths_mm must differ from each other, got {list(self.lengths_mm)}")

    @property
    def env_id(self) -> str:
        return ENV_OF_METHOD[self.method]

    @property
    def action_dim(self) -> int:
        return 4 if self.method == "straight" else 2


def sample_start(seed: int, index: int, sheet_mm: tuple[float, float]) -> np.ndarray:
    """Start of sample `index`: uniform >= 10 mm inside the sheet, from its own stream (resumable)."""
    rng = np.random.default_rng([seed, index])
    return rng.uniform(MARGIN_MM, np.array(sheet_mm) - MARGIN_MM)


class StrokeExecutor(Protocol):
    """How the learner draws lines and sees them: a batch of strokes from one start -> drawn angles and lengths."""

    sheet_mm: tuple[float, float]
    strokes: int  # every stroke executed so far: the learning's cost on a real robot

    def execute(self, start_mm: np.ndarray, alphas: np.ndarray, aims=None) -> tuple[np.ndarray, np.ndarray]:
        """aims (n, 2): the lines the strokes are meant to draw (angle_deg, length_mm), for a robot that must
        place them apart on its board; executors that need not may ignore them."""
        ...

    def reachable(self, start_mm: np.ndarray, ends_mm: np.ndarray) -> np.ndarray: ...


class SimulatorExecutor:
    """The simulator with its model known (the paper's set-up): starts by the nominal inverse kinematics,
    lines measured from the pen tip's trace in physics."""

    def __init__(self, sim: StrokeSimulator):
        self.sim = sim
        self.sheet_mm = (sim.sheet.width_mm, sim.sheet.height_mm)
        self.strokes = 0

    def execute(self, start_mm: np.ndarray, alphas: np.ndarray, aims=None) -> tuple[np.ndarray, np.ndarray]:
        m = self.measure(start_mm, alphas)
        return m.angle_deg, m.length_mm

    def measure(self, start_mm: np.ndarray, actions: np.ndarray, aims=None) -> LineMeasure:
        """The drawn lines in full (chord deviations included), for the straight-line refinement."""
        q = np.repeat(self.sim.sheet.joints_for(np.asarray(start_mm, dtype=float))[None], len(actions), 0)
        self.strokes += len(actions)
        return self.sim.evaluate(q, actions).measure

    def reachable(self, start_mm: np.ndarray, ends_mm: np.ndarray, margin_rad: float = 0.05) -> np.ndarray:
        """Whether each end is within the arm's reach with `margin_rad` to the joint limits (25 mm lines from
        starts near the near or far edge are not: the elbow folds or straightens fully)."""
        q = self.sim.sheet.joints_for(ends_mm)
        low, high = self.sim.physics.ctrl_low + margin_rad, self.sim.physics.ctrl_high - margin_rad
        return np.all((q >= low) & (q <= high), axis=1)  # NaN (out of reach) compares False


class Learner:
    """Holds the SOM, the samples (start, alphas (L, 8, 2)) and the per-sample log.

    executor: how strokes are drawn and measured (default: `SimulatorExecutor(sim)`, the known model).
    """

    def __init__(
        self,
        sim: StrokeSimulator | None,
        config: LearnConfig = LearnConfig(),
        seed: int = 0,
        executor: StrokeExecutor | None = None,
    ):
        self.executor = executor or SimulatorExecutor(sim)
        self.config, self.seed = config, seed
        w, h = self.executor.sheet_mm
        self.som = SOM((MARGIN_MM, MARGIN_MM, w - MARGIN_MM, h - MARGIN_MM), config.som, seed)
        self.starts: list[np.ndarray] = []
        self.alphas: list[np.ndarray] = []
        self.records: list[dict] = []
        L, A = len(config.lengths_mm), len(config.angles_deg)
        self.targets = np.array([(a, length) for length in config.lengths_mm for a in config.angles_deg])  # (L*A, 2)
        self.shape = (L, A, config.action_dim)

    # -- map ------------------------------------------------------------------------------------------
    def coordination_map(self, meta: dict | None = None) -> CoordinationMap:
        neuron_moments, _ = self.som.neuron_alphas(np.array(self.starts), to_moments(np.array(self.alphas)))
        neuron_alphas = from_moments(neuron_moments)  # v1 timings are averaged as moments (coordination_map)
        return CoordinationMap(
            weights=self.som.flat_weights.copy(),
            grid_shape=(self.config.som.rows, self.config.som.cols),
            alphas=neuron_alphas,
            angles_deg=np.array(self.config.angles_deg),
            lengths_mm=np.array(self.config.lengths_mm),
            sheet_mm=tuple(self.executor.sheet_mm),
            method=self.config.method,
            env_id=self.config.env_id,
            meta=meta or {},
        )

    def add_sample(self, start: np.ndarray, alphas: np.ndarray) -> None:
        self.starts.append(np.asarray(start, dtype=float))
        self.alphas.append(np.asarray(alphas, dtype=float).reshape(self.shape))
        self.som.update(start)

    # -- one sample -----------------------------------------------------------------------------------
    def execute(self, start: np.ndarray, alphas: np.ndarray, aims: np.ndarray):
        """Draw the given lines (n, 2 alphas), meant as aims (n, 2), from start in one batch; returns (angle,
        length) drawn."""
        return self.executor.execute(np.asarray(start, dtype=float), np.asarray(alphas, dtype=float), aims=aims)

    def learn_map(self, samples: int, first=None, progress=None, after_sample=None) -> None:
        """The transfer loop (paper sec. 4): the first start's acquired lines refined (first = (start, alphas,
        how), needed when nothing is learned yet), then new samples until `samples` starts are learned; a
        restored learner goes on from its records. progress(indices) -> an iterable over them (a tqdm bar);
        after_sample(learner) runs after each sample (a checkpoint)."""
        if not self.records:
            if first is None:
                raise CpgdrawError("nothing is learned yet: give the first start's (start, alphas, how)")
            start, alphas, how = first
            self.records.append(self.refine(np.asarray(start, float), alphas, how))
        indices = range(len(self.records), samples)
        for index in progress(indices) if progress else indices:
            self.learn_sample(index)
            if after_sample is not None:
                after_sample(self)

    def learn_sample(self, index: int) -> dict:
        """Estimate at a new random start, refine every line, add it to the SOM; returns the log record."""
        start = sample_start(self.seed, index, self.executor.sheet_mm)
        estimate, how = self.coordination_map().estimate(start)
        record = self.refine(start, estimate.reshape(-1, self.config.action_dim), how)
        self.records.append(record)
        return record

    def refine(self, start: np.ndarray, alphas: np.ndarray, how: str) -> dict:
        """Angle-based IDW refinement (eq 12) of all lines at once, until within tolerance or max_trials.

        Every line drawn at this start joins a pool; each trial proposes, for every line still off, the
        IDW of the pooled lines of the same length drawn just below and above its desired angle. A line
        keeps its best alphas so far (by the method's error).
        """
        if self.config.method == "straight":
            return self.refine_straight(start, alphas, how)
        targets = self.targets
        alphas = np.array(alphas, dtype=float)
        angle, length = self.execute(start, alphas, targets)
        pool = Pool(targets[:, 1].copy(), angle.copy(), length.copy(), alphas.copy())
        initial_angle_err, initial_length_err = wrap_deg(angle - targets[:, 0]), length - targets[:, 1]
        trials = np.zeros(len(targets), dtype=int)
        trace_a = [[float(v)] for v in initial_angle_err]  # Figure 4: every line's error after every trial
        trace_l = [[float(v)] for v in initial_length_err]
        reach = self.reachable(start)
        done = self._within(angle, length) | ~reach  # a line the arm cannot finish is logged, not refined
        while not done.all() and trials.max() < self.config.max_trials:
            todo = np.flatnonzero(~done)
            proposal = np.array([self._propose(i, pool, alphas[i], angle[i], length[i]) for i in todo])
            a, ln = self.execute(start, proposal, targets[todo])
            trials[todo] += 1
            for j, i in enumerate(todo):
                trace_a[i].append(float(wrap_deg(a[j] - targets[i, 0])))
                trace_l[i].append(float(ln[j] - targets[i, 1]))
            pool.add(targets[todo, 1], a, ln, proposal)
            better = self._score(a, ln, todo) < self._score(angle[todo], length[todo], todo)
            idx = todo[better]
            angle[idx], length[idx], alphas[idx] = a[better], ln[better], proposal[better]
            done = self._within(angle, length) | ~reach
        self.add_sample(start, alphas)
        return {
            "start_mm": start.tolist(),
            "estimate": how,
            "initial_angle_error_deg": initial_angle_err.tolist(),
            "initial_length_error_mm": initial_length_err.tolist(),
            "trials": trials.tolist(),
            "reachable": reach.tolist(),
            "final_angle_error_deg": wrap_deg(angle - targets[:, 0]).tolist(),
            "final_length_error_mm": (length - targets[:, 1]).tolist(),
            "trace_angle_error_deg": trace_a,
            "trace_length_error_mm": trace_l,
        }

    def refine_straight(self, start: np.ndarray, actions: np.ndarray, how: str) -> dict:
        """Method "straight": every reachable line refined by transfer.straighten (v1 actions; 2-column
        actions, e.g. the paper's acquisition, start with rho = delta = 0)."""
        if not hasattr(self.executor, "measure"):
            raise CpgdrawError("method straight needs an executor that measures the chord deviation (the simulator's)")
        actions = np.asarray(actions, dtype=float)
        if actions.shape[1] == 2:
            actions = np.column_stack([actions, np.zeros((len(actions), 2))])
        c = self.config
        config = StraightenConfig(c.max_trials, c.angle_tol_deg, c.length_tol_mm, c.straight_tol_mm)
        reach = self.reachable(start)
        result = straighten(self.executor.measure, start, self.targets, actions, reach, config)
        self.add_sample(start, result.action)
        first = result.initial
        return {
            "start_mm": np.asarray(start).tolist(),
            "estimate": how,
            "initial_angle_error_deg": wrap_deg(first.angle_deg - self.targets[:, 0]).tolist(),
            "initial_length_error_mm": (first.length_mm - self.targets[:, 1]).tolist(),
            "initial_straightness_mm": first.straightness_mm.tolist(),
            "trials": result.trials.tolist(),
            "reachable": reach.tolist(),
            "final_angle_error_deg": wrap_deg(result.angle_deg - self.targets[:, 0]).tolist(),
            "final_length_error_mm": (result.length_mm - self.targets[:, 1]).tolist(),
            "final_straightness_mm": result.straightness_mm.tolist(),
            "trace_angle_error_deg": result.trace_angle_error_deg,
            "trace_length_error_mm": result.trace_length_error_mm,
        }

    def reachable(self, start: np.ndarray) -> np.ndarray:
        """Whether each desired line can be drawn from start (the executor decides: the arm's reach)."""
        a = np.radians(self.targets[:, 0])
        ends = start + self.targets[:, 1:2] * np.stack([np.cos(a), np.sin(a)], axis=1)
        return self.executor.reachable(start, ends)

    def _score(self, angle, length, idx=slice(None)) -> np.ndarray:
        """Error in units of the tolerance: <= 1 is done. "paper" scores the angle only."""
        a = np.abs(wrap_deg(angle - self.targets[idx, 0])) / self.config.angle_tol_deg
        if self.config.method == "paper":
            return a
        return np.maximum(a, np.abs(length - self.targets[idx, 1]) / self.config.length_tol_mm)

    def _within(self, angle, length) -> np.ndarray:
        return self._score(angle, length) <= 1.0

    def _propose(self, i: int, pool: Pool, current: np.ndarray, angle: float, length: float) -> np.ndarray:
        """Eq 12 between the pooled lines of the same length drawn just below and above target i's angle.

        angle+length: a line whose angle is already within tolerance only has its alphas rescaled by
        lambda = l_d / l; otherwise the eq 12 estimate is rescaled by l_d over its IDW-expected length.
        """
        target_angle, target_length = self.targets[i]
        angle_ok = abs(float(wrap_deg(angle - target_angle))) <= self.config.angle_tol_deg
        if self.config.method == "angle+length" and angle_ok:
            return current * (target_length / max(length, 1e-3))
        same = pool.length_d == target_length
        alpha = angle_idw(target_angle, pool.angle[same], pool.alpha[same])
        if alpha is None:  # no bracket on one side: keep the current alphas
            return current
        if self.config.method == "angle+length":
            expected = angle_idw(target_angle, pool.angle[same], pool.length[same][:, None])[0]
            alpha = alpha * (target_length / max(float(expected), 1e-3))  # lambda ~ l_d / l (length refinement)
        return alpha

    # -- checkpoints ----------------------------------------------------------------------------------
    def state(self) -> dict:
        return {
            "seed": self.seed,
            "config": {
                "method": self.config.method,
                "max_trials": self.config.max_trials,
                "tolerances": [self.config.angle_tol_deg, self.config.length_tol_mm, self.config.straight_tol_mm],
                "lengths_mm": list(self.config.lengths_mm),
                "angles_deg": list(self.config.angles_deg),
                "som": asdict(self.config.som),
            },
            "som_weights": self.som.weights.tolist(),
            "som_steps": self.som.steps,
            "starts": [s.tolist() for s in self.starts],
            "alphas": [a.tolist() for a in self.alphas],
            "records": self.records,
        }

    def restore(self, state: dict) -> None:
        mine = self.state()["config"]
        if state.get("config") != mine or state.get("seed") != self.seed:
            raise CpgdrawError(
                "the checkpoint was made with other settings (seed, method, lengths, SOM); "
                "rerun without --resume or with the same settings"
            )
        self.som.weights = np.array(state["som_weights"], dtype=float)
        self.som.steps = int(state["som_steps"])
        self.starts = [np.array(s, dtype=float) for s in state["starts"]]
        self.alphas = [np.array(a, dtype=float) for a in state["alphas"]]
        self.records = list(state["records"])


@dataclass
class Pool:
    """Every line drawn at one start: desired length, drawn angle and length, alphas (flat arrays)."""

    length_d: np.ndarray
    angle: np.ndarray
    length: np.ndarray
    alpha: np.ndarray

    def add(self, length_d, angle, length, alpha) -> None:
        self.length_d = np.concatenate([self.length_d, length_d])
        self.angle = np.concatenate([self.angle, angle])
        self.length = np.concatenate([self.length, length])
        self.alpha = np.concatenate([self.alpha, alpha])
