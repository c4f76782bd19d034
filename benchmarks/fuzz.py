"""Fuzz and soak (prints its figures; not a test).

    python benchmarks/fuzz.py [--cases 1000] [--strokes 10000] [--seed 0]

Fuzz: `--cases` random and corrupted images through `perception.perceive`, and `--cases` random actions and
reset options through NaoDrawLine-v0 and its vector env. Each case must give a result or a CpgdrawError; any
other exception, or a case slower than 10 s, is a failure. Soak: `--strokes` strokes through the vector env,
with the resident memory after each batch: its growth after the first batches is reported (aim: none).
"""

from __future__ import annotations

import argparse
import resource
import time

import gymnasium as gym
import numpy as np

from cpgdraw import envs
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception import perceive
from cpgdraw.perception.patterns import FIGURES, figure_lines, render_pattern, synthetic_photo

SLOW_S = 10.0


def random_image(rng: np.random.Generator, base: list[np.ndarray]) -> np.ndarray:
    """A random, corrupted or hostile image: noise, blanks, odd shapes and dtypes, truncated photos."""
    kind = int(rng.integers(8))
    if kind == 0:
        return rng.integers(0, 256, size=(int(rng.integers(1, 400)), int(rng.integers(1, 400)), 3), dtype=np.uint8)
    if kind == 1:
        return np.full((int(rng.integers(16, 300)), int(rng.integers(16, 300)), 3), int(rng.integers(256)), np.uint8)
    if kind == 2:  # a photo with a block of pixels destroyed
        img = base[int(rng.integers(len(base)))].copy()
        y, x = int(rng.integers(img.shape[0])), int(rng.integers(img.shape[1]))
        img[y : y + int(rng.integers(5, 200)), x : x + int(rng.integers(5, 200))] = rng.integers(0, 256, 3)
        return img
    if kind == 3:  # a cropped photo
        img = base[int(rng.integers(len(base)))]
        return img[: int(rng.integers(1, img.shape[0])), : int(rng.integers(1, img.shape[1]))]
    if kind == 4:
        return rng.normal(size=(64, 64, int(rng.integers(1, 6)))).astype(rng.choice([np.float32, np.float64]))
    if kind == 5:
        return np.zeros(tuple(int(v) for v in rng.integers(0, 5, size=int(rng.integers(0, 4)))), np.uint8)
    if kind == 6:  # a photo with blue noise sprinkled (false markers)
        img = base[int(rng.integers(len(base)))].copy()
        n = int(rng.integers(1, 30))
        img[rng.integers(0, img.shape[0], n), rng.integers(0, img.shape[1], n)] = (20, 40, 210)
        return img
    return base[int(rng.integers(len(base)))]


def random_options(rng: np.random.Generator) -> dict:
    pool = {
        "start_mm": lambda: rng.uniform(-20, 80, size=int(rng.integers(1, 4))),
        "start_joint_rad": lambda: rng.uniform(-2, 2, 2),
        "target": lambda: [rng.uniform(-400, 400), rng.choice([rng.uniform(-10, 90), np.nan, np.inf])],
        "keep_ink": lambda: rng.choice([True, False, "no", 1, None]),
        "colour": lambda: "blue",
    }
    keys = rng.choice(list(pool), size=int(rng.integers(0, 4)), replace=False)
    return {k: pool[k]() for k in keys}


def random_action(rng: np.random.Generator):
    kind = int(rng.integers(5))
    if kind == 0:
        return rng.uniform(-0.06, 0.06, 2)
    if kind == 1:
        return rng.uniform(-5, 5, 2)
    if kind == 2:
        return np.array([np.nan, 0.0])
    if kind == 3:
        return rng.uniform(-0.05, 0.05, int(rng.integers(0, 5)))
    return [rng.choice([np.inf, -np.inf, 1e300]), 0.0]


def run(fn) -> tuple[str, float]:
    t0 = time.perf_counter()
    try:
        fn()
        outcome = "result"
    except CpgdrawError:
        outcome = "clear error"
    except Exception as e:  # noqa: BLE001 -- exactly what the fuzz looks for
        outcome = f"CRASH {type(e).__name__}: {e}"
    return outcome, time.perf_counter() - t0


def fuzz(cases: int, seed: int) -> dict:
    rng = np.random.default_rng(seed)
    names = sorted(FIGURES)
    base = [synthetic_photo(render_pattern(figure_lines(n)), (60, 60), rng)[0] for n in names[:6]]
    env = gym.make(envs.ENV_ID).unwrapped
    venv = gym.make_vec(envs.ENV_ID, num_envs=4, vectorization_mode="vector_entry_point")
    tally: dict = {}
    worst = 0.0
    for i in range(cases):
        image = random_image(rng, base)
        sheet = rng.choice([(60.0, 60.0), (rng.uniform(-10, 500), rng.uniform(-10, 500)), (np.nan, 60.0)])
        cases_now = (
            ("perceive", lambda im=image, sh=sheet: perceive(im, sh)),
            ("env", lambda k=i: (env.reset(seed=k, options=random_options(rng)), env.step(random_action(rng)))),
            (
                "vector env",
                lambda k=i: (venv.reset(seed=k), venv.step(rng.uniform(-0.1, 0.1, (4, int(rng.integers(1, 4)))))),
            ),
        )
        for label, fn in cases_now:
            outcome, seconds = run(fn)
            worst = max(worst, seconds)
            if seconds > SLOW_S:
                outcome = f"SLOW {seconds:.1f} s"
            key = (label, outcome if outcome.startswith(("CRASH", "SLOW")) else outcome)
            tally[key] = tally.get(key, 0) + 1
    env.close()
    venv.close()
    return {"tally": tally, "slowest_s": worst}


def soak(strokes: int, seed: int) -> dict:
    venv = gym.make_vec(envs.ENV_ID, num_envs=64, vectorization_mode="vector_entry_point")
    venv.reset(seed=seed)
    rng = np.random.default_rng(seed)
    rss, t0, done = [], time.perf_counter(), 0
    while done < strokes:
        venv.step(rng.uniform(-0.04, 0.04, (64, 2)))
        done += 64
        rss.append(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
    venv.close()
    warm = rss[min(len(rss) - 1, 10)]
    return {"strokes": done, "seconds": time.perf_counter() - t0, "rss_mb_after_warmup": warm, "rss_mb_end": rss[-1]}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=1000)
    parser.add_argument("--strokes", type=int, default=10000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    f = fuzz(args.cases, args.seed)
    crashes = sum(n for (label, outcome), n in f["tally"].items() if outcome.startswith(("CRASH", "SLOW")))
    print(f"fuzz: {args.cases} images through perceive, {args.cases} option/action cases through each env")
    for (label, outcome), n in sorted(f["tally"].items()):
        print(f"  {label:11} {outcome:70.70} {n:6d}")
    print(f"  crashes or hangs: {crashes}; slowest case {f['slowest_s']:.2f} s")
    s = soak(args.strokes, args.seed)
    growth = s["rss_mb_end"] - s["rss_mb_after_warmup"]
    print(
        f"soak: {s['strokes']} strokes in {s['seconds']:.1f} s; peak resident memory {s['rss_mb_after_warmup']:.0f} MB "
        f"after 640 strokes, {s['rss_mb_end']:.0f} MB at the end: growth {growth:.1f} MB"
    )


if __name__ == "__main__":
    main()
