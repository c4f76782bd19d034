"""Rhythm-generation layer: the Rowat-Selverston cell (paper eqs 1-5) integrated with RK4.

Without sensory feedback (w = 0 in eq 7) the RG membrane potential V(t) does not depend on the
pattern-formation slope alpha at all, so one integration per (pattern, times, pulse) serves a whole
population; `rg_response` caches it.
"""

from __future__ import annotations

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


def _derivatives(state: np.ndarray, i_inj: np.ndarray, cell: RGPattern, cfg: RGConfig) -> np.ndarray:
    """d/dt of (V, q) for each cell; state has shape (n_cells, 2)."""
    V, q = state[:, 0], state[:, 1]
    fast = V - cfg.A_f * np.tanh((cell.sigma_f / cfg.A_f) * V)  # eq 4
    q_inf = cell.sigma_s * (V - cfg.E_s)  # eq 5
    dV = -(fast + q - i_inj) / cell.tau_m  # eq 1
    dq = (-q + q_inf) / cell.tau_s  # eq 2, tau_s = 20 tau_m (eq 3)
    return np.stack([dV, dq], axis=1)


def _rk4(state: np.ndarray, i_inj: np.ndarray, h: float, n: int, cell: RGPattern, cfg: RGConfig) -> np.ndarray:
    for _ in range(n):
        k1 = _derivatives(state, i_inj, cell, cfg)
        k2 = _derivatives(state + 0.5 * h * k1, i_inj, cell, cfg)
        k3 = _derivatives(state + 0.5 * h * k2, i_inj, cell, cfg)
        k4 = _derivatives(state + h * k3, i_inj, cell, cfg)
        state = state + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
    return state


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
    state = np.zeros((2, 2))
    values = {0.0: state[:, 0].copy()}
    for t0, t1 in zip(nodes[:-1], nodes[1:]):
        i_inj = np.array([amplitude, -amplitude]) if t0 < cfg.pulse_s else np.zeros(2)
        n_sub = int(np.ceil((t1 - t0) / cfg.dt_max - 1e-9))
        state = _rk4(state, i_inj, (t1 - t0) / n_sub, n_sub, cell, cfg)
        values[float(t1)] = state[:, 0].copy()
    return np.stack([values[float(t)] for t in times], axis=1)
