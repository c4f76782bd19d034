"""The simulation core: settle the pen at a start, run CPG strokes in batches with mujoco.rollout.

Everything that evaluates a stroke (the single env, the vector env, the GA, the transfer loop) goes
through `StrokeSimulator`, so they agree to the bit: same initial states, same warm start, same controls.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field

import mujoco
import numpy as np
from mujoco import rollout

from cpgdraw import cpg
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import PENALTY, LineMeasure, measure_lines, objectives
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import Physics, SheetFrame, load_model, make_sheet

ALPHA_MAX = 0.4  # |alpha*| bound of the action space: g (MN_F - MN_E) then spans ~1.6 rad, a roll joint's range
RHO_MAX = 1.0  # v1: |rho| bound, the elbow CPG up to twice as fast or slow as the shoulder's
DELTA_MAX_S = 0.1  # v1: |delta| bound in s; the straightest lines need under 0.03 s
FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


@dataclass(frozen=True)
class StrokeConfig:
    """One stroke: settle at the start, then one CPG action of `duration_s` seconds.

    ink_gap_mm: a sample is inked when the tip is within this height of the board (a felt tip's give;
        the sliding tip hops by up to ~0.15 mm in the fastest strokes, and a real marker keeps marking).
    limit_margin_rad: a roll joint closer than this to its limit counts as a joint-limit hit.
    """

    duration_s: float = 1.0
    settle_s: float = 0.05
    pattern: str = "plateau"
    cpg: cpg.CPGConfig = field(default_factory=cpg.CPGConfig)
    ink_gap_mm: float = 0.2
    limit_margin_rad: float = 1e-3


@dataclass(frozen=True)
class StrokeBatch:
    """Results of n strokes. `measure` holds the lines; the rest are per-stroke arrays."""

    measure: LineMeasure
    f1: np.ndarray
    f2: np.ndarray
    joint_limit_hit: np.ndarray
    final_state: np.ndarray  # (n, nstate)
    final_qroll: np.ndarray  # (n, 2) rad, the roll joints' last sensor reading
    final_tip_mm: np.ndarray  # (n, 2) the pen tip's last sensor reading, sheet mm
    sim_steps: int
    states: np.ndarray | None = None  # (n, T, nstate) when recorded, for rendering
    inked: np.ndarray | None = None  # (n, T) when recorded
    tip_mm: np.ndarray | None = None  # (n, T, 2) when recorded


class StrokeSimulator:
    """Batched stroke evaluation on one scene; one MjData per thread (`nthread` defaults to the cores)."""

    def __init__(
        self,
        sheet: SheetFrame | None = None,
        config: StrokeConfig = StrokeConfig(),
        nthread: int | None = None,
        robot: RobotSpec | None = None,
    ):
        self.sheet = sheet or make_sheet()
        self.config = config
        self.robot = robot or RobotSpec.nominal()  # the simulator's secret: never handed to a learner
        self.model = load_model(self.sheet, self.robot)
        self.physics = Physics(self.model)
        self.nthread = max(1, nthread or os.cpu_count() or 1)
        self._datas = [mujoco.MjData(self.model) for _ in range(self.nthread)]
        self._pool = rollout.Rollout(nthread=self.nthread if self.nthread > 1 else 0)
        dt = self.model.opt.timestep
        self.n_steps = int(round(config.duration_s / dt))
        self.latency_steps = int(round(self.robot.latency_s / dt))
        self.settle_steps = max(1, int(round(config.settle_s / dt)))
        self.times = np.arange(self.n_steps) * dt  # ctrl of step k acts from t_k = k dt (t = 0: pulse onset)
        self.nstate = mujoco.mj_stateSize(self.model, FULL)
        self._scratch = mujoco.MjData(self.model)
        self._buffers: dict[tuple[int, int], tuple[np.ndarray, np.ndarray, np.ndarray]] = {}
        self.tip_radius_mm = 1000.0 * float(self.model.geom_size[self.model.geom("pen_tip").id, 0])
        cpg.joint_offsets(np.zeros(1), self.times, config.pattern, config.cpg)  # fill the RG cache once

    def close(self) -> None:
        self._pool.close()

    # -- states -------------------------------------------------------------------------------------
    def posed_states(self, q_start: np.ndarray, link_lag: np.ndarray | None = None) -> np.ndarray:
        """Physics states at rest with the roll joints at q_start and the pen tip just touching the board;
        link_lag (n, 2): where gear play leaves each link relative to its rotor (None: centred)."""
        q_start = np.atleast_2d(q_start)
        out = np.empty((len(q_start), self.nstate))
        d = self._scratch
        for i, q in enumerate(q_start):
            self.physics.pose(d, q, forward=False, link_lag=None if link_lag is None else link_lag[i])
            mujoco.mj_getState(self.model, d, out[i], FULL)
        return out

    def _rollout(self, states: np.ndarray, ctrl: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """One multi-threaded rollout into reused output buffers (valid until the next call)."""
        n, nstep = ctrl.shape[:2]
        key = (n, nstep)
        if key not in self._buffers:
            if len(self._buffers) > 8:
                self._buffers.clear()
            self._buffers[key] = (
                np.empty((n, nstep, self.nstate)),
                np.empty((n, nstep, self.model.nsensordata)),
                np.zeros((n, self.model.nv)),
            )
        state, sensordata, warm = self._buffers[key]
        # zero warm start for every rollout: results must not depend on what a thread ran before
        return self._pool.rollout(
            self.model,
            self._datas,
            np.ascontiguousarray(states),
            np.ascontiguousarray(ctrl),
            initial_warmstart=warm,
            state=state,
            sensordata=sensordata,
        )

    def settle(self, q_start: np.ndarray, readout: bool = False, link_lag: np.ndarray | None = None):
        """Pose the arm at q_start (n, 2) and let the pen settle on the board; returns states (n, nstate),
        and with readout=True also the pen tip (n, 2) mm and roll joints (n, 2) rad its sensors last read.
        link_lag: see `posed_states` (a robot with gear play lands differently by the way it came)."""
        q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
        ctrl = np.repeat(q_start[:, None, :], self.settle_steps, axis=1)
        state, sensordata = self._rollout(self.posed_states(q_start, link_lag), ctrl)
        final = state[:, -1].copy()
        final[:, 0] = 0.0  # the stroke's clock starts at the pulse onset
        if not readout:
            return final
        return (final, *self.readout(sensordata[:, -1]))

    def readout(self, sensordata: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Pen tip (..., 2) in sheet mm and roll joints (..., 2) rad from sensor rows (..., nsensordata)."""
        s = self.physics.sensor
        tip = sensordata[..., s["pen_tip_sheet"]][..., :2] * 1000.0
        q = np.concatenate([sensordata[..., s["LShoulderRoll"]], sensordata[..., s["LElbowRoll"]]], axis=-1)
        return tip, q

    def inked(self, sensordata: np.ndarray) -> np.ndarray:
        """True (...) where the pen lays ink, the tip within `ink_gap_mm` of the board; rows (..., nsensordata)."""
        height_mm = 1000.0 * sensordata[..., self.physics.sensor["pen_tip_sheet"]][..., 2] - self.tip_radius_mm
        return height_mm <= self.config.ink_gap_mm

    # -- strokes ------------------------------------------------------------------------------------
    def run(
        self,
        states: np.ndarray,
        q_start: np.ndarray,
        action: np.ndarray,
        target: np.ndarray | None = None,
        record: bool = False,
    ) -> StrokeBatch:
        """Run n strokes from settled `states`; target (n, 2) = (angle_deg, length_mm).

        action: the signed alphas (n, 2) of NaoDrawLine-v0, or alphas, rho and delta (n, 4) of v1.
        Without a target, f1 and f2 are NaN. With record=True the full state trajectory is kept.
        """
        q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
        action = np.atleast_2d(np.asarray(action, dtype=float))
        targets = cpg.joint_targets(action, q_start, self.times, self.config.pattern, self.config.cpg)
        return self.run_targets(states, targets, target, record)

    def run_targets(
        self, states: np.ndarray, targets: np.ndarray, target: np.ndarray | None = None, record: bool = False
    ) -> StrokeBatch:
        """Run n strokes from `states` with given joint-target trajectories (n, n_steps, 2) in rad: the
        CPG's (via `run`) or a baseline controller's. Measured exactly like a CPG stroke."""
        targets = np.asarray(targets, dtype=float)
        if targets.shape != (len(states), self.n_steps, 2):
            raise CpgdrawError(f"targets must have shape ({len(states)}, {self.n_steps}, 2), got {targets.shape}")
        low, high = self.physics.ctrl_low, self.physics.ctrl_high
        commanded_past_limit = np.any((targets < low) | (targets > high), axis=(1, 2))
        ctrl = np.clip(targets, low, high)
        if self.latency_steps:  # a command reaches the servo latency_steps later; until then the start holds
            k = min(self.latency_steps, self.n_steps)
            ctrl = np.concatenate([np.repeat(ctrl[:, :1], k, axis=1), ctrl[:, : self.n_steps - k]], axis=1)
        state, sensordata = self._rollout(states, ctrl)
        tip_mm, q_roll = self.readout(sensordata)
        inked = self.inked(sensordata)
        margin = self.config.limit_margin_rad
        at_limit = np.any((q_roll < low + margin) | (q_roll > high - margin), axis=(1, 2))
        limit_hit = commanded_past_limit | at_limit
        measure = measure_lines(tip_mm, inked)
        if target is None:
            f1 = f2 = np.full(len(states), np.nan)
        else:
            target = np.broadcast_to(np.asarray(target, dtype=float), (len(states), 2))
            f1, f2 = objectives(measure.angle_deg, measure.length_mm, target[:, 0], target[:, 1])
            bad = limit_hit | (measure.n_inked < 2)
            f1, f2 = np.where(bad, PENALTY, f1), np.where(bad, PENALTY, f2)
        return StrokeBatch(
            measure=measure,
            f1=f1,
            f2=f2,
            joint_limit_hit=limit_hit,
            final_state=state[:, -1].copy(),
            final_qroll=q_roll[:, -1].copy(),
            final_tip_mm=tip_mm[:, -1].copy(),
            sim_steps=self.n_steps,
            states=state.copy() if record else None,
            inked=inked if record else None,
            tip_mm=tip_mm if record else None,
        )

    def evaluate(
        self, q_start: np.ndarray, action: np.ndarray, target: np.ndarray | None = None, record: bool = False
    ) -> StrokeBatch:
        """Settle and stroke in one call; starts that repeat are settled once (a GA population)."""
        q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
        unique, inverse = np.unique(q_start, axis=0, return_inverse=True)
        states = self.settle(unique)[inverse.reshape(-1)]
        return self.run(states, q_start, action, target, record)
