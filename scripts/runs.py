"""Run folders (CleanRL style) and the command line a run records."""

from __future__ import annotations

import argparse
import shutil
import time
from contextlib import contextmanager
from pathlib import Path

from cpgdraw.assets import CpgdrawError, partial_folder, run_lock, staged_output


def run_dir(command: str, seed: int) -> Path:
    """runs/{command}__{seed}__{time}."""
    return Path("runs") / f"{command}__{seed}__{time.strftime('%Y%m%d-%H%M%S')}"


def command_line(args: argparse.Namespace) -> str:
    """The command as typed, for the record inside each artifact."""
    return "cpgdraw " + " ".join(getattr(args, "argv", []))


def robot_spec(args: argparse.Namespace):
    """The simulated robot a command runs on: --robot-seed S is the variant RobotSpec.sample(S), else nominal."""
    from cpgdraw.envs.robot_spec import RobotSpec

    seed = getattr(args, "robot_seed", None)
    return None if seed is None else RobotSpec.sample(seed)


@contextmanager
def output_folder(args: argparse.Namespace, command: str, seed: int = 0, resumable: bool = False, fresh: bool = True):
    """(out, work): the command writes into `work`, a partial folder beside `out` (--out, or a new run
    folder), which becomes `out` when the command finishes; an interrupted or failed run leaves `out` as it
    was. resumable: an interrupted run keeps its partial folder, and the next one continues from it; with
    fresh=False a finished run's files seed it (to continue a complete run)."""
    out = args.out if args.out is not None else run_dir(command, seed)
    with run_lock(out):  # one run per folder; refuses /, home and assets/ before creating anything
        partial = partial_folder(out)
        if resumable and not fresh and not partial.exists() and out.is_dir():
            shutil.copytree(out, partial)
        if resumable and fresh and partial.exists():
            shutil.rmtree(partial)
        with staged_output(out, keep_partial=resumable) as work:
            yield Path(out), work


def refuse_overwrite(out: Path, marker: str, args: argparse.Namespace) -> None:
    """A finished run in `out` is not replaced silently: --resume continues it, --force replaces it."""
    if (out / marker).exists() and not getattr(args, "resume", False) and not getattr(args, "force", False):
        raise CpgdrawError(f"{out} already holds a finished run ({marker}); --resume continues it, --force replaces it")
