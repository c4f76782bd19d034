"""The command line's argument types (each checks its value when the command line is parsed, so a bad one is a
one-line usage error before any work, exit 2), the options several subcommands share, and `command`."""

from __future__ import annotations

import argparse
import importlib
import math
from pathlib import Path

from cpgdraw.assets.errors import CpgdrawError


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be >= 1, got {value}")
    return value


def number(text: str) -> float:
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"must be a finite number, got {text}")
    return value


def positive_float(text: str) -> float:
    value = float(text)
    if not (value > 0 and value < float("inf")):
        raise argparse.ArgumentTypeError(f"must be a number > 0, got {text}")
    return value


def in_range(kind, low, high, *, closed: bool = True, note: str = ""):
    """An argparse type: a `kind` (int or float) in [low, high] ([low, high) unless closed)."""

    def parse(text: str):
        value = kind(text)
        if not (low <= value <= high if closed else low <= value < high):
            raise argparse.ArgumentTypeError(f"must be in [{low:g}, {high:g}{']' if closed else ')'}{note}, got {text}")
        return value

    return parse


tcp_port = in_range(int, 0, 65535, note=" (0: a free one)")
share = in_range(float, 0.0, 1.0, closed=False)
latency_ms = in_range(float, 0.0, 10_000.0, note=" ms")


def out_path(text: str) -> Path:
    """An output folder a run may write to, checked before any work (assets.outputs.check_out)."""
    from cpgdraw.assets.outputs import check_out

    if not text.strip() or text.strip() == ".":
        raise argparse.ArgumentTypeError("must name a folder (not empty, not the current folder)")
    try:
        return check_out(Path(text))
    except CpgdrawError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def sheet_size(text: str) -> float:
    """One side of a sheet in mm: finite, positive, at most MAX_SHEET_MM (perception's image limit)."""
    from cpgdraw.perception.pipeline import MAX_SHEET_MM

    value = float(text)
    if not (value > 0 and value <= MAX_SHEET_MM):  # also refuses nan and inf
        raise argparse.ArgumentTypeError(f"must be in (0, {MAX_SHEET_MM:g}] mm, got {text}")
    return value


def command(module: str, function: str):
    """A subcommand's entry point, imported when the command runs."""

    def run(args: argparse.Namespace) -> int:
        return getattr(importlib.import_module(module), function)(args)

    return run


def variant(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--robot-seed", type=int, default=None, help="run on the NAO variant RobotSpec.sample(S) (default: nominal)"
    )


def model_free(p: argparse.ArgumentParser, what: str) -> None:
    p.add_argument(
        "--model-free",
        action="store_true",
        help=f"{what} from encoders and camera only: starts by --calibration, lines seen by the camera",
    )
    p.add_argument("--calibration", type=Path, default=None, help="calibration.json of this robot (default: shipped)")


def run_folder(p: argparse.ArgumentParser, command: str) -> None:
    """--resume, --force, --out and --quiet of a long, resumable command."""
    p.add_argument("--resume", action="store_true", help="continue an interrupted (or finished) run in --out")
    p.add_argument("--force", action="store_true", help="replace a finished run in --out")
    p.add_argument("--out", type=out_path, default=None, help=f"output folder (default runs/{command}__SEED__TIME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
