"""The study's statistics: a drawer's mean over the variants with its bootstrap 95% interval, paired differences
variant by variant, and the slope of a difference over a property of the variant. The variants are the
independent draws (the figures of one robot share its calibration); a difference stands where its interval
excludes 0."""

from __future__ import annotations

import numpy as np

from cpgdraw.studies.mismatch import CONTROLLERS, SUMMARISED

# the comparisons the docs draw: (A, B) for the paired difference A - B
PAIRS = (("draw_learned", "draw_default"), ("draw_learned", "ik_identified"), ("draw_learned", "draw_default_no_joins"),
         ("draw_default_no_joins", "draw_default"),
         ("fine_tuned", "draw_default"), ("fine_tuned", "ik_identified"), ("draw_default", "paper_recipe"),
         ("draw_default", "ik_identified"), ("fine_tuned", "paper_recipe"), ("fine_tuned_ink_starts", "draw_default"),
         ("ik_identified", "ik_nominal"), ("scratch", "fine_tuned"))  # fmt: skip


def _cell(robot: dict, drawer: str, metric: str, figures) -> float:
    """One variant's mean of a metric over its figures (NaN where a record has no such metric)."""
    return float(np.mean([robot["results"][drawer]["figures"][f].get(metric, np.nan) for f in figures]))


def interval(values, seed: int = 0) -> dict:
    """The mean of per-variant values and its bootstrap 95% interval over the variants (scipy's BCa, 9999
    resamples, a fixed seed: the same numbers on every run); a single variant has no interval."""
    from scipy.stats import bootstrap

    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    if len(v) < 2 or np.ptp(v) == 0:
        return {"mean": float(v.mean()) if len(v) else float("nan"), "ci95": [float("nan"), float("nan")], "n": len(v)}
    ci = bootstrap((v,), np.mean, confidence_level=0.95, n_resamples=9999, random_state=seed).confidence_interval
    return {"mean": float(v.mean()), "ci95": [float(ci.low), float(ci.high)], "n": len(v)}


def summarise(robots: list[dict]) -> tuple[dict, dict]:
    """(summary[drawer][metric], paired["A - B"][metric]), each {"mean", "ci95": [lo, hi], "n"}: a variant's
    value is its mean over the figures (the figures of one robot share its calibration, so the variants, not
    the figures, are the independent draws), bootstrapped over the variants; a paired difference is taken
    variant by variant, so that what the variants share cancels. A difference stands where its ci95 excludes 0."""
    if not robots:
        return {}, {}
    figures = sorted(next(iter(robots[0]["results"].values()))["figures"])
    drawers = [c for c in CONTROLLERS if all(c in r["results"] for r in robots)]
    summary = {c: {m: interval([_cell(r, c, m, figures) for r in robots]) for m in SUMMARISED} for c in drawers}
    paired = {}
    for a, b in PAIRS:
        if a in drawers and b in drawers:
            paired[f"{a} - {b}"] = {m: interval([_cell(r, a, m, figures) - _cell(r, b, m, figures) for r in robots])
                                    for m in SUMMARISED}  # fmt: skip
    return summary, paired


def paired_on(robots: list[dict], a: str, b: str, figures, metric: str = "chamfer_mm") -> dict:
    """The paired difference A - B of a metric over some of the figures only (e.g. the curves O S), with its
    interval over the variants, as `summarise` takes it over all of them."""
    return interval([_cell(r, a, metric, figures) - _cell(r, b, metric, figures) for r in robots])


# what a variant's robustness is read against: its gear-train friction and its command latency
FACTORS = {"friction_nm": lambda spec: float(np.sum(spec["friction_nm"])), "latency_s": lambda spec: spec["latency_s"]}


def slope_interval(robots: list[dict], a: str, b: str, factor: str, metric: str = "chamfer_mm", seed: int = 0) -> dict:
    """How the paired difference A - B of a metric moves with a property of the variant (FACTORS): the least
    squares slope over the variants and its bootstrap 95% interval (pairs resampled, percentile, 9999
    resamples, a fixed seed). An interval that excludes 0 says that one drawer suffers more from it."""
    figures = sorted(next(iter(robots[0]["results"].values()))["figures"])
    x = np.array([FACTORS[factor](r["spec"]) for r in robots])
    y = np.array([_cell(r, a, metric, figures) - _cell(r, b, metric, figures) for r in robots])
    lo = hi = np.nan
    if len(x) > 2:  # fewer variants have no interval
        rng = np.random.default_rng(seed)
        picks = np.array([rng.integers(0, len(x), len(x)) for _ in range(9999)])  # one resample at a time, as drawn
        lo, hi = np.nanpercentile(_slopes(x[picks], y[picks]), [2.5, 97.5])
    return {"slope": float(_slopes(x[None], y[None])[0]), "ci95": [float(lo), float(hi)], "n": len(x),
            "range": [float(x.min()), float(x.max())]}  # fmt: skip


def _slopes(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """The least squares slope of each row's y over its x, (k, n) -> (k,); NaN where a row's x are all one."""
    dx, dy = x - x.mean(axis=1, keepdims=True), y - y.mean(axis=1, keepdims=True)
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(np.ptp(x, axis=1) > 0, (dx * dy).sum(axis=1) / (dx * dx).sum(axis=1), np.nan)
