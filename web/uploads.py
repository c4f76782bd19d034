"""What the page (or any client) may send to draw, checked before it is queued: a one-line reason if not.

An upload is one of four kinds, each drawn as `cpgdraw draw` (or `write`) draws its file:
  picture   a PNG (or other raster) that covers the sheet, dark figure on light paper: the canvas's sketch
  photo     a camera photo (a JPEG) of a sheet with its 4 blue corner markers
  svg       an SVG whose paths become lines and arcs directly
  text      a short UTF-8 text written in the Hershey font the field `font` names (`cpgdraw write --font`)
The check perceives the upload as the drawing will (the flat picture, the photo's markers, the SVG's paths), in
well under a second, so that a figure with no lines, of the wrong aspect or off the sheet is refused at once
with the reason, instead of failing later in the queue. What an upload may cost is bounded before that work
is done (`LIMITS`: bytes and pixels from the header, an SVG's path length and counts from its segments) and
after it (the lines, arcs and dots the robot would draw): over a limit is 413 (too large) or 422.
"""

from __future__ import annotations

import io
import warnings
from dataclasses import asdict, dataclass
from pathlib import Path

from PIL import Image

from cpgdraw.assets.errors import CpgdrawError

__all__ = ["CONTROLLERS", "CURVES", "KINDS", "LIMITS", "MAX_PICTURE_PIXELS", "MAX_UPLOAD_BYTES", "SHEETS",
           "DrawRequest", "UploadLimits", "UploadError", "check_upload", "parse_request"]  # fmt: skip

MAX_UPLOAD_BYTES = 8 * 1024 * 1024  # a phone's JPEG photo; the canvas's PNG is ~20 kB
MAX_PICTURE_PIXELS = 4096 * 4096  # perception rectifies the sheet at 8 px/mm: a 140 mm sheet needs 1120 px
SHEETS = {"60,60": (60.0, 60.0), "140,40": (140.0, 40.0)}  # the shipped maps' sheets (drawing.shipped)
KINDS = ("auto", "picture", "photo", "svg", "text")  # auto: SVG by its text, JPEG a photo, other rasters a picture
CURVES = ("arcs", "lines", "none")  # drawing.figure.CURVES
CONTROLLERS = ("cpg", "ik")  # drawing.figure.CONTROLLERS
SUFFIX = {"picture": ".png", "photo": ".jpg", "svg": ".svg", "text": ".txt"}
MAX_TEXT_CHARS = 60  # a line across the wide sheet at the smallest height


@dataclass(frozen=True)
class UploadLimits:
    """The most one upload may ask of the server (docs/web.md). figure_mm: an SVG's paths, all together, on
    the sheet (an icon is 100-400 mm, a line of Hershey text ~1,500); subpaths and segments: an SVG's counts,
    checked before anything is sampled; primitives: the lines, arcs and dots to draw (each a stroke of ~1 s
    or more: 300 is a drawing of several minutes); picture_pixels: a raster's, from its header."""

    figure_mm: float = 3000.0
    subpaths: int = 400
    segments: int = 4000
    primitives: int = 300
    picture_pixels: int = MAX_PICTURE_PIXELS
    upload_bytes: int = MAX_UPLOAD_BYTES
    text_chars: int = MAX_TEXT_CHARS

    def svg_limits(self, sheet_mm):
        from cpgdraw.perception.svg import SvgLimits

        return SvgLimits(self.figure_mm / (2 * sum(sheet_mm)), self.subpaths, self.segments)

    def to_dict(self) -> dict:
        return asdict(self)


LIMITS = UploadLimits()


class UploadError(CpgdrawError):
    """An upload that cannot be drawn; status is the HTTP status to answer with (400, 413 or 422)."""

    def __init__(self, message: str, status: int = 422):
        super().__init__(message)
        self.status = status


@dataclass(frozen=True)
class DrawRequest:
    """One drawing asked for: the sheet, the curve mode, the controller, the figure's kind (its file is
    figure<SUFFIX[kind]> in the drawing's folder) and, for a text, its Hershey font."""

    sheet_mm: tuple[float, float]
    curves: str = "arcs"
    controller: str = "cpg"
    kind: str = "picture"
    font: str = "futural"

    @property
    def figure_file(self) -> str:
        return "figure" + SUFFIX[self.kind]

    def to_dict(self) -> dict:
        return {"sheet_mm": list(self.sheet_mm), "curves": self.curves, "controller": self.controller,
                "kind": self.kind, "font": self.font}  # fmt: skip


def parse_request(sheet: str | None, curves: str | None, controller: str | None, kind: str | None,
                  font: str | None = None) -> DrawRequest:  # fmt: skip
    """The form's fields (None: the default) -> DrawRequest with kind possibly still "auto"; UploadError (400)."""
    from cpgdraw.perception.hershey import font_names

    sheet = (sheet or "60,60").replace(" ", "").replace("x", ",")
    if sheet not in SHEETS:
        raise UploadError(f"sheet_mm must be one of {' or '.join(SHEETS)} (W,H in mm), got {sheet!r}", 400)
    for name, value, valid in (("curves", curves, CURVES), ("controller", controller, CONTROLLERS),
                               ("kind", kind, KINDS)):  # fmt: skip
        if value is not None and value not in valid:
            raise UploadError(f"{name} must be one of {', '.join(valid)}, got {value!r}", 400)
    if font is not None and font not in font_names():
        raise UploadError(f"font must be a Hershey font ({', '.join(font_names())}), got {font!r}", 400)
    return DrawRequest(SHEETS[sheet], curves or "arcs", controller or "cpg", kind or "auto", font or "futural")


def check_upload(data: bytes, request: DrawRequest, folder: Path) -> tuple[DrawRequest, int]:
    """Write the upload into `folder` as the request's figure file, after checking that it can be drawn:
    (the request with its kind resolved, how many lines and arcs were perceived). UploadError otherwise; nothing
    is left in `folder` then."""
    if not data:
        raise UploadError("the upload is empty: send a PNG, a JPEG photo or an SVG as the field 'image'", 400)
    if len(data) > MAX_UPLOAD_BYTES:
        raise UploadError(f"the upload is {len(data) / 1e6:.1f} MB: at most {MAX_UPLOAD_BYTES / 1e6:.1f} MB", 413)
    kind = _kind(data, request.kind)
    resolved = DrawRequest(request.sheet_mm, request.curves, request.controller, kind, request.font)
    path = Path(folder) / resolved.figure_file
    path.write_bytes(data)
    try:
        primitives = _perceived(path, resolved)
    except CpgdrawError as e:
        path.unlink(missing_ok=True)
        raise e if isinstance(e, UploadError) else UploadError(_one_line(e)) from None
    return resolved, primitives


def _kind(data: bytes, asked: str) -> str:
    """The upload's kind: as asked, or (auto) SVG by its text, a JPEG as a photo, another raster as a picture."""
    if asked == "text":
        try:
            text = data.decode("utf-8")
        except UnicodeDecodeError:
            raise UploadError("the text is not UTF-8", 400) from None
        if len(text) > MAX_TEXT_CHARS or "\n" in text.strip():
            raise UploadError(f"the text is one line of at most {MAX_TEXT_CHARS} characters", 413)
        return "text"
    looks_svg = b"<svg" in data[:4096].lower()
    if asked == "svg" or (asked == "auto" and looks_svg):
        if not looks_svg:
            raise UploadError("the upload is not an SVG (no <svg> element at its start)", 400)
        return "svg"
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with Image.open(io.BytesIO(data)) as picture:  # the header only
                w, h, fmt = picture.size[0], picture.size[1], picture.format
    except Exception:  # Pillow raises several types for bytes that are no picture
        raise UploadError("the upload is not an image: send a PNG, a JPEG photo or an SVG", 400) from None
    if w * h > MAX_PICTURE_PIXELS:
        raise UploadError(f"the picture is {w} x {h} px: at most {MAX_PICTURE_PIXELS / 1e6:.1f} megapixels", 413)
    if asked != "auto":
        return asked
    return "photo" if fmt == "JPEG" else "picture"


def _perceived(path: Path, request: DrawRequest, limits: UploadLimits = LIMITS) -> int:
    """How many lines, arcs and dots the drawing will start from, perceived as the worker will; CpgdrawError
    if none, if the figure runs off the sheet, or UploadError if it is more than `limits` allow."""
    from cpgdraw.perception import ArcConfig, check_lines, perceive, perceive_pattern
    from cpgdraw.perception.images import check_aspect, read_image
    from cpgdraw.perception.svg import SvgTooLarge, read_svg

    if request.kind == "svg":
        try:
            return _counted(len(read_svg(path, request.sheet_mm, limits=limits.svg_limits(request.sheet_mm))), limits)
        except SvgTooLarge as e:
            raise UploadError(f"{e} (the page draws at most {limits.figure_mm:g} mm of path, {limits.subpaths} "
                              f"subpaths and {limits.segments} segments)", 413) from None  # fmt: skip
    if request.kind == "text":
        from cpgdraw.perception.hershey import hershey_primitives, hershey_strokes

        strokes = hershey_strokes(path.read_text(encoding="utf-8").strip(), request.font, request.sheet_mm, fit=True)
        return _counted(len(hershey_primitives(strokes)), limits)
    arcs = None if request.curves == "none" else ArcConfig()
    image = read_image(path)
    if request.kind == "picture":
        check_aspect(image, request.sheet_mm)
        seen = perceive_pattern(image, request.sheet_mm, arcs)
    else:
        seen = perceive(image, request.sheet_mm, arcs=arcs)
    check_lines(seen, request.sheet_mm)
    return _counted(len(seen.primitives), limits)


def _counted(primitives: int, limits: UploadLimits) -> int:
    if primitives > limits.primitives:
        raise UploadError(f"the figure has {primitives} lines, arcs and dots: the page draws at most "
                          f"{limits.primitives}", 413)  # fmt: skip
    return primitives


def _one_line(error: Exception) -> str:
    """An error's message on one line, without the command line's advice (`--sheet-mm`) a page user cannot take."""
    text = " ".join(str(error).split())
    return text.replace("; give --sheet-mm in the picture's aspect, or crop the picture", "; crop the picture")


def warm_up() -> None:
    """One picture checked as an upload is, before the page is served: the first upload's check then pays no
    library loading (perception loads SciPy's ndimage and skimage when it first thins a picture: 0.4 s)."""
    import tempfile

    import numpy as np

    from cpgdraw.perception.patterns import render_pattern

    png = io.BytesIO()
    Image.fromarray(render_pattern(np.array([[[20.0, 30.0], [40.0, 30.0]]]), (60.0, 60.0))).save(png, format="PNG")
    with tempfile.TemporaryDirectory(prefix="cpgdraw-warm-up-") as folder:
        check_upload(png.getvalue(), DrawRequest((60.0, 60.0), "arcs", "cpg", "auto", "futural"), Path(folder))
