"""Reading a picture file into the RGB uint8 array the camera stage expects."""

from __future__ import annotations

import warnings
from pathlib import Path

import imageio.v2 as imageio
import numpy as np

from assets.errors import CpgdrawError


def read_image(path: str | Path) -> np.ndarray:
    """An RGB uint8 image from a file. Transparency is laid over white paper (a PNG exported with a
    transparent background is a figure on blank paper, not on black); CpgdrawError when it cannot be used."""
    path = Path(path)
    if not path.exists():
        raise CpgdrawError(f"image {path} does not exist")
    if path.is_dir():
        raise CpgdrawError(f"{path} is a folder, not an image")
    if path.stat().st_size == 0:
        raise CpgdrawError(f"image {path} is an empty file (0 bytes)")
    try:
        with warnings.catch_warnings():  # imageio's plugin probing warns about plugins a picture does not need
            warnings.simplefilter("ignore")
            img = np.asarray(imageio.imread(path))
    except Exception:  # imageio raises several types (and suggests plugins) for files that are no picture
        raise CpgdrawError(f"cannot read image {path}: not a picture file (PNG, JPEG, BMP, TIFF ...)") from None
    if img.size == 0 or img.ndim not in (2, 3):
        raise CpgdrawError(f"image {path} is empty or not a picture (shape {img.shape})")
    if img.ndim == 2:
        img = img[..., None]
    if img.dtype != np.uint8:  # 16-bit or float files: scale to 0..255
        img = img.astype(float) * (255.0 / max(float(img.max()), 1.0))
    img = img.astype(float)
    if img.shape[2] in (2, 4):  # grey + alpha or RGBA: composite over white
        alpha = img[..., -1:] / 255.0
        img = img[..., :-1] * alpha + 255.0 * (1.0 - alpha)
    if img.shape[2] == 1:
        img = np.repeat(img, 3, axis=2)
    return np.ascontiguousarray(np.clip(np.round(img[..., :3]), 0, 255).astype(np.uint8))


def check_aspect(picture: np.ndarray, sheet_mm, tolerance: float = 0.02) -> None:
    """A picture that covers the sheet must have the sheet's aspect ratio: it is never stretched silently."""
    h, w = np.asarray(picture).shape[:2]
    pic, sheet = w / h, float(sheet_mm[0]) / float(sheet_mm[1])
    if abs(pic / sheet - 1.0) > tolerance:
        raise CpgdrawError(
            f"the picture is {w} x {h} px (aspect {pic:.3f}) but the sheet is {sheet_mm[0]:g} x {sheet_mm[1]:g} mm "
            f"(aspect {sheet:.3f}); give --sheet-mm in the picture's aspect, or crop the picture"
        )
