"""Figures made of straight lines, pattern PNGs that cover the sheet, and synthetic camera photos.

A pattern of w x h pixels covers the sheet exactly: pixel (u, v) is sheet point (u W / w, (1 - v / h) H).
"""

from __future__ import annotations

import cv2
import numpy as np

from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError

# letters and shapes in a unit box (x right, y up); scaled into the sheet by `figure_lines`
FIGURES: dict[str, list[tuple[tuple[float, float], tuple[float, float]]]] = {
    "A": [((0.0, 0.0), (0.5, 1.0)), ((0.5, 1.0), (1.0, 0.0)), ((0.25, 0.45), (0.75, 0.45))],
    "X": [((0.0, 0.0), (1.0, 1.0)), ((0.0, 1.0), (1.0, 0.0))],
    "Y": [((0.0, 1.0), (0.5, 0.5)), ((1.0, 1.0), (0.5, 0.5)), ((0.5, 0.5), (0.5, 0.0))],
    "Z": [((0.0, 1.0), (1.0, 1.0)), ((1.0, 1.0), (0.0, 0.0)), ((0.0, 0.0), (1.0, 0.0))],
    "T": [((0.0, 1.0), (1.0, 1.0)), ((0.5, 1.0), (0.5, 0.0))],
    "H": [((0.0, 0.0), (0.0, 1.0)), ((1.0, 0.0), (1.0, 1.0)), ((0.0, 0.5), (1.0, 0.5))],
    "K": [((0.0, 0.0), (0.0, 1.0)), ((0.0, 0.45), (0.9, 1.0)), ((0.3, 0.63), (0.9, 0.0))],
    "N": [((0.0, 0.0), (0.0, 1.0)), ((0.0, 1.0), (1.0, 0.0)), ((1.0, 0.0), (1.0, 1.0))],
    "E": [((0.0, 0.0), (0.0, 1.0)), ((0.0, 1.0), (0.9, 1.0)), ((0.0, 0.5), (0.7, 0.5)), ((0.0, 0.0), (0.9, 0.0))],
    "triangle": [((0.0, 0.0), (1.0, 0.0)), ((1.0, 0.0), (0.5, 0.9)), ((0.5, 0.9), (0.0, 0.0))],
    "square": [((0.0, 0.0), (1.0, 0.0)), ((1.0, 0.0), (1.0, 1.0)), ((1.0, 1.0), (0.0, 1.0)), ((0.0, 1.0), (0.0, 0.0))],
    "plus": [((0.0, 0.5), (1.0, 0.5)), ((0.5, 0.0), (0.5, 1.0))],
}


FIGURE_SHARE = 28.0 / 60.0  # a built-in figure's box side over the sheet's shorter side: 28 mm on 60 x 60


def figure_box(sheet_mm=DEFAULT_SHEET_MM) -> tuple[float, float, float, float]:
    """The box (x0, y0, x1, y1) mm a built-in figure fills: a square centred on the sheet, FIGURE_SHARE of
    its shorter side (its 40 mm diagonals stay short enough for one stroke each)."""
    w, h = (float(v) for v in sheet_mm)
    half = FIGURE_SHARE * min(w, h) / 2
    return (w / 2 - half, h / 2 - half, w / 2 + half, h / 2 + half)


def figure_lines(name: str, sheet_mm=DEFAULT_SHEET_MM, box_mm=None) -> np.ndarray:
    """Lines (n, 2, 2) of a built-in figure in sheet mm, scaled into box_mm = (x0, y0, x1, y1)
    (default: `figure_box(sheet_mm)`)."""
    box_mm = figure_box(sheet_mm) if box_mm is None else box_mm
    try:
        unit = np.array(FIGURES[name], dtype=float)
    except KeyError:
        raise CpgdrawError(f"unknown figure {name!r}; built in: {', '.join(FIGURES)}") from None
    x0, y0, x1, y1 = box_mm
    return unit * [x1 - x0, y1 - y0] + [x0, y0]


def render_pattern(
    lines_mm: np.ndarray, sheet_mm=DEFAULT_SHEET_MM, px_per_mm: float = 8.0, width_mm: float = 1.2
) -> np.ndarray:
    """A white RGB picture covering the sheet with the lines drawn in black."""
    w, h = int(round(sheet_mm[0] * px_per_mm)), int(round(sheet_mm[1] * px_per_mm))
    img = np.full((h, w, 3), 255, np.uint8)
    shift = 4
    for a, b in np.asarray(lines_mm, dtype=float):
        pa = _to_px(a, sheet_mm, (w, h), shift)
        pb = _to_px(b, sheet_mm, (w, h), shift)
        cv2.line(img, pa, pb, (0, 0, 0), max(1, int(round(width_mm * px_per_mm))), cv2.LINE_AA, shift)
    return img


def _to_px(p, sheet_mm, size, shift: int) -> tuple[int, int]:
    u = p[0] / sheet_mm[0] * size[0]
    v = (1.0 - p[1] / sheet_mm[1]) * size[1]
    return int(round(u * (1 << shift))), int(round(v * (1 << shift)))


def with_markers(
    pattern: np.ndarray, sheet_mm, margin_mm: float = 8.0, marker_mm: float = 6.0
) -> tuple[np.ndarray, np.ndarray]:
    """The sheet picture on a larger white page with blue markers centred on the sheet's corners.
    Returns the page and the sheet corners' page pixels (BL, BR, TR, TL)."""
    h, w = pattern.shape[:2]
    ppm = w / sheet_mm[0]
    m = int(round(margin_mm * ppm))
    page = np.full((h + 2 * m, w + 2 * m, 3), 250, np.uint8)
    page[m : m + h, m : m + w] = pattern
    corners = np.array([[m, m + h], [m + w, m + h], [m + w, m], [m, m]], dtype=float)
    half = marker_mm * ppm / 2
    for cx, cy in corners:
        cv2.rectangle(page, (int(cx - half), int(cy - half)), (int(cx + half), int(cy + half)), (20, 40, 210), -1)
    return page, corners


def synthetic_photo(
    pattern: np.ndarray,
    sheet_mm,
    rng: np.random.Generator,
    size=(640, 480),
    noise: float = 6.0,
    blur: float = 0.8,
    light: float = 0.35,
    rotation_deg: float = 12.0,
    far_edge: tuple[float, float] = (0.65, 0.95),
    jpeg_quality: int | None = None,
    share: tuple[float, float] = (0.55, 0.75),
) -> tuple[np.ndarray, np.ndarray]:
    """A camera-like photo of the page: random perspective, uneven light, blur and noise.

    rotation_deg: the largest in-plane rotation; far_edge: the range of the far edge's length over the near
    edge's (perspective); jpeg_quality: compress and decode the photo as a JPEG of that quality; share: the
    range of the page's size over the frame's.
    Returns the photo (H, W, 3 uint8) and the homography page pixel -> photo pixel.
    """
    page, corners = with_markers(pattern, sheet_mm)
    ph, pw = page.shape[:2]
    W, H = size
    src = np.array([[0, 0], [pw, 0], [pw, ph], [0, ph]], dtype=np.float32)
    # a tilted view: the far edge shorter than the near one, random rotation, shift and skew
    scale = rng.uniform(*share) * min(W / pw, H / ph)
    top = rng.uniform(*far_edge)
    base = np.array([[-0.5 * top, -0.5], [0.5 * top, -0.5], [0.5, 0.5], [-0.5, 0.5]]) * [pw * scale, ph * scale * 0.8]
    angle = np.radians(rng.uniform(-rotation_deg, rotation_deg))
    R = np.array([[np.cos(angle), -np.sin(angle)], [np.sin(angle), np.cos(angle)]])
    dst = base @ R.T + [W / 2 + rng.uniform(-0.08, 0.08) * W, H / 2 + rng.uniform(-0.08, 0.08) * H]
    dst += rng.normal(scale=0.01 * W, size=dst.shape)
    M = cv2.getPerspectiveTransform(src, dst.astype(np.float32))
    grey = rng.uniform(60, 140)
    background = np.array([grey * 1.1, grey, grey * 0.8]).clip(0, 255).astype(np.uint8)  # a brownish table
    photo = cv2.warpPerspective(page, M, (W, H), flags=cv2.INTER_AREA, borderValue=tuple(int(v) for v in background))
    yy, xx = np.mgrid[0:H, 0:W] / max(W, H)
    gx, gy = rng.uniform(-1, 1, size=2)
    gain = 1.0 - light * (0.5 + 0.5 * (gx * (xx - 0.5) + gy * (yy - 0.5)) / max(abs(gx) + abs(gy), 1e-6))
    photo = photo.astype(np.float32) * gain[..., None]
    if blur > 0:
        photo = cv2.GaussianBlur(photo, (0, 0), blur)
    photo += rng.normal(scale=noise, size=photo.shape)
    photo = np.clip(photo, 0, 255).astype(np.uint8)
    if jpeg_quality is not None:
        ok, data = cv2.imencode(".jpg", photo[..., ::-1], [cv2.IMWRITE_JPEG_QUALITY, int(jpeg_quality)])
        photo = np.ascontiguousarray(cv2.imdecode(data, cv2.IMREAD_COLOR)[..., ::-1])
    return photo, M


def hard_photo(pattern: np.ndarray, sheet_mm, rng: np.random.Generator, size=(640, 480), share=(0.55, 0.75)):
    """A phone-photo-like view that is hard on marker finding: rotation up to 25 deg, strong perspective,
    strongly uneven light, noise, JPEG quality 40 (at the NAO camera's 640 x 480 or 320 x 240); share: the
    page's size over the frame's (smaller: the lines 1-2 px wide at 320 x 240).
    Returns the photo and the homography page pixel -> photo pixel."""
    scale = size[0] / 640
    return synthetic_photo(
        pattern,
        sheet_mm,
        rng,
        size=size,
        noise=8.0,
        blur=0.8 * scale,
        light=0.6,
        rotation_deg=25.0,
        far_edge=(0.45, 0.8),
        jpeg_quality=40,
        share=share,
    )


# figures with curves, in mm on a 60 x 60 sheet (scaled to others by `curve_figure`): lines as
# ((x0, y0), (x1, y1)), arcs as (centre, radius, start_deg, sweep_deg)
CURVED_FIGURES: dict[str, list] = {
    "O": [("arc", (30.0, 30.0), 14.0, 0.0, 360.0)],
    "C": [("arc", (30.0, 30.0), 14.0, 45.0, 270.0)],
    "S": [("arc", (30.0, 37.0), 7.0, 20.0, 250.0), ("arc", (30.0, 23.0), 7.0, 90.0, -250.0)],
    "U": [("line", (18.0, 46.0), (18.0, 28.0)), ("arc", (30.0, 28.0), 12.0, 180.0, 180.0),
          ("line", (42.0, 28.0), (42.0, 46.0))],
    "D": [("line", (20.0, 16.0), (20.0, 44.0)), ("arc", (20.0, 30.0), 14.0, 90.0, -180.0)],
    "8": [("arc", (30.0, 38.5), 8.5, 270.0, 360.0), ("arc", (30.0, 21.5), 8.5, 90.0, 360.0)],
    "smiley": [("arc", (30.0, 30.0), 18.0, 0.0, 360.0), ("line", (23.5, 34.0), (23.5, 42.0)),
               ("line", (36.5, 34.0), (36.5, 42.0)), ("arc", (30.0, 30.0), 10.0, 205.0, 130.0)],
}  # fmt: skip


def curve_figure(name: str, sheet_mm=DEFAULT_SHEET_MM) -> list:
    """Primitives (perception.Line / Arc) of a built-in curved figure, scaled to the sheet's shorter side
    and centred on it."""
    from cpgdraw.perception.primitives import Arc, make_line

    if name not in CURVED_FIGURES:
        raise CpgdrawError(f"unknown curved figure {name!r}; built in: {', '.join(CURVED_FIGURES)}")
    w, h = (float(v) for v in sheet_mm)
    k = min(w, h) / 60.0
    off = np.array([w, h]) / 2 - 30.0 * k
    out = []
    for kind, *args in CURVED_FIGURES[name]:
        if kind == "line":
            out.append(make_line(np.array(args[0]) * k + off, np.array(args[1]) * k + off))
        else:
            c = np.array(args[0]) * k + off
            out.append(Arc((float(c[0]), float(c[1])), args[1] * k, args[2], args[3]))
    return out


def builtin_figure(name: str, sheet_mm=DEFAULT_SHEET_MM) -> tuple[np.ndarray, np.ndarray]:
    """A built-in figure (FIGURES or CURVED_FIGURES) as a picture covering the sheet, and its true strokes as
    segments (n, 2, 2) mm (arcs as fine chords). CpgdrawError for an unknown name."""
    from cpgdraw.perception.primitives import primitive_segments

    if name in CURVED_FIGURES:
        prims = curve_figure(name, sheet_mm)
        return render_primitives(prims, sheet_mm), primitive_segments(prims)
    true = figure_lines(name, sheet_mm)
    return render_pattern(true, sheet_mm), true


def render_primitives(prims, sheet_mm=DEFAULT_SHEET_MM, px_per_mm: float = 8.0, width_mm: float = 1.2) -> np.ndarray:
    """A white RGB picture covering the sheet with lines and arcs drawn in black."""
    from cpgdraw.perception.primitives import primitive_points

    w, h = int(round(sheet_mm[0] * px_per_mm)), int(round(sheet_mm[1] * px_per_mm))
    img = np.full((h, w, 3), 255, np.uint8)
    shift = 4
    for p in prims:
        pts = np.array([_to_px(q, sheet_mm, (w, h), shift) for q in primitive_points(p, 400)], np.int32)
        cv2.polylines(img, [pts], False, (0, 0, 0), max(1, int(round(width_mm * px_per_mm))), cv2.LINE_AA, shift)
    return img


def random_figure(rng: np.random.Generator, sheet_mm=DEFAULT_SHEET_MM, n_lines: int = 4,
                  lengths_mm=(5.0, 30.0), margin_mm: float = 6.0) -> np.ndarray:  # fmt: skip
    """Lines (n, 2, 2) mm of a random figure a person could draw in one go: a chain of n_lines straight lines,
    each lengths_mm long, turning by at least 35 deg at each corner, inside the sheet's margins, and no line
    within 3 mm of a line it does not touch (so that a camera sees them apart). CpgdrawError after 500 tries."""
    w, h = (float(v) for v in sheet_mm)
    lo, hi = np.array([margin_mm, margin_mm]), np.array([w - margin_mm, h - margin_mm])
    for _ in range(500):
        p = rng.uniform(lo, hi)
        heading = rng.uniform(-180.0, 180.0)
        lines = []
        for k in range(n_lines):
            if k:
                heading += rng.choice([-1.0, 1.0]) * rng.uniform(35.0, 145.0)
            q = p + rng.uniform(*lengths_mm) * np.array([np.cos(np.radians(heading)), np.sin(np.radians(heading))])
            if np.any(q < lo) or np.any(q > hi) or any(_gap_mm(q, p, a, b) < 3.0 for a, b in lines[:-1]):
                break
            lines.append((p, q))
            p = q
        if len(lines) == n_lines:
            return np.array(lines)
    raise CpgdrawError(f"no random figure of {n_lines} lines fits the {w:g} x {h:g} mm sheet")


def _gap_mm(p, q, a, b) -> float:
    """The least distance between segments p-q and a-b (sampled finely; exact enough for a 3 mm check)."""
    s = np.linspace(0.0, 1.0, 41)[:, None]
    u, v = p + s * (q - p), a + s * (b - a)
    return float(np.min(np.linalg.norm(u[:, None] - v[None], axis=2)))


def random_dashes(rng: np.random.Generator, sheet_mm=DEFAULT_SHEET_MM, lengths_mm=(5.0, 10.0), cell_mm: float = 14.0,
                  margin_mm: float = 6.0) -> np.ndarray:  # fmt: skip
    """Lines (n, 2, 2) mm: one short line of lengths_mm, at a random angle, centred in each cell_mm square of a
    grid inside the sheet's margins (small figures' strokes: eyes, serifs), each apart from the others."""
    w, h = (float(v) for v in sheet_mm)
    nx, ny = int((w - 2 * margin_mm) // cell_mm), int((h - 2 * margin_mm) // cell_mm)
    x0, y0 = (w - nx * cell_mm) / 2, (h - ny * cell_mm) / 2
    out = []
    for i in range(nx):
        for j in range(ny):
            c = np.array([x0 + (i + 0.5) * cell_mm, y0 + (j + 0.5) * cell_mm])
            a, n = np.radians(rng.uniform(-180.0, 180.0)), rng.uniform(*lengths_mm)
            d = 0.5 * n * np.array([np.cos(a), np.sin(a)])
            out.append((c - d, c + d))
    return np.array(out)
