"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

import numpy as np
import pytest

from cpgdraw.perception.text import GLYPHS, TextLayout, text_lines, text_primitives


def test_text_layout_known_answer_and_bad_input():
    lines = text_lines("HI", (140, 40), TextLayout(height_mm=20.0))
    assert len(lines) == len(GLYPHS["H"]) + len(GLYPHS["I"])
    # 20 mm high, glyphs 15 mm wide, 7 mm apart, centred: H from x = 70 - 18.5 = 51.5; I at its box middle, 81
    assert lines[:, :, 1].min() == pytest.approx(10.0) and lines[:, :, 1].max() == pytest.approx(30.0)
    assert lines[:, :, 0].min() == pytest.approx(51.5) and lines[:, :, 0].max() == pytest.approx(81.0)
    with pytest.raises(ValueError, match="'O' have arcs"):
        text_lines("HOT", (140, 40))
    with pytest.raises(ValueError, match="no glyph for '&'"):
        text_primitives("H&T", (140, 40))
    o = text_primitives("O", (140, 40), TextLayout(height_mm=20.0))[0]  # a circle of the glyph's width, centred
    assert o.radius_mm == pytest.approx(7.5) and np.allclose(o.centre_mm, (70.0, 20.0))
    with pytest.raises(ValueError, match="--fit"):
        text_lines("MAZE MAZE", (140, 40), TextLayout(height_mm=20.0))
    small = text_lines("MAZE MAZE", (140, 40), TextLayout(height_mm=20.0), fit=True)
    assert small[:, :, 0].max() <= 134.0 + 1e-9 and small[:, :, 0].min() >= 6.0 - 1e-9
    with pytest.raises(ValueError, match="smallest"):
        text_lines("MAZE " * 6, (140, 40), TextLayout(height_mm=20.0), fit=True)
    # by default as large as the sheet allows: 28 mm high inside the 6 mm margins, or as wide as fits
    tall = text_lines("HI", (140, 40))
    assert tall[:, :, 1].min() == pytest.approx(6.0) and tall[:, :, 1].max() == pytest.approx(34.0)
    wide = text_lines("MAZE MAZE", (140, 40))
    assert wide[:, :, 0].min() == pytest.approx(6.0) and wide[:, :, 0].max() <= 134.0 + 1e-9
    with pytest.raises(ValueError, match="smallest"):
        text_lines("MAZE " * 6, (140, 40))
