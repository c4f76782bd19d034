"""Artifact files: atomic JSON writes, and reading a JSON file that must carry a known format."""

from __future__ import annotations

import json
import math
import os
import tempfile
from pathlib import Path
from typing import Any

import numpy as np

from cpgdraw.assets.errors import CpgdrawError


def _default(o: Any):
    if isinstance(o, np.ndarray):
        return o.tolist()
    if isinstance(o, np.generic):
        return o.item()
    if isinstance(o, Path):
        return str(o)
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def atomic_write(path: str | Path, write, private: bool = False) -> None:
    """Write a file atomically: `write(tmp_path)` fills a temporary file in the same folder, then
    os.replace puts it in place, so a reader never sees half a file and an interruption leaves the old one.
    private: readable by its owner only (0600: it holds a secret), from its first byte."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.stem}.", suffix=path.suffix or ".tmp")
    os.close(fd)
    try:
        write(Path(tmp))
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o600 if private else 0o666 & ~umask)  # mkstemp makes 0600; an artifact is as readable as any
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _finite(obj: Any) -> Any:
    """NaN and infinities become null: they are not JSON, and a reader in another language fails on them."""
    if type(obj) is float:  # most of a drawing's numbers: math.isfinite is a tenth of np.isfinite's cost here
        return obj if math.isfinite(obj) else None
    if isinstance(obj, float | np.floating):
        return float(obj) if np.isfinite(obj) else None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, list | tuple):
        return [_finite(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _finite(obj.tolist())
    return obj


def write_json(path: str | Path, obj: Any) -> None:
    """Write JSON atomically (numpy arrays and scalars become lists and numbers, NaN and inf null)."""
    text = json.dumps(_finite(obj), indent=1, default=_default, allow_nan=False)
    atomic_write(path, lambda tmp: tmp.write_text(text))


MAX_JSON_BYTES = 200 * 2**20  # the largest artifact cpgdraw writes is a few MB; /dev/zero is not one


def read_json(path: str | Path, max_bytes: int = MAX_JSON_BYTES) -> Any:
    """Parsed JSON; CpgdrawError when the file is missing, larger than max_bytes (read no further: an
    endless device is refused too), not JSON, or holds NaN or Infinity (cpgdraw writes those as null)."""
    path = Path(path)
    if not path.exists():
        raise CpgdrawError(f"{path} does not exist")
    if path.is_dir():
        raise CpgdrawError(f"{path} is a folder, not a JSON file")
    with open(path, "rb") as f:
        data = f.read(max_bytes + 1)
    if len(data) > max_bytes:
        raise CpgdrawError(f"{path} is larger than {max_bytes / 2**20:g} MB: not a cpgdraw file")

    def not_finite(word: str):
        raise CpgdrawError(f"{path} holds {word}: every number must be finite")

    try:
        return json.loads(data.decode("utf-8"), parse_constant=not_finite)
    except (json.JSONDecodeError, UnicodeDecodeError) as e:
        raise CpgdrawError(f"{path} is not valid JSON ({e})") from None


def load_format(path: str | Path, fmt: str, versions: tuple[int, ...], made_by: str) -> dict:
    """A JSON object whose "format" is `fmt` and "version" one of `versions`.

    made_by names the command that makes such a file, for the message when the file is missing.
    """
    path = Path(path)
    if not path.exists():
        raise CpgdrawError(f"{path} does not exist; `{made_by}` makes one")
    d = read_json(path)
    if not isinstance(d, dict) or d.get("format") != fmt:
        what = fmt.replace(".", " ").replace("_", " ")
        raise CpgdrawError(f"{path} is not a {what} file (its format field must be {fmt!r})")
    if d.get("version") not in versions:
        raise CpgdrawError(
            f"{path} has {fmt} version {d.get('version')!r}; this cpgdraw reads version "
            + " or ".join(str(v) for v in versions)
        )
    return d
