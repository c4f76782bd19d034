"""This robot's dynamics, learned from its own strokes: a simulator that draws the way the robot does.

`draw_default` rehearses every line in the nominal simulator, aimed at the joints the calibration gives: the
calibration says where, the model only how. What the model cannot know is how this robot's servos move the
arm between the two: a weaker shoulder servo, a heavier gear train, dry friction and gear play bend each
stroke and stop it short (on the sampled variants the end lands 0.5 mm from the aimed joints and the stroke
bows 0.55 mm, both twice what the calibration leaves). Rehearsed in a simulator with the robot's own
dynamics, the lines of the study's figures land 0.19 mm from the figure where they landed 0.33 mm (variant 7).

So the robot draws learning lines (planned exactly as a drawing plans them, placed apart on the board by
`BoardExecutor`), and each gives what the robot itself senses of it: the encoders at its end, and the camera's
signed chord deviations at 1/4, 1/2, 3/4 (its bow). The dynamic parameters theta of a `RobotSpec` (per roll
joint: servo gain and armature scale, dry friction, gear play; the pen's friction on the board) are fitted
so that the simulator, from the same commanded start joints with the same action, ends and bows the same:

    r_i(theta) = [(q_end_model - q_end_read) / encoder step,  (dev_model - dev_seen) / sigma_dev]

by scipy's trust-region least squares with finite differences. The kinematics stay nominal (the calibration
places every stroke); nothing reads the simulator's truth.

A gate decides what is kept, from the robot's own measure: learning goes in rounds, each round's strokes
planned with the model kept so far and, before anything is fitted on them, used to judge the last round's fit
against the model it would replace (their residual RMS, held out). A fit that does not lower it is rolled back;
learning stops at the round budget, or when the kept model's held-out residual is at the measurement's noise
floor (the encoders' step and the camera's deviation noise), or after a rejected round. On the nominal NAO the
prior, the nominal model, is then never replaced by a worse one (tests/robot_learning/test_dynamics.py).
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.robot_learning.board import BoardExecutor
from cpgdraw.robot_learning.starts import InkCorrectedCalibration, self_corrected

ENCODER_STEP_RAD = 2 * np.pi / 4096  # the NAO's 12-bit encoders: the joint residuals' unit
# theta: log servo gain scale (2), log armature scale (2), friction in 0.01 N m (2), gear play in 0.1 deg (2),
# the pen's friction coefficient; bounds a little wider than any plausible NAO (envs.robot_spec's table)
THETA_LOW = np.array([-0.7, -0.7, -0.7, -0.7, 0.0, 0.0, 0.0, 0.0, 0.05])
THETA_HIGH = np.array([0.7, 0.7, 0.7, 0.7, 6.0, 6.0, 6.0, 6.0, 1.0])
THETA_NOMINAL = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, RobotSpec().pen_friction])


def spec_of(theta) -> RobotSpec:
    """The RobotSpec of parameters theta (see THETA_LOW): nominal kinematics, the fitted dynamics."""
    x = np.clip(np.asarray(theta, float), THETA_LOW, THETA_HIGH)
    return RobotSpec(
        servo_gain_scale=tuple(float(v) for v in np.exp(x[0:2])),
        armature_scale=tuple(float(v) for v in np.exp(x[2:4])),
        friction_nm=tuple(float(v) for v in 0.01 * x[4:6]),
        backlash_rad=tuple(float(v) for v in np.radians(0.1 * x[6:8])),
        pen_friction=float(x[8]),
    )


@dataclass(frozen=True)
class DynamicsConfig:
    """rounds x strokes_per_round learning lines at most (lengths in lengths_mm, any direction: up to the
    figures' longest lines, the X's 40 mm diagonals, which a model learned from 30 mm lines bowed 1 mm); sigma_dev_mm:
    the camera's deviation noise, the deviations' unit; noise_floor: the kept model's held-out residual RMS (in
    those units) at which learning stops; max_fits: residual evaluations per fit."""

    rounds: int = 4
    strokes_per_round: int = 60
    lengths_mm: tuple[float, float] = (8.0, 40.0)
    sigma_dev_mm: float = 0.1
    noise_floor: float = 1.2
    max_fits: int = 40
    wipes: int = 5

    def __post_init__(self):
        if not (1 <= self.rounds <= 20 and 4 <= self.strokes_per_round <= 500):
            raise CpgdrawError(f"rounds must be in [1, 20] and strokes_per_round in [4, 500], got {self}")
        if not (0 < self.lengths_mm[0] < self.lengths_mm[1] and self.sigma_dev_mm > 0 and self.max_fits >= 1):
            raise CpgdrawError("lengths_mm must be 0 < low < high, sigma_dev_mm > 0 and max_fits >= 1")


@dataclass(frozen=True)
class Samples:
    """Learning strokes as the robot sensed them: commanded start joints (n, 2), actions (n, k), encoders at
    the end (n, 2), camera chord deviations (n, 3) mm (NaN: hidden by old ink); for the self-calibration the
    encoders at pen-down (n, 2) and the ends of the camera's ink (n, 2, 2) mm (NaN: not seen whole)."""

    q_start: np.ndarray
    action: np.ndarray
    q_end: np.ndarray
    deviation_mm: np.ndarray
    q_down: np.ndarray
    seen_ends_mm: np.ndarray

    def __len__(self) -> int:
        return len(self.q_start)

    def __add__(self, other: Samples) -> Samples:
        return Samples(*(np.concatenate([a, b]) for a, b in zip(self.arrays, other.arrays)))

    @property
    def arrays(self) -> tuple[np.ndarray, ...]:
        return self.q_start, self.action, self.q_end, self.deviation_mm, self.q_down, self.seen_ends_mm

    def pairs(self, strokes: int | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(ink points (m, 2) mm, encoder readings (m, 2) rad) where the camera saw a stroke's ends (of the first
        `strokes` strokes; None: all): where the pen was when the encoders read q_down and q_end."""
        n = len(self) if strokes is None else strokes
        points = self.seen_ends_mm[:n].reshape(-1, 2)
        joints = np.stack([self.q_down[:n], self.q_end[:n]], axis=1).reshape(-1, 2)
        seen = np.all(np.isfinite(points), axis=1)
        return points[seen], joints[seen]


def residuals(theta, samples: Samples, sheet_mm, sigma_dev_mm: float = 0.1) -> np.ndarray:
    """r(theta): each stroke's end joints against its encoders (encoder steps) and its chord deviations against
    the camera's (sigma_dev_mm units; 0 where the camera could not see), the model stroked from the same
    commanded start with the same action."""
    sim = StrokeSimulator(make_sheet(sheet_mm), robot=spec_of(theta), nthread=2)
    try:
        q0 = samples.q_start
        batch = sim.run(sim.settle(q0), q0, samples.action)
    finally:
        sim.close()
    seen = np.isfinite(samples.deviation_mm)
    dev = np.where(seen, batch.measure.deviation_mm - np.nan_to_num(samples.deviation_mm), 0.0) / sigma_dev_mm
    return np.concatenate([((batch.final_qroll - samples.q_end) / ENCODER_STEP_RAD).ravel(), dev.ravel()])


def rms(theta, samples: Samples, sheet_mm, sigma_dev_mm: float = 0.1) -> float:
    """The robot's own measure of a model: the residuals' RMS over what was sensed."""
    r = residuals(theta, samples, sheet_mm, sigma_dev_mm)
    n_seen = 2 * len(samples) + int(np.isfinite(samples.deviation_mm).sum())
    return float(np.sqrt(np.sum(r**2) / max(n_seen, 1)))


def fit(samples: Samples, theta0, sheet_mm, config: DynamicsConfig = DynamicsConfig()) -> np.ndarray:
    """theta fitted to the samples from theta0 (least squares, finite differences of 5% steps)."""
    from scipy.optimize import least_squares  # here: scipy.optimize is a quarter second of every start

    out = least_squares(
        residuals, np.clip(theta0, THETA_LOW, THETA_HIGH), bounds=(THETA_LOW, THETA_HIGH), diff_step=0.05,
        max_nfev=config.max_fits, args=(samples, sheet_mm, config.sigma_dev_mm),
    )  # fmt: skip
    return out.x


@dataclass
class LearnedDynamics:
    """What `learn_dynamics` kept: theta (THETA_NOMINAL if no round paid), its spec, the rounds' log."""

    theta: np.ndarray
    strokes: int
    rounds: list[dict] = field(default_factory=list)
    seconds: float = 0.0
    samples: Samples | None = None

    def self_calibrated(self, calibration, strokes: int | None = None) -> InkCorrectedCalibration:
        """The calibration corrected by the learning strokes' ends (camera ink, encoders; the first `strokes`
        of them, None: all): `robot_learning.starts`' residual kernel, filled before the first stroke of a drawing
        instead of during it, its outliers dropped and its reach chosen by the pairs (`starts.self_corrected`)."""
        if self.samples is None:
            return InkCorrectedCalibration(calibration)
        return self_corrected(calibration, *self.samples.pairs(strokes))[0]

    @property
    def spec(self) -> RobotSpec:
        return spec_of(self.theta)

    @property
    def identified(self) -> bool:
        return not np.allclose(self.theta, THETA_NOMINAL)

    def to_dict(self) -> dict:
        return {"theta": self.theta.round(4).tolist(), "strokes": self.strokes, "identified": self.identified,
                "spec": self.spec.to_dict(), "rounds": self.rounds, "seconds": round(self.seconds, 1)}  # fmt: skip


def learning_lines(executor: BoardExecutor, planner, n: int, rng, lengths_mm) -> Samples:
    """n learning lines drawn and sensed: random direction and length, a start where the board has room,
    planned (rehearsed) as a drawing plans them: planner.stroke(a, b) -> a planned stroke with `program` and
    `action` (a drawing.planner.LinePlanner; handed in, as this room sits below drawing)."""
    rows = []
    while len(rows) < n:
        angle, length = float(rng.uniform(-180.0, 180.0)), float(rng.uniform(*lengths_mm))
        aim = (angle, length)
        a = executor.free_start(aim, rng)
        b = a + length * np.array([np.cos(np.radians(angle)), np.sin(np.radians(angle))])
        planned = planner.stroke(a, b)
        refused, drawn = executor.refused, executor.strokes
        stroke = executor.draw(a, planned.program, aim)
        if executor.refused > refused or executor.strokes == drawn:
            continue  # too fast for a NAO: never drawn, nothing sensed
        h = executor.history[-1]
        q_cmd = executor.start_joints(np.asarray(executor.placed_mm[-1]))
        dev = [np.nan if d is None else d for d in h["deviation_mm"]]
        ends = np.asarray(stroke.seen_ends_mm, float) if stroke.visible else np.full((2, 2), np.nan)
        rows.append((q_cmd, planned.action, h["joints_rad"][1], dev, h["joints_rad"][0], ends))
    return Samples(*(np.array(col, float) for col in zip(*rows)))


def learn_dynamics(executor: BoardExecutor, make_planner, config: DynamicsConfig = DynamicsConfig(),
                   seed: int = 0, progress=None) -> LearnedDynamics:  # fmt: skip
    """The robot's dynamics learned in gated rounds (module docstring). make_planner(spec): a LinePlanner
    whose rehearsal runs in a simulator of that RobotSpec (the learning lines are planned with the model kept
    so far, as the drawing would plan them)."""
    t0, rng, sheet = time.perf_counter(), np.random.default_rng(seed), executor.sheet_mm
    kept, candidate, data, log = THETA_NOMINAL.copy(), None, None, []
    for k in range(config.rounds):
        planner = make_planner(spec_of(kept))
        try:
            new = learning_lines(executor, planner, config.strokes_per_round, rng, config.lengths_mm)
        finally:
            planner.rehearsal.close()
        entry = {"round": k + 1, "strokes": len(new)}
        held_kept = rms(kept, new, sheet, config.sigma_dev_mm)  # new strokes: held out from every fit so far
        entry["kept_rms"] = round(held_kept, 3)
        if candidate is not None:
            held_cand = rms(candidate, new, sheet, config.sigma_dev_mm)
            entry["candidate_rms"] = round(held_cand, 3)
            entry["kept_candidate"] = bool(held_cand < held_kept)
            if held_cand < held_kept:
                kept, held_kept = candidate, held_cand
        data = new if data is None else data + new
        log.append(entry)
        if progress is not None:
            progress(entry)
        if held_kept <= config.noise_floor or (candidate is not None and not entry["kept_candidate"]):
            entry["stopped"] = "at the noise floor" if held_kept <= config.noise_floor else "a round did not pay"
            break
        if k + 1 < config.rounds:
            candidate = fit(data, kept, sheet, config)
    return LearnedDynamics(kept, int(len(data)), log, time.perf_counter() - t0, data)
