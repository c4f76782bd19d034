"""The subcommands that study or serve robots: `cpgdraw mismatch`, `study`, `serve-naoqi` and `serve-web`
(their parsers; `scripts.cli` builds the command line from them)."""

from __future__ import annotations

from pathlib import Path

from cpgdraw.scripts.arguments import (
    command,
    latency_ms,
    number,
    out_path,
    positive_float,
    positive_int,
    share,
    tcp_port,
    variant,
)
from cpgdraw.transfer.learning import METHODS, LearnConfig


def mismatch(sub) -> None:
    from cpgdraw.studies.mismatch import CONTROLLERS, MismatchConfig

    cfg = MismatchConfig()
    p = sub.add_parser("mismatch", help="ten drawers a NAO owner can choose, on NAO variants nobody has a model of")
    p.add_argument("--robots", type=positive_int, default=cfg.robots, help="sampled variants (RobotSpec.sample)")
    p.add_argument("--seed", type=int, default=0, help="the first variant's seed; the others follow")
    p.add_argument("--postures", type=positive_int, default=cfg.calibration_postures, help="calibration postures")
    p.add_argument("--fine-tune-strokes", type=positive_int, default=cfg.fine_tune_strokes,
                   help="robot strokes of the fine-tuning")  # fmt: skip
    p.add_argument("--fine-tune-wipes", type=int, default=cfg.fine_tune_wipes, help="wipes it may ask for")
    p.add_argument("--scratch-strokes", type=positive_int, default=cfg.scratch_strokes,
                   help="robot strokes of the learning from nothing")  # fmt: skip
    p.add_argument("--scratch-lengths", type=positive_float, nargs="+", default=list(cfg.scratch_lengths_mm),
                   metavar="MM", help="the line lengths the learning from nothing learns, mm")  # fmt: skip
    p.add_argument("--figures", default=cfg.figures, help="built-in figures to draw, one character each (A X Y Z O S)")
    p.add_argument("--drawers", nargs="+", choices=CONTROLLERS, default=list(cfg.drawers), metavar="DRAWER",
                   help="the drawers compared (default: all ten); only the learning they need is done")  # fmt: skip
    p.add_argument("--dynamics-rounds", type=positive_int, default=cfg.dynamics.rounds,
                   help=f"draw_learned: rounds of {cfg.dynamics.strokes_per_round} learning lines at most")  # fmt: skip
    p.add_argument("--via-naoqi", action="store_true",
                   help="drive each variant over NAOqi, served as `serve-naoqi --no-truth` serves it")  # fmt: skip
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=positive_int, default=None,
                   help="LocalCluster workers (default: the cores; 1: in this process, no cluster)")  # fmt: skip
    p.add_argument("--wait-workers", type=positive_float, default=60.0, metavar="S",
                   help="with --scheduler: fail when no worker has joined after S seconds")  # fmt: skip
    p.add_argument("--out", type=out_path, default=None, help="output folder (default runs/mismatch__SEED__TIME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--markdown", action="store_true", help="also print the tables of docs/robot-learning.md")
    p.set_defaults(func=command("cpgdraw.scripts.mismatch", "run_mismatch"))


def study(sub) -> None:
    p = sub.add_parser("study", help="seeds x methods x robots of learning runs as Dask tasks (local or a cluster)")
    p.add_argument("--seeds", type=positive_int, default=20, help="learning seeds per method and robot")
    p.add_argument("--samples", type=positive_int, default=100, help="samples per learning run")
    p.add_argument(
        "--methods", nargs="+", default=["paper", "angle+length"], help=f"transfer methods ({', '.join(METHODS)})"
    )
    p.add_argument("--robots", type=int, default=0, help="NAO variants (seeds 0..M-1) beside the nominal robot")
    p.add_argument("--lengths", type=number, nargs="+", default=list(LearnConfig().lengths_mm), help="lengths, mm")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a Dask scheduler (default: a LocalCluster)")
    p.add_argument("--workers", type=positive_int, default=None, help="LocalCluster workers (default: the cores)")
    p.add_argument("--wait-workers", type=positive_float, default=60.0, metavar="S",
                   help="with --scheduler: fail when no worker has joined after S seconds")  # fmt: skip
    p.add_argument("--retries", type=int, default=2, help="retries of a failing run before it is reported")
    p.add_argument("--out", type=out_path, default=None, help="output folder (default runs/study__0__TIME)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=command("cpgdraw.scripts.study", "run_study_command"))


def naoqi(sub) -> None:
    p = sub.add_parser(
        "serve-naoqi",
        help="serve the simulated NAO as NAOqi services (ALMotion, ALVideoDevice, ...), as a NAO answers",
        epilog="By default the robot behaves as a NAO V6 with NAOqi 2.8 does: it starts resting, wakeUp leaves "
        "it standing (not drawing), Autonomous Life and Smart Stiffness are on, keyframes are followed smoothly "
        "at ALMotion's cycle behind the DCM's delay, camera frames come from a buffer. --fast: the unit tests' "
        "robot (already drawing, keyframes reached at once, every frame fresh).",
    )
    p.add_argument("--port", type=tcp_port, default=9559, help="TCP port (0: a free one, printed)")
    p.add_argument("--host", default="127.0.0.1", help="listen address (default loopback: NAOqi has no auth)")
    p.add_argument("--url-file", type=Path, default=None, help="write tcp://HOST:PORT here once serving")
    p.add_argument("--realtime", action="store_true", help="motions take their wall-clock time")
    timing = p.add_mutually_exclusive_group()
    timing.add_argument("--naoqi", choices=["2.1", "2.8"], default="2.8", help="timings: 2.1 (a V5) or 2.8 (a V6)")
    timing.add_argument("--fast", action="store_true", help="the unit tests' robot (see below)")
    p.add_argument("--latency-ms", type=latency_ms, default=0.0, help="added to every call (a network's)")
    p.add_argument("--flaky", type=share, default=0.0, help="share of camera calls that return None (seeded)")
    p.add_argument("--seed", type=int, default=0, help="seeds Autonomous Life's idle motion and --flaky")
    p.add_argument("--fault-after", type=positive_int, default=None, metavar="N",
                   help="a fault, to test a client: every arm joint goes limp after N motion calls")  # fmt: skip
    p.add_argument("--no-truth", action="store_true", help="serve only what a real NAO has (no CpgdrawSimulator)")
    p.add_argument("--pattern", type=Path, default=None, help="a figure printed on the simulated sheet")
    variant(p)
    p.set_defaults(func=command("cpgdraw.scripts.serve_naoqi", "run_serve_naoqi"))


def web(sub) -> None:
    p = sub.add_parser(
        "serve-web",
        help="a page to sketch or upload a figure and watch the robot copy it (needs the [web] extra)",
        epilog="The page and its HTTP API (POST /api/drawings, GET /api/drawings/{id}, .../events, .../files/NAME, "
        "DELETE) are described in the README. It listens on loopback; with --host ADDRESS (e.g. 0.0.0.0) every "
        "request needs the token printed at start: a robot arm must not be driven by whoever is on the network.",
    )
    p.add_argument("--port", type=tcp_port, default=8000, help="TCP port (0: a free one, printed)")
    p.add_argument("--host", default="127.0.0.1", help="listen address (default loopback; any other needs the token)")
    p.add_argument("--url-file", type=Path, default=None, help="write the page's URL (and token) here once serving")
    p.add_argument("--robot", default=None, metavar="URL", help="draw on the NAO at URL over NAOqi (e.g. "
                   "tcp://nao.local:9559, or what serve-naoqi prints); default: a simulated NAO, filmed")  # fmt: skip
    p.add_argument("--map", type=Path, default=None, help="map.json to draw with (default: the shipped map)")
    p.add_argument("--arc-map", type=Path, default=None, help="arc_map.json (default: the shipped arc map)")
    p.add_argument("--calibration", type=Path, default=None,
                   help="calibration.json of that robot (default: the shipped one, the simulated NAO's)")  # fmt: skip
    p.add_argument("--out", type=out_path, default=Path("runs/web"),
                   help="a folder per drawing; the earlier ones are the page's gallery (default runs/web)")  # fmt: skip
    p.add_argument("--keep-drawings", type=positive_int, default=500,
                   help="keep at most this many ended drawings in --out, the oldest removed first (default 500)")
    p.add_argument("--keep-mb", type=positive_int, default=5120,
                   help="keep at most this many MB of ended drawings in --out, oldest removed first (default 5120)")
    p.add_argument("--video-size", type=positive_int, nargs=2, default=(480, 360), metavar=("W", "H"),
                   help="one panel of the film, px (default 480 360)")  # fmt: skip
    p.set_defaults(func=command("cpgdraw.scripts.serve_web", "run_serve_web"))
