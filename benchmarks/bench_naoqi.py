"""Time per stroke over LibQi (NaoqiRobot -> serve-naoqi on loopback) against the direct SimRobot (not a test).

    python benchmarks/bench_naoqi.py [--strokes 20]

Each stroke is what draw_figure does per line: move the lifted pen to the start, lower it, one CPG action,
lift it. Both robots run the same strokes in one run, interleaved, on the same machine.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from cpgdraw.robots import CPGAction, SimRobot
from cpgdraw.robots.naoqi_robot import NaoqiRobot
from cpgdraw.robots.naoqi_server import serve


def one_stroke(robot, q, alpha) -> None:
    robot.pen_up()
    robot.move_to(q)
    robot.pen_down()
    robot.stroke(CPGAction(tuple(alpha)))
    robot.pen_up()


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--strokes", type=int, default=20)
    args = parser.parse_args()
    session, url, served = serve(SimRobot, naoqi="fast")  # LibQi's own overhead, not NAOqi's timings
    nao, direct = NaoqiRobot(url), SimRobot()
    rng = np.random.default_rng(0)
    qs = direct.sim.sheet.joints_for(rng.uniform(20, 40, (args.strokes, 2)))
    alphas = rng.uniform(-0.015, 0.015, (args.strokes, 2))
    times = {"naoqi": [], "direct": []}
    for q, a in zip(qs, alphas):
        for name, robot in (("naoqi", nao), ("direct", direct)):
            t0 = time.perf_counter()
            one_stroke(robot, q, a)
            times[name].append(time.perf_counter() - t0)
    naoqi, simulated = 1000 * np.median(times["naoqi"]), 1000 * np.median(times["direct"])
    print(f"{args.strokes} strokes (move, pen down, one CPG action of 1 s, pen up), median per stroke:")
    print(f"  over LibQi (4 ALMotion motions, each checked by 2 calls):  {naoqi:7.1f} ms")
    print(f"  direct SimRobot:                                           {simulated:7.1f} ms")
    print(
        f"  LibQi overhead: {naoqi - simulated:.1f} ms per stroke ({naoqi / simulated:.2f}x); "
        "on a real NAO a stroke takes ~2 s"
    )
    nao.close()
    direct.close()
    session.close()
    served.close()


if __name__ == "__main__":
    main()
