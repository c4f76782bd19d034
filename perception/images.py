"""Reading a picture file into the RGB uint8 array the camera stage expects."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
from PIL import Image

from cpgdraw.assets.errors import CpgdrawError

MAX_PIXELS = 40_000_000  # 8000 x 5000: a photo far finer than perception needs, 120 MB decoded


def read_image(path: str | Path) -> np.ndarray:
    """An RGB uint8 image from a file. Its size is read from the header before anything is decoded; CMYK
    is converted to RGB, 16-bit samples scaled by 1/257; transparency is laid over white paper (a PNG
    exported with a transparent background is a figure on blank paper, not on black); CpgdrawError when it
    cannot be used."""
    path = Path(path)
    if not path.exists():
        raise CpgdrawError(f"image {path} does not exist")
    if path.is_dir():
        raise CpgdrawError(f"{path} is a folder, not an image")
    if path.stat().st_size == 0:
        raise CpgdrawError(f"image {path} is an empty file (0 bytes)")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            picture = Image.open(path)  # the header only
    except Exception:  # Pillow raises several types for files that are no picture
        raise CpgdrawError(f"cannot read image {path}: not a picture file (PNG, JPEG, BMP, TIFF ...)") from None
    with picture:
        w, h = picture.size
        if w * h > MAX_PIXELS or w == 0 or h == 0:
            raise CpgdrawError(f"image {path} is {w} x {h} px: at most {MAX_PIXELS / 1e6:g} megapixels, and not empty")
        try:
            img = _decoded(picture)
        except CpgdrawError:
            raise
        except Exception as e:  # a truncated or corrupt file
            raise CpgdrawError(f"cannot decode image {path}: {e}") from None
    return np.ascontiguousarray(np.clip(np.round(img), 0, 255).astype(np.uint8))


def _decoded(picture: Image.Image) -> np.ndarray:
    """(h, w, 3) float 0..255 of an opened picture, whatever its mode."""
    mode = picture.mode
    if mode in ("I;16", "I;16L", "I;16B", "I;16N"):  # 16-bit grey
        grey = np.asarray(picture, dtype=np.float64) / 257.0
        return np.repeat(grey[..., None], 3, axis=2)
    if mode in ("I", "F"):  # 32-bit int or float grey: scaled to its own range
        grey = np.asarray(picture, dtype=np.float64)
        grey = grey * (255.0 / max(float(np.nanmax(grey)), 1.0)) if grey.size else grey
        return np.repeat(np.nan_to_num(grey)[..., None], 3, axis=2)
    if mode == "CMYK":  # Pillow undoes the inversion of Adobe's CMYK JPEGs
        return np.asarray(picture.convert("RGB"), dtype=np.float64)
    has_alpha = mode in ("RGBA", "LA", "PA", "La", "RGBa") or "transparency" in picture.info
    if has_alpha:
        rgba = np.asarray(picture.convert("RGBA"), dtype=np.float64)
        alpha = rgba[..., 3:] / 255.0
        return rgba[..., :3] * alpha + 255.0 * (1.0 - alpha)
    return np.asarray(picture.convert("RGB"), dtype=np.float64)


def check_aspect(picture: np.ndarray, sheet_mm, tolerance: float = 0.02) -> None:
    """A picture that covers the sheet must have the sheet's aspect ratio: it is never stretched silently."""
    h, w = np.asarray(picture).shape[:2]
    pic, sheet = w / h, float(sheet_mm[0]) / float(sheet_mm[1])
    if abs(pic / sheet - 1.0) > tolerance:
        raise CpgdrawError(
            f"the picture is {w} x {h} px (aspect {pic:.3f}) but the sheet is {sheet_mm[0]:g} x {sheet_mm[1]:g} mm "
            f"(aspect {sheet:.3f}); give --sheet-mm in the picture's aspect, or crop the picture"
        )
