"""Shipped MJCF models and data files, and how every cpgdraw data file is read and written.

`path(name)` locates a shipped file; `write_json` / `read_json` / `load_format` are the one way artifacts
are written (atomically) and read (format and version checked); `CpgdrawError` is the one error type
for bad input.
"""

from pathlib import Path

from cpgdraw.assets.errors import CpgdrawError

DEFAULT_SHEET_MM = (60.0, 60.0)  # the paper's sheet, W x H mm; every other one is centred on the same board point
from cpgdraw.assets.io import atomic_write, load_format, read_json, write_json
from cpgdraw.assets.outputs import ASSETS_DIR, check_out, new_staging, partial_folder, publish, run_lock, staged_output


def path(name: str) -> Path:
    """Absolute path of an asset file; FileNotFoundError names the folder searched."""
    p = ASSETS_DIR / name
    if not p.exists():
        raise FileNotFoundError(f"asset {name!r} not found in {ASSETS_DIR}")
    return p


__all__ = [
    "DEFAULT_SHEET_MM",
    "ASSETS_DIR",
    "CpgdrawError",
    "atomic_write",
    "check_out",
    "new_staging",
    "run_lock",
    "load_format",
    "partial_folder",
    "path",
    "publish",
    "read_json",
    "staged_output",
    "write_json",
]
