"""Issue 37: what makes a drawing cheaper must not change it: pieces rehearsed at once as one after the other,
the film encoded on a thread of its own (its failures still told), the film rendered without multisampling."""

import numpy as np
import pytest

from drawing.film import FilmConfig, VideoFiles
from drawing.shipped import default_calibration, default_map
from transfer.rehearse import Rehearsal


def test_lines_rehearsed_at_once_are_the_lines_rehearsed_one_after_the_other():
    cmap, cal = default_map(), default_calibration()
    ends = [(np.array([12.0, 40.0]), np.array([24.0, 34.0])), (np.array([24.0, 34.0]), np.array([36.0, 28.0])),
            (np.array([36.0, 28.0]), np.array([48.0, 22.0]))]  # fmt: skip
    requests = []
    for a, b in ends:
        d = b - a
        action = cmap.plan(a, float(np.degrees(np.arctan2(d[1], d[0]))), float(np.linalg.norm(d)))
        requests.append({"q_start": cal.joints_for(a), "action": action, "end_mm": b})
    rehearsal = Rehearsal((60.0, 60.0), workers=2)
    try:
        together = rehearsal.lines(requests)
        alone = [rehearsal.line(**r) for r in requests]
    finally:
        rehearsal.close()
    for t, a in zip(together, alone):
        np.testing.assert_array_equal(t.action, a.action)
        assert t.end_error_mm == a.end_error_mm and t.strokes == a.strokes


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
    from drawing.sim_robot import SimRobot

    robot = SimRobot((60.0, 60.0), film=FilmConfig(width=160, height=120))
    try:
        robot.camera_image()
        assert robot.sim.model.vis.quality.offsamples == 4  # the model's, for the camera the robot sees with
        assert robot.film.config.samples == 0
    finally:
        robot.close()
