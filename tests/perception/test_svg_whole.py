"""An SVG read whole: every shape kind becomes lines, arcs and dots within 0.1 mm of the file's own geometry
(sampled by svgelements), both ways: nothing of a shape is lost, nothing is added."""

import numpy as np
import pytest

from cpgdraw.perception.evaluate import _segment_distances
from cpgdraw.perception.primitives import Arc, Dot, primitive_segments
from cpgdraw.perception.svg import read_svg, svg_reference

SHAPES = {
    "circle": '<circle cx="30" cy="30" r="25"/>',  # 25 mm: the largest arc radius (it lost 25 deg once)
    "small circle": '<circle cx="30" cy="30" r="2"/>',
    "ellipse": '<ellipse cx="30" cy="30" rx="20" ry="10"/>',
    "rounded rect": '<rect x="10" y="15" width="40" height="30" rx="6" ry="4"/>',
    "line": '<line x1="10" y1="10" x2="50" y2="40"/>',
    "polyline": '<polyline points="10,50 20,10 30,50 40,10 50,50"/>',
    "polygon": '<polygon points="30,8 52,24 44,50 16,50 8,24"/>',
    "path with arcs": '<path d="M 10 30 A 10 10 0 0 1 30 30 A 10 10 0 1 0 50 30"/>',
    "path with Beziers": '<path d="M 10 40 C 10 10 30 10 30 30 S 50 50 50 20 Q 40 5 20 12 T 8 8"/>',
    "transformed": '<g transform="translate(30 30) rotate(30) scale(1.2 0.8)"><rect x="-15" y="-10" width="30" '
    'height="20" rx="3"/><circle cx="0" cy="0" r="6"/></g>',
    "dot": '<path d="M 30 30 l 0.01 0" stroke-linecap="round"/><line x1="20" y1="20" x2="20" y2="20"/>',
}


def _svg(tmp_path, body: str):
    path = tmp_path / "shape.svg"
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 60 60" fill="none" stroke="black">'
                    f'<rect width="60" height="60" stroke="none"/>{body}</svg>')  # fmt: skip
    return path


@pytest.mark.parametrize("kind", list(SHAPES))
def test_every_shape_kind_is_read_within_a_tenth_of_a_millimetre_both_ways(tmp_path, kind):
    path = _svg(tmp_path, SHAPES[kind])  # with an invisible frame, as Tabler's icons have: not part of the figure
    prims = read_svg(path, (60, 60))
    reference = svg_reference(path, (60, 60))
    drawn = primitive_segments(prims, step_mm=0.05)
    drawn_points = np.concatenate([drawn[:, 0], drawn[:, 1]])
    assert _segment_distances(drawn_points, reference.segments).max() <= 0.1  # nothing added
    assert _segment_distances(reference.points, drawn).max() <= 0.1  # nothing lost
    if kind == "dot":
        assert len(prims) == 2 and all(isinstance(p, Dot) for p in prims)
    if kind == "circle":
        assert len(prims) == 1 and isinstance(prims[0], Arc) and abs(prims[0].sweep_deg) == 360.0


def test_an_invisible_shape_is_no_part_of_the_figure(tmp_path):
    path = _svg(tmp_path, '<line x1="10" y1="10" x2="50" y2="10" visibility="hidden"/>')
    with pytest.raises(ValueError, match="no paths or shapes"):
        read_svg(path, (60, 60))
