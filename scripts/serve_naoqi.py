"""`cpgdraw serve-naoqi`: the simulated NAO arm as NAOqi services over LibQi (robots.naoqi_server)."""

from __future__ import annotations

import argparse
import threading

from cpgdraw import assets
from cpgdraw.perception.images import read_image
from cpgdraw.robots.sim_robot import SimRobot
from cpgdraw.scripts.runs import robot_spec


def run_serve_naoqi(args: argparse.Namespace) -> int:
    from cpgdraw.robots.naoqi_server import serve

    spec = robot_spec(args)
    pattern = read_image(args.pattern) if args.pattern else None
    truth = not args.no_truth
    session, url, robot = serve(
        lambda: SimRobot(robot=spec), args.host, args.port, args.realtime, truth,
        naoqi="fast" if args.fast else args.naoqi, latency_ms=args.latency_ms, flaky=args.flaky, seed=args.seed,
        stiffness_drop_after=args.fault_after,
    )  # fmt: skip
    if pattern is not None:
        robot.place_figure(pattern)
    if args.host not in ("127.0.0.1", "localhost"):
        print(f"warning: listening on {args.host}: NAOqi has no authentication, anyone who can reach it drives the arm")
    which = f"variant {args.robot_seed}" if spec else "nominal"
    served = ", the unit tests' fast robot" if args.fast else f", NAOqi {args.naoqi} timings"
    served += "" if truth else ", only what a real NAO serves"
    print(f"serving the simulated NAO ({which}{served}) at {url}", flush=True)
    if args.url_file:
        assets.atomic_write(args.url_file, lambda p: p.write_text(url + "\n"))
    try:
        threading.Event().wait()  # until Ctrl-C or a signal
    finally:
        session.close()
    return 0
