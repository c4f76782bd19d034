"""Issue 37: what makes a drawing cheaper must not change it: pieces rehearsed at once as one after the other,
the film encoded on a thread of its own (its failures still told), the film rendered without multisampling."""

import numpy as np
import pytest

from cpgdraw.drawing.shipped import default_calibration, default_map
from cpgdraw.robots.film import FilmConfig
from cpgdraw.robots.video import VideoFiles
from cpgdraw.transfer.rehearse import Rehearsal


def _requests(ends: list) -> list[dict]:
    """The rehearsals of lines (a, b), as the planner asks for them: the shipped map's action, the shipped
    calibration's start joints."""
    cmap, cal = default_map(), default_calibration()
    requests = []
    for a, b in ends:
        d = b - a
        action = cmap.plan(a, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)))
        requests.append({"q_start": cal.joints_for(a), "action": action, "end_mm": b})
    return requests


def test_lines_rehearsed_at_once_are_the_lines_rehearsed_one_after_the_other():
    ends = [(np.array([12.0, 40.0]), np.array([24.0, 34.0])), (np.array([24.0, 34.0]), np.array([36.0, 28.0])),
            (np.array([36.0, 28.0]), np.array([48.0, 22.0]))]  # fmt: skip
    requests = _requests(ends)
    rehearsal = Rehearsal((60.0, 60.0), workers=2)
    try:
        together = rehearsal.lines(requests)
        alone = [rehearsal.line(**r) for r in requests]
    finally:
        rehearsal.close()
    for t, a in zip(together, alone):
        np.testing.assert_array_equal(t.action, a.action)
        assert t.end_error_mm == a.end_error_mm and t.strokes == a.strokes


def test_a_cancelled_rehearsal_stops_and_leaves_the_others_as_they_would_be():
    requests = _requests([(np.array([20.0, 20.0]), np.array([34.0, 24.0])), (np.array([30.0, 40.0]),
                                                                          np.array([18.0, 30.0]))])  # fmt: skip
    for workers in (1, 2):
        rehearsal = Rehearsal((60.0, 60.0), workers=workers)
        try:
            first, second = rehearsal.start(requests)
            second.cancel()
            kept = first.result()
            alone = rehearsal.line(**requests[0])
            again = rehearsal.lines(requests)  # the cancelled one's simulator serves again
        finally:
            rehearsal.close()
        np.testing.assert_array_equal(kept.action, alone.action)
        np.testing.assert_array_equal(again[0].action, alone.action)
        assert kept.end_error_mm == alone.end_error_mm and kept.strokes == alone.strokes


def test_the_rehearsals_simulators_made_on_their_own_thread_tell_a_failure_where_first_wanted(monkeypatch):
    from cpgdraw.transfer import rehearse

    def broken(self, *args, **kwargs):
        raise ValueError("no model here")

    monkeypatch.setattr(rehearse.StrokeSimulator, "__init__", broken)
    rehearsal = Rehearsal((60.0, 60.0))
    with pytest.raises(ValueError, match="no model here"):
        rehearsal.line(**_requests([(np.array([20.0, 20.0]), np.array([34.0, 24.0]))])[0])
    rehearsal.close()  # quietly: there is nothing to close


def test_a_long_lines_cuts_begun_with_it_and_given_up_early_plan_it_as_trying_them_in_turn():
    """X's long stroke: its cuts in 2, 3 and 4 pieces rehearsed with the whole line, each given up once one of its
    pieces draws no better than 0.8 of the best so far, choose the pieces that trying the cuts one after the
    other chooses, to the bit."""
    from cpgdraw.drawing.figure import DrawConfig
    from cpgdraw.drawing.planner import LinePlanner

    a, b = np.array([17.0, 12.0]), np.array([43.0, 48.0])
    config = DrawConfig()
    rehearsal = Rehearsal((60.0, 60.0), workers=2)
    try:
        planner = LinePlanner("cpg", default_map(), default_calibration(), (60.0, 60.0), config, rehearsal=rehearsal)
        together, why = planner.plan(a, b)
        whole = planner.stroke(a, b)
        in_turn = planner._pieces(a, b, whole)  # no cut begun ahead: each cut rehearsed when it is tried
    finally:
        rehearsal.close()
    assert why is not None and len(together) == len(in_turn) > 1
    for t, s in zip(together, in_turn):
        np.testing.assert_array_equal(t.action, s.action)
        assert t.rehearsal["model_error_mm"] == s.rehearsal["model_error_mm"]


def test_a_piece_set_off_from_where_the_last_ended_is_rehearsed_warm_in_few_strokes_and_as_well():
    """A joined piece is rehearsed again from the last piece's end encoders: from its own rehearsed action and
    Jacobian (no probes), until it draws about as well as it did from the calibration's start."""
    (request,) = _requests([(np.array([14.0, 38.0]), np.array([30.0, 30.0]))])
    moved = {**request, "q_start": request["q_start"] + np.array([0.004, -0.003])}  # ~0.2 mm off, as an ink end
    rehearsal = Rehearsal((60.0, 60.0), workers=1)
    try:
        first = rehearsal.line(**request)
        cold = rehearsal.line(**moved)
        warm = rehearsal.line(**{**moved, "action": first.action}, jacobian=first.jacobian,
                              within_mm=first.error_mm + 0.005)  # fmt: skip
    finally:
        rehearsal.close()
    assert first.jacobian is not None and first.jacobian.shape == (5, len(first.action))
    assert cold.strokes == 12 and warm.strokes <= 3
    assert warm.error_mm <= max(0.05, first.error_mm + 0.005) and warm.error_mm <= cold.error_mm + 0.01


def test_the_film_is_encoded_on_its_own_thread_and_its_files_are_whole(tmp_path):
    video = VideoFiles(tmp_path, fps=30)
    frames = [np.full((64, 96, 3), 6 * k, np.uint8) for k in range(40)]
    for f in frames:
        video.append(f)
    assert sorted(video.finish()) == ["drawing.gif", "drawing.mp4", "final.png"]
    import imageio.v2 as imageio
    import imageio_ffmpeg

    assert imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "drawing.mp4"))[0] == 40
    assert np.array_equal(imageio.imread(tmp_path / "final.png"), frames[-1])


def test_an_encoder_failure_reaches_the_drawing(tmp_path):
    video = VideoFiles(tmp_path, fps=30)
    video.append(np.zeros((64, 96, 3), np.uint8))
    video.append(np.zeros((10, 10), np.uint8))  # not a frame FFmpeg takes after the first: the encoder fails
    with pytest.raises(Exception):  # noqa: B017 - FFmpeg's own error, whatever its type
        for _ in range(50):
            video.append(np.zeros((64, 96, 3), np.uint8))
        video.finish()


def test_the_film_renders_without_multisampling_and_the_robots_camera_with():
    from cpgdraw.robots.sim_robot import SimRobot

    robot = SimRobot((60.0, 60.0), film=FilmConfig(width=160, height=120))
    try:
        robot.camera_image()
        assert robot.sim.model.vis.quality.offsamples == 4  # the model's, for the camera the robot sees with
        assert robot.film.config.samples == 0
    finally:
        robot.close()


def test_the_wide_shot_from_a_smaller_texture_looks_as_from_the_scenes_and_bad_sizes_are_refused():
    """The film's wide shot sees the board at ~150 px: its paper uploaded at 320 texels (the painted 640 shrunk)
    renders as the scene's 640 do, the ink and the printed figure where they were."""
    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.scene import PAPER_PX, load_model, make_sheet

    sheet, frames = make_sheet((60.0, 60.0)), []
    ink = np.array([[17.0, 12.0], [30.0, 48.0], [43.0, 12.0]])
    for px in (PAPER_PX, FilmConfig().wide_paper_px):
        renderer = SceneRenderer(load_model(sheet, paper_px=px), sheet, 480, 360, samples=0, paint_px=PAPER_PX)
        try:
            renderer.paint_ink(np.linspace(ink[0], ink[1], 60), np.ones(60, bool))
            renderer.paint_ink(np.linspace(ink[1], ink[2], 60), np.ones(60, bool))
            renderer.physics.pose(renderer.data, sheet.joints_for(ink[2]), 0.0)
            frames.append(renderer.render(renderer.data, "front").astype(int))
            assert renderer.paper.shape == (PAPER_PX, PAPER_PX, 3)
        finally:
            renderer.close()
    diff = np.abs(frames[0] - frames[1]).max(axis=2)
    assert diff.mean() < 0.05 and np.mean(diff > 8) < 0.002  # a few ink-edge pixels, nothing moved
    scene = load_model(sheet)
    assert scene.tex_width[scene.texture("paper").id] == PAPER_PX  # the paper is placed for the scene's texels
    with pytest.raises(ValueError, match="wide_paper_px must be in"):
        FilmConfig(wide_paper_px=8)


def test_the_composed_close_up_looks_as_the_rendered_one():
    import mujoco

    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.simulator import StrokeSimulator
    from cpgdraw.envs.top_view import TopView

    sim = StrokeSimulator()
    renderer = SceneRenderer(sim.model, sim.sheet, 240, 180, samples=0)
    data = mujoco.MjData(sim.model)
    try:
        renderer.paint_ink(np.array([[10.0, 10.0], [50.0, 45.0]]), np.ones(2, bool))
        view = TopView(renderer)
        renderer.physics.pose(data, sim.sheet.joints_for(np.array([45.0, 15.0])), 0.0)
        view.calibrate(data, renderer.render(data, "top"))
        for p, lift in (((30.0, 30.0), 0.0), ((15.0, 45.0), 12.0), ((50.0, 20.0), 0.0)):  # not where calibrated
            renderer.physics.pose(data, sim.sheet.joints_for(np.array(p)), lift)
            rendered, composed = renderer.render(data, "top").astype(int), view.compose(data).astype(int)
            diff = np.abs(rendered - composed).max(axis=2)
            # the pen where it is: what differs much is the rim of its silhouette, a pixel wide
            assert diff.mean() < 3.0 and np.mean(diff > 40) < 0.02, (p, diff.mean(), np.mean(diff > 40))
    finally:
        renderer.close()
        sim.close()


def test_the_close_up_warps_again_only_where_ink_was_laid_and_looks_as_warped_whole():
    import mujoco

    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.simulator import StrokeSimulator
    from cpgdraw.envs.top_view import TopView

    sim = StrokeSimulator()
    renderer = SceneRenderer(sim.model, sim.sheet, 240, 180, samples=0)
    data = mujoco.MjData(sim.model)
    try:
        view = TopView(renderer)
        renderer.physics.pose(data, sim.sheet.joints_for(np.array([45.0, 15.0])), 0.0)
        view.calibrate(data, renderer.render(data, "top"))
        before = view.compose(data).astype(int)
        for tip in (np.array([[10.0, 10.0], [20.0, 12.0]]), np.array([[40.0, 50.0], [41.0, 35.0]])):
            renderer.paint_ink(tip, np.ones(2, bool), upload=False)
            view.changed(renderer.ink_rect(tip, np.ones(2, bool)))
        incremental = view.compose(data).astype(int)
        view.changed()  # everything: warped whole
        whole = view.compose(data).astype(int)
        assert np.abs(incremental - whole).max() <= 1
        assert np.abs(incremental - before).max() > 100  # the new ink is there
    finally:
        renderer.close()
        sim.close()


def test_a_looks_swing_is_filmed_in_few_frames_and_a_kept_film_has_every_frame():
    from cpgdraw.robots.protocol import REST_RAD
    from cpgdraw.robots.sim_robot import SimRobot

    robot = SimRobot((60.0, 60.0), film=FilmConfig(width=160, height=120))
    try:
        start = np.array([0.35, -0.96])
        robot.move_to(start)
        before = len(robot.film.frames)
        robot.move_to(REST_RAD)  # out of the camera's view, for a look
        assert len(robot.film.frames) - before == FilmConfig().look_frames
        robot.move_to(start)
        robot.move_to(start + 0.6)  # a full swing elsewhere: transfer_frames
        assert len(robot.film.frames) - before == 2 * FilmConfig().look_frames + FilmConfig().transfer_frames
        assert robot.film.frames[-1].shape == (120, 2 * 160 + 8, 3)
    finally:
        robot.close()


def test_a_stroke_that_stands_still_is_not_rendered_again_frame_by_frame():
    from cpgdraw.robots.protocol import CPGAction
    from cpgdraw.robots.sim_robot import SimRobot

    robot = SimRobot((60.0, 60.0), film=FilmConfig(width=160, height=120))
    try:
        robot.move_to((0.35, -0.96))
        robot.pen_down()
        before = len(robot.film.frames)
        robot.stroke(CPGAction((0.0, 0.0)))  # no alpha: the arm holds where it is for the stroke's second
        frames = robot.film.frames[before:]
        repeated = sum(a is b for a, b in zip(frames, frames[1:]))
        assert len(frames) >= 25 and repeated >= len(frames) // 2  # still frames are the frame before, as is
    finally:
        robot.close()


def test_the_wide_shot_is_rendered_again_only_when_something_in_it_moved_by_a_pixel():
    """A slow stroke: the wide shot is rendered at most at its own rate, and not again while no geom moved by
    still_px in its picture; every frame's wide shot then differs from the one rendered for it only where an
    edge moved by under a pixel (still_px=0: every wide frame rendered, as before)."""
    from cpgdraw.envs import layered
    from cpgdraw.robots.protocol import CPGAction
    from cpgdraw.robots.sim_robot import SimRobot

    counts, frames = {}, {}
    for still in (0.0, 1.0):
        robot = SimRobot((60.0, 60.0), film=FilmConfig(width=240, height=180, still_px=still))
        rendered, plain = [], layered.LayeredCamera.render

        def counted(self, data, plain=plain, rendered=rendered):
            rendered.append(self.camera)
            return plain(self, data)

        layered.LayeredCamera.render = counted
        try:
            robot.move_to((0.35, -0.96))
            robot.pen_down()
            robot.film.wait()
            rendered.clear()
            before = len(robot.film.frames)
            robot.stroke(CPGAction((0.02, -0.02)))  # a slow stroke of a few millimetres
            frames[still] = [f[:, :240].astype(int) for f in robot.film.frames[before:]]
            counts[still] = rendered.count("front")
        finally:
            layered.LayeredCamera.render = plain
            robot.close()
    assert counts[1.0] <= 0.5 * counts[0.0] and counts[0.0] >= 12  # every other of ~30 frames before
    diff = [np.abs(a - b).max(axis=2) for a, b in zip(frames[0.0], frames[1.0])]
    assert len(frames[0.0]) == len(frames[1.0])  # the same frames, some of them the wide shot before
    assert max(float(np.mean(d > 16)) for d in diff) < 0.01  # the arm's edges, shifted by under a pixel


def test_a_closed_robots_camera_serves_the_next_robot_and_sees_what_a_new_one_sees():
    from cpgdraw.envs.robot_spec import RobotSpec
    from cpgdraw.robots import SimRobot
    from cpgdraw.robots.sim_robot import KEPT_CAMERAS

    def drawn_and_seen(robot: SimRobot) -> np.ndarray:
        robot.move_to((0.35, -0.96))
        robot.pen_down()
        robot.pen_up()
        return robot.camera_image()

    first = SimRobot()
    first.place_figure(np.zeros((60, 60, 3), np.uint8))  # a black sheet and a dot: nothing of it may stay
    drawn_and_seen(first)
    camera = first._camera
    first.close()
    assert camera in KEPT_CAMERAS.values()
    kept = SimRobot()
    seen_kept = drawn_and_seen(kept)
    assert kept._camera is camera
    KEPT_CAMERAS.clear()  # the next robot makes its own
    fresh = SimRobot()
    seen_fresh = drawn_and_seen(fresh)
    assert fresh._camera is not camera and np.array_equal(seen_kept, seen_fresh)
    variant = SimRobot(robot=RobotSpec.sample(1))  # another scene: never handed a camera of this one
    drawn_and_seen(variant)
    assert variant._camera is not fresh._camera
    for robot in (kept, fresh, variant):
        robot.close()


def test_a_closed_films_renderer_films_the_next_drawing_as_a_new_one_would():
    from cpgdraw.robots import SimRobot
    from cpgdraw.robots.film import KEPT_STUDIOS

    def filmed(picture=None) -> list[np.ndarray]:
        robot = SimRobot(film=FilmConfig(transfer_frames=2))
        robot.place_figure(picture)
        robot.move_to((0.35, -0.96))
        robot.pen_down()
        robot.pen_up()
        frames, studio = [f.copy() for f in robot.film.frames], robot.film._studio
        robot.close()
        return frames, studio

    _, first = filmed(np.zeros((60, 60, 3), np.uint8))  # a black sheet and a dot: nothing of it may stay
    assert first in KEPT_STUDIOS.values()
    kept_frames, again = filmed()
    assert again is first
    KEPT_STUDIOS.clear()
    fresh_frames, fresh = filmed()
    assert fresh is not first and len(kept_frames) == len(fresh_frames)
    assert all(np.array_equal(a, b) for a, b in zip(kept_frames, fresh_frames))
    first.stop()


def test_a_look_with_nothing_changed_is_not_rendered_again_but_its_noise_is_new(monkeypatch):
    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.robot_spec import RobotSpec
    from cpgdraw.robots import SimRobot

    renders = {"n": 0}
    real = SceneRenderer.render

    def counting(self, *args, **kwargs):
        renders["n"] += 1
        return real(self, *args, **kwargs)

    monkeypatch.setattr(SceneRenderer, "render", counting)
    spec = RobotSpec.sample(1)
    with SimRobot(robot=spec) as robot, SimRobot(robot=spec) as twin:
        robot.move_to((0.35, -0.96))
        twin.move_to((0.35, -0.96))
        first, again = robot.camera_image(), robot.camera_image()
        assert renders["n"] == 1 and not np.array_equal(first, again)  # one render; a new frame's own noise
        twin.camera_image()
        assert np.array_equal(twin.camera_image(), again)  # the same picture and noise as rendered twice
        for change in (lambda r: r.pen_down(), lambda r: r.pen_up(), lambda r: r.move_to((0.4, -0.9)),
                       lambda r: r.place_figure(None), lambda r: r.request_wipe()):  # fmt: skip
            change(robot)
            before = renders["n"]
            robot.camera_image()
            assert renders["n"] == before + 1
        robot.move_to((0.4, -0.9))  # where the arm is: its gear play's links centred (this variant has play)
        robot.camera_image()
        robot.move_to((0.4, -0.9))  # and again (a drawing's second look before its first stroke): no render
        before = renders["n"]
        robot.camera_image()
        assert renders["n"] == before
        robot.move_to((0.4, -0.9) + np.array([0.0, 1e-3]))  # a move however small is one
        robot.camera_image()
        assert renders["n"] == before + 1


def test_the_layered_wide_shot_is_the_wide_shot_rendered_whole_to_the_pixel():
    """The still geoms rendered once and the moving ones over them give every pixel of the whole render, however
    the arm stands and whatever ink the paper has (and a camera that cannot be layered renders whole)."""
    from cpgdraw.envs.layered import LayeredCamera, still_geoms
    from cpgdraw.envs.render import SceneRenderer
    from cpgdraw.envs.scene import load_model, make_sheet

    sheet = make_sheet((60.0, 60.0))
    model = load_model(sheet, paper_px=FilmConfig().wide_paper_px)
    renderer = SceneRenderer(model, sheet, 240, 180, samples=0, paint_px=640)
    try:
        still = still_geoms(model)
        assert still[model.body("torso").geomadr[0]] and not still[model.geom("paper").id]
        assert not still[model.geom("pen_tip").id]
        layered = LayeredCamera(renderer, "front")
        assert layered.usable and not LayeredCamera(renderer, "top").usable
        for q, ink in (((0.35, -0.96), None), ((0.1, -0.4), [[10.0, 10.0], [50.0, 45.0]]), ((0.5, -1.2), None)):
            if ink is not None:
                renderer.paint_ink(np.array(ink), np.ones(2, bool))
            renderer.physics.pose(renderer.data, np.array(q), 0.0)
            whole = renderer.render(renderer.data, "front")
            np.testing.assert_array_equal(layered.render(renderer.data), whole)
    finally:
        renderer.close()


def test_a_film_frame_goes_to_ffmpeg_as_studio_swing_yuv_with_each_blocks_mean_colour():
    from cpgdraw.robots.video import i420

    frame = np.zeros((4, 6, 3), np.uint8)
    frame[:2, :2] = (255, 255, 255)
    frame[2:, :2] = [[(255, 0, 0), (0, 0, 255)], [(255, 0, 0), (0, 0, 255)]]  # red beside blue: their mean
    planes = i420(frame)
    y, u, v = planes[:4], planes[4:5].reshape(2, 3), planes[5:6].reshape(2, 3)
    assert planes.shape == (6, 6) and y[0, 0] == 235 and y[0, 2] == 16  # white and black, studio swing
    assert u[0, 0] == 128 and v[0, 0] == 128 and u[0, 1] == 128  # no colour: no chroma
    mean = cv2_yuv_of((128, 0, 128))
    assert abs(int(u[1, 0]) - mean[1]) <= 1 and abs(int(v[1, 0]) - mean[2]) <= 1


def cv2_yuv_of(rgb) -> tuple[int, int, int]:
    """BT.601 studio-swing Y, U, V of one colour (the textbook's coefficients)."""
    r, g, b = (float(c) for c in rgb)
    y = 16 + (65.481 * r + 128.553 * g + 24.966 * b) / 255
    u = 128 + (-37.797 * r - 74.203 * g + 112.0 * b) / 255
    v = 128 + (112.0 * r - 93.786 * g - 18.214 * b) / 255
    return round(y), round(u), round(v)
