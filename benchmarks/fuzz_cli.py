"""Fuzz the command line itself (prints its figures; not a test): `python benchmarks/fuzz_cli.py [--cases 80]`.

1. Random options: every subcommand, run as a user would (a fresh `cpgdraw` process), with small budgets and
   one to three options set to hostile values (empty, NaN, infinities, negatives, huge numbers, words, and
   hostile files: empty, text, a 12000 x 12000 PNG of 170 kB, a CMYK JPEG, a truncated PNG, /dev/zero, a
   folder). Each case must finish with exit 0, or with exit 2 and a one-line reason (argparse's usage line
   allowed), within the time limit: a traceback or another exit code is a crash, the time limit a hang.
2. Concurrent runs into one folder: two `draw`s into the same --out at once: one draws, the other is refused.
3. Signals at random moments: SIGTERM or SIGINT to a `draw` at a random time: it stops with exit 130 (or has
   finished), `--out` is complete or absent, and nothing is left beside it.
Peak memory is the largest resident set of any case (ru_maxrss of the children).
"""

from __future__ import annotations

import argparse
import functools
import os
import re
import resource
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import numpy as np

TINY = {  # small budgets, so that a case that succeeds does so in seconds
    "acquire": ["--max-generations", "2", "--pop-size", "8", "--lengths", "15", "--angles", "0", "90"],
    "learn": ["--samples", "2", "--lengths", "15", "--max-trials", "2"],
    "learn-arcs": ["--samples", "1", "--arcs", "2", "--generations", "1", "--population", "4", "--refine-evals", "2"],
    "calibrate": ["--samples", "10"],
    "perceive": ["--pattern", "@figure"],
    "draw": ["--figure", "T", "--no-video", "--quiet"],
    "write": ["HI", "--no-video", "--quiet"],
    "mismatch": ["--robots", "1", "--postures", "10", "--fine-tune-strokes", "3", "--scratch-strokes", "3",
                 "--figures", "T"],
    "study": ["--seeds", "1", "--samples", "2", "--workers", "1", "--methods", "paper"],
    "bench": ["--quick"],
    "figures": ["--no-drawing"],
    "demo": ["--letters", "T", "--width", "96", "--height", "72"],
}  # fmt: skip
SKIP = {"serve-naoqi"}  # serves forever by design (its options are fuzzed by tests/robots/test_naoqi_faithful.py)
VALUES = [
    "",
    "nan",
    "inf",
    "-inf",
    "-1",
    "0",
    "1e308",
    "-1e308",
    "999999999999",
    "abc",
    "3.5",
    "/",
    "@empty",
    "@text",
    "@huge",
    "@cmyk",
    "@truncated",
    "/dev/zero",
    "@folder",
    "tcp://127.0.0.1:1",
    "garbage://x",
]
OUTCOMES = ("ok", "clear error", "crash", "hang")


def hostile_files(root: Path) -> dict[str, str]:
    import cv2
    from PIL import Image

    from cpgdraw.perception.patterns import figure_lines, render_pattern

    figure = render_pattern(figure_lines("T"))
    cv2.imwrite(str(root / "figure.png"), figure[..., ::-1])
    (root / "empty.png").write_bytes(b"")
    (root / "text.png").write_text("not a picture")
    cv2.imwrite(str(root / "huge.png"), np.zeros((12000, 12000), np.uint8))
    Image.fromarray(figure).convert("CMYK").save(root / "cmyk.jpg")
    data = (root / "figure.png").read_bytes()
    (root / "truncated.png").write_bytes(data[: len(data) // 3])
    (root / "folder").mkdir()
    names = {"@figure": "figure.png", "@empty": "empty.png", "@text": "text.png", "@huge": "huge.png",
             "@cmyk": "cmyk.jpg", "@truncated": "truncated.png", "@folder": "folder"}  # fmt: skip
    return {k: str(root / v) for k, v in names.items()}


@functools.cache
def usage_of(command: str) -> str:
    """The subcommand's usage text, as `cpgdraw COMMAND --help` prints it (scripts never import the CLI)."""
    env = {**os.environ, "MUJOCO_GL": "egl", "COLUMNS": "1000"}
    argv = [sys.executable, "-m", "cpgdraw.scripts.cli", command, "--help"]
    return subprocess.run(argv, capture_output=True, text=True, env=env).stdout.split("\n\n")[0]


def options_of(command: str) -> dict[str, int]:
    """The subcommand's options and how many values each takes (0: a flag), from its usage line."""
    out = {}
    value = r"(?: (?:[A-Z_]+|\{[^}]*\}|\[[A-Z_]+ \.\.\.\]))"
    for name, values in re.findall(rf"\[(--[a-z0-9-]+)({value}*)\]", usage_of(command)):
        if name not in ("--out", "--help"):
            out[name] = len(re.findall(r" (?:[A-Z_]+|\{[^}]*\})(?= |$)", values))
    return out


def run(argv: list[str], timeout_s: float) -> tuple[str, float, str]:
    """(outcome, seconds, the stderr's last line) of one `cpgdraw` process."""
    env = {**os.environ, "MUJOCO_GL": "egl"}
    t0 = time.perf_counter()
    try:
        r = subprocess.run([sys.executable, "-m", "cpgdraw.scripts.cli", *argv], capture_output=True, text=True,
                           env=env, timeout=timeout_s)  # fmt: skip
    except subprocess.TimeoutExpired:
        return "hang", time.perf_counter() - t0, f"no answer within {timeout_s:g} s"
    seconds = time.perf_counter() - t0
    lines = [x for x in r.stderr.strip().splitlines() if not x.startswith(("[W]", "[I]")) and "%|" not in x]
    last = lines[-1] if lines else ""
    if r.returncode == 0:
        return "ok", seconds, last
    errors = [x for x in lines if "error:" in x]
    clear = r.returncode == 2 and "Traceback" not in r.stderr and len(errors) == 1 and errors[0] == last
    return ("clear error" if clear else "crash"), seconds, last


def random_case(rng: np.random.Generator, commands: list[str], files: dict, out: Path) -> list[str]:
    command = str(rng.choice(commands))
    argv = [command, *TINY.get(command, [])]
    opts = options_of(command)
    for name in rng.choice(sorted(opts), size=min(len(opts), int(rng.integers(1, 4))), replace=False):
        n = opts[name]
        argv += [name] + [str(rng.choice(VALUES)) for _ in range(n)]
    argv = [files.get(a, a) for a in argv]
    return [*argv, "--out", str(out)] if "--out" in TINY_OUT[command] else argv


TINY_OUT: dict[str, set] = {}


def concurrent_runs(root: Path, timeout_s: float) -> dict:
    out = root / "together"
    env = {**os.environ, "MUJOCO_GL": "egl"}
    argv = [sys.executable, "-m", "cpgdraw.scripts.cli", "draw", "--figure", "T", "--no-video", "--quiet",
            "--out", str(out)]  # fmt: skip
    runs = [subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for _ in "ab"]
    results = [(p.wait(timeout=timeout_s), p.stderr.read()) for p in runs]
    codes = sorted(c for c, _ in results)
    refused = any("another run" in e for _, e in results)
    complete = (out / "result.json").exists()
    return {"codes": codes, "one_refused": refused, "complete": complete,
            "ok": (codes == [0, 2] and refused and complete) or codes == [0, 0]}  # fmt: skip


def signalled_run(root: Path, rng: np.random.Generator, k: int) -> dict:
    out = root / f"sig{k}"
    env = {**os.environ, "MUJOCO_GL": "egl"}
    argv = [sys.executable, "-m", "cpgdraw.scripts.cli", "draw", "--figure", "A", "--quiet", "--out", str(out)]
    p = subprocess.Popen(argv, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=_default_sigint)  # fmt: skip
    after = float(rng.uniform(0.5, 8.0))
    sig = signal.SIGTERM if rng.random() < 0.5 else signal.SIGINT
    time.sleep(after)
    p.send_signal(sig)
    code = p.wait(timeout=60)
    left = [x.name for x in root.iterdir() if x.name.startswith(f".sig{k}.")]
    complete = (out / "result.json").exists()
    ok = (code == 130 and not out.exists() and not left) or (code == 0 and complete and not left)
    return {"signal": sig.name, "after_s": round(after, 2), "code": code, "left": left, "ok": ok}


def _default_sigint() -> None:
    """In the child: SIGINT as a terminal sends it (a background job inherits it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=80)
    p.add_argument("--signals", type=int, default=6)
    p.add_argument("--timeout", type=float, default=120.0, help="a case slower than this is a hang")
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    root = Path(tempfile.mkdtemp(prefix="cpgdraw-fuzz-"))
    files = hostile_files(root)
    commands = sorted(TINY)
    for c in commands:
        TINY_OUT[c] = {"--out"} if "--out" in {a for a in _all_options(c)} else set()
    tally, slowest, crashes = Counter(), (0.0, []), []
    t0 = time.perf_counter()
    for k in range(args.cases):
        case = random_case(rng, commands, files, root / f"case{k}")
        outcome, seconds, last = run(case, args.timeout)
        tally[(case[0], outcome)] += 1
        if seconds > slowest[0]:
            slowest = (seconds, case)
        if outcome in ("crash", "hang"):
            crashes.append((outcome, case, last))
        shutil.rmtree(root / f"case{k}", ignore_errors=True)
    together = concurrent_runs(root, args.timeout)
    signalled = [signalled_run(root, rng, k) for k in range(args.signals)]
    peak_mb = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024
    totals = Counter({o: sum(n for (_, out), n in tally.items() if out == o) for o in OUTCOMES})
    print(f"{args.cases} random cases over {len(commands)} subcommands in {time.perf_counter() - t0:.0f} s:")
    print("  " + ", ".join(f"{o} {totals[o]}" for o in OUTCOMES))
    print("  per subcommand: " + "; ".join(
        f"{c} " + "/".join(str(tally[(c, o)]) for o in OUTCOMES) for c in commands))  # fmt: skip
    print(f"  slowest case: {slowest[0]:.1f} s: cpgdraw {' '.join(slowest[1])}")
    for outcome, case, last in crashes:
        print(f"  {outcome.upper()}: cpgdraw {' '.join(case)}\n    {last}")
    print(
        f"concurrent runs into one --out: exit codes {together['codes']}, the second refused: "
        f"{together['one_refused']}, output complete: {together['complete']} -> {'ok' if together['ok'] else 'FAIL'}"
    )
    for s in signalled:
        print(f"{s['signal']} after {s['after_s']} s: exit {s['code']}, left behind {s['left'] or 'nothing'} -> "
              f"{'ok' if s['ok'] else 'FAIL'}")  # fmt: skip
    print(f"peak memory of any case: {peak_mb:.0f} MB")
    shutil.rmtree(root, ignore_errors=True)
    failed = totals["crash"] + totals["hang"] + (not together["ok"]) + sum(not s["ok"] for s in signalled)
    return 1 if failed else 0


def _all_options(command: str) -> set[str]:
    return set(re.findall(r"--[a-z0-9-]+", usage_of(command)))


if __name__ == "__main__":
    raise SystemExit(main())
