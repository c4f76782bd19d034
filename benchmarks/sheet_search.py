"""How large a sheet can the arm draw on? Reach, camera view and board, for landscape sheets.

    python benchmarks/sheet_search.py [--heights 40 45 50] [--step 10]

Every sheet is centred on the board point (envs.scene.SHEET_CENTRE_TORSO). For each height, widths grow in
steps until the sheet is no longer (1) wholly reachable with both roll joints inside their limits
(`make_sheet`: the planar inverse kinematics of a 61 x 61 grid over it), (2) on the 160 x 160 mm board, and
(3) seen whole by the bottom camera from its fixed head pose, its four markers found. Prints the widest
sheet of each height that passes all three.
"""

from __future__ import annotations

import argparse

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.scene import make_sheet
from cpgdraw.perception.markers import find_markers
from cpgdraw.robots import SimRobot
from cpgdraw.robots.protocol import look

BOARD_MM = 160.0


def passes(w: float, h: float) -> str | None:
    """None if a w x h sheet passes, else which test it fails."""
    try:
        make_sheet((w, h))
    except CpgdrawError:
        return "reach"
    if w > BOARD_MM or h > BOARD_MM:
        return "board"
    robot = SimRobot((w, h))
    try:
        find_markers(look(robot), sheet_mm=(w, h))
    except CpgdrawError:
        return "camera"
    finally:
        robot.close()
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--heights", type=float, nargs="+", default=[40.0, 45.0, 50.0, 60.0])
    parser.add_argument("--step", type=float, default=10.0)
    args = parser.parse_args()
    for h in args.heights:
        w, best, why = h, None, None
        while why is None:
            why = passes(w, h)
            if why is None:
                best = w
                w += args.step
        print(f"height {h:g} mm: widest {best:g} mm" if best else f"height {h:g} mm: none", f"({w:g} mm fails: {why})")


if __name__ == "__main__":
    main()
