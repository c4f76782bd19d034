"""Random arcs, and arcs planned by an ArcMap, drawn in the simulator and measured (benchmarks/eval_arcs.py,
arc_options.py, arc_mismatch.py)."""

from __future__ import annotations

import numpy as np

from cpgdraw.envs.arc_measure import arc_points, measure_arcs
from cpgdraw.envs.scene import MARGIN_MM, make_sheet
from cpgdraw.envs.simulator import StrokeConfig, StrokeSimulator
from cpgdraw.transfer.arc_map import ArcMap
from cpgdraw.transfer.arc_refine import draw_arcs


def random_arcs(rng: np.random.Generator, n: int, radii, sheet_mm, keep=None) -> tuple[np.ndarray, np.ndarray]:
    """n (start, target) pairs wholly 3 mm inside the sheet; keep(points) -> bool: a further condition."""
    size = np.asarray(sheet_mm, float)
    starts, targets = [], []
    while len(starts) < n:
        s = rng.uniform(MARGIN_MM, size - MARGIN_MM)
        t = np.array([rng.uniform(-180, 180), rng.uniform(*radii), rng.choice([-1, 1]) * rng.uniform(60, 360)])
        pts = arc_points(s, *t, np.linspace(0, 1, 80))
        if np.all((pts > 3) & (pts < size - 3)) and (keep is None or keep(pts)):
            starts.append(s), targets.append(t)
    return np.array(starts), np.array(targets)


def evaluate(arc_map: ArcMap, starts, targets, joints_for, robot=None, params=None, slow: bool = True) -> dict:
    """Plan, draw (one rollout per stroke duration) and measure; slow=False: every arc at the map's own speed."""
    q0 = np.array([joints_for(s[None])[0] for s in starts])
    programs = [arc_map.program_for(t) if slow else arc_map.program for t in targets]
    out = {k: np.zeros(len(targets)) for k in ("chamfer", "max_dev", "radius", "sweep")}
    for duration in sorted({p.duration_s for p in programs}):
        idx = [i for i, p in enumerate(programs) if p.duration_s == duration]
        program = programs[idx[0]]
        sim = StrokeSimulator(make_sheet(arc_map.sheet_mm), StrokeConfig(duration_s=duration), robot=robot)
        actions = np.array([arc_map.plan(starts[i], targets[i], joints_for, params, program=program) for i in idx])
        tip, inked = draw_arcs(sim, sim.settle(q0[idx]), q0[idx], actions, program)
        sim.close()
        m = measure_arcs(tip, inked, tip[:, 0], targets[idx])
        out["chamfer"][idx], out["max_dev"][idx] = m.chamfer_mm, m.max_deviation_mm
        out["radius"][idx] = np.abs(m.radius_mm - targets[idx, 1])
        out["sweep"][idx] = np.abs(np.abs(m.sweep_deg) - np.abs(targets[idx, 2]))
    return out
