"""Curves (issue 14): arc motor programs, NaoDrawArc-v0, arc primitives from images and SVG, arc maps."""

import numpy as np
import pytest

from cpgdraw import envs  # noqa: F401  (registers the envs)
from cpgdraw.envs.arc_measure import arc_points, fit_circle, swept_deg, validate_arc
from cpgdraw.perception.patterns import curve_figure, figure_lines, render_pattern, render_primitives
from cpgdraw.perception.pipeline import perceive_pattern
from cpgdraw.perception.primitives import Arc, arc_as_chords, primitive_segments, split_path


def test_arc_geometry_known_answers():
    full = arc_points((30, 30), 0.0, 10.0, 360.0, np.linspace(0, 1, 361))
    assert np.allclose(full[0], full[-1]) and np.allclose(full[90], [40, 40])  # CCW: the centre at (30, 40)
    centre, r = fit_circle(full)
    assert np.allclose(centre, [30, 40]) and np.isclose(r, 10)
    assert np.isclose(swept_deg(full[:181], centre), 180) and np.isclose(swept_deg(full[::-1][:91], centre), -90)
    cw = arc_points((30, 30), 0.0, 10.0, -90.0, np.array([1.0]))
    assert np.allclose(cw, [[40, 20]])
    for bad in ((0, 1, 90), (0, 10, 0), (0, 10, 400), (0, np.nan, 90)):
        with pytest.raises(ValueError, match="arc"):
            validate_arc(bad)


def test_split_path_known_figures():
    circle = Arc((30, 30), 12, 0, 360).points(300)[:-1]
    (only,) = split_path(circle, closed=True)
    assert isinstance(only, Arc) and abs(only.sweep_deg) == 360 and np.isclose(only.radius_mm, 12, atol=0.05)
    u = np.vstack([np.linspace([18, 46], [18, 28], 60), Arc((30, 28), 12, 180, 180).points(120)[1:],
                   np.linspace([42, 28], [42, 46], 60)[1:]])  # fmt: skip
    kinds = [type(p).__name__ for p in split_path(u)]
    assert kinds == ["Line", "Arc", "Line"]
    s = np.vstack([Arc((30, 37), 7, 20, 250).points(150), Arc((30, 23), 7, 90, -250).points(150)[1:]])
    arcs = split_path(s)
    assert len(arcs) == 2 and np.sign(arcs[0].sweep_deg) == -np.sign(arcs[1].sweep_deg)
    zigzag = np.array([[10, 10], [20, 20], [30, 10], [40, 20]], float)
    dense = np.vstack([np.linspace(a, b, 40) for a, b in zip(zigzag[:-1], zigzag[1:])])
    assert all(not isinstance(p, Arc) for p in split_path(dense))
    assert len(arc_as_chords(Arc((30, 30), 12, 0, 360), 6.0)) == 13
    assert primitive_segments([Arc((30, 30), 12, 0, 90)]).shape[1:] == (2, 2)


def test_perception_finds_arcs_and_keeps_straight_figures_straight():
    o = perceive_pattern(render_primitives(curve_figure("O")))
    assert not o.lines and len(o.arcs) == 1 and np.allclose(o.arcs[0].centre_mm, (30, 30), atol=0.3)
    assert np.isclose(o.arcs[0].radius_mm, 14, atol=0.3) and abs(o.arcs[0].sweep_deg) == 360
    d = perceive_pattern(render_primitives(curve_figure("D")))
    assert len(d.lines) == 1 and len(d.arcs) == 1 and abs(abs(d.arcs[0].sweep_deg) - 180) < 10
    eight = perceive_pattern(render_primitives(curve_figure("8")))
    assert not eight.lines and sorted(abs(a.sweep_deg) for a in eight.arcs) == [360, 360]
    for name in ("A", "square"):
        p = perceive_pattern(render_pattern(figure_lines(name)))
        assert not p.arcs and len(p.lines) == {"A": 3, "square": 4}[name]


def test_svg_paths_become_lines_and_arcs(tmp_path):
    from cpgdraw.perception.svg import read_svg

    f = tmp_path / "f.svg"
    f.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">'
        '<circle cx="30" cy="20" r="10" fill="none" stroke="black"/>'
        '<path d="M 10 50 L 40 50" stroke="black"/></svg>'
    )
    prims = read_svg(f, (60, 60))
    arcs = [p for p in prims if isinstance(p, Arc)]
    lines = [p for p in prims if not isinstance(p, Arc)]
    assert len(arcs) == 1 and np.allclose(arcs[0].centre_mm, (30, 40), atol=1e-3)  # y flipped: SVG top = far edge
    assert len(lines) == 1 and np.allclose(sorted([lines[0].start_mm[0], lines[0].end_mm[0]]), [10, 40], atol=1e-3)
    assert np.isclose(lines[0].start_mm[1], 10)
    big = tmp_path / "big.svg"  # the viewBox covers the sheet: 120 units over 60 mm
    big.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 120 120">'
                   '<circle cx="60" cy="60" r="20" fill="none" stroke="black"/></svg>')  # fmt: skip
    (a,) = read_svg(big, (60, 60))
    assert np.isclose(a.radius_mm, 10, atol=1e-3)
    bad = tmp_path / "bad.svg"
    bad.write_text("<svg xmlns='http://www.w3.org/2000/svg' viewBox='0 0 60 60'></svg>")
    with pytest.raises(ValueError, match="no paths"):
        read_svg(bad, (60, 60))
    with pytest.raises(ValueError, match="does not exist"):
        read_svg(tmp_path / "none.svg", (60, 60))
    unsized = tmp_path / "unsized.svg"  # without a viewBox or width and height its extent is a guess: refused
    unsized.write_text('<svg xmlns="http://www.w3.org/2000/svg"><circle cx="30" cy="30" r="10"/></svg>')
    with pytest.raises(ValueError, match="no viewBox"):
        read_svg(unsized, (60, 60))


def test_svg_bezier_is_split_into_arcs_within_the_stated_tolerance(tmp_path):
    from cpgdraw.perception.primitives import ArcConfig, primitive_points
    from cpgdraw.perception.svg import read_svg

    f = tmp_path / "s.svg"
    f.write_text('<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60">'
                 '<path d="M 15 45 C 25 5, 35 55, 45 15" fill="none" stroke="black"/></svg>')  # fmt: skip
    prims = read_svg(f, (60, 60))
    assert len(prims) >= 2 and any(isinstance(p, Arc) for p in prims)
    t = np.linspace(0, 1, 400)[:, None]  # the cubic Bezier itself, in sheet mm (y flipped)
    p0, p1, p2, p3 = (np.array([x, 60 - y]) for x, y in ((15, 45), (25, 5), (35, 55), (45, 15)))
    curve = (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3
    ours = np.vstack([primitive_points(p, 400) for p in prims])
    from scipy.spatial import cKDTree

    tol = max(ArcConfig().arc_tol_mm, ArcConfig().line_tol_mm)
    assert cKDTree(curve).query(ours)[0].max() <= tol + 0.05  # every primitive within the tolerance of the curve
    assert cKDTree(ours).query(curve)[0].max() <= tol + 0.05  # and the whole curve covered


def test_a_coarse_photo_gets_tolerances_of_its_own_pixel():
    from cpgdraw.perception import ArcConfig
    from cpgdraw.perception.pipeline import COARSE_TOL_PX, for_resolution, source_px_per_mm

    markers = np.array([[10.0, 200.0], [130.0, 200.0], [130.0, 80.0], [10.0, 80.0]])  # 120 px for 60 mm
    assert source_px_per_mm(markers, (60, 60)) == pytest.approx(2.0)
    coarse = for_resolution(ArcConfig(), 2.0)
    assert coarse.arc_tol_mm == pytest.approx(COARSE_TOL_PX / 2.0) and coarse.line_tol_mm == coarse.arc_tol_mm
    assert for_resolution(ArcConfig(), 8.0) == ArcConfig()  # the robot's own camera: as fine as before


def test_a_coarse_photos_thin_dashes_are_bridged_and_wide_strokes_left_alone():
    import cv2

    from cpgdraw.perception.pipeline import _bridged
    from cpgdraw.perception.skeleton import skeletonize

    thin = np.zeros((200, 200), bool)
    for x in range(20, 180, 12):  # a 0.5 mm line in 1 mm dashes 0.5 mm apart, rectified at 8 px/mm
        thin[98:102, x : x + 8] = True
    joined, skel = _bridged(thin, 8.0, 2.0)  # a photo of 2 px per mm: each gap is one of its pixels
    assert cv2.connectedComponents(joined.astype(np.uint8))[0] == 2 and skel is None  # one stroke (and background)
    fine, skel = _bridged(thin, 8.0, 5.0)
    assert np.array_equal(fine, thin) and skel is None  # a fine photo: as it was, never thinned
    wide = np.zeros((200, 200), bool)
    wide[90:110, 20:90] = wide[90:110, 95:180] = True  # 2.5 mm wide: 5 of the photo's pixels
    kept, skel = _bridged(wide, 8.0, 2.0)
    assert np.array_equal(kept, wide) and np.array_equal(skel, skeletonize(wide))  # its skeleton, made to tell
