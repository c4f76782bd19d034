"""Shipped MJCF models and data files; `path(name)` locates one."""

from pathlib import Path

ASSETS_DIR = Path(__file__).resolve().parent


def path(name: str) -> Path:
    """Absolute path of an asset file; FileNotFoundError names the folder searched."""
    p = ASSETS_DIR / name
    if not p.exists():
        raise FileNotFoundError(f"asset {name!r} not found in {ASSETS_DIR}")
    return p
