"""What the single and the vector NaoDrawLine env share: reset options, observations, info. One implementation."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
from gymnasium import spaces

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import PAPER_ANGLES_DEG, InkTrace, wrap_deg
from cpgdraw.envs.scene import MARGIN_MM, SheetFrame
from cpgdraw.envs.simulator import ALPHA_MAX, DELTA_MAX_S, RHO_MAX, StrokeBatch, StrokeSimulator

OPTION_KEYS = ("start_mm", "start_joint_rad", "target", "keep_ink")
DEFAULT_LENGTHS_MM = (15.0, 25.0)


@dataclass(frozen=True)
class Episodes:
    """The starts (n, 2) rad and targets (n, 2) = (angle_deg, length_mm) of n episodes about to begin."""

    q_start: np.ndarray
    targets: np.ndarray
    keep_ink: bool


def check_option_keys(options: dict[str, Any] | None, known: tuple[str, ...]) -> dict[str, Any]:
    """A copy of reset options with known keys only, one start given at most, keep_ink a bool."""
    if options is not None and not isinstance(options, Mapping):
        raise CpgdrawError(f"reset options must be a dict of {', '.join(known)}; got a {type(options).__name__}")
    options = dict(options or {})
    unknown = set(options) - set(known)
    if unknown:
        raise CpgdrawError(f"unknown reset option(s) {sorted(unknown)}; known: {', '.join(known)}")
    if "start_mm" in options and "start_joint_rad" in options:
        raise CpgdrawError("give start_mm or start_joint_rad, not both")
    keep_ink = options.get("keep_ink", False)  # a truthy string such as "no" is refused, not taken as True
    if not isinstance(keep_ink, bool | np.bool_):
        raise CpgdrawError(f"keep_ink must be True or False, got {keep_ink!r}")
    return options


def parse_options(
    options: dict[str, Any] | None, n: int | None, sim: StrokeSimulator, rng: np.random.Generator, lengths_mm
) -> Episodes:
    """Validate reset options and draw what is missing at random.

    n=None: one env, each option one row (2,); n: a vector env, each option (n, 2). A missing start is
    uniform >= MARGIN_MM inside the sheet; a missing target one of the paper's 8 directions x lengths_mm.
    """
    options = check_option_keys(options, OPTION_KEYS)
    keep_ink = options.get("keep_ink", False)
    rows = 1 if n is None else n

    def table(key: str) -> np.ndarray:
        value = np.asarray(options[key], dtype=float)
        want = (2,) if n is None else (n, 2)
        if value.shape != want:
            raise CpgdrawError(f"{key} must have shape {want}, got {value.shape}")
        return value.reshape(rows, 2)

    if "start_joint_rad" in options:
        q = np.array([validate_start_joints(r, sim) for r in table("start_joint_rad")])
    else:
        if "start_mm" in options:
            starts = table("start_mm")
        else:
            sheet = sim.sheet
            starts = rng.uniform(MARGIN_MM, np.array([sheet.width_mm, sheet.height_mm]) - MARGIN_MM, size=(rows, 2))
        q = np.array([start_joints_for(r, sim.sheet) for r in starts])
    if "target" in options:
        targets = np.array([validate_target(r) for r in table("target")])
    else:
        angles = np.asarray(PAPER_ANGLES_DEG)[rng.integers(len(PAPER_ANGLES_DEG), size=rows)]
        lengths = np.asarray(lengths_mm, dtype=float)[rng.integers(len(lengths_mm), size=rows)]
        targets = np.stack([angles, lengths], axis=1)
    return Episodes(q, targets, bool(keep_ink))


MAX_LENGTH_MM = 80.0  # no line on the reachable sheet is longer
MAX_DURATION_S = 5.0  # a stroke is one CPG action of about a second; longer ones only cost time


def check_lengths(lengths_mm) -> tuple[float, ...]:
    """Target lengths of random episodes: one or more numbers in (0, MAX_LENGTH_MM] mm."""
    try:
        lengths = tuple(float(v) for v in lengths_mm)
    except (TypeError, ValueError):
        raise CpgdrawError(f"lengths_mm must be numbers in (0, {MAX_LENGTH_MM:g}] mm, got {lengths_mm!r}") from None
    if not lengths or not all(np.isfinite(v) and 0 < v <= MAX_LENGTH_MM for v in lengths):
        raise CpgdrawError(f"lengths_mm must be one or more numbers in (0, {MAX_LENGTH_MM:g}] mm, got {lengths_mm!r}")
    return lengths


def check_durations(duration_s, settle_s) -> None:
    for name, v, hi in (("duration_s", duration_s, MAX_DURATION_S), ("settle_s", settle_s, 1.0)):
        if not (isinstance(v, int | float) and np.isfinite(v) and 0 < v <= hi):
            raise CpgdrawError(f"{name} must be in (0, {hi:g}] s, got {v!r}")


# the one table of env ids and their action dimensions (envs/__init__.py registers them)
ENV_ID = "NaoDrawLine-v0"  # the paper's action: two signed alphas
ENV_ID_V1 = "NaoDrawLine-v1"  # straight lines: two alphas, then rho and delta (the joints' relative timing)
ARC_ENV_ID = "NaoDrawArc-v0"  # one circular arc: a plateau and 10 quiescent chains per joint
ACTION_DIMS = {ENV_ID: 2, ENV_ID_V1: 4}  # the line envs' actions


def action_bounds(action_dim: int) -> np.ndarray:
    """|action| bound per component: alphas within ALPHA_MAX; v1's rho within RHO_MAX, delta within DELTA_MAX_S."""
    if action_dim not in (2, 4):
        raise CpgdrawError(f"an action has 2 (v0) or 4 (v1) components, got {action_dim}")
    return np.array([ALPHA_MAX, ALPHA_MAX, RHO_MAX, DELTA_MAX_S][:action_dim])


def make_spaces(action_dim: int = 2) -> tuple[spaces.Box, spaces.Box]:
    """(action_space, observation_space) of one stroke, as tabled in the env docstrings (v0: 2, v1: 4)."""
    bound = action_bounds(action_dim)
    action = spaces.Box(-bound, bound, dtype=np.float64)
    low = np.array([-1000.0, -1000.0, -1.0, -1.0, 0.0, -np.pi, -np.pi])
    high = np.array([1000.0, 1000.0, 1.0, 1.0, 1000.0, np.pi, np.pi])
    return action, spaces.Box(low, high, dtype=np.float64)


def observation(tip_mm: np.ndarray, q_roll: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Observations (n, 7) from the pen-tip and joint sensors' readings and the targets (angle_deg, length_mm)."""
    a = np.radians(target[:, 0])
    return np.column_stack([tip_mm, np.cos(a), np.sin(a), target[:, 1], q_roll])


def real_array(values, what: str = "actions") -> np.ndarray:
    """values as float64; a complex array is refused (numpy would drop its imaginary part in silence)."""
    a = np.asarray(values)
    if np.iscomplexobj(a):
        raise CpgdrawError(f"{what} must be real numbers, got a complex array")
    try:
        return a.astype(np.float64)
    except (TypeError, ValueError):
        raise CpgdrawError(f"{what} must be numbers, got {values!r}") from None


def check_alphas(actions, shape: tuple[int, ...], space: spaces.Box) -> tuple[np.ndarray, np.ndarray]:
    """Finite actions of the given shape, clipped into the Box; returns (clipped, clipped-or-not per row)."""
    actions = real_array(actions)
    if actions.shape != shape or not np.all(np.isfinite(actions)):
        raise CpgdrawError(f"actions must be finite signed alphas of shape {shape}, got {actions!r}")
    alpha = np.clip(actions, space.low, space.high)
    return alpha, np.any((alpha != actions).reshape(-1, shape[-1]), axis=1)


def start_joints_for(start_mm, sheet: SheetFrame) -> np.ndarray:
    start = np.asarray(start_mm, dtype=float).reshape(-1)
    if start.shape != (2,) or not np.all(np.isfinite(start)):
        raise CpgdrawError(f"start_mm must be two finite numbers (x, y) in mm, got {start_mm!r}")
    if not sheet.contains(start):
        raise CpgdrawError(
            f"start_mm {start.tolist()} is outside {sheet.region()}; the pen can only start on the sheet"
        )
    q = sheet.joints_for(start)
    if np.any(np.isnan(q)):
        raise CpgdrawError(f"start_mm {start.tolist()} is out of the pen's reach; reachable: {sheet.region()}")
    return q


def validate_start_joints(q, sim: StrokeSimulator) -> np.ndarray:
    q = np.asarray(q, dtype=float).reshape(-1)
    low, high = sim.physics.ctrl_low, sim.physics.ctrl_high
    if q.shape != (2,) or not np.all(np.isfinite(q)) or np.any(q < low) or np.any(q > high):
        raise CpgdrawError(
            f"start_joint_rad must be (LShoulderRoll, LElbowRoll) within [{low[0]}, {high[0]}] x "
            f"[{low[1]}, {high[1]}] rad, got {q!r}"
        )
    tip = sim.sheet.pen_mm(q)
    if not sim.sheet.contains(tip):
        raise CpgdrawError(
            f"start_joint_rad {q.tolist()} puts the pen at {tip.round(1).tolist()} mm, outside {sim.sheet.region()}"
        )
    return q


def validate_target(target) -> np.ndarray:
    t = np.asarray(target, dtype=float).reshape(-1)
    if t.shape != (2,) or not np.all(np.isfinite(t)) or t[1] <= 0:
        raise CpgdrawError(f"target must be (angle_deg, length_mm) with length_mm > 0, got {target!r}")
    return np.array([float(wrap_deg(t[0])), t[1]])


def batch_info(batch: StrokeBatch, targets: np.ndarray) -> dict[str, Any]:
    """The documented info keys as arrays over the strokes of a batch (trace_mm an object array)."""
    m = batch.measure
    traces = np.empty(len(m.traces), dtype=object)
    traces[:] = m.traces
    return {
        "angle_deg": m.angle_deg,
        "length_mm": m.length_mm,
        "start_mm": m.start_mm,
        "end_mm": m.end_mm,
        "trace_mm": traces,
        "angle_error_deg": wrap_deg(m.angle_deg - targets[:, 0]),
        "length_error_mm": m.length_mm - targets[:, 1],
        "f1": batch.f1,
        "f2": batch.f2,
        "straightness_mm": m.straightness_mm,
        "chord_deviation_mm": m.deviation_mm,
        "joint_limit_hit": batch.joint_limit_hit,
        "sim_steps": np.full(len(targets), batch.sim_steps),
    }


def row_info(info: dict[str, Any], i: int) -> dict[str, Any]:
    """Stroke i of a batch_info: numbers as Python floats, ints and bools, points as arrays, the trace as an
    InkTrace (so that Gymnasium's own vector envs can batch traces of different lengths)."""
    out = {}
    for key, values in info.items():
        v = values[i]
        out[key] = v.copy() if isinstance(v, np.ndarray) else v.item() if isinstance(v, np.generic) else v
    out["trace_mm"] = InkTrace(out["trace_mm"])
    return out
