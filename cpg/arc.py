"""Curved strokes from the MLMP-CPG (NaoDrawArc-v0): a plateau chain and a train of quiescent chains per joint.

The paper's future work: "involving other CPG patterns such as quiescent, oscillatory, etc. to allow
drawing shapes not only consisting of straight lines". A line is one plateau chain per joint: a step.
An arc needs each joint to move out and, for large sweeps, back: along a circle the roll angles are
smooth loops, not steps. Each joint therefore gets one plateau chain (its net displacement, as for a
line) and `n_bends` quiescent chains whose current pulses start one after the other through the
stroke; a quiescent RG answers its pulse with a transient (paper section 2), so each chain adds one bend
to the joint's path. The action is the signed alpha of every chain (eq 8). How this was chosen against
the oscillatory and almost-oscillatory patterns, by measurement, is in `benchmarks/arc_options.py`.

`fit_arc_action` is the inverse used for planning: the action whose motor program best follows a
desired joint path (least squares on the CPG's own equations, no robot model).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.motor import CPGConfig, joint_offsets, retimed_offsets


@dataclass(frozen=True)
class ArcProgram:
    """The chains of an arc stroke. The quiescent pulses start at `first_onset_s` + k `spacing_s`."""

    n_bends: int = 10
    first_onset_s: float = 0.0
    spacing_s: float = 0.11
    duration_s: float = 1.6  # the stroke: the bends' pulses start over its first 1 s
    bend_scale: float = 1.5  # the quiescent RGs run this many times slower: wider, smoother bends
    plateau_scale: float = 8.0  # the plateau RG runs this many times slower than a line's: a gradual step
    bend_pattern: str = "quiescent"
    cpg: CPGConfig = field(default_factory=CPGConfig)

    @property
    def n_chains(self) -> int:
        return 1 + self.n_bends

    @property
    def action_dim(self) -> int:
        return 2 * self.n_chains

    @property
    def onsets_s(self) -> np.ndarray:
        return self.first_onset_s + self.spacing_s * np.arange(self.n_bends)

    def slowed(self, k: float) -> ArcProgram:
        """The same program k times slower: every RG time scale, pulse onset and the stroke's duration."""
        if not (np.isfinite(k) and k > 0):
            raise CpgdrawError(f"a program's slow-down must be > 0, got {k}")
        return replace(self, first_onset_s=self.first_onset_s * k, spacing_s=self.spacing_s * k,
                       bend_scale=self.bend_scale * k, plateau_scale=self.plateau_scale * k,
                       duration_s=self.duration_s * k)  # fmt: skip


def chain_offsets(alpha: np.ndarray, times: np.ndarray, program: ArcProgram = ArcProgram()) -> np.ndarray:
    """Offsets (n, n_chains, T) of every chain alone; alpha (n, n_chains) signed alphas of one joint."""
    alpha = np.asarray(alpha, dtype=float)
    n = len(alpha)
    out = np.empty((n, program.n_chains, len(times)))
    if program.plateau_scale == 1.0:
        out[:, 0] = joint_offsets(alpha[:, 0], times, "plateau", program.cpg)
    else:
        scale = np.full(n, program.plateau_scale)
        out[:, 0] = retimed_offsets(alpha[:, 0], times, np.zeros(n), scale, "plateau", program.cpg)
    onset = np.tile(program.onsets_s, n)
    scale = np.full_like(onset, program.bend_scale)
    bends = retimed_offsets(alpha[:, 1:].reshape(-1), times, onset, scale, program.bend_pattern, program.cpg)
    out[:, 1:] = bends.reshape(n, program.n_bends, -1)
    return out


def arc_targets(action: np.ndarray, q_start: np.ndarray, times: np.ndarray, program: ArcProgram = ArcProgram()):
    """Motor program (n, T, 2) rad of arc actions (n, 2 n_chains): [plateau SR, plateau ER, bend 1 SR,
    bend 1 ER, ...]; each joint's target is its start angle plus the sum of its chains' outputs."""
    action = np.atleast_2d(np.asarray(action, dtype=float))
    q_start = np.atleast_2d(np.asarray(q_start, dtype=float))
    n = len(q_start)
    if action.shape != (n, program.action_dim) or q_start.shape[1] != 2:
        raise CpgdrawError(f"arc action must have shape ({n}, {program.action_dim}), got {action.shape}")
    if not np.all(np.isfinite(action)):
        raise CpgdrawError("arc action must be finite")
    per_joint = action.reshape(n, program.n_chains, 2).transpose(2, 0, 1).reshape(2 * n, program.n_chains)
    offsets = chain_offsets(per_joint, times, program).sum(axis=1).reshape(2, n, -1)
    return q_start[:, None, :] + offsets.transpose(1, 2, 0)


def fit_arc_action(
    offsets: np.ndarray, times: np.ndarray, program: ArcProgram = ArcProgram(), iterations: int = 4, ridge: float = 1e-6
) -> np.ndarray:
    """The action (2 n_chains,) whose motor program best follows desired joint offsets (T, 2) rad.

    Gauss-Newton on the CPG's equations (the chains' outputs are nearly linear in small alphas, so the
    first step, a ridge regression on the chains' unit responses, is already close)."""
    offsets = np.asarray(offsets, dtype=float)
    if offsets.shape != (len(times), 2):
        raise CpgdrawError(f"offsets must have shape ({len(times)}, 2), got {offsets.shape}")
    K, h = program.n_chains, 1e-4
    alpha = np.zeros((2, K))
    for _ in range(iterations):
        base = chain_offsets(alpha, times, program)  # (2, K, T)
        bumped = chain_offsets(alpha + h, times, program)
        J = ((bumped - base) / h).transpose(0, 2, 1)  # (2, T, K): each chain's output moves with its alpha only
        r = offsets.T - base.sum(axis=1)
        for j in range(2):
            A = J[j]
            step = np.linalg.solve(A.T @ A + ridge * np.trace(A.T @ A) * np.eye(K), A.T @ r[j])
            alpha[j] += step
    return alpha.T.reshape(-1)
