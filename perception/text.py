"""Words as straight-line figures: a built-in single-stroke font and its layout on a sheet.

Each glyph is a set of straight lines in a unit box (x right, y up; width `GLYPH_WIDTH` of the height).
Only glyphs made of straight lines are built in (A E F H I K L M N T V W X Y Z, the digits 1 4 7); curved
ones need curved strokes. `text_lines` lays a text out on one line, centred on the sheet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from assets.errors import CpgdrawError
from perception.patterns import FIGURES

GLYPH_WIDTH = 0.75  # a glyph's box width over its height
_UNIT = {  # x in [0, 1] of the glyph's width, y in [0, 1] of its height
    "F": [((0.0, 0.0), (0.0, 1.0)), ((0.0, 1.0), (0.9, 1.0)), ((0.0, 0.5), (0.7, 0.5))],
    "I": [((0.5, 0.0), (0.5, 1.0))],
    "L": [((0.0, 1.0), (0.0, 0.0)), ((0.0, 0.0), (0.9, 0.0))],
    "M": [((0.0, 0.0), (0.0, 1.0)), ((0.0, 1.0), (0.5, 0.35)), ((0.5, 0.35), (1.0, 1.0)), ((1.0, 1.0), (1.0, 0.0))],
    "V": [((0.0, 1.0), (0.5, 0.0)), ((0.5, 0.0), (1.0, 1.0))],
    "W": [((0.0, 1.0), (0.25, 0.0)), ((0.25, 0.0), (0.5, 0.7)), ((0.5, 0.7), (0.75, 0.0)), ((0.75, 0.0), (1.0, 1.0))],
    "1": [((0.25, 0.75), (0.6, 1.0)), ((0.6, 1.0), (0.6, 0.0))],
    "4": [((0.7, 0.0), (0.7, 1.0)), ((0.7, 1.0), (0.0, 0.35)), ((0.0, 0.35), (1.0, 0.35))],
    "7": [((0.0, 1.0), (1.0, 1.0)), ((1.0, 1.0), (0.35, 0.0))],
}
GLYPHS: dict[str, list] = {**{k: FIGURES[k] for k in "AEHKNTXYZ"}, **_UNIT}


@dataclass(frozen=True)
class TextLayout:
    """Glyph height, spacing (of the height) and the sheet margin kept free, in mm."""

    height_mm: float = 20.0  # on the 40 mm sheet: y 10-30 mm, where the map's samples start (10 mm margins)
    spacing: float = 0.35  # the gap between glyphs, of the height; a space is one glyph wide
    margin_mm: float = 6.0
    min_height_mm: float = 10.0  # --fit shrinks no further: the shortest strokes would fall under 5 mm


def text_width_mm(text: str, height_mm: float, layout: TextLayout = TextLayout()) -> float:
    glyph, gap = GLYPH_WIDTH * height_mm, layout.spacing * height_mm
    return len(text) * glyph + max(0, len(text) - 1) * gap


def text_lines(text: str, sheet_mm, layout: TextLayout = TextLayout(), fit: bool = False) -> np.ndarray:
    """Lines (n, 2, 2) in sheet mm of `text` written in one line, centred on the sheet.

    ValueError (CpgdrawError) for glyphs that are not built in, for an empty text, and for a text too wide
    for the sheet; with fit=True a too-wide text is written smaller, down to `layout.min_height_mm`.
    """
    text = str(text).upper()
    unknown = sorted({c for c in text if c != " " and c not in GLYPHS})
    if unknown:
        raise CpgdrawError(
            f"no straight-line glyph for {' '.join(repr(c) for c in unknown)}; built in: {''.join(GLYPHS)} and space"
        )
    if not text.strip():
        raise CpgdrawError("the text is empty")
    w, h = (float(v) for v in sheet_mm)
    room_w, room_h = w - 2 * layout.margin_mm, h - 2 * layout.margin_mm
    height = min(layout.height_mm, room_h)
    need = text_width_mm(text, height, layout)
    if need > room_w:
        if not fit:
            raise CpgdrawError(
                f"{text!r} needs {need:.0f} mm at {height:g} mm high; the sheet has {room_w:g} mm inside its "
                f"{layout.margin_mm:g} mm margins (shorter text, a wider sheet, or --fit)"
            )
        height *= room_w / need
        if height < layout.min_height_mm:
            raise CpgdrawError(
                f"{text!r} would be {height:.1f} mm high to fit; the smallest is {layout.min_height_mm:g} mm"
            )
    glyph_w, gap = GLYPH_WIDTH * height, layout.spacing * height
    x = (w - text_width_mm(text, height, layout)) / 2
    y0 = (h - height) / 2
    lines = []
    for c in text:
        for (ax, ay), (bx, by) in GLYPHS.get(c, []):
            lines.append([[x + ax * glyph_w, y0 + ay * height], [x + bx * glyph_w, y0 + by * height]])
        x += glyph_w + gap
    return np.array(lines, dtype=float)
