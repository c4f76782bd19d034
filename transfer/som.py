"""Self-Organizing Map over start points in sheet mm (paper eq 10), MiniSom style.

    w_v(s+1) = w_v(s) + gamma(s) h(u, v, s) (n(t) - w_v(s))

with u the winner for sample n(t), gamma decaying by `decay` per update to `min_learning_rate`, and a
Gaussian neighbourhood h over grid distance whose width decays the same way (to `min_sigma`). Each neuron
also holds a coordination vector: the weighted mean of the signed alphas of the samples in its cluster.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError


@dataclass(frozen=True)
class SOMConfig:
    """Authors' values: 5 x 8 neurons, learning rate 0.6 decaying by 0.95 to 0.01, Gaussian neighbourhood.
    sigma (grid units) is not given in the paper: 1.0, decaying like the learning rate to 0.3."""

    rows: int = 5
    cols: int = 8
    learning_rate: float = 0.6
    decay: float = 0.95
    min_learning_rate: float = 0.01
    sigma: float = 1.0
    min_sigma: float = 0.3


class SOM:
    """A rows x cols map of 2-D weights (sheet mm), initialised as a regular grid over `region`.

    region = (x0, y0, x1, y1) mm; seed perturbs the initial grid slightly (same seed, same map).
    """

    def __init__(self, region: tuple[float, float, float, float], config: SOMConfig = SOMConfig(), seed: int = 0):
        if config.rows < 2 or config.cols < 2:
            raise CpgdrawError(f"the SOM needs at least 2 x 2 neurons, got {config.rows} x {config.cols}")
        self.config = config
        x0, y0, x1, y1 = region
        gx, gy = np.meshgrid(np.linspace(x0, x1, config.cols), np.linspace(y0, y1, config.rows))
        rng = np.random.default_rng(seed)
        jitter = 0.02 * min(x1 - x0, y1 - y0) * rng.standard_normal((config.rows, config.cols, 2))
        self.weights = np.stack([gx, gy], axis=-1) + jitter  # (rows, cols, 2)
        r, c = np.meshgrid(np.arange(config.rows), np.arange(config.cols), indexing="ij")
        self.grid = np.stack([r, c], axis=-1).reshape(-1, 2)  # neuron index -> (row, col)
        self.steps = 0

    @property
    def n_neurons(self) -> int:
        return self.config.rows * self.config.cols

    @property
    def flat_weights(self) -> np.ndarray:
        return self.weights.reshape(-1, 2)

    def learning_rate(self) -> float:
        c = self.config
        return max(c.learning_rate * c.decay**self.steps, c.min_learning_rate)

    def sigma(self) -> float:
        c = self.config
        return max(c.sigma * c.decay**self.steps, c.min_sigma)

    def winner(self, x: np.ndarray) -> int:
        """Index of the neuron nearest to x (ties: the lowest index)."""
        return int(np.argmin(np.linalg.norm(self.flat_weights - np.asarray(x, dtype=float), axis=1)))

    def update(self, x: np.ndarray) -> int:
        """One step of eq 10 for sample x; returns the winner."""
        x = np.asarray(x, dtype=float)
        u = self.winner(x)
        d2 = np.sum((self.grid - self.grid[u]) ** 2, axis=1)
        h = np.exp(-d2 / (2.0 * self.sigma() ** 2))
        flat = self.flat_weights + self.learning_rate() * h[:, None] * (x - self.flat_weights)
        self.weights = flat.reshape(self.weights.shape)
        self.steps += 1
        return u

    def clusters(self, points: np.ndarray) -> np.ndarray:
        """Winner of every point (n,) for points (n, 2)."""
        points = np.atleast_2d(points)
        d = np.linalg.norm(points[:, None, :] - self.flat_weights[None], axis=2)
        return np.argmin(d, axis=1)

    def neuron_alphas(self, starts: np.ndarray, alphas: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Coordination vector of every neuron: the inverse-distance weighted mean of its cluster's alphas.

        starts (n, 2), alphas (n, ...) -> (n_neurons, ...) and a trained mask (n_neurons,); untrained
        neurons (empty cluster) hold NaN.
        """
        starts = np.atleast_2d(starts)
        out = np.full((self.n_neurons, *alphas.shape[1:]), np.nan)
        if len(starts) == 0:
            return out, np.zeros(self.n_neurons, bool)
        winners = self.clusters(starts)
        for v in np.unique(winners):
            members = winners == v
            w = 1.0 / (np.linalg.norm(starts[members] - self.flat_weights[v], axis=1) + 1e-6)
            out[v] = np.tensordot(w / w.sum(), alphas[members], axes=1)
        trained = ~np.isnan(out.reshape(self.n_neurons, -1)[:, 0])
        return out, trained


def grid_neighbours(shape: tuple[int, int], v: int) -> np.ndarray:
    """Neurons adjacent to neuron v (row-major index) on a rows x cols grid (8-neighbourhood)."""
    rows, cols = shape
    r, c = divmod(v, cols)
    out = [
        rr * cols + cc
        for rr in range(r - 1, r + 2)
        for cc in range(c - 1, c + 2)
        if (rr, cc) != (r, c) and 0 <= rr < rows and 0 <= cc < cols
    ]
    return np.array(out, dtype=int)
