"""`cpgdraw mismatch --markdown`'s tables, from records of known numbers."""

import numpy as np

from cpgdraw.scripts.mismatch import print_markdown
from cpgdraw.studies.intervals import summarise

FIGURES = ("A", "O")


def _record(seed: int, chamfer: dict[str, dict[str, float]]) -> dict:
    results = {}
    for drawer, per_figure in chamfer.items():
        figures = {f: {"chamfer_mm": v, "p95_mm": 2 * v, "max_mm": 3 * v, "coverage": 1.0, "precision": 1.0,
                       "jerk": 100.0, "commands": 10} for f, v in per_figure.items()}  # fmt: skip
        mean = {k: float(np.mean([m[k] for m in figures.values()])) for k in ("chamfer_mm", "p95_mm", "max_mm")}
        cost = {"strokes": 120, "postures": 300, "wipes": 5, "robot_minutes": 26.5, "moves": 800, "looks": 400}
        results[drawer] = {**mean, "coverage": 1.0, "jerk": 100.0, "figures": figures, "cost": cost}
    rounds = [{"round": 1, "strokes": 60, "kept_rms": 3.0}, {"round": 2, "strokes": 60, "kept_rms": 3.1,
              "candidate_rms": 1.1, "kept_candidate": True, "stopped": "at the noise floor"}]  # fmt: skip
    spec = {"friction_nm": [0.01 * seed, 0.02], "latency_s": 0.001 * seed}
    return {"seed": seed, "fk_shift_mm": 3.0, "spec": spec, "results": results,
            "dynamics": {"strokes": 120, "rounds": rounds}}  # fmt: skip


def test_the_learned_drawer_s_table_says_its_gate_and_its_gain_on_lines_and_curves_apart(capsys):
    # draw_learned gains 0.07-0.1 mm on the line (A) and nothing on the curve (O), on every variant
    robots = [_record(s, {"draw_learned": {"A": 0.2 + 0.02 * s, "O": 0.3},
                          "draw_default": {"A": 0.3 + 0.01 * s, "O": 0.3},
                          "ik_identified": {"A": 0.25, "O": 0.35 + 0.01 * s}}) for s in range(4)]  # fmt: skip
    summary, paired = summarise(robots)
    print_markdown(robots, summary, paired)
    out = capsys.readouterr().out
    assert "| 0 | 120 | 2 (1) | 3.00 -> 1.10 | at the noise floor | 5 | 26.5 |" in out
    assert "| chamfer A - B | lines (A) | curves (O) |" in out
    row = next(line for line in out.splitlines() if line.startswith("| draw_learned - draw_default | **-0.085"))
    assert "+0.000" in row  # the curve: no gain, and no interval claimed from four equal values
