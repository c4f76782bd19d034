"""SimRobot: the MuJoCo NAO arm (envs) as a drawing `Robot`, with the simulator's truth kept apart."""

from __future__ import annotations

import dataclasses
import threading

import mujoco
import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.envs.episode import MAX_DURATION_S, batch_info, row_info
from cpgdraw.envs.render import Kept, SceneRenderer, distort, scene_key
from cpgdraw.envs.robot_spec import RobotSpec
from cpgdraw.envs.scene import DEFAULT_SHEET_MM, make_sheet
from cpgdraw.envs.simulator import FULL, StrokeConfig, StrokeSimulator
from cpgdraw.robots.film import Film, FilmConfig
from cpgdraw.robots.protocol import REST_RAD, MotorProgram, Robot, StrokeLog, check_joint_angles

PEN_LIFT_MM = 12.0  # how far the lifted pen is drawn up in the hand
CAMERA_SIZE = (640, 480)  # the NAO bottom camera's native 640 x 480 mode (resolution 2)
# a figure is printed on the sheet in grey, this share of its darkness: the pen's ink over a black print would
# not darken it, and the robot measures each stroke by the ink it adds (robots.executor), as on a real board
PRINT_SHADE = 0.6
# cameras of closed SimRobots, kept for the next one of the same scene, in the main thread only (a GL context
# is current in one thread at a time, and a thread's id outlives it): making one costs 0.3-0.5 s on Mesa, most
# of a web drawing's first stroke and of a short figure; a kept one is handed over with the next robot's sheet
# painted, so it renders the same
KEPT_CAMERAS = Kept(2, SceneRenderer.close)


class SimRobot(Robot):
    """The simulated NAO: strokes in full physics (`envs.StrokeSimulator`), the camera rendered offscreen.

    Pen-up moves are kinematic (a lifted pen cannot ink); `pen_down` settles the pen on the board in
    physics and leaves a dot where it lands; `stroke` runs the motor program at the 2 ms physics step.

    Simulator truth, which a real robot lacks, is kept out of the `Robot` methods: `last_stroke` (the
    info of NaoDrawLine-v0 for the last stroke: trace_mm is the ink the pen tip laid), `pen_tip_mm()`,
    `sheet_scan()`. `place_figure(picture)` puts a figure on the sheet, as a person would.

    robot: an `envs.RobotSpec` (None: the nominal NAO); only the simulator sees it.
    film: a FilmConfig (or True for the default) records a video in `film.frames`.
    """

    def __init__(
        self,
        sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM,
        *,
        robot: RobotSpec | None = None,
        film: FilmConfig | bool | None = None,
        config: StrokeConfig = StrokeConfig(),
    ):
        self.sim = StrokeSimulator(make_sheet(sheet_mm), config, nthread=1, robot=robot)
        spec = self.sim.robot
        self._noise = np.random.default_rng([7, spec.seed or 0]) if spec.image_noise > 0 else None
        self.sheet_mm = (self.sim.sheet.width_mm, self.sim.sheet.height_mm)
        model = self.sim.model
        self.camera_fovy_deg = float(model.cam_fovy[model.camera("nao_bottom").id])
        self.control_dt_s = float(model.opt.timestep)  # a target per physics step
        self.dry_run = False
        self.film = Film(self.sim, FilmConfig() if film is True else film) if film else None
        self._q = self.sim.physics.home_roll  # commanded roll angles
        self._q_sensed = self._q.copy()
        self._lag = np.zeros(2)  # gear play: where the links rest against their rotors after a move
        self._state: np.ndarray | None = None  # the settled physics state while the pen is down
        self._data = mujoco.MjData(model)
        self._ink: list[tuple[np.ndarray, np.ndarray]] = []  # every (tip_mm, inked) laid on the board
        self._pattern: np.ndarray | None = None
        self._camera: SceneRenderer | None = None
        self._camera_painted = 0
        # what the lens made of the last render, and the scene it showed: a look with nothing moved or inked
        # since (the NAOqi camera's next frame, a look before and after a move that came back) is not rendered
        # again; its sensor noise is new each time, as a camera's
        self._scene_version = 0
        self._last_view: tuple[int, np.ndarray] | None = None
        self.last_stroke: dict | None = None
        self.wipes = 0  # times the operator wiped the board
        self._other_sims: dict[float, StrokeSimulator] = {}

    # -- Robot ----------------------------------------------------------------------------------------
    @property
    def pen_is_down(self) -> bool:
        return self._state is not None

    def move_to(self, q_roll) -> None:
        if self.pen_is_down:
            raise CpgdrawError("lift the pen (pen_up) before moving the arm to another posture")
        q = check_joint_angles(q_roll)
        if self.film:  # to or from the rest posture: the arm swung out of the camera's view for a look
            self.film.transfer(self._q, q, look=bool(np.allclose(q, REST_RAD) or np.allclose(self._q, REST_RAD)))
        # with gear play the links trail their rotors by half the play, against the way the arm came
        lag = -np.sign(q - self._q) * np.asarray(self.sim.robot.backlash_rad) / 2
        if not (np.array_equal(q, self._q) and np.array_equal(lag, self._lag)):  # else the camera sees the same
            self._scene_version += 1
        self._lag, self._q, self._q_sensed = lag, q, q + lag  # the encoders sit on the links

    def pen_down(self) -> None:
        if self.pen_is_down:
            return
        states, tip, q = self.sim.settle(self._q[None], readout=True, link_lag=self._lag[None])
        self._state, self._q_sensed = states[0], q[0]
        self._scene_version += 1
        mujoco.mj_setState(self.sim.model, self._data, self._state, FULL)
        mujoco.mj_forward(self.sim.model, self._data)
        if self.sim.inked(self._data.sensordata)[()]:
            self._lay_ink(tip, np.array([True]))
        if self.film:
            self.film.pose(self._q, lifted=False)

    def pen_up(self) -> None:
        if not self.pen_is_down:
            return
        self._state = None
        self._scene_version += 1
        if self.film:
            self.film.pose(self._q, lifted=True)

    def stroke(self, program: MotorProgram) -> StrokeLog:
        if not self.pen_is_down:
            raise CpgdrawError("put the pen down (pen_down) before a stroke")
        sim = self._simulator_for(program.duration_s)
        targets = program.targets(self._q, sim.times)
        batch = sim.run_targets(self._state[None], targets[None], record=True)
        self.last_stroke = row_info(batch_info(batch, np.full((1, 2), np.nan)), 0)
        if self.film:
            self.film.stroke(batch.states[0], batch.tip_mm[0], batch.inked[0])
        self._lay_ink(batch.tip_mm[0], batch.inked[0], filmed=True)
        self._state = batch.final_state[0].copy()
        self._state[0] = 0.0
        self._q = np.clip(targets[-1], self.sim.physics.ctrl_low, self.sim.physics.ctrl_high)
        self._q_sensed = batch.final_qroll[0].copy()
        self._scene_version += 1
        return StrokeLog(program.commands, sim.config.duration_s)

    def _simulator_for(self, duration_s: float) -> StrokeSimulator:
        """The simulator of strokes of this duration (lines 1 s, arcs longer): same model, same robot."""
        if not (np.isfinite(duration_s) and 0 < duration_s <= MAX_DURATION_S):
            raise CpgdrawError(f"a stroke lasts (0, {MAX_DURATION_S:g}] s, got a program of {duration_s:g} s")
        if abs(duration_s - self.sim.config.duration_s) < 1e-9:
            return self.sim
        key = round(duration_s, 6)
        if key not in self._other_sims:
            config = dataclasses.replace(self.sim.config, duration_s=duration_s)
            self._other_sims[key] = StrokeSimulator(self.sim.sheet, config, nthread=1, robot=self.sim.robot)
        return self._other_sims[key]

    def joint_angles(self) -> np.ndarray:
        return self.sim.robot.quantise(self._q_sensed)  # the encoders count whole steps

    def camera_image(self) -> np.ndarray:
        if self._last_view is None or self._last_view[0] != self._scene_version:
            self._last_view = (self._scene_version, self._render_view())
        view = self._last_view[1]  # kept for the next look: the caller gets its own copy
        if self._noise is None:
            return view.copy()
        noisy = self._noise.normal(0.0, self.sim.robot.image_noise, view.shape)
        noisy += view  # in place: the same numbers as image + noise, without two more frames of floats
        return np.clip(noisy, 0, 255, out=noisy).astype(np.uint8)

    def request_wipe(self) -> None:
        """The operator wipes the board: the ink goes, the figure printed on the sheet stays."""
        self._clear_board()
        self.wipes += 1

    # -- the world around the robot (what a person does) ----------------------------------------------
    def place_figure(self, picture: np.ndarray | None) -> None:
        """A fresh sheet with `picture` (h, w, 3 uint8, covering the sheet) printed on it in grey (PRINT_SHADE of
        its darkness), or a blank one."""
        if picture is not None:
            picture = (255.0 - PRINT_SHADE * (255.0 - np.asarray(picture, np.float32))).round().astype(np.uint8)
        self._pattern = None if picture is None else np.ascontiguousarray(picture)
        self._clear_board()

    # -- simulator truth ------------------------------------------------------------------------------
    def pen_tip_mm(self) -> np.ndarray:
        """Where the pen tip is now, sheet mm (physics truth)."""
        if self.pen_is_down:
            mujoco.mj_setState(self.sim.model, self._data, self._state, FULL)
            mujoco.mj_forward(self.sim.model, self._data)
        else:
            self.sim.physics.pose(self._data, self._q, PEN_LIFT_MM)
        return self.sim.sheet.to_sheet(self._data.site("pen_tip").xpos[:2])

    def ink_traces(self) -> list[np.ndarray]:
        """Every stroke's ink as the pen tip laid it since the last wipe (time-ordered, sheet mm; not the dots
        a pen leaves where it lands): physics truth, for evaluation."""
        return [tip[inked] for tip, inked in self._ink if len(inked) > 1]

    def sheet_scan(self, with_figure: bool = True) -> np.ndarray:
        """The sheet as a flat scan: the ink the pen laid, over the figure or alone."""
        camera = self._camera_renderer()
        if with_figure:
            return camera.sheet_scan()
        camera.set_pattern_visible(False)
        scan = camera.sheet_scan()
        camera.set_pattern_visible(True)
        return scan

    # -- internals ------------------------------------------------------------------------------------
    def _clear_board(self) -> None:
        """No ink on the board, and the sheet's figure shown by the camera and the film."""
        self._ink, self._camera_painted = [], 0
        self._scene_version += 1
        for r in self._renderers():
            r.set_pattern(self._pattern)
        if self.film:
            self.film.set_pattern(self._pattern)

    def _render_view(self) -> np.ndarray:
        """The bottom camera's picture of the scene now, through its lens, before the sensor's noise."""
        camera = self._camera_renderer()
        if self.pen_is_down:
            image = camera.render_state(self._state, "nao_bottom")
        else:
            image = camera.render_pose(self._q, "nao_bottom", PEN_LIFT_MM)
        spec = self.sim.robot
        return distort(image, spec.lens_k1, spec.lens_k2, self.camera_fovy_deg)

    def _renderers(self) -> list[SceneRenderer]:
        return [self._camera] if self._camera is not None else []  # the film's renderer is the film's own

    def _camera_key(self) -> tuple | None:
        """What a kept camera must share with this robot to render its scene (sheet, variant); None: not in
        the main thread, where no camera is kept."""
        if threading.current_thread() is not threading.main_thread():
            return None
        return (*scene_key(self.sim), CAMERA_SIZE)

    def _camera_renderer(self) -> SceneRenderer:
        if self._camera is None:
            key = self._camera_key()
            kept = KEPT_CAMERAS.take(key) if key is not None else None
            self._camera = kept or SceneRenderer(self.sim.model, self.sim.sheet, *CAMERA_SIZE)
            self._camera.show_pattern = True
            self._camera.set_pattern(self._pattern)  # a kept camera's last board goes: this robot's sheet
            self._camera_painted = 0
        for tip, inked in self._ink[self._camera_painted :]:
            self._camera.paint_ink(tip, inked, upload=False)
        if self._camera_painted < len(self._ink):
            self._camera.upload()
        self._camera_painted = len(self._ink)
        return self._camera

    def _keep_camera(self) -> None:
        """This robot's camera kept for the next robot of the same scene, or closed outside the main thread."""
        camera, self._camera, key = self._camera, None, self._camera_key()
        if key is None:
            camera.close()
        else:
            KEPT_CAMERAS.keep(key, camera)

    def _lay_ink(self, tip_mm: np.ndarray, inked: np.ndarray, filmed: bool = False) -> None:
        self._ink.append((tip_mm, inked))
        self._scene_version += 1
        if self.film and not filmed:  # a filmed stroke painted its ink frame by frame already
            self.film.paint_ink(tip_mm, inked)

    def close(self) -> None:
        if self._camera is not None:
            self._keep_camera()
        if self.film:
            self.film.close()
        self.sim.close()
        for sim in self._other_sims.values():
            sim.close()


def camera_view(picture: np.ndarray | None, sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM) -> np.ndarray:
    """What the simulated NAO's bottom camera sees of `picture` on its sheet, the arm out of view."""
    from cpgdraw.robots.protocol import look

    robot = SimRobot(sheet_mm)
    try:
        robot.place_figure(picture)
        return look(robot)
    finally:
        robot.close()
