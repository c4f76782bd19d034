"""Run folders (CleanRL style) and the command line a run records."""

from __future__ import annotations

import argparse
import time
from pathlib import Path


def run_dir(command: str, seed: int) -> Path:
    """runs/{command}__{seed}__{time}."""
    return Path("runs") / f"{command}__{seed}__{time.strftime('%Y%m%d-%H%M%S')}"


def command_line(args: argparse.Namespace) -> str:
    """The command as typed, for the record inside each artifact."""
    return "cpgdraw " + " ".join(getattr(args, "argv", []))


def robot_spec(args: argparse.Namespace):
    """The simulated robot a command runs on: --robot-seed S is the variant RobotSpec.sample(S), else nominal."""
    from envs.robot_spec import RobotSpec

    seed = getattr(args, "robot_seed", None)
    return None if seed is None else RobotSpec.sample(seed)
