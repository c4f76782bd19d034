"""Which temporal parameter straightens a CPG stroke best? Per-line optima, executed in the simulator.

    python benchmarks/straight_options.py [--lines 12] [--seed 0]

For random lines of 10-45 mm (start >= 10 mm inside the 60 x 60 mm sheet, end on it and in reach) each
family of motor programs is fitted per line by least squares (scipy) on the drawn line: its end against the
desired end (in units of 0.3 mm) and its distance from the chord at 20 points (0.1 mm). Families:
  alphas      the paper's two signed alphas (NaoDrawLine-v0)
  rho         + log2 of the elbow CPG's time scale over the shoulder's
  delta       + the delay between the joints' pulse onsets (s)
  rho+delta   + both (NaoDrawLine-v1)
  bend        + a quiescent RG chain on each joint, its signed slope (a transient that returns to rest)
Prints every line's straightness (max distance from the chord) per family, then median, p90 and max.
Not a test: it takes about 40 s for 12 lines.
"""

from __future__ import annotations

import argparse

import numpy as np
from scipy.optimize import least_squares

from cpgdraw import cpg
from cpgdraw.envs.scene import MARGIN_MM
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.acquisition import ik_guess

EXTRA = {"alphas": 0, "rho": 1, "delta": 1, "rho+delta": 2, "bend": 2}


def offsets(family: str, p: np.ndarray, times: np.ndarray) -> np.ndarray:
    """Joint offsets (T, 2) of one motor program of a family."""
    if family == "bend":
        plateau = cpg.joint_offsets(p[:2], times)
        return (plateau + cpg.joint_offsets(p[2:], times, "quiescent")).T
    extra = list(p[2:]) + [0.0, 0.0]
    rho, delta = {"alphas": (0, 0), "rho": (extra[0], 0), "delta": (0, extra[0]), "rho+delta": extra[:2]}[family]
    onset = np.array([max(-delta, 0.0), max(delta, 0.0)])
    return cpg.retimed_offsets(p[:2], times, onset, np.array([1.0, 2.0**rho])).T


def random_lines(sim: StrokeSimulator, n: int, seed: int) -> list[tuple[np.ndarray, float, float]]:
    rng, lines = np.random.default_rng(seed), []
    low, high = sim.physics.ctrl_low + 0.05, sim.physics.ctrl_high - 0.05
    while len(lines) < n:
        s, a, length = rng.uniform(MARGIN_MM, 60 - MARGIN_MM, 2), rng.uniform(-180, 180), rng.uniform(10, 45)
        e = s + length * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
        q = sim.sheet.joints_for(e)
        if sim.sheet.contains(e, 3.0) and not np.isnan(q).any() and np.all((q > low) & (q < high)):
            lines.append((s, a, length))
    return lines


def fit(sim, state, q0, end, family, x0):
    def drawn(p):
        targets = q0[None, None, :] + offsets(family, p, sim.times)[None]
        return sim.run_targets(state[None], targets).measure

    def residual(p):
        m = drawn(p)
        trace = m.traces[0]
        if len(trace) < 5:
            return np.full(22, 50.0)
        chord = end - trace[0]
        normal = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
        deviation = (trace - trace[0]) @ normal
        picks = np.linspace(0, len(trace) - 1, 20).astype(int)
        return np.concatenate([(trace[-1] - end) / 0.3, deviation[picks] / 0.1])

    best = least_squares(residual, x0, diff_step=1e-3, max_nfev=200)
    return best.x, float(drawn(best.x).straightness_mm[0])


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--lines", type=int, default=12)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    sim = StrokeSimulator(nthread=1)
    results = {f: [] for f in EXTRA}
    for s, a, length in random_lines(sim, args.lines, args.seed):
        q0 = sim.sheet.joints_for(s)
        state = sim.settle(q0[None])[0]
        end = s + length * np.array([np.cos(np.radians(a)), np.sin(np.radians(a))])
        alphas, _ = fit(sim, state, q0, end, "alphas", ik_guess(sim, q0, s, a, length))
        row = []
        for family, extra in EXTRA.items():
            x, straightness = fit(sim, state, q0, end, family, np.concatenate([alphas, np.zeros(extra)]))
            results[family].append(straightness)
            row.append(f"{family} {straightness:.2f}")
        print(f"start ({s[0]:.1f}, {s[1]:.1f}) angle {a:6.1f} length {length:4.1f}: " + ", ".join(row), flush=True)
    for family, v in results.items():
        v = np.array(v)
        print(f"{family:10} median {np.median(v):.3f}  p90 {np.percentile(v, 90):.3f}  max {v.max():.3f} mm")


if __name__ == "__main__":
    main()
