"""Words as figures: a built-in single-stroke font of lines and arcs, and its layout on a sheet.

A straight glyph is a set of lines in a unit box (x right, y up; width `GLYPH_WIDTH` of the height): A E F
H I K L M N T V W X Y Z, the digits 1 4 7. A curved glyph (O C D U J S P R, the digits 0 8) is lines and
circular arcs in units of the glyph's height (x in [0, GLYPH_WIDTH]), so that its arcs stay circular.
`text_primitives` lays a text out on one line, centred on the sheet, by default as large as the sheet allows;
`text_lines` is its straight-only form.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.patterns import FIGURES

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
_O = [("arc", (0.375, 0.5), 0.375, 90.0, 360.0)]
CURVED_GLYPHS: dict[str, list] = {  # ("line", a, b) / ("arc", centre, radius, start_deg, sweep_deg), height units
    "O": _O,
    "0": _O,
    "C": [("arc", (0.375, 0.5), 0.375, 45.0, 270.0)],
    "D": [("line", (0.0, 0.0), (0.0, 1.0)), ("arc", (0.0, 0.5), 0.5, 90.0, -180.0)],
    "U": [("line", (0.0, 1.0), (0.0, 0.375)), ("arc", (0.375, 0.375), 0.375, 180.0, 180.0),
          ("line", (0.75, 0.375), (0.75, 1.0))],
    "J": [("line", (0.75, 1.0), (0.75, 0.3)), ("arc", (0.45, 0.3), 0.3, 0.0, -180.0)],
    "S": [("arc", (0.375, 0.75), 0.25, 20.0, 250.0), ("arc", (0.375, 0.25), 0.25, 90.0, -250.0)],
    "P": [("line", (0.0, 0.0), (0.0, 1.0)), ("line", (0.0, 1.0), (0.35, 1.0)),
          ("arc", (0.35, 0.75), 0.25, 90.0, -180.0), ("line", (0.35, 0.5), (0.0, 0.5))],
    "R": [("line", (0.0, 0.0), (0.0, 1.0)), ("line", (0.0, 1.0), (0.35, 1.0)),
          ("arc", (0.35, 0.75), 0.25, 90.0, -180.0), ("line", (0.35, 0.5), (0.0, 0.5)),
          ("line", (0.25, 0.5), (0.75, 0.0))],
    "8": [("arc", (0.375, 0.75), 0.25, 270.0, 360.0), ("arc", (0.375, 0.25), 0.25, 90.0, 360.0)],
}  # fmt: skip


@dataclass(frozen=True)
class TextLayout:
    """Glyph height, spacing (of the height) and the sheet margin kept free, in mm."""

    height_mm: float | None = None  # None: the largest the sheet allows (28 mm on the 40 mm sheet, or less if wide)
    spacing: float = 0.35  # the gap between glyphs, of the height; a space is one glyph wide
    margin_mm: float = 6.0
    min_height_mm: float = 10.0  # --fit shrinks no further: the shortest strokes would fall under 5 mm


def text_width_mm(text: str, height_mm: float, layout: TextLayout = TextLayout()) -> float:
    glyph, gap = GLYPH_WIDTH * height_mm, layout.spacing * height_mm
    return len(text) * glyph + max(0, len(text) - 1) * gap


def text_primitives(text: str, sheet_mm, layout: TextLayout = TextLayout(), fit: bool = False) -> list:
    """Lines and arcs (perception.Line / Arc, sheet mm) of `text` written in one line, centred on the sheet.

    ValueError (CpgdrawError) for glyphs that are not built in, for an empty text, and for a text too wide
    for the sheet at `layout.min_height_mm`. With a given `layout.height_mm` a text too wide for it is refused,
    or with fit=True written smaller, down to `layout.min_height_mm`.
    """
    from cpgdraw.perception.primitives import Arc, make_line

    text, height = _layout(text, sheet_mm, layout, fit)
    w, h = (float(v) for v in sheet_mm)
    glyph_w, gap = GLYPH_WIDTH * height, layout.spacing * height
    x = (w - text_width_mm(text, height, layout)) / 2
    y0 = (h - height) / 2
    out = []
    for c in text:
        for (ax, ay), (bx, by) in GLYPHS.get(c, []):
            out.append(make_line((x + ax * glyph_w, y0 + ay * height), (x + bx * glyph_w, y0 + by * height)))
        for kind, *g in CURVED_GLYPHS.get(c, []):
            if kind == "line":
                (ax, ay), (bx, by) = g
                out.append(make_line((x + ax * height, y0 + ay * height), (x + bx * height, y0 + by * height)))
            else:
                (cx, cy), r, start, sweep = g
                out.append(Arc((x + cx * height, y0 + cy * height), r * height, start, sweep))
        x += glyph_w + gap
    return out


def text_lines(text: str, sheet_mm, layout: TextLayout = TextLayout(), fit: bool = False) -> np.ndarray:
    """Lines (n, 2, 2) in sheet mm of a text of straight glyphs (`text_primitives` for any)."""
    curved = sorted({c for c in str(text).upper() if c in CURVED_GLYPHS})
    if curved:
        raise CpgdrawError(f"{' '.join(repr(c) for c in curved)} have arcs: use text_primitives")
    return np.array([[p.start_mm, p.end_mm] for p in text_primitives(text, sheet_mm, layout, fit)], dtype=float)


def _layout(text: str, sheet_mm, layout: TextLayout, fit: bool) -> tuple[str, float]:
    """The text in capitals and its glyph height (mm), or CpgdrawError."""
    text = str(text).upper()
    unknown = sorted({c for c in text if c != " " and c not in GLYPHS and c not in CURVED_GLYPHS})
    if unknown:
        raise CpgdrawError(
            f"no glyph for {' '.join(repr(c) for c in unknown)}; built in: {''.join(GLYPHS)}"
            f"{''.join(CURVED_GLYPHS)} and space"
        )
    if not text.strip():
        raise CpgdrawError("the text is empty")
    w, h = (float(v) for v in sheet_mm)
    room_w, room_h = w - 2 * layout.margin_mm, h - 2 * layout.margin_mm
    if layout.height_mm is None:  # as large as the sheet's height and width allow
        height = min(room_h, room_w / text_width_mm(text, 1.0, layout))
        if height < layout.min_height_mm:
            raise CpgdrawError(
                f"{text!r} would be {height:.1f} mm high to fit the {w:g} x {h:g} mm sheet; the smallest is "
                f"{layout.min_height_mm:g} mm (shorter text or a wider sheet)"
            )
        return text, height
    if not layout.min_height_mm <= layout.height_mm <= room_h:  # never shrunk or drawn empty without a word
        raise CpgdrawError(
            f"a glyph height of {layout.height_mm:g} mm cannot be written on the {w:g} x {h:g} mm sheet: "
            f"it must be in [{layout.min_height_mm:g}, {room_h:g}] mm (shorter strokes than 5 mm are not drawn; "
            f"taller glyphs leave the {layout.margin_mm:g} mm margins)"
        )
    height = layout.height_mm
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
    return text, height
