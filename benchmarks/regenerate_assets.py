"""`make assets`: regenerate the shipped data files from the commands recorded inside them.

Every shipped artifact in assets/ records the `cpgdraw` command that made it. This reruns each one into
runs/assets/NAME/ (never into assets/: `--out` refuses the package's own data) and, when it finishes, copies
its file over the shipped one: the only way the shipped data changes. Hours for all of them on 2 cores
(`--list` shows the commands; `--only NAME` regenerates one).

    python benchmarks/regenerate_assets.py --list
    python benchmarks/regenerate_assets.py --only calibration.json
"""

from __future__ import annotations

import argparse
import shlex
import shutil
import subprocess
import sys
import time
from pathlib import Path

from cpgdraw import assets

PRODUCES = {"acquire": "acquisition.json", "learn": "map.json", "calibrate": "calibration.json",
            "learn-arcs": "arc_map.json"}  # fmt: skip


def recorded_command(name: str) -> list[str]:
    """The cpgdraw command (argv after `cpgdraw`) a shipped file records, its --out dropped."""
    doc = assets.read_json(assets.path(name))
    command = (doc.get("meta") or {}).get("command") or doc.get("command") or ""
    argv = shlex.split(command)[1:] if command.startswith("cpgdraw ") else []
    if not argv or argv[0] not in PRODUCES:
        raise assets.CpgdrawError(f"{name} records no command that regenerates it ({command!r})")
    out = [a for i, a in enumerate(argv) if a != "--out" and (i == 0 or argv[i - 1] != "--out")]
    return [a for a in out if a not in ("--force", "--resume")]


def shipped_files() -> list[str]:
    return sorted(p.name for p in assets.ASSETS_DIR.glob("*.json") if p.name != "learning.json")


def companion(name: str, command: list[str]) -> bool:
    """Whether the shipped learning.json is the log of the run that makes `name` (same recorded command)."""
    try:
        return recorded_command("learning.json") == command
    except assets.CpgdrawError:
        return False


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--list", action="store_true", help="print each file's command, run none")
    p.add_argument("--only", nargs="+", default=None, metavar="NAME", help="these shipped files only")
    args = p.parse_args(argv)
    names = args.only or shipped_files()
    for name in names:
        command = recorded_command(name)
        out = Path("runs/assets") / f"{Path(name).stem}__{time.strftime('%Y%m%d-%H%M%S')}"  # a new folder
        print(f"{name}: cpgdraw {shlex.join(command)} --out {out}")
        if args.list:
            continue
        subprocess.run([sys.executable, "-m", "cpgdraw.scripts.cli", *command, "--out", str(out)], check=True)
        shutil.copyfile(out / PRODUCES[command[0]], assets.ASSETS_DIR / name)
        if companion(name, command):
            shutil.copyfile(out / "learning.json", assets.ASSETS_DIR / "learning.json")
        print(f"  -> {assets.ASSETS_DIR / name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
