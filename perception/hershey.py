"""Words in the Hershey fonts: single-stroke glyphs, as plotters write them, laid out on the sheet.

The glyphs' strokes are the `hershey-fonts` package's (`HersheyFonts`, MIT: futural, scripts, cursive,
gothiceng, timesr and the rest of `FONTS`), polylines in the font's own units. `hershey_strokes` lays a text out
on one line, centred on the sheet, with the font's whole body (descender to ascender) `height_mm` high (by
default as high as the sheet's margins allow); those polylines are the figure as given, what a drawing of the
text is scored against (`hershey_reference`). `hershey_primitives` cuts them into the lines, arcs and dots a
robot draws, within 0.1 mm of them (`perception.primitives.EXACT`).
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.primitives import EXACT, ArcConfig, Primitive, split_path

MARGIN_MM = 6.0
MIN_HEIGHT_MM = 8.0  # smaller, a script font's loops close up under the pen's width
SAMPLE_MM = 0.2  # a polyline's points this far apart before it is cut (its corners kept)


@lru_cache(maxsize=1)
def _fonts():
    try:
        from HersheyFonts import HersheyFonts
    except ImportError as e:  # a declared dependency; only a broken install lacks it
        raise CpgdrawError("the Hershey fonts need the hershey-fonts package (pip install hershey-fonts)") from e
    return HersheyFonts, tuple(HersheyFonts().default_font_names)


def font_names() -> tuple[str, ...]:
    """The Hershey fonts built into the hershey-fonts package (futural, scripts, cursive, ...)."""
    return _fonts()[1]


def hershey_strokes(text: str, font: str, sheet_mm, height_mm: float | None = None, fit: bool = False) -> list:
    """The text's glyph strokes, polylines (k, 2) sheet mm, written in `font` on one line centred on the sheet,
    its body height_mm high (None: as high as the sheet allows). CpgdrawError for an unknown font, a text with
    nothing to write, or one that does not fit (with fit: written smaller, down to MIN_HEIGHT_MM)."""
    factory, names = _fonts()
    if font not in names:
        raise CpgdrawError(f"no Hershey font {font!r}; valid: {', '.join(names)}")
    if not str(text).strip():
        raise CpgdrawError("the text is empty")
    hf = factory()
    hf.load_default_font(font)
    hf.normalize_rendering(1.0)  # the body (descender to ascender) 1 unit high, y up
    strokes = [np.asarray(list(s), float).reshape(-1, 2) for s in hf.strokes_for_text(str(text))]
    strokes = [s for s in strokes if len(s)]
    if not strokes:
        raise CpgdrawError(f"{text!r} has no glyphs in {font}")
    lo = np.min([s.min(axis=0) for s in strokes], axis=0)
    hi = np.max([s.max(axis=0) for s in strokes], axis=0)
    width = float(hi[0] - lo[0])
    height = _height(text, width, sheet_mm, height_mm, fit)
    w, h = (float(v) for v in sheet_mm)
    origin = np.array([(w - width * height) / 2, (h - height) / 2])
    return [(s - [lo[0], 0.0]) * height + origin for s in strokes]


def _height(text: str, width: float, sheet_mm, height_mm: float | None, fit: bool) -> float:
    """The body height (mm) the text is written at, or CpgdrawError (width: the text's width per unit height)."""
    w, h = (float(v) for v in sheet_mm)
    room_w, room_h = w - 2 * MARGIN_MM, h - 2 * MARGIN_MM
    largest = min(room_h, room_w / max(width, 1e-9))
    if height_mm is None:
        height = largest
    elif not MIN_HEIGHT_MM <= height_mm <= room_h:
        raise CpgdrawError(f"a text height of {height_mm:g} mm cannot be written on the {w:g} x {h:g} mm sheet: it "
                           f"must be in [{MIN_HEIGHT_MM:g}, {room_h:g}] mm")  # fmt: skip
    elif height_mm * width > room_w and not fit:
        raise CpgdrawError(f"{text!r} needs {height_mm * width:.0f} mm at {height_mm:g} mm high; the sheet has "
                           f"{room_w:g} mm inside its {MARGIN_MM:g} mm margins (shorter text, or --fit)")  # fmt: skip
    else:
        height = min(height_mm, largest)
    if height < MIN_HEIGHT_MM:
        raise CpgdrawError(f"{text!r} would be {height:.1f} mm high to fit the {w:g} x {h:g} mm sheet; the smallest "
                           f"is {MIN_HEIGHT_MM:g} mm (shorter text or a wider sheet)")  # fmt: skip
    return height


def densified(polyline: np.ndarray, step_mm: float = SAMPLE_MM) -> np.ndarray:
    """A polyline with points at most step_mm apart along it, its own vertices kept."""
    p = np.asarray(polyline, float).reshape(-1, 2)
    out = [p[:1]]
    for a, b in zip(p[:-1], p[1:]):
        n = max(1, int(np.ceil(np.linalg.norm(b - a) / step_mm)))
        out.append(a + (b - a) * (np.arange(1, n + 1) / n)[:, None])
    return np.vstack(out)


def hershey_primitives(strokes: list, config: ArcConfig = EXACT) -> list[Primitive]:
    """The lines, arcs and dots (sheet mm) of a text's glyph strokes, each within 0.1 mm of them."""
    out: list[Primitive] = []
    for s in strokes:
        closed = len(s) > 2 and np.linalg.norm(s[0] - s[-1]) < 1e-9
        pts = densified(s)
        out += split_path(pts[:-1] if closed else pts, closed, config)
    return out


def hershey_reference(strokes: list):
    """The text's glyph strokes as the figure a drawing of it is scored against (kind "font")."""
    from cpgdraw.perception.reference import Reference

    return Reference.from_polylines(strokes, "font")
