"""The coordination of curved strokes: plan one NaoDrawArc-v0 action per arc, anywhere on the sheet.

An arc's action has 2 (1 + n_bends) alphas; a lookup table over start, heading, radius and sweep would
need thousands of learned arcs. It is planned instead from what the robot has learned without a model:
1. the joint path of the arc, from the learned image -> joint calibration (paper 5.3) at points along it,
   timed by a minimum-jerk law over `move_s`;
2. per joint, the learned dynamics of the arm under the CPG: the servo follows its target late and short,
   the more so the faster the path turns, so the target is the path scaled by `gain` and pushed outward
   where it curves, against its acceleration (q0 + gain (q - q0) - accel d2q/dt2; a lead on dq/dt was
   tried first and learned to about zero); these four numbers are what `transfer.arc_learning` learns by
   drawing (GA at two starts, refinement at sample starts), interpolated over the sheet by distance IDW
   (eq 11, three nearest starts);
3. the CPG action whose motor program follows that target (`cpg.fit_arc_action`, the CPG's equations only).
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from pathlib import Path

import numpy as np

from cpgdraw import assets
from cpgdraw.assets import load_format, write_json
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.arc import ArcProgram, fit_arc_action
from cpgdraw.envs.arc_measure import arc_points, validate_arc
from cpgdraw.envs.episode import ARC_ENV_ID
from cpgdraw.transfer.idw import idw

FORMAT, VERSION = "cpgdraw.arc_map", 1
DEFAULT_ARC_MAP = "arc_map.json"
NOMINAL = np.array([1.0, 1.0, 0.0, 0.0])  # gain SR, ER; accel SR, ER (s^2): the target is the path itself
PARAM_NAMES = ("gain_sr", "gain_er", "accel_sr_s2", "accel_er_s2")
SLOW_STEP, MAX_SLOW = 0.25, 2.0


def minimum_jerk(x: np.ndarray) -> np.ndarray:
    """Progress 0 -> 1 along the arc at normalised times x (clipped to [0, 1]): 10x^3 - 15x^4 + 6x^5."""
    x = np.clip(x, 0.0, 1.0)
    return x**3 * (10 - 15 * x + 6 * x**2)


def arc_joint_path(start_mm, target, joints_for, times, move_s: float) -> np.ndarray:
    """The arc's joint path (T, 2) rad at `times`, timed by a minimum-jerk law over move_s.

    joints_for: sheet mm (n, 2) -> joint angles (n, 2), e.g. `Calibration.joints_for` (the learned one)."""
    pts = arc_points(start_mm, *target, minimum_jerk(np.asarray(times) / move_s))
    return np.asarray(joints_for(pts), dtype=float)


def compensated_offsets(q: np.ndarray, times, params) -> np.ndarray:
    """Joint target offsets (T, 2) rad for path q: gain (q - q0) - accel d2q/dt2, per joint."""
    gain, accel = np.asarray(params[:2]), np.asarray(params[2:])
    ddq = np.gradient(np.gradient(q, times, axis=0), times, axis=0)
    return gain * (q - q[0]) - accel * ddq


@dataclass
class ArcMap:
    """Learned arc dynamics params (m, 4) at starts nodes_mm (m, 2) on a sheet; `plan` gives an action."""

    nodes_mm: np.ndarray
    params: np.ndarray
    sheet_mm: tuple[float, float]
    program: ArcProgram = field(default_factory=ArcProgram)
    move_s: float = 1.4
    meta: dict = field(default_factory=dict)
    # a long arc is drawn slower, so that the pen's mean speed stays under this (its jerk falls as speed^5);
    # the slow-down goes in steps of SLOW_STEP up to MAX_SLOW, so that few stroke durations occur
    max_speed_mm_s: float = 25.0

    def __post_init__(self):
        self.nodes_mm = np.atleast_2d(np.asarray(self.nodes_mm, dtype=float))
        self.params = np.atleast_2d(np.asarray(self.params, dtype=float))
        if self.params.shape != (len(self.nodes_mm), 4) or not np.all(np.isfinite(self.params)):
            raise CpgdrawError(f"arc map params must be finite, shape ({len(self.nodes_mm)}, 4)")
        if not 0 < self.move_s <= self.program.duration_s:
            raise CpgdrawError(f"move_s must be in (0, {self.program.duration_s}] s, got {self.move_s}")

    def params_at(self, p_mm) -> np.ndarray:
        """Eq 11 over the three learned starts nearest p (exact at a learned start)."""
        p = np.asarray(p_mm, dtype=float)
        nearest = np.argsort(np.linalg.norm(self.nodes_mm - p, axis=1))[:3]
        return idw(self.nodes_mm[nearest], self.params[nearest], p)

    def slow_down(self, target) -> float:
        """How many times slower than `program` the arc target (heading, radius, sweep) is drawn (>= 1)."""
        length = np.radians(abs(target[2])) * target[1]
        k = length / (self.max_speed_mm_s * self.move_s)
        return float(np.clip(np.ceil(k / SLOW_STEP - 1e-9) * SLOW_STEP, 1.0, MAX_SLOW))

    def program_for(self, target) -> ArcProgram:
        """The program an arc target is drawn with: `program`, slowed for a long arc."""
        k = self.slow_down(validate_arc(target))
        return self.program if k == 1.0 else self.program.slowed(k)

    def plan(self, start_mm, target, joints_for, params=None, dt: float = 0.002, program=None) -> np.ndarray:
        """The action (2 n_chains,) for arc target (heading_deg, radius_mm, sweep_deg) from start_mm, for
        `program` (default: `program_for(target)`; its duration sets the motion's: move_s scaled alike)."""
        target = validate_arc(target)
        program = self.program_for(target) if program is None else program
        times = self.times(program, dt)
        p = self.params_at(start_mm) if params is None else np.asarray(params, float)
        q = arc_joint_path(start_mm, target, joints_for, times, self.move_s_for(program))
        return fit_arc_action(compensated_offsets(q, times, p), times, program)

    def times(self, program: ArcProgram, dt: float = 0.002) -> np.ndarray:
        return np.arange(int(round(program.duration_s / dt))) * dt

    def move_s_for(self, program: ArcProgram) -> float:
        """The motion's length in a (slowed) program: move_s scaled as its duration."""
        return self.move_s * program.duration_s / self.program.duration_s

    # -- files -----------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        pr = self.program
        return {
            "format": FORMAT,
            "version": VERSION,
            "env_id": ARC_ENV_ID,
            "sheet_mm": list(self.sheet_mm),
            "param_names": list(PARAM_NAMES),
            "nodes_mm": self.nodes_mm.tolist(),
            "params": self.params.tolist(),
            "move_s": self.move_s,
            "max_speed_mm_s": self.max_speed_mm_s,
            "program": {k: v for k, v in asdict(pr).items() if k != "cpg"},  # the CPG's constants are the code's
            "meta": self.meta,
        }

    def save(self, path: str | Path) -> None:
        write_json(path, self.to_dict())

    @classmethod
    def load(cls, path: str | Path) -> ArcMap:
        d = load_format(path, FORMAT, (VERSION,), "cpgdraw learn-arcs --out DIR (DIR/arc_map.json)")
        try:
            return cls(
                nodes_mm=np.array(d["nodes_mm"], float),
                params=np.array(d["params"], float),
                sheet_mm=tuple(float(v) for v in d["sheet_mm"]),
                program=ArcProgram(**d["program"]),
                move_s=float(d["move_s"]),
                meta=dict(d.get("meta", {})),
                max_speed_mm_s=float(d.get("max_speed_mm_s", 40.0)),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise CpgdrawError(f"corrupt arc map {path}: {e}") from None

    @classmethod
    def load_default(cls) -> ArcMap:
        return cls.load(assets.ASSETS_DIR / DEFAULT_ARC_MAP)
