"""Words in the Hershey fonts: laid out on the sheet, cut into primitives within 0.1 mm of the glyph strokes."""

import numpy as np
import pytest

from cpgdraw.perception.evaluate import _segment_distances
from cpgdraw.perception.hershey import MARGIN_MM, font_names, hershey_primitives, hershey_reference, hershey_strokes
from cpgdraw.perception.primitives import primitive_segments


def test_the_fonts_plotter_users_write_with_are_there():
    assert {"futural", "scripts", "cursive", "gothiceng", "timesr"} <= set(font_names())


@pytest.mark.parametrize("font", ["futural", "scripts", "gothiceng"])
def test_a_word_is_centred_as_large_as_the_margins_allow(font):
    strokes = hershey_strokes("Robot", font, (140, 40))
    pts = np.concatenate(strokes)
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    assert hi[1] - lo[1] == pytest.approx(40 - 2 * MARGIN_MM, abs=1e-6) or hi[0] - lo[0] <= 140 - 2 * MARGIN_MM + 1e-6
    assert lo.min() >= MARGIN_MM - 1e-6 and hi[0] <= 140 - MARGIN_MM + 1e-6 and hi[1] <= 40 - MARGIN_MM + 1e-6
    assert (lo[0] + hi[0]) / 2 == pytest.approx(70.0, abs=0.5)


def test_the_primitives_cover_the_strokes_within_a_tenth_of_a_millimetre_both_ways():
    strokes = hershey_strokes("Nat ig,", "scripts", (140, 40))
    prims = hershey_primitives(strokes)
    reference = hershey_reference(strokes)
    drawn = primitive_segments(prims, step_mm=0.05)
    assert _segment_distances(np.concatenate([drawn[:, 0], drawn[:, 1]]), reference.segments).max() <= 0.1
    assert _segment_distances(reference.points, drawn).max() <= 0.1
    assert reference.kind == "font" and any(p.length_mm < 3.0 for p in prims)  # a script font's hooks are there


def test_bad_text_and_fonts_are_refused_with_the_valid_choices():
    with pytest.raises(ValueError, match="no Hershey font 'comic'; valid: .*futural"):
        hershey_strokes("a", "comic", (140, 40))
    with pytest.raises(ValueError, match="empty"):
        hershey_strokes("  ", "futural", (140, 40))
    with pytest.raises(ValueError, match="needs .* mm at 20 mm high"):
        hershey_strokes("a long sentence that will not fit", "futural", (140, 40), height_mm=20)
    with pytest.raises(ValueError, match="must be in \\[8, 28\\] mm"):
        hershey_strokes("a", "futural", (140, 40), height_mm=3)
    small = hershey_strokes("a long sentence", "futural", (140, 40), height_mm=20, fit=True)
    assert np.ptp(np.concatenate(small)[:, 0]) <= 140 - 2 * MARGIN_MM + 1e-6
