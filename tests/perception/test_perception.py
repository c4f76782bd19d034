import cv2
import numpy as np
import pytest

from cpgdraw.perception import extract_lines, find_markers, order_corners, perceive
from cpgdraw.perception.evaluate import match_lines
from cpgdraw.perception.homography import rectifier
from cpgdraw.perception.lines import make_line
from cpgdraw.perception.patterns import FIGURES, figure_lines, render_pattern, synthetic_photo, with_markers


def test_corner_ordering_is_rotation_invariant_in_the_plane():
    square = np.array([[100, 300], [300, 300], [300, 100], [100, 100]], float)  # BL, BR, TR, TL in image px
    rng = np.random.default_rng(0)
    for _ in range(5):
        np.testing.assert_array_equal(order_corners(square[rng.permutation(4)]), square)


def test_homography_maps_corners_and_eq14_lengths():
    corners = np.array([[120, 400], [520, 380], [470, 90], [160, 110]], float)
    rect = rectifier(corners, (60.0, 40.0), px_per_mm=5.0)
    np.testing.assert_allclose(rect.camera_to_mm(corners), [[0, 0], [60, 0], [60, 40], [0, 40]], atol=1e-6)
    assert rect.size == (300, 200)


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_straight_figures_on_a_flat_page(name):
    true = figure_lines(name)
    page, _ = with_markers(render_pattern(true), (60, 60))
    found = extract_lines(page)
    m = match_lines(true, found)
    assert m["missed"] == 0 and m["spurious"] == 0, (len(true), [ln.to_dict() for ln in found])
    assert m["endpoint_mm"].max() < 1.0 and m["angle_deg"].max() < 1.0


@pytest.mark.parametrize("seed", range(8))
def test_synthetic_photos_perspective_noise_blur_uneven_light(seed):
    rng = np.random.default_rng(seed)
    name = sorted(FIGURES)[seed % len(FIGURES)]
    true = figure_lines(name)
    photo, _ = synthetic_photo(render_pattern(true), (60, 60), rng)
    m = match_lines(true, extract_lines(photo))
    assert m["missed"] == 0 and m["spurious"] == 0
    assert m["endpoint_mm"].max() < 1.5 and m["angle_deg"].max() < 2.0


def test_non_square_sheet_and_free_lines():
    true = np.array([[[5.0, 5.0], [35.0, 12.0]], [[10.0, 30.0], [40.0, 25.0]]])
    page, _ = with_markers(render_pattern(true, (45.0, 36.0)), (45.0, 36.0))
    m = match_lines(true, extract_lines(page, sheet_mm=(45.0, 36.0)))
    assert m["missed"] == 0 and m["spurious"] == 0 and m["endpoint_mm"].max() < 0.8


def test_line_direction_convention():
    assert make_line((10, 10), (0, 0)).start_mm == (0.0, 0.0)
    assert make_line((5, 10), (5, 0)).angle_deg == pytest.approx(90.0)


@pytest.mark.parametrize("n_markers", [3, 5])
def test_wrong_number_of_markers_says_how_many_and_where(n_markers):
    page, corners = with_markers(render_pattern(figure_lines("X")), (60, 60))
    if n_markers == 3:
        x, y = corners[0].astype(int)
        page[y - 40 : y + 40, x - 40 : x + 40] = 250
    else:
        page[200:240, 200:240] = (20, 40, 210)
    with pytest.raises(ValueError, match=f"found {n_markers} blue markers .* at \\("):
        find_markers(page)


@pytest.mark.parametrize(
    "image", [np.zeros((4, 4, 3), np.uint8), np.zeros((100, 100), np.uint8), np.zeros((100, 100, 3), np.float32)]
)
def test_bad_images_raise(image):
    with pytest.raises(ValueError):
        perceive(image)


def test_blank_sheet_has_no_lines():
    page, _ = with_markers(np.full((480, 480, 3), 255, np.uint8), (60, 60))
    assert extract_lines(page) == []


@pytest.mark.parametrize("name", ["A", "X", "Y", "Z"])
def test_rendered_camera_view_of_the_papers_letters(name):
    from cpgdraw.robots import camera_view

    true = figure_lines(name)
    image = camera_view(render_pattern(true))
    assert image.shape == (480, 640, 3)
    m = match_lines(true, extract_lines(image))
    assert m["missed"] == 0 and m["spurious"] == 0
    assert m["endpoint_mm"].max() < 1.0 and m["angle_deg"].max() < 1.0


@pytest.mark.parametrize("seed", range(6))
def test_markers_hold_on_hard_photos(seed):
    from cpgdraw.perception.patterns import hard_photo

    size = ((640, 480), (320, 240))[seed % 2]
    true = figure_lines("A")
    photo, M = hard_photo(render_pattern(true), (60, 60), np.random.default_rng(seed), size)
    page, corners = with_markers(render_pattern(true), (60, 60))
    expected = cv2.perspectiveTransform(corners[None].astype(np.float32), M)[0]
    found = find_markers(photo)
    # each marker centre within a pixel or two of the true sheet corner's image (the ordering too)
    assert np.max(np.linalg.norm(found - expected, axis=1)) < 2.0
    lines = extract_lines(photo)
    assert len(lines) == 3


def test_thinning_by_opencv_is_skimages_thin_to_the_pixel():
    """The skeleton's thinning (two sub-iterations by OpenCV's correlation and table look-up) against
    skimage.morphology.thin: rendered figures' ink and random blobs touching the image's border."""
    import cv2
    from skimage.morphology import thin as skimage_thin

    from cpgdraw.perception.patterns import builtin_figure
    from cpgdraw.perception.skeleton import segments, skeletonize, thin

    rng = np.random.default_rng(3)
    masks = [builtin_figure(name, (60.0, 60.0))[0].min(axis=2) < 128 for name in ("X", "E", "square", "plus")]
    for _ in range(60):
        blob = rng.random((40, 56)) < rng.uniform(0.2, 0.8)
        masks.append(cv2.dilate(blob.astype(np.uint8), np.ones((2, 2), np.uint8)) > 0)
    for mask in masks:
        np.testing.assert_array_equal(thin(mask), skimage_thin(mask))
    np.testing.assert_array_equal(skeletonize(masks[0]), skimage_thin(masks[0]))
    assert not skeletonize(np.zeros((8, 8), bool)).any()
    assert segments(np.zeros((8, 8), bool))[0] == [] and len(segments(skeletonize(masks[0]))[0]) == 4  # X's arms
