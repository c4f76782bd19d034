"""Fine-tuning the simulation's arc dynamics numbers on the robot itself, from its encoders and camera.

The arc map (`transfer.arc_map`) plans an arc from the calibration's joint path and four learned dynamics
numbers per start (gain and accel per joint). On the robot, each stroke draws a training arc (as
`transfer.arc_learning` draws them) from a start the executor finds free on the board, as the current map
plans it. What the robot measures of it: where it started and ended (the encoders through the identified
arm, when there is one) and the circle the camera's ink fits (centre, radius). The residual against the
target arc anchored where the stroke really started (the CPG cannot move its start) is

    r = (centre - centre*, radius - radius*, end - end*)   (5,) mm; NaN where unmeasured,

and it is turned into a change of the four numbers by one damped Gauss-Newton step with the Jacobian of
the *nominal* simulator drawing the same arc from the same start (the prior model; no robot stroke). A
round's changes are spread over the map's starts by a Gaussian kernel in start position, shrunk towards no
change where few arcs were measured (as `transfer.fine_tune` does for lines). The next round measures the
changed map at new starts.
"""

from __future__ import annotations

import copy
from dataclasses import asdict, dataclass

import numpy as np
from tqdm import tqdm

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.assets.geometry import fit_circle
from cpgdraw.envs.arc_measure import arc_points
from cpgdraw.envs.scene import MARGIN_MM, make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
from cpgdraw.transfer.arc_learning import PARAM_HIGH, PARAM_LOW, ArcLearnConfig, training_arcs
from cpgdraw.transfer.arc_map import ArcMap
from cpgdraw.transfer.arc_refine import draw_arcs

PARAM_SCALE = PARAM_HIGH - PARAM_LOW  # the step is taken in units of the learning's box


@dataclass(frozen=True)
class ArcFineTuneConfig:
    """max_strokes: robot arcs in all, split evenly over `rounds`; kernel_mm: how far one arc's change of
    the numbers reaches among the map's starts; shrink: the kernel weight of "no change" at every start;
    gain: share of each Gauss-Newton step taken; max_step: the largest change of any number in one arc's
    step, as a share of the learning's box."""

    max_strokes: int = 40
    rounds: int = 2
    kernel_mm: float = 20.0
    shrink: float = 0.5
    gain: float = 0.7
    max_step: float = 0.3
    damping: float = 0.05
    probe: float = 0.05  # finite-difference step of the nominal Jacobian, share of the box
    use_centre: bool = False
    radii_mm: tuple[float, ...] = (6.0, 10.0, 14.0)
    sweeps_deg: tuple[float, ...] = (120.0, 240.0, 360.0)

    def __post_init__(self):
        if not 1 <= self.max_strokes <= 10_000:
            raise CpgdrawError(f"max_strokes must be in [1, 10000], got {self.max_strokes}")
        if not 1 <= self.rounds <= self.max_strokes:
            raise CpgdrawError(f"rounds must be in [1, max_strokes], got {self.rounds}")
        if not (self.kernel_mm > 0 and self.shrink >= 0 and 0 < self.gain <= 1):
            raise CpgdrawError("kernel_mm must be > 0, shrink >= 0 and gain in (0, 1]")


def arc_error(start_mm, end_mm, centre_mm, radius_mm, target) -> np.ndarray:
    """The residual (5,) mm of a drawn arc against target (heading, radius, sweep) anchored at start_mm:
    fitted centre, radius and the end, each minus the target's; NaN rows stay NaN (not measured)."""
    start = np.asarray(start_mm, float)
    heading, radius, sweep = (float(v) for v in target)
    e = np.radians(heading)
    centre_star = start + radius * np.sign(sweep) * np.array([-np.sin(e), np.cos(e)])
    end_star = arc_points(start, heading, radius, sweep, [1.0])[0]
    return np.concatenate([np.asarray(centre_mm, float) - centre_star, [radius_mm - radius],
                           np.asarray(end_mm, float) - end_star])  # fmt: skip


class NominalArcs:
    """The nominal simulator at every stroke duration an arc asks for (a long arc is drawn slower)."""

    def __init__(self, sheet_mm):
        self.sheet = make_sheet(sheet_mm)
        self._sims: dict[float, StrokeSimulator] = {}

    def __call__(self, duration_s: float) -> StrokeSimulator:
        key = round(float(duration_s), 6)
        if key not in self._sims:
            self._sims[key] = StrokeSimulator(self.sheet, StrokeConfig(duration_s=key), nthread=1)
        return self._sims[key]

    def close(self) -> None:
        for sim in self._sims.values():
            sim.close()


def simulated_errors(sims, arc_map: ArcMap, joints_for, start_mm, target, params: np.ndarray) -> np.ndarray:
    """Residuals (k, 5) of one arc drawn in simulation with k rows of dynamics numbers (one rollout);
    sims(duration_s) gives the simulator for a stroke of that duration."""
    program = arc_map.program_for(target)
    sim = sims(program.duration_s)
    actions = np.array([arc_map.plan(start_mm, target, joints_for, params=p, program=program) for p in params])
    q0 = np.repeat(np.asarray(joints_for(np.asarray(start_mm, float)[None]), float), len(params), 0)
    tip, inked = draw_arcs(sim, sim.settle(q0), q0, actions, program)
    out = np.full((len(params), 5), np.nan)
    for i in range(len(params)):
        pts = tip[i][inked[i]]
        if len(pts) >= 8:
            centre, radius = fit_circle(pts)
            out[i] = arc_error(pts[0], pts[-1], centre, radius, target)
    return out


def nominal_jacobian(sims: NominalArcs, arc_map: ArcMap, start_mm, target, params, config: ArcFineTuneConfig):
    """d residual / d numbers (5, 4) of the nominal simulator at one start, forward differences."""
    h = config.probe * PARAM_SCALE
    rows = np.vstack([params, params + np.diag(h)])
    r = simulated_errors(sims, arc_map, sims.sheet.joints_for, start_mm, target, rows)
    return (r[1:] - r[0]).T / h


def gauss_newton_step(J: np.ndarray, r: np.ndarray, config: ArcFineTuneConfig) -> np.ndarray:
    """The damped Gauss-Newton change (4,) of the numbers from the measured rows of r (NaN rows skipped)."""
    rows = np.isfinite(r) & np.all(np.isfinite(J), axis=1)
    if rows.sum() < 2:
        return np.zeros(4)
    A = J[rows] * PARAM_SCALE  # in units of the box
    H = A.T @ A
    step = -np.linalg.solve(H + config.damping * np.trace(H) / 4 * np.eye(4), A.T @ r[rows])
    step *= min(1.0, config.max_step / max(np.abs(step).max(), 1e-12))
    return step * PARAM_SCALE


def fine_tune_arcs(
    prior: ArcMap, executor, joints_for, config: ArcFineTuneConfig = ArcFineTuneConfig(), seed: int = 0,
    quiet: bool = True,
) -> tuple[ArcMap, dict]:  # fmt: skip
    """The prior arc map's numbers corrected on the robot behind `executor` (a BoardExecutor: its
    `measure_arc` draws one arc and says what the robot measured). joints_for: the robot's calibration.
    Returns the map and a log: per round the arcs and their measured errors (mean, p95, max)."""
    arc_map = copy.deepcopy(prior)
    arc_map.meta = {**prior.meta, "fine_tuned": True, "prior_params": prior.params.tolist()}
    sims = NominalArcs(prior.sheet_mm)
    rng = np.random.default_rng([seed, 2023])
    shapes = ArcLearnConfig(radii_mm=config.radii_mm, sweeps_deg=config.sweeps_deg)
    per_round = [len(a) for a in np.array_split(np.arange(config.max_strokes), config.rounds)]
    rounds = []
    try:
        with tqdm(total=config.max_strokes, desc="fine-tune arcs on the robot", unit="arc", disable=quiet) as bar:
            for n_arcs in per_round:
                starts, steps, errors = [], [], []
                for _ in range(n_arcs):
                    start, target, offsets = _free_arc(executor, prior.sheet_mm, rng, shapes)
                    params = arc_map.params_at(start)
                    program = arc_map.program_for(target)
                    alphas = arc_map.plan(start, target, joints_for, params=params, program=program)
                    seen = executor.measure_arc(start, alphas, program, offsets)
                    r = arc_error(seen.start_mm, seen.end_mm, seen.centre_mm, seen.radius_mm, target)
                    if not config.use_centre:
                        r[:2] = np.nan
                    J = nominal_jacobian(sims, arc_map, seen.start_mm, target, params, config)
                    starts.append(np.asarray(seen.start_mm, float))
                    steps.append(config.gain * gauss_newton_step(J, r, config))
                    errors.append(r)
                    bar.update(1)
                _spread(arc_map, np.array(starts), np.array(steps), config)
                rounds.append(_round_log(np.array(errors)))
    finally:
        sims.close()
    cfg = {k: list(v) if isinstance(v, tuple) else v for k, v in asdict(config).items()}
    return arc_map, {"config": cfg, "rounds": rounds}


def _free_arc(executor, sheet_mm, rng, shapes: ArcLearnConfig, tries: int = 100):
    """(start, target, path offsets) of a training arc the executor finds room for, wholly on the sheet."""
    low, high = np.full(2, MARGIN_MM / 2), np.asarray(sheet_mm, float) - MARGIN_MM / 2
    for _ in range(tries):
        target = training_arcs(np.asarray(sheet_mm, float) / 2, sheet_mm, rng, 1, shapes)[0]
        offsets = arc_points(np.zeros(2), *target, np.linspace(0.0, 1.0, 90))
        start = executor.free_start(offsets, rng)
        if np.all((start + offsets >= low) & (start + offsets <= high)):
            return start, target, offsets
    raise CpgdrawError(f"no room on the {sheet_mm} mm sheet for a training arc in {tries} tries")


def _spread(arc_map: ArcMap, starts: np.ndarray, steps: np.ndarray, config: ArcFineTuneConfig) -> None:
    """Each start's numbers move by the kernel-weighted mean of the round's steps (in place)."""
    d2 = np.sum((arc_map.nodes_mm[:, None] - starts[None]) ** 2, axis=2)
    w = np.exp(-d2 / (2 * config.kernel_mm**2))  # (nodes, arcs)
    arc_map.params = np.clip(arc_map.params + (w @ steps) / (w.sum(axis=1, keepdims=True) + config.shrink),
                             PARAM_LOW, PARAM_HIGH)  # fmt: skip


def _round_log(errors: np.ndarray) -> dict:
    def stats(x):
        x = x[np.isfinite(x)]
        if len(x) == 0:
            return {"mean": float("nan"), "p95": float("nan"), "max": float("nan")}
        return {"mean": float(np.mean(x)), "p95": float(np.percentile(x, 95)), "max": float(np.max(x))}

    return {
        "arcs": len(errors),
        "seen": int(np.isfinite(errors[:, 2]).sum()),
        "centre_error_mm": stats(np.linalg.norm(errors[:, :2], axis=1)),
        "radius_error_mm": stats(np.abs(errors[:, 2])),
        "end_error_mm": stats(np.linalg.norm(errors[:, 3:], axis=1)),
    }
