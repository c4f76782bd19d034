"""`cpgdraw serve-web`: the page to sketch a figure and watch the robot copy it (web.serve)."""

from __future__ import annotations

import argparse

from cpgdraw.assets.errors import CpgdrawError


def run_serve_web(args: argparse.Namespace) -> int:
    try:
        from cpgdraw.web import Retention, WorkerConfig, serve
    except ImportError as e:  # starlette, uvicorn or python-multipart missing
        raise CpgdrawError(f"serve-web needs the web extra ({e.name} is missing): pip install -e '.[web]'") from None
    for name in ("map", "arc_map", "calibration"):
        path = getattr(args, name)
        if path is not None and not path.is_file():
            raise CpgdrawError(f"--{name.replace('_', '-')} {path} is not a file")
    width, height = args.video_size
    if width % 8 or height % 8:
        raise CpgdrawError(f"--video-size {width} {height}: both must be multiples of 8 (the MP4's macroblocks)")
    worker = WorkerConfig(robot_url=args.robot, map_path=_text(args.map), arc_map_path=_text(args.arc_map),
                          calibration_path=_text(args.calibration), film_width=width, film_height=height)  # fmt: skip
    try:
        serve(args.out, args.host, args.port, args.url_file, worker,
              retention=Retention(args.keep_drawings, args.keep_mb * 1024 * 1024))  # fmt: skip
    except KeyboardInterrupt:  # Ctrl-C or SIGTERM after uvicorn's own shutdown: the drawings so far are kept
        pass
    print(f"stopped; the drawings are in {args.out}")
    return 0


def _text(path) -> str | None:
    return None if path is None else str(path)
