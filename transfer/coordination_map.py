"""CoordinationMap: the learned SOM with its alpha vectors; plans the signed alphas of any line."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from cpgdraw import assets
from cpgdraw.assets import load_format, write_json
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import ACTION_DIMS, ENV_ID, ENV_ID_V1, action_bounds
from cpgdraw.transfer.idw import angle_idw, enclosing_triangle, idw
from cpgdraw.transfer.som import grid_neighbours

FORMAT = "cpgdraw.coordination_map"
VERSION = 2  # 2 adds env_id (the env whose action the map plans); version-1 files plan NaoDrawLine-v0
DEFAULT_MAP = "coordination_map.json"


def _bounds(k: int) -> tuple[np.ndarray, np.ndarray]:
    b = action_bounds(k)
    return -b, b


def _coupling(alphas: np.ndarray) -> np.ndarray:
    """w = alpha_SR alpha_ER / |alpha|: how much a change of the joints' relative timing bends the path.

    Retiming one joint against the other moves the joint path off its chord by about
    timing x dq_SR dq_ER / |dq| (the two joints' progress differs by timing x speed), so a line whose one
    joint barely moves needs a huge timing for a small bend, and the timing a line needs jumps between
    directions. The bend it makes, timing x w, varies smoothly: maps interpolate that."""
    a1, a2 = alphas[..., 0], alphas[..., 1]
    w = a1 * a2 / np.sqrt(a1**2 + a2**2 + 1e-12)
    return np.where(np.abs(w) < 1e-6, np.where(w < 0, -1e-6, 1e-6), w)


def to_moments(actions: np.ndarray) -> np.ndarray:
    """v1 actions (..., 4) -> (alphas, rho w, delta w): the form in which they interpolate (see _coupling)."""
    actions = np.array(actions, dtype=float)
    if actions.shape[-1] == 4:
        actions[..., 2:] *= _coupling(actions)[..., None]
    return actions


def from_moments(moments: np.ndarray, clip: bool = True) -> np.ndarray:
    """Inverse of to_moments; the timing is clipped to the action space (a line whose one joint would have to
    move out and back asks for more timing than there is: it is drawn with the most there is)."""
    actions = np.array(moments, dtype=float)
    if actions.shape[-1] == 4:
        actions[..., 2:] /= _coupling(actions)[..., None]
        if clip:
            actions[..., 2:] = np.clip(actions[..., 2:], -action_bounds(4)[2:], action_bounds(4)[2:])
    return actions


@dataclass
class CoordinationMap:
    """SOM neurons (sheet mm) with an action for every learned (length, angle); plans any line.

    alphas: (n_neurons, n_lengths, n_angles, k), NaN where a neuron is untrained; k = 2 (the signed
    alphas, env_id NaoDrawLine-v0) or 4 (alphas, rho, delta: NaoDrawLine-v1).
    """

    weights: np.ndarray
    grid_shape: tuple[int, int]
    alphas: np.ndarray
    angles_deg: np.ndarray
    lengths_mm: np.ndarray
    sheet_mm: tuple[float, float]
    method: str = "paper"
    meta: dict = field(default_factory=dict)
    env_id: str = ENV_ID  # after meta: positional construction of v0 maps stays as it was
    # a fine-tuned map's corrections (neurons, lengths, angles, k) in action space, added to what the neurons
    # plan (transfer.fine_tune); None: none. The decision to draw a line in pieces stays the neurons'.
    corrections: np.ndarray | None = None

    def __post_init__(self):
        self.weights = np.asarray(self.weights, dtype=float)
        self.alphas = np.asarray(self.alphas, dtype=float)
        self.angles_deg = np.asarray(self.angles_deg, dtype=float)
        self.lengths_mm = np.asarray(self.lengths_mm, dtype=float)
        n = self.grid_shape[0] * self.grid_shape[1]
        if self.env_id not in ACTION_DIMS:
            raise CpgdrawError(f"unknown env_id {self.env_id!r}; valid: {', '.join(ACTION_DIMS)}")
        expected = (n, len(self.lengths_mm), len(self.angles_deg), ACTION_DIMS[self.env_id])
        if self.weights.shape != (n, 2) or self.alphas.shape != expected:
            raise CpgdrawError(
                f"map arrays have shapes {self.weights.shape}, {self.alphas.shape}; expected ({n}, 2), {expected}"
            )
        if not self.trained.any():
            raise CpgdrawError("the map has no trained neuron")
        if len(np.unique(self.lengths_mm)) != len(self.lengths_mm) or not np.all(self.lengths_mm > 0):
            raise CpgdrawError(f"the map's lengths must be positive and differ, got {self.lengths_mm.tolist()}")
        if not np.all(np.isfinite(self.alphas[self.trained])) or not np.all(np.isfinite(self.weights)):
            raise CpgdrawError("the map holds non-finite alphas or neuron weights")
        if self.corrections is not None:
            self.corrections = np.asarray(self.corrections, dtype=float)
            if self.corrections.shape != expected or not np.all(np.isfinite(self.corrections)):
                raise CpgdrawError(f"map corrections must be finite with shape {expected}")

    @property
    def trained(self) -> np.ndarray:
        return ~np.isnan(self.alphas.reshape(len(self.alphas), -1)).any(axis=1)

    # -- estimation -----------------------------------------------------------------------------------
    def estimate(self, start_mm) -> tuple[np.ndarray, str]:
        """Actions (n_lengths, n_angles, k) at a start: eq 11 over the enclosing triangle, else the nearest."""
        moments, how = self._estimate_moments(start_mm)
        return from_moments(moments), how

    def _estimate_moments(self, start_mm) -> tuple[np.ndarray, str]:
        p = self._check_start(start_mm)
        tri = enclosing_triangle(p, self.weights, self.trained, lambda v: grid_neighbours(self.grid_shape, v))
        if tri is not None:
            idx = list(tri)
            return idw(self.weights[idx], to_moments(self.alphas[idx]), p), "idw"
        idx = np.flatnonzero(self.trained)
        nearest = idx[np.argmin(np.linalg.norm(self.weights[idx] - p, axis=1))]
        return to_moments(self.alphas[nearest]), "nearest"

    def plan(self, start_mm, angle_deg: float, length_mm: float) -> np.ndarray:
        """The action for a line of any angle and length from a start on the sheet: the signed alphas
        (alpha*_SR, alpha*_ER), and for a v1 map also (rho, delta), interpolated the same way; plus a
        fine-tuned map's corrections, interpolated alike."""
        action = from_moments(self._plan_moments(start_mm, angle_deg, length_mm))
        if self.corrections is None:
            return action
        return np.clip(action + self._plan_correction(start_mm, angle_deg, length_mm), *_bounds(len(action)))

    def _plan_correction(self, start_mm, angle_deg: float, length_mm: float) -> np.ndarray:
        """The corrections at a line, interpolated as the neurons' actions are (eq 11, eq 12, length)."""
        p = self._check_start(start_mm)
        tri = enclosing_triangle(p, self.weights, self.trained, lambda v: grid_neighbours(self.grid_shape, v))
        if tri is not None:
            per_length = idw(self.weights[list(tri)], self.corrections[list(tri)], p)
        else:
            idx = np.flatnonzero(self.trained)
            per_length = self.corrections[idx[np.argmin(np.linalg.norm(self.weights[idx] - p, axis=1))]]
        by_length = np.array([angle_idw(angle_deg, self.angles_deg, c) for c in per_length])
        return self._scale_length(by_length, float(length_mm))

    def straight_in_one(self, start_mm, angle_deg: float, length_mm: float, margin: float = 0.8) -> bool:
        """Whether one action can draw the line straight: False when a v1 map asks for more than `margin` of
        the timing the action space has (a line on which one joint would have to move out and back: near the
        bound the learned timings are few and the stroke misses its angle). Always True for v0 maps."""
        if self.env_id != ENV_ID_V1:
            return True
        timing = from_moments(self._plan_moments(start_mm, angle_deg, length_mm), clip=False)[2:]
        return bool(np.all(np.abs(timing) <= margin * action_bounds(4)[2:]))

    def _plan_moments(self, start_mm, angle_deg: float, length_mm: float) -> np.ndarray:
        if not np.isfinite(angle_deg):
            raise CpgdrawError(f"angle_deg must be finite, got {angle_deg}")
        if not (np.isfinite(length_mm) and length_mm > 0):
            raise CpgdrawError(f"length_mm must be > 0, got {length_mm}")
        per_length, _ = self._estimate_moments(start_mm)  # v1 timing as moments: they interpolate smoothly
        by_length = np.array([angle_idw(angle_deg, self.angles_deg, a) for a in per_length])  # eq 12 over directions
        action = self._scale_length(by_length, float(length_mm))
        action[:2] *= self._chord_lambda(float(angle_deg))  # the alphas' magnitude sets the length, not the timing
        return action

    def _chord_lambda(self, angle_deg: float) -> float:
        """Length correction for eq 12 between two learned directions. Locally the stroke is about linear in
        alpha, so the IDW of two alphas draws the IDW of their two displacement vectors, which is shorter
        than either (a chord: 7.6% at 22.5 deg between directions 45 deg apart). lambda undoes that."""
        unit = np.stack([np.cos(np.radians(self.angles_deg)), np.sin(np.radians(self.angles_deg))], axis=1)
        mixed = angle_idw(angle_deg, self.angles_deg, unit)
        return 1.0 / max(float(np.linalg.norm(mixed)), 1e-6)

    def _scale_length(self, by_length: np.ndarray, length_mm: float) -> np.ndarray:
        """One learned length: lambda = l_n / l_a (paper 5); several: linear in length between (or beyond)
        the two nearest learned lengths, so lambda follows the measured, non-proportional growth."""
        L = self.lengths_mm
        if len(L) == 1:
            return by_length[0] * (length_mm / L[0])
        order = np.argsort(L)
        L, by_length = L[order], by_length[order]
        k = int(np.clip(np.searchsorted(L, length_mm) - 1, 0, len(L) - 2))
        t = (length_mm - L[k]) / (L[k + 1] - L[k])
        return (1 - t) * by_length[k] + t * by_length[k + 1]

    def _check_start(self, start_mm) -> np.ndarray:
        p = np.asarray(start_mm, dtype=float).reshape(-1)
        w, h = self.sheet_mm
        if p.shape != (2,) or not np.all(np.isfinite(p)) or not (0 <= p[0] <= w and 0 <= p[1] <= h):
            raise CpgdrawError(f"start_mm {start_mm!r} is outside the sheet [0, {w:g}] x [0, {h:g}] mm")
        return p

    # -- files ----------------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {
            "format": FORMAT,
            "version": VERSION,
            "method": self.method,
            "env_id": self.env_id,
            "sheet_mm": list(self.sheet_mm),
            "grid_shape": list(self.grid_shape),
            "angles_deg": self.angles_deg.tolist(),
            "lengths_mm": self.lengths_mm.tolist(),
            "weights_mm": self.weights.tolist(),
            "alphas": np.where(np.isnan(self.alphas), None, self.alphas).tolist(),
            "meta": self.meta,
        } | ({} if self.corrections is None else {"corrections": self.corrections.tolist()})

    def save(self, path: str | Path) -> None:
        write_json(path, self.to_dict())

    @classmethod
    def from_dict(cls, d: dict) -> CoordinationMap:
        """A map from its document (format and version already checked by `load`)."""
        try:
            alphas = np.array(
                [[[[np.nan if x is None else x for x in pair] for pair in ang] for ang in ln] for ln in d["alphas"]],
                dtype=float,
            )
            return cls(
                weights=np.array(d["weights_mm"], dtype=float),
                grid_shape=tuple(int(v) for v in d["grid_shape"]),
                alphas=alphas,
                angles_deg=np.array(d["angles_deg"], dtype=float),
                lengths_mm=np.array(d["lengths_mm"], dtype=float),
                sheet_mm=tuple(float(v) for v in d["sheet_mm"]),
                method=str(d.get("method", "paper")),
                env_id=str(d.get("env_id", ENV_ID)),
                meta=dict(d.get("meta", {})),
                corrections=None if d.get("corrections") is None else np.array(d["corrections"], dtype=float),
            )
        except (KeyError, TypeError, ValueError) as e:
            raise CpgdrawError(f"corrupt coordination map: {e}") from None

    @classmethod
    def load(cls, path: str | Path) -> CoordinationMap:
        return cls.from_dict(load_format(path, FORMAT, (1, VERSION), "cpgdraw learn --out DIR (DIR/map.json)"))

    @classmethod
    def load_default(cls) -> CoordinationMap:
        """The map shipped in assets/ (its meta records the command that made it)."""
        return cls.load(assets.ASSETS_DIR / DEFAULT_MAP)
