"""Line measurement from the simulated ink, and the objectives of eq 9. Pure functions on arrays."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

PENALTY = 10.0  # f1 and f2 of a stroke that hit a joint limit or laid no line ("significantly high", sec. 3)
PAPER_ANGLES_DEG = (0.0, 45.0, 90.0, 135.0, 180.0, -135.0, -90.0, -45.0)


def wrap_deg(angle: np.ndarray) -> np.ndarray:
    """Angles in degrees wrapped into (-180, 180]."""
    wrapped = np.remainder(np.asarray(angle, dtype=float) + 180.0, 360.0) - 180.0
    return np.where(wrapped == -180.0, 180.0, wrapped)


def objectives(angle_deg, length_mm, target_angle_deg, target_length_mm) -> tuple[np.ndarray, np.ndarray]:
    """Eq 9: f1 = |theta - theta_d| / 180 (degrees, wrapped), f2 = |l - l_d| / 100 (millimetres)."""
    f1 = np.abs(wrap_deg(np.asarray(angle_deg) - np.asarray(target_angle_deg))) / 180.0
    f2 = np.abs(np.asarray(length_mm) - np.asarray(target_length_mm)) / 100.0
    return f1, f2


@dataclass(frozen=True)
class LineMeasure:
    """Measured strokes of a batch; every field has leading dimension n (traces is a list of n arrays)."""

    start_mm: np.ndarray  # (n, 2) first inked point
    end_mm: np.ndarray  # (n, 2) last inked point
    angle_deg: np.ndarray  # (n,)
    length_mm: np.ndarray  # (n,)
    straightness_mm: np.ndarray  # (n,) max distance of the ink from the start-end chord
    deviation_mm: np.ndarray  # (n, 3) signed distance from the chord at 1/4, 1/2, 3/4 of it (+: left of start->end)
    n_inked: np.ndarray  # (n,) number of inked samples
    traces: list[np.ndarray]  # n arrays (k_i, 2) of inked points, sheet mm


def mean_squared_jerk(tip_mm, dt: float) -> float:
    """Mean squared jerk of the pen tip, (m/s^3)^2: third differences of its positions at step dt."""
    p = np.asarray(tip_mm, float) / 1000.0
    if len(p) < 4:
        return float("nan")
    jerk = np.diff(p, n=3, axis=0) / dt**3
    return float(np.mean(np.sum(jerk**2, axis=1)))


def measure_lines(tip_mm: np.ndarray, inked: np.ndarray) -> LineMeasure:
    """Angle and length from the first to the last inked point of each stroke.

    tip_mm: (n, T, 2) pen-tip positions in the sheet frame; inked: (n, T) True where the tip pressed on
    the board. A stroke with fewer than two inked samples has length 0 and angle 0.
    """
    tip_mm = np.asarray(tip_mm, dtype=float)
    inked = np.asarray(inked, dtype=bool)
    n, T = inked.shape
    rows = np.arange(n)
    any_ink = inked.any(axis=1)
    first = np.argmax(inked, axis=1)
    last = T - 1 - np.argmax(inked[:, ::-1], axis=1)
    start = np.where(any_ink[:, None], tip_mm[rows, first], np.nan)
    end = np.where(any_ink[:, None], tip_mm[rows, last], np.nan)
    chord = end - start
    length = np.nan_to_num(np.hypot(chord[:, 0], chord[:, 1]))
    angle = np.where(length > 0, wrap_deg(np.degrees(np.arctan2(chord[:, 1], chord[:, 0]))), 0.0)
    rel = tip_mm - start[:, None, :]
    cross = (rel[..., 1] * chord[:, None, 0] - rel[..., 0] * chord[:, None, 1]) / np.maximum(length, 1e-12)[:, None]
    dist = np.where(inked, np.abs(cross), 0.0)
    straightness = np.where(length > 0, dist.max(axis=1), 0.0)
    along = np.sum(rel * chord[:, None, :], axis=-1) / np.maximum(length, 1e-12)[:, None] ** 2
    deviation = np.array([_deviation_at(along[i], cross[i], inked[i]) for i in range(n)]).reshape(n, 3)
    traces = [tip_mm[i, inked[i]] for i in range(n)]
    return LineMeasure(start, end, angle, length, straightness, deviation, inked.sum(axis=1), traces)


DEVIATION_AT = (0.25, 0.5, 0.75)  # where along the chord `deviation_mm` is read


def _deviation_at(along: np.ndarray, cross: np.ndarray, inked: np.ndarray) -> np.ndarray:
    """Signed distance from the chord where the ink first passes each fraction of it (0 without ink)."""
    u, d = along[inked], cross[inked]
    out = np.zeros(len(DEVIATION_AT))
    if len(u) < 2:
        return out
    reach = np.maximum.accumulate(u)  # the ink's progress; a stroke that dwells or backs up reads its first pass
    for k, f in enumerate(DEVIATION_AT):
        j = int(np.searchsorted(reach, f))
        if 0 < j < len(u):
            w = (f - reach[j - 1]) / max(reach[j] - reach[j - 1], 1e-12)
            out[k] = (1 - w) * d[j - 1] + w * d[j]
        elif j == 0:
            out[k] = d[0]
    return out


class InkTrace:
    """The inked points of one stroke, (N, 2) sheet mm. It behaves as that array (np.asarray, indexing,
    slicing, shape, len, tolist) but is not an ndarray subclass, so Gymnasium's sync and async vector envs can
    batch the infos of strokes of different lengths: they stack ndarrays of one shape, and keep other objects
    as they are (the native vector env gives an object array of arrays)."""

    __slots__ = ("points",)

    def __init__(self, points):
        self.points = np.asarray(points, dtype=float).reshape(-1, 2)

    def __array__(self, dtype=None, copy=None):
        return self.points if dtype is None else self.points.astype(dtype)

    def __len__(self) -> int:
        return len(self.points)

    def __getitem__(self, key):
        return self.points[key]

    def __iter__(self):
        return iter(self.points)

    @property
    def shape(self) -> tuple[int, ...]:
        return self.points.shape

    def tolist(self) -> list:
        return self.points.tolist()

    def __eq__(self, other) -> bool:  # equal points, equal traces (Gymnasium's determinism checks compare infos)
        return isinstance(other, InkTrace) and np.array_equal(self.points, other.points)

    __hash__ = None

    def copy(self) -> InkTrace:
        return InkTrace(self.points.copy())

    def __repr__(self) -> str:
        return f"InkTrace({len(self.points)} points)"
