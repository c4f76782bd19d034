"""Fine-tuning a coordination map learned in simulation on the robot itself, from its own camera.

The prior is the simulation's map (the paper's recipe: "the optimization process was run in simulation").
On the robot, each stroke draws one of the map's learned lines (a direction and a length) from a start the
executor finds free on the board, as the current map plans it; the camera measures where it went. The
residual (drawn minus desired displacement, and for NaoDrawLine-v1 the chord deviations at 1/4, 1/2, 3/4)
is turned into a correction of that line's action by one damped Gauss-Newton step with the Jacobian of the
*nominal* simulator at the same start (the prior model, cheap: no robot stroke). The corrections of a round
are spread over the map's neurons by a Gaussian kernel in start position, shrunk towards no change where
few strokes were measured, and kept apart from the prior's neurons (`CoordinationMap.corrections`, added
to what the neurons plan): the prior still decides which lines are drawn in pieces. The next round measures
the corrected map at new starts.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass, field

import numpy as np
from tqdm import tqdm

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import action_bounds
from cpgdraw.envs.measure import LineMeasure, wrap_deg
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.coordination_map import CoordinationMap
from cpgdraw.transfer.straighten import StraightenConfig, _gauss_newton, residual

STRAIGHT_MARGIN = 0.8  # as CoordinationMap.straight_in_one's margin


@dataclass(frozen=True)
class FineTuneConfig:
    """max_strokes: robot strokes in all, split evenly over `rounds`; kernel_mm: the width over which one
    stroke's correction reaches the neurons, kernel_deg: the map's directions it reaches (same length);
    shrink: the kernel weight of "no change" at every neuron."""

    max_strokes: int = 300
    rounds: int = 3
    kernel_mm: float = 18.0
    kernel_deg: float = 12.0
    gain: float = 1.0  # share of each Gauss-Newton step taken: < 1 averages the measurement noise over rounds
    shrink: float = 0.3
    max_timing_step: tuple[float, float] = (0.15, 0.015)  # (rho, delta s) per stroke's correction
    max_timing_change: tuple[float, float] = (0.2, 0.02)  # (rho, delta s) from the prior's, in all
    step: StraightenConfig = field(default_factory=StraightenConfig)

    def __post_init__(self):
        if not 1 <= self.max_strokes <= 100_000:
            raise CpgdrawError(f"max_strokes must be in [1, 100000], got {self.max_strokes}")
        if not 1 <= self.rounds <= self.max_strokes:
            raise CpgdrawError(f"rounds must be in [1, max_strokes], got {self.rounds}")
        if not (self.kernel_mm > 0 and self.shrink >= 0):
            raise CpgdrawError("kernel_mm must be > 0 and shrink >= 0")


def _slots(cmap: CoordinationMap) -> list[tuple[int, int]]:
    return [(li, ai) for li in range(len(cmap.lengths_mm)) for ai in range(len(cmap.angles_deg))]


def nominal_jacobians(sim: StrokeSimulator, starts: np.ndarray, actions: np.ndarray, config: StraightenConfig):
    """d residual / d action (n, r, k) of the nominal simulator at each (start, action), forward differences."""
    n, k = actions.shape
    bound = action_bounds(k)
    h = config.probe_step * np.asarray(config.scale[:k])
    q = sim.sheet.joints_for(starts)
    probes = np.clip(np.repeat(actions[:, None], k, 1) + np.eye(k)[None] * h, -bound, bound)
    base = sim.evaluate(q, actions).measure
    moved = sim.evaluate(np.repeat(q, k, 0), probes.reshape(n * k, k)).measure
    zero = np.zeros((n * k, 2))  # residuals against any common target difference cancel: use 0
    r0 = residual(base, np.zeros((n, 2)), config)
    r = residual(moved, zero, config).reshape(n, k, -1)
    step = (probes - actions[:, None])[:, np.arange(k), np.arange(k)]
    return np.transpose((r - r0[:, None]) / np.where(step == 0, 1.0, step)[..., None], (0, 2, 1))


def fine_tune(
    prior: CoordinationMap, executor, config: FineTuneConfig = FineTuneConfig(), seed: int = 0, quiet: bool = True,
    on_round=None,
) -> tuple[CoordinationMap, dict]:  # fmt: skip
    """The prior map corrected on the robot behind `executor` (robot_learning.board.BoardExecutor).

    Returns the fine-tuned map and a log: per round the strokes and what the camera saw (angle, length and
    straightness errors: mean, p95, max). on_round(map, log) is called after every round (a checkpoint:
    what a robot that faults later has already taught)."""
    cmap = copy.deepcopy(prior)
    cmap.meta = {**prior.meta, "fine_tuned": True}
    if cmap.corrections is None:
        cmap.corrections = np.zeros_like(np.nan_to_num(prior.alphas))
    sim = StrokeSimulator(make_sheet(prior.sheet_mm))
    rng = np.random.default_rng([seed, 2022])
    slots = _slots(cmap)
    per_round = [len(a) for a in np.array_split(np.arange(config.max_strokes), config.rounds)]
    rounds = []
    try:
        with tqdm(total=config.max_strokes, desc="fine-tune on the robot", unit="stroke", disable=quiet) as bar:
            total_wipes = getattr(executor, "wipe_budget", None)
            for r, n_strokes in enumerate(per_round):
                if total_wipes is not None:  # the camera's chord deviations in every round, not the first only
                    executor.wipe_budget = (total_wipes * (r + 1)) // len(per_round)
                order = [slots[i % len(slots)] for i in rng.permutation(max(n_strokes, len(slots)))][:n_strokes]
                order.sort(key=lambda slot: -cmap.lengths_mm[slot[0]])  # the longest first, on the clean board
                starts, actions, aims, seen = [], [], [], []
                for li, ai in order:
                    aim = (float(cmap.angles_deg[ai]), float(cmap.lengths_mm[li]))
                    start = executor.free_start(aim, rng)
                    action = cmap.plan(start, *aim)
                    m = executor.measure(start, action[None], np.array([aim]), unseen=np.nan)
                    starts.append(start)
                    actions.append(action)
                    aims.append(aim)
                    seen.append(m)
                    bar.update(1)
                rounds.append(_correct(cmap, sim, order, np.array(starts), np.array(actions), np.array(aims),
                                       _stack(seen), config))  # fmt: skip
                _keep_timing_near(cmap, prior, config)
                if on_round is not None:
                    on_round(copy.deepcopy(cmap), {"rounds": list(rounds)})
    finally:
        sim.close()
        if total_wipes is not None:
            executor.wipe_budget = total_wipes
    log = {"config": {k: v for k, v in asdict(config).items() if k != "step"}, "rounds": rounds}
    return cmap, log


def _correct(cmap, sim, order, starts, actions, aims, seen: LineMeasure, config: FineTuneConfig) -> dict:
    """One round's corrections spread onto the neurons (in place); the round's log record."""
    step_config = config.step
    unseen = np.isnan(seen.deviation_mm)  # chord deviations old ink may have hidden: not used
    seen_dev = LineMeasure(**{**seen.__dict__, "deviation_mm": np.where(unseen, 0.0, seen.deviation_mm)})
    r = residual(seen_dev, aims, step_config)
    ok = seen.length_mm > 0.5 * aims[:, 1]  # a stroke hardly drawn (a joint limit, a hop) teaches nothing
    J = nominal_jacobians(sim, starts, actions, step_config)
    delta = config.gain * _steps(J, r, actions, unseen.any(axis=1), config)
    delta = np.where(ok[:, None], delta, 0.0)
    slot_of = np.array([li * len(cmap.angles_deg) + ai for li, ai in order])
    trained = np.flatnonzero(cmap.trained)
    flat = cmap.corrections.reshape(len(cmap.alphas), -1, cmap.alphas.shape[-1])
    n_angles = len(cmap.angles_deg)
    for s in range(flat.shape[1]):
        # the strokes of this slot's length, weighted by how near their direction is (a robot's errors
        # change smoothly with direction) and by how near their start is to each neuron
        gap = wrap_deg(cmap.angles_deg[slot_of % n_angles] - cmap.angles_deg[s % n_angles])
        near = np.exp(-(gap**2) / (2 * config.kernel_deg**2)) * ((slot_of // n_angles) == s // n_angles) * ok
        rows = np.flatnonzero(near > 1e-3)
        if len(rows) == 0:
            continue
        d2 = np.sum((cmap.weights[trained][:, None] - starts[rows][None]) ** 2, axis=2)
        w = np.exp(-d2 / (2 * config.kernel_mm**2)) * near[rows][None]  # (neurons, strokes)
        flat[trained, s] += (w @ delta[rows]) / (w.sum(axis=1, keepdims=True) + config.shrink)
    cmap.corrections = flat.reshape(cmap.alphas.shape)
    angle_err = np.abs(wrap_deg(seen.angle_deg - aims[:, 0]))
    length_err = np.abs(seen.length_mm - aims[:, 1])
    return {
        "strokes": len(order),
        "measured": int(ok.sum()),
        "seen_angle_error_deg": _stats(angle_err[ok]),
        "seen_length_error_mm": _stats(length_err[ok]),
        "seen_straightness_mm": _stats(np.abs(seen.deviation_mm[ok & ~unseen.any(axis=1)]).max(axis=1)),
        "unseen": int(unseen.any(axis=1).sum()),
    }


def _keep_timing_near(cmap: CoordinationMap, prior: CoordinationMap, config: FineTuneConfig) -> None:
    """A trust region around the prior's timing (NaoDrawLine-v1's rho, delta), in place: each neuron's
    timing correction stays within max_timing_change, and is none where the prior's timing is beyond the
    share of the action space at which a line no longer counts as straight in one (there the line is drawn
    in pieces, the decision the prior's neurons keep making; a few strokes must not retime such lines)."""
    if cmap.alphas.shape[-1] <= 2:
        return
    bound = action_bounds(cmap.alphas.shape[-1])[2:]
    limit = np.asarray(config.max_timing_change)
    timing = np.clip(cmap.corrections[..., 2:], -limit, limit)
    beyond = np.any(np.abs(np.nan_to_num(prior.alphas[..., 2:])) > STRAIGHT_MARGIN * bound, axis=-1, keepdims=True)
    cmap.corrections[..., 2:] = np.where(beyond, 0.0, timing)


def _steps(J: np.ndarray, r: np.ndarray, actions: np.ndarray, unseen: np.ndarray, config: FineTuneConfig):
    """Each stroke's correction: a damped Gauss-Newton step (transfer.straighten) on its end and, when the
    camera saw it, its chord deviations; without them only the two alphas move (the end alone cannot say
    how to retime the joints). The timing's change is capped (max_timing_step): a correction stays in
    the neighbourhood where the prior's Jacobian holds."""
    delta = _gauss_newton(J, r, actions, config.step)
    if actions.shape[1] > 2:
        delta[:, 2:] = np.clip(delta[:, 2:], -np.asarray(config.max_timing_step), config.max_timing_step)
    for i in np.flatnonzero(unseen):
        A = J[i, :2, :2]
        delta[i] = 0.0
        delta[i, :2] = -np.linalg.solve(A.T @ A + 1e-3 * np.trace(A.T @ A) / 2 * np.eye(2), A.T @ r[i, :2])
    return delta


def _stats(x: np.ndarray) -> dict:
    if len(x) == 0:
        return {"mean": float("nan"), "p95": float("nan"), "max": float("nan")}
    return {"mean": float(np.mean(x)), "p95": float(np.percentile(x, 95)), "max": float(np.max(x))}


def _stack(ms: list[LineMeasure]) -> LineMeasure:
    return LineMeasure(
        start_mm=np.concatenate([m.start_mm for m in ms]),
        end_mm=np.concatenate([m.end_mm for m in ms]),
        angle_deg=np.concatenate([m.angle_deg for m in ms]),
        length_mm=np.concatenate([m.length_mm for m in ms]),
        straightness_mm=np.concatenate([m.straightness_mm for m in ms]),
        deviation_mm=np.concatenate([m.deviation_mm for m in ms]),
        n_inked=np.concatenate([m.n_inked for m in ms]),
        traces=[t for m in ms for t in m.traces],
    )
