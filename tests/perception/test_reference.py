"""The figure as given: references, the one measure, and the parts not drawn, with known answers."""

import numpy as np
import pytest

from cpgdraw.perception.reference import Reference, not_drawn, picture_reference


def test_a_reference_of_segments_and_a_dot_is_sampled_and_measured_exactly():
    ref = Reference.from_polylines([np.array([[0.0, 0.0], [10.0, 0.0]]), np.array([[5.0, 5.0]])], "svg")
    assert ref.lengths == (10.0, 0.0) and ref.to_dict() == {"kind": "svg", "parts": 2, "length_mm": 10.0}
    assert np.max(np.diff(ref.parts[0][:, 0])) <= 0.25 + 1e-9
    beside = np.column_stack([np.linspace(0.0, 10.0, 11), np.full(11, 0.5)])  # 0.5 mm beside the line, every 1 mm
    m = ref.measure([beside])
    assert m["max_mm"] == pytest.approx(4.5)  # the dot, 4.5 mm from the nearest ink
    assert m["coverage"] == pytest.approx(len(ref.parts[0]) / len(ref.points))  # all of the line, not the dot
    assert ref.measure([])["coverage"] == 0.0 and ref.measure([])["max_mm"] == float("inf")
    with pytest.raises(ValueError, match="kind"):
        Reference("mine", (), np.zeros((0, 2, 2)))


def test_resampling_weighs_a_dwelling_pen_no_more_and_camera_pixels_stay_as_they_are():
    ref = Reference.from_segments(np.array([[[0.0, 0.0], [10.0, 0.0]]]))
    dwell = np.vstack([np.column_stack([np.linspace(0.0, 10.0, 41), np.zeros(41)]), np.tile([[10.0, 1.0]], (500, 1))])
    resampled = ref.measure([dwell])
    assert resampled["chamfer_mm"] < 0.1  # 500 samples parked 1 mm off count as one place, not as most of the ink
    assert ref.measure([dwell], ordered=False)["chamfer_mm"] > 0.4  # the raw samples: the mean is the dwell's


def test_the_parts_no_stroke_will_draw_are_named_and_nothing_else():
    ref = Reference.from_polylines([np.array([[0.0, 0.0], [20.0, 0.0]]), np.array([[30.0, 30.0]])], "svg")
    drawn = np.array([[[0.0, 0.0], [12.0, 0.0]]])  # 8 mm of the line and the dot left out
    named = not_drawn(ref, drawn)
    assert len(named) == 2 and "dot at [30.0, 30.0]" in named[1]
    assert "7.4 of its 20.0 mm" in named[0] or "7.5 of its 20.0 mm" in named[0]  # beyond 12 + 0.5 mm
    assert not_drawn(ref, np.array([[[0.0, 0.0], [20.0, 0.0]], [[30.0, 30.0], [30.0, 30.0]]])) == []


def test_a_pictures_reference_is_its_strokes_thinned_where_they_are():
    from cpgdraw.perception.patterns import render_pattern

    lines = np.array([[[30.0, 10.0], [30.0, 50.0]], [[10.0, 20.0], [50.0, 20.0]]])
    ref = picture_reference(render_pattern(lines), (60, 60))
    assert ref.kind == "skeleton" and len(ref.parts) == 1  # the two lines cross: one connected stroke
    truth = Reference.from_segments(lines)
    assert truth.measure([ref.points], ordered=False)["max_mm"] < 0.6  # the skeleton lies on the true lines
