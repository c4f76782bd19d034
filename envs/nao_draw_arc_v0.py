"""NaoDrawArc-v0: one episode = one circular arc drawn by one MLMP-CPG action (plateau + quiescent chains)."""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from gymnasium.utils import EzPickle

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.arc import ArcProgram, arc_targets
from cpgdraw.envs.arc_measure import (
    MAX_SWEEP_DEG,
    RADIUS_RANGE_MM,
    arc_points,
    arc_residual,
    measure_arcs,
    validate_arc,
)
from cpgdraw.envs.episode import check_option_keys, real_array, start_joints_for, validate_start_joints
from cpgdraw.envs.nao_draw_line_v0 import NaoDrawLineEnv
from cpgdraw.envs.scene import DEFAULT_SHEET_MM, MARGIN_MM
from cpgdraw.envs.simulator import ALPHA_MAX

ARC_OPTION_KEYS = ("start_mm", "start_joint_rad", "target", "keep_ink")
DEFAULT_ARCS = dict(radii_mm=(6.0, 10.0, 14.0), sweeps_deg=(120.0, 240.0, 360.0))


class NaoDrawArcEnv(NaoDrawLineEnv):
    """
    ## Description
    The paper's future work: "involving other CPG patterns such as quiescent, oscillatory, etc. to allow
    drawing shapes not only consisting of straight lines". One episode is one circular arc, drawn by ONE
    action of the MLMP-CPG in which each roll joint is driven by one plateau chain (its net displacement,
    as for a line, but with its RG 8 times slower) and 10 quiescent chains (RGs 1.5 times slower) whose
    current pulses start 0.11 s apart: each quiescent RG answers its pulse with a transient (section 2 of
    the paper), a bend in the joint's path; the joint's target is its start angle plus the sum of its
    chains (`cpg.arc`).
    Why these chains, against sustained oscillation with a phase lag and the almost-oscillatory pattern,
    is measured by `python benchmarks/arc_options.py` (README). A stroke lasts 1.6 s.

    ## Action Space
    `Box(-0.4, 0.4, (22,), float64)`: the signed alpha (eq 8) of every chain, interleaved by joint:

    | Num   | Action                                           | Min  | Max | Joint         |
    |-------|--------------------------------------------------|------|-----|---------------|
    | 0     | plateau chain of LShoulderRoll                   | -0.4 | 0.4 | LShoulderRoll |
    | 1     | plateau chain of LElbowRoll                      | -0.4 | 0.4 | LElbowRoll    |
    | 2k    | quiescent chain k (pulse at 0.11 (k - 1) s), SR | -0.4 | 0.4 | LShoulderRoll |
    | 2k+1  | quiescent chain k, ER                            | -0.4 | 0.4 | LElbowRoll    |

    for k = 1..10. Out-of-box actions are clipped (`info["action_clipped"]`), non-finite ones raise.

    ## Observation Space
    `Box(8,)`: pen tip (x, y) mm on the sheet, cos and sin of the target heading, the target radius (mm)
    and signed sweep (deg), then the roll joints (rad).

    ## Rewards
    -(RMS distance of the ink from the target arc at 24 equal arc-length fractions + the gap at its end),
    in mm, the target anchored where the stroke started; no ink or a joint-limit hit: -1000.

    ## Starting State
    The pen on the board at `start_mm` (default: uniform >= 10 mm inside the sheet); the target
    (heading_deg, radius_mm, sweep_deg) from the options, else one of 8 headings x radius {6, 10, 14} mm
    x sweep +-{120, 240, 360} deg that stays on the sheet.

    ## Episode End
    Every step terminates: one action, one arc.

    ## Reset options
    | Key               | Value                                                                   |
    |-------------------|-------------------------------------------------------------------------|
    | `start_mm`        | (x, y) on the sheet                                                     |
    | `start_joint_rad` | (LShoulderRoll, LElbowRoll) instead of start_mm                         |
    | `target`          | (heading_deg, radius_mm in [3, 25], sweep_deg in [-360, 360] and not 0) |
    | `keep_ink`        | True: the ink of earlier episodes stays on the rendered board           |

    ## Info (after step)
    `centre_mm`, `radius_mm`, `sweep_deg` of the circle fitted to the ink; `chamfer_mm` and
    `max_deviation_mm` of the ink against the target arc from the requested start; `rms_mm`, `end_gap_mm`
    (the reward's terms); `trace_mm` (the ink), `joint_limit_hit`, `action_clipped`, `alphas`.

    ## Arguments
    | argument      | default        | meaning                                              |
    |---------------|----------------|------------------------------------------------------|
    | `render_mode` | None           | "rgb_array" or "rgb_array_list" (frames across the stroke) |
    | `sheet_mm`    | (60.0, 60.0)   | sheet size, centred on the board, must be reachable  |
    | `camera`      | "overview"     | "overview", "nao_bottom" or "top"                    |
    | `width`       | 480            | render width in pixels                               |
    | `height`      | 360            | render height in pixels                              |
    | `robot`       | None           | an `envs.RobotSpec` variant (None: the nominal NAO) |
    | `slow_down`   | 1.0            | in [1, 3]: the program that many times slower        |

    slow_down runs the same program k times slower (every RG time scale, pulse onset and the stroke's
    duration: `ArcProgram.slowed`); `cpgdraw draw` slows arcs longer than 35 mm so that the pen's mean speed
    stays under 25 mm/s (`ArcMap.program_for`).

    ## Version History
    * v0: plateau + 10 quiescent chains per joint, 1.6 s strokes.
    """

    PROGRAM = ArcProgram()
    ACTION_DIM = PROGRAM.action_dim

    def __init__(
        self,
        render_mode: str | None = None,
        sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
        camera: str = "overview",
        width: int = 480,
        height: int = 360,
        robot=None,
        slow_down: float = 1.0,
    ):
        if not (np.isfinite(slow_down) and 1.0 <= slow_down <= 3.0):
            raise CpgdrawError(f"slow_down must be in [1, 3], got {slow_down}")
        self.program = self.PROGRAM if slow_down == 1.0 else self.PROGRAM.slowed(slow_down)
        super().__init__(render_mode=render_mode, sheet_mm=sheet_mm, duration_s=self.program.duration_s,
                         camera=camera, width=width, height=height, robot=robot)  # fmt: skip
        # pickles as its own arguments, not the line env's (EzPickle, which the line env set up)
        EzPickle.__init__(self, render_mode=render_mode, sheet_mm=sheet_mm, camera=camera, width=width,
                          height=height, robot=robot, slow_down=slow_down)  # fmt: skip
        self._target = np.array([0.0, RADIUS_RANGE_MM[0], 90.0])
        self._start_mm = self.sheet.centre_mm

    def _make_spaces(self) -> tuple[spaces.Box, spaces.Box]:
        bound = np.full(self.ACTION_DIM, ALPHA_MAX)
        low = np.array([-1000.0, -1000.0, -1.0, -1.0, 0.0, -MAX_SWEEP_DEG, -np.pi, -np.pi])
        high = np.array([1000.0, 1000.0, 1.0, 1.0, RADIUS_RANGE_MM[1], MAX_SWEEP_DEG, np.pi, np.pi])
        return spaces.Box(-bound, bound, dtype=np.float64), spaces.Box(low, high, dtype=np.float64)

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        gym.Env.reset(self, seed=seed)
        options = check_option_keys(options, ARC_OPTION_KEYS)
        if "start_joint_rad" in options:
            self._q_start = validate_start_joints(options["start_joint_rad"], self.sim)
            start = self.sheet.pen_mm(self._q_start)
        else:
            hi = np.array([self.sheet.width_mm, self.sheet.height_mm]) - MARGIN_MM
            start = (
                np.asarray(options["start_mm"], float)
                if "start_mm" in options
                else self.np_random.uniform(MARGIN_MM, hi)
            )
            self._q_start = start_joints_for(start, self.sheet)
        self._start_mm = np.asarray(start, float)
        self._target = validate_arc(options["target"]) if "target" in options else self._random_arc(self._start_mm)
        keep_ink = options.get("keep_ink", False)
        states, tip, q = self.sim.settle(self._q_start[None], readout=True)
        self._state, self._tip, self._qroll = states[0], tip[0], q[0]
        self._frames = []
        if self._renderer is not None and not keep_ink:
            self._renderer.clear_ink()
        if self.render_mode == "rgb_array_list":
            self._frames.append(self._render_state(self._state))
        self._awaiting_step = True
        return self._obs(), {"start_joint_rad": self._q_start.copy(), "target": self._target.copy()}

    def _random_arc(self, start: np.ndarray) -> np.ndarray:
        size = np.array([self.sheet.width_mm, self.sheet.height_mm])
        for _ in range(500):
            rng = self.np_random
            radius, sweep = rng.choice(DEFAULT_ARCS["radii_mm"]), rng.choice(DEFAULT_ARCS["sweeps_deg"])
            t = np.array([rng.integers(8) * 45.0, radius, rng.choice([-1, 1]) * sweep])
            pts = arc_points(start, *t, np.linspace(0, 1, 60))
            if np.all((pts >= 2.0) & (pts <= size - 2.0)):
                return t
        return np.array([0.0, RADIUS_RANGE_MM[0], 90.0])

    def step(self, action):
        self._begin_step()
        act = real_array(action).reshape(-1)
        if act.shape != (self.ACTION_DIM,) or not np.all(np.isfinite(act)):
            raise CpgdrawError(f"an arc action is {self.ACTION_DIM} finite alphas, got shape {act.shape}")
        clipped = np.clip(act, self.action_space.low, self.action_space.high)
        targets = arc_targets(clipped[None], self._q_start[None], self.sim.times, self.program)
        batch = self.sim.run_targets(self._state[None], targets, record=True)
        info = self._arc_info(batch)
        self._finish(batch)
        info.update(action_clipped=bool(np.any(clipped != act)), alphas=clipped.copy())
        return self._obs(), float(info["reward"]), True, False, info

    def _arc_info(self, batch) -> dict[str, Any]:
        tip, inked = batch.tip_mm, batch.inked
        m = measure_arcs(tip, inked, self._start_mm[None], self._target[None])
        d = np.linalg.norm(arc_residual(tip, inked, self._target[None]).reshape(-1, 2), axis=1)
        rms, gap = float(np.sqrt(np.mean(d**2))), float(d[-1])
        bad = bool(batch.joint_limit_hit[0]) or m.n_inked[0] < 3
        return {
            "centre_mm": m.centre_mm[0], "radius_mm": float(m.radius_mm[0]), "sweep_deg": float(m.sweep_deg[0]),
            "chamfer_mm": float(m.chamfer_mm[0]), "max_deviation_mm": float(m.max_deviation_mm[0]),
            "rms_mm": rms, "end_gap_mm": gap, "reward": -1000.0 if bad else -(rms + gap),
            "trace_mm": tip[0][inked[0]].copy(), "joint_limit_hit": bool(batch.joint_limit_hit[0]),
        }  # fmt: skip

    def _obs(self) -> np.ndarray:
        a = np.radians(self._target[0])
        return np.concatenate([self._tip, [np.cos(a), np.sin(a), self._target[1], self._target[2]], self._qroll])
