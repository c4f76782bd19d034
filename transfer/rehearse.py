"""Rehearsal: a line's action refined in the nominal simulator just before the robot draws it.

The map (SOM + IDW, paper sec. 4) gives an action learned at other starts, lengths and angles; what it plans
for this start is an interpolation, 0.7 deg off on average and several degrees off for short lines or near
the sheet's edges. The IK baseline plans through the nominal kinematic model; the CPG planner can do the same
with the nominal simulator: it draws the line in the model from the start joints the calibration gives,
where the model's pen really lands there, and corrects the action by Gauss-Newton on the drawn end and chord
(`transfer.straighten`, the transfer's own refinement) until the model's stroke ends on the line's end and
stays on its chord. The robot still draws it with one CPG action: a dozen model strokes of ~2 ms of CPU each
decide which one.

What the model cannot know is the robot's own difference from it: on a robot unlike the simulation a map
learned on that robot (`transfer.fine_tune`) is not rehearsed (`draw_figure` decides).
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Callable
from concurrent.futures import Future, ThreadPoolExecutor, as_completed
from dataclasses import dataclass, replace

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.measure import LineMeasure
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import make_sheet
from cpgdraw.envs.simulator import StrokeSimulator
from cpgdraw.transfer.straighten import StraightenConfig, straighten


@dataclass(frozen=True)
class RehearsalConfig:
    """max_strokes: model strokes per line at most (probes included); end_tol_mm, straight_tol_mm: the model's
    stroke is good enough when its end is this close to the line's end and its ink this close to its chord;
    patience: a line's refinement ends after this many steps in a row that drew it no better (None: never):
    a line that stalls short of the tolerances mostly stays stalled (the quality table within 0.01 mm with 2)."""

    max_strokes: int = 12
    end_tol_mm: float = 0.05
    straight_tol_mm: float = 0.05
    patience: int | None = 2

    def __post_init__(self):
        if not 1 <= self.max_strokes <= 100:
            raise CpgdrawError(f"max_strokes must be in [1, 100], got {self.max_strokes}")
        if not (self.end_tol_mm > 0 and self.straight_tol_mm > 0):
            raise CpgdrawError("end_tol_mm and straight_tol_mm must be > 0")
        if self.patience is not None and self.patience < 1:
            raise CpgdrawError(f"patience must be at least 1 (or None), got {self.patience}")


@dataclass(frozen=True)
class Rehearsed:
    """A line's rehearsed action and how the model drew it (map-frame mm)."""

    action: np.ndarray  # (k,) the action to draw it with
    model_start_mm: np.ndarray  # where the model's pen lands at the start joints
    end_error_mm: float  # the model stroke's end against the line's end
    straightness_mm: float  # the model stroke's farthest ink from its chord
    map_end_error_mm: float  # the same for the map's own action, before rehearsal
    strokes: int  # model strokes spent
    jacobian: np.ndarray | None = None  # (5, k) the model stroke's residual by action, last known (None: not refined)

    @property
    def error_mm(self) -> float:
        """The model stroke's worst place: end error or bow, whichever is larger."""
        return max(self.end_error_mm, self.straightness_mm)


class _Stopped(Exception):
    """A rehearsal cancelled between two model strokes: its result was not wanted."""


class Pending:
    """A line's rehearsal under way on a worker thread, or (with one worker) to be done when its result is asked
    for: `result()` waits for it; `cancel()` stops it at its next model stroke, or before it begins, and its
    result is then never asked for (a line's halves, not needed once the whole line rehearses well)."""

    def __init__(self, run: Callable[[Callable[[], bool]], Rehearsed], submit=None):
        self._run, self._stop, self._value = run, threading.Event(), None
        self._future = submit(run, self._stop.is_set) if submit is not None else None

    def result(self) -> Rehearsed:
        if self._future is not None:
            return self._future.result()
        if self._value is None:
            self._value = self._run(self._stop.is_set)
        return self._value

    def cancel(self) -> None:
        self._stop.set()
        if self._future is not None:
            self._future.cancel()


def finished(pending: list[Pending]):
    """The indices of `pending` as their rehearsals finish (in order, for those run when asked: one worker)."""
    futures = {p._future: i for i, p in enumerate(pending) if p._future is not None}
    if len(futures) < len(pending):
        yield from range(len(pending))
        return
    for future in as_completed(futures):
        yield futures[future]


class Rehearsal:
    """The nominal simulator of a sheet, to rehearse lines in; `line(q_start, action, end_mm)` one line,
    `lines([...])` several independent ones (a line's pieces) at once, one per core."""

    def __init__(self, sheet_mm, config: RehearsalConfig = RehearsalConfig(), nthread: int | None = 2,
                 workers: int = 2, robot: RobotSpec | None = None):  # fmt: skip
        # nthread: the rollout threads of the simulator lines rehearsed on the caller's thread use (a lone line,
        # the workers idle): two, so that a fresh line's first stroke and its four probes run as 3 strokes' time,
        # not 5 (`straighten(probe_ahead=)`); independent lines instead go to `workers` threads, each with a
        # one-thread simulator of its own (MuJoCo releases the GIL while it steps, so they run on both cores)
        # robot: the simulator's RobotSpec, the nominal NAO's unless the robot's own dynamics were learned
        # (robot_learning.dynamics): then lines are rehearsed the way this robot's servos move its arm
        self.sheet_mm = (float(sheet_mm[0]), float(sheet_mm[1]))
        self.config, self.robot = config, robot
        self.workers = max(1, int(workers))  # 1: every line rehearsed on the caller's thread, one after the other
        self._spare: queue.SimpleQueue = queue.SimpleQueue()
        self._pool: ThreadPoolExecutor | None = None
        # the simulators (~9 ms each) are made on a thread of their own while the drawing perceives its figure
        self._made: Future = Future()
        threading.Thread(target=self._make, args=(nthread,), name="cpgdraw-rehearsal-make", daemon=True).start()

    def _make(self, nthread: int | None) -> None:
        try:
            sheet = make_sheet(self.sheet_mm)
            own = StrokeSimulator(sheet, nthread=nthread, robot=self.robot)
            n_spares = self.workers if self.workers > 1 else 0  # one worker: the caller's thread, on `sim`
            spares = [StrokeSimulator(sheet, nthread=1, robot=self.robot) for _ in range(n_spares)]
            self._made.set_result((own, spares))
        except BaseException as e:  # raised where a simulator is first wanted
            self._made.set_exception(e)

    @property
    def sim(self) -> StrokeSimulator:
        """This rehearsal's own simulator (the worker threads have one each)."""
        return self._made.result()[0]

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
        if self._made.exception() is not None:  # told where a simulator was wanted; nothing to close
            return
        own, spares = self._made.result()
        for sim in spares:
            sim.close()
        own.close()

    def lines(self, requests: list[dict]) -> list[Rehearsed]:
        """`line(**request)` for each request, at once on up to `workers` threads; the same results as one after
        the other (each line's strokes are its own)."""
        if len(requests) <= 1 or self.workers == 1:
            return [self.line(**r) for r in requests]
        return [p.result() for p in self.start(requests)]

    def start(self, requests: list[dict]) -> list[Pending]:
        """`line(**request)` for each request, begun at once on the worker threads (with one worker: each when
        its result is asked for); a cancelled one costs at most the model stroke it is in."""
        if self.workers == 1:
            return [Pending(lambda stopped, r=r: self.line(**r, stopped=stopped)) for r in requests]
        if self._pool is None:
            self._pool = ThreadPoolExecutor(self.workers, thread_name_prefix="cpgdraw-rehearsal")
            for sim in self._made.result()[1]:
                self._spare.put(sim)
        return [Pending(lambda stopped, r=r: self._on_spare(r, stopped), self._pool.submit) for r in requests]

    def _on_spare(self, request: dict, stopped: Callable[[], bool] | None = None) -> Rehearsed:
        sim = self._spare.get()
        try:
            return self.line(**request, sim=sim, stopped=stopped)
        finally:
            self._spare.put(sim)

    def model_start_mm(self, q_start) -> np.ndarray:
        """Where the nominal model's pen settles at the start joints q_start (2,) rad."""
        _, tip, _ = self.sim.settle(np.asarray(q_start, float)[None], readout=True)
        return tip[0]

    def line(self, q_start, action, end_mm, start_mm=None, sim: StrokeSimulator | None = None,
             stopped: Callable[[], bool] | None = None, within_mm: float | None = None,
             jacobian: np.ndarray | None = None) -> Rehearsed:  # fmt: skip
        """Refine `action` (k,) so that the model's stroke from q_start is straight and ends at end_mm (map-frame
        mm), or with start_mm given draws the line start_mm -> end_mm from wherever the model's pen lands
        (its displacement: the model's kinematics are not trusted to place the stroke). sim: the simulator to
        use (default this rehearsal's own); stopped: asked before each model stroke, True ends the rehearsal
        (its result not wanted: `Pending.cancel`); within_mm: good enough once the model's stroke ends and stays
        this close (default the config's tolerances; a warm start, `action` already rehearsed for a nearby start,
        says how close that one came); jacobian (5, k): that one's `Rehearsed.jacobian`, to step with instead of
        probing."""
        sim = sim or self.sim
        q = np.asarray(q_start, float).reshape(2)
        settled, tip, _ = sim.settle(q[None], readout=True)  # once: every model stroke starts from here
        start = tip[0]
        d = np.asarray(end_mm, float) - (start if start_mm is None else np.asarray(start_mm, float))
        end_mm = start + d
        length = float(np.hypot(*d))
        if length < 1e-6:
            raise CpgdrawError("the line's end is where its start lands: nothing to rehearse")
        target = np.array([[np.degrees(np.arctan2(d[1], d[0])), length]])
        c = self.config
        end_tol, straight_tol = c.end_tol_mm, c.straight_tol_mm
        if within_mm is not None:
            end_tol, straight_tol = max(end_tol, within_mm), max(straight_tol, within_mm)
        fit = StraightenConfig(
            max_trials=c.max_strokes - 1,  # the first stroke is the map's own action
            angle_tol_deg=float(np.degrees(end_tol / length)),
            length_tol_mm=end_tol,
            straight_tol_mm=straight_tol,
            patience=c.patience,
        )

        def measure(_start, actions, _aims):
            if stopped is not None and stopped():
                raise _Stopped
            n = len(actions)
            return farthest_reach(sim.run(np.repeat(settled, n, 0), np.repeat(q[None], n, 0), actions).measure)

        known = None if jacobian is None else np.asarray(jacobian, float)[None]
        refine = np.array([c.max_strokes > 1])
        # a simulator of two threads (the caller's, the workers idle) measures the first stroke and the probes
        # together: 5 strokes in the time of 3, not 1 + 4
        ahead = sim.nthread > 1
        out = straighten(measure, start, target, np.asarray(action, float)[None], refine, fit, known, ahead)
        first = out.initial
        jac = out.jacobian[0]
        return Rehearsed(
            action=out.action[0],
            model_start_mm=start,
            end_error_mm=_end_error(start, out.angle_deg[0], out.length_mm[0], end_mm),
            straightness_mm=float(out.straightness_mm[0]),
            map_end_error_mm=_end_error(start, first.angle_deg[0], first.length_mm[0], end_mm),
            strokes=int(out.trials[0]) + 1,
            jacobian=jac if np.all(np.isfinite(jac)) else None,
        )


def farthest_reach(m: LineMeasure) -> LineMeasure:
    """The strokes measured to the farthest their ink reached along the chord, not to where it stopped: a pen
    that overshoots the end and comes back inked past the end (a stem's end sticking out), and a person sees
    that, not the point where it stopped."""
    ends, angles, lengths = m.end_mm.copy(), m.angle_deg.copy(), m.length_mm.copy()
    for i, t in enumerate(m.traces):
        if len(t) < 2 or not lengths[i] > 0:
            continue
        chord = m.end_mm[i] - m.start_mm[i]
        j = int(np.argmax((t - m.start_mm[i]) @ chord))
        d = t[j] - m.start_mm[i]
        ends[i], lengths[i] = t[j], float(np.hypot(*d))
        angles[i] = float(np.degrees(np.arctan2(d[1], d[0])))
    return replace(m, end_mm=ends, angle_deg=angles, length_mm=lengths)


def _end_error(start, angle_deg: float, length_mm: float, end_mm) -> float:
    """How far a stroke of that angle and length from start ends from end_mm (inf if it drew nothing)."""
    if not (np.isfinite(angle_deg) and np.isfinite(length_mm)):
        return float("inf")
    a = np.radians(angle_deg)
    return float(np.linalg.norm(start + length_mm * np.array([np.cos(a), np.sin(a)]) - np.asarray(end_mm)))
