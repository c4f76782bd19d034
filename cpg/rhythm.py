"""Rhythm-generation layer: the Rowat-Selverston cell (paper eqs 1-5) integrated with RK4.

Without sensory feedback (w = 0 in eq 7) the RG membrane potential V(t) does not depend on the
pattern-formation slope alpha at all, so one integration per (pattern, times, pulse) serves a whole
population; `rg_response` caches it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.cpg.patterns import RGPattern, get_pattern


@dataclass(frozen=True)
class RGConfig:
    """Cell constants shared by all patterns and the injected-current pulse.

    A_f: width of the N-shaped I-V curve (eq 4). E_s: reversal potential (eq 5).
    pulse_s: duration of the current pulse in seconds; afterwards i_inj = 0.
    current: magnitude I of the pulse (the paper's i_inj = +-1), times the pattern's factor.
    dt_max: largest RK4 step in seconds.
    """

    A_f: float = 5.0
    E_s: float = 0.0
    pulse_s: float = 0.2
    current: float = 1.0
    dt_max: float = 1e-3


def _integrate_cell(nodes: list[float], current: float, cell: RGPattern, cfg: RGConfig) -> list[float]:
    """V of one cell at each node (nodes[0] = 0, at rest), RK4 in steps of at most dt_max between nodes, the
    cell receiving `current` until pulse_s (a node, so that no step crosses the pulse's end), 0 after.

    The cell is 2-D, so V and q are Python floats: NumPy calls on arrays of two cost more than their
    arithmetic (7-9x slower here); math.tanh is the C library's, within 3 ulp of NumPy's.
    """
    slope, A_f, E_s = cell.sigma_f / cfg.A_f, cfg.A_f, cfg.E_s
    sigma_s, tau_m, tau_s = cell.sigma_s, cell.tau_m, cell.tau_s
    tanh, ceil = math.tanh, math.ceil
    V = q = 0.0
    out = [V]
    for t0, t1 in zip(nodes[:-1], nodes[1:]):
        i = current if t0 < cfg.pulse_s else 0.0
        n = int(ceil((t1 - t0) / cfg.dt_max - 1e-9))
        h = (t1 - t0) / n
        half, sixth = 0.5 * h, h / 6.0
        for _ in range(n):
            # eq 1 with eq 4's fast current, eq 2 with eq 5's q_inf (tau_s = 20 tau_m, eq 3); RK4's four stages
            dV1, dq1 = -((V - A_f * tanh(slope * V)) + q - i) / tau_m, (-q + sigma_s * (V - E_s)) / tau_s
            V2, q2 = V + half * dV1, q + half * dq1
            dV2, dq2 = -((V2 - A_f * tanh(slope * V2)) + q2 - i) / tau_m, (-q2 + sigma_s * (V2 - E_s)) / tau_s
            V3, q3 = V + half * dV2, q + half * dq2
            dV3, dq3 = -((V3 - A_f * tanh(slope * V3)) + q3 - i) / tau_m, (-q3 + sigma_s * (V3 - E_s)) / tau_s
            V4, q4 = V + h * dV3, q + h * dq3
            dV4, dq4 = -((V4 - A_f * tanh(slope * V4)) + q4 - i) / tau_m, (-q4 + sigma_s * (V4 - E_s)) / tau_s
            V = V + sixth * (dV1 + 2.0 * dV2 + 2.0 * dV3 + dV4)
            q = q + sixth * (dq1 + 2.0 * dq2 + 2.0 * dq3 + dq4)
        out.append(V)
    return out


def _validate_times(times: np.ndarray) -> np.ndarray:
    times = np.asarray(times, dtype=float)
    if times.ndim != 1 or times.size == 0:
        raise CpgdrawError(f"times must be a non-empty 1-D array, got shape {times.shape}")
    if not np.all(np.isfinite(times)) or times.min() < 0.0:
        raise CpgdrawError("times must be finite and >= 0 (t = 0 is the onset of the current pulse)")
    return times


def rg_response(times: np.ndarray, pattern: str | RGPattern = "plateau", config: RGConfig = RGConfig()) -> np.ndarray:
    """Membrane potentials of the two cells of a joint, shape (2, len(times)).

    Row 0 is the cell that receives +I during the pulse, row 1 the cell that receives -I. Both start at
    rest (V0 = q0 = 0). The pulse end is an integration node, so RK4 never steps across the discontinuity.
    """
    times = _validate_times(times)
    cell = get_pattern(pattern)
    return _cached_response(times.tobytes(), cell, config).copy()


@lru_cache(maxsize=64)
def _cached_response(times_bytes: bytes, cell: RGPattern, cfg: RGConfig) -> np.ndarray:
    times = np.frombuffer(times_bytes, dtype=float)
    nodes = np.union1d(times, [0.0, cfg.pulse_s] if cfg.pulse_s < times.max() else [0.0])
    amplitude = cfg.current * cell.current_factor
    plus = np.array(_integrate_cell(nodes.tolist(), amplitude, cell, cfg))
    # with E_s = 0 the cell is odd (eqs 1-5 change sign with V, q and i; tanh is odd to the bit): the cell
    # receiving -I is the other's mirror, exactly, and is not integrated again
    minus = -plus if cfg.E_s == 0.0 else np.array(_integrate_cell(nodes.tolist(), -amplitude, cell, cfg))
    return np.stack([plus, minus])[:, np.searchsorted(nodes, times)]
