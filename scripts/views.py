"""What the robot's camera sees: a pattern on the sheet, the arm at rest, the nao_bottom camera."""

from __future__ import annotations

from pathlib import Path

import imageio.v2 as imageio
import mujoco
import numpy as np

from envs.render import SceneRenderer
from envs.scene import load_model, make_sheet

REST_RAD = (1.3, -0.05)  # LShoulderRoll, LElbowRoll: the arm swung out of the camera's view


def read_image(path: str | Path) -> np.ndarray:
    """An RGB uint8 image from a file; ValueError with the reason when it cannot be used."""
    path = Path(path)
    if not path.exists():
        raise ValueError(f"image {path} does not exist")
    try:
        img = np.asarray(imageio.imread(path))
    except Exception as e:  # imageio raises several types for unreadable files
        raise ValueError(f"cannot read image {path}: {e}") from None
    if img.size == 0 or img.ndim not in (2, 3):
        raise ValueError(f"image {path} is empty or not a picture (shape {img.shape})")
    if img.ndim == 2:
        img = np.repeat(img[..., None], 3, axis=2)
    if img.dtype != np.uint8:
        img = (255 * (img.astype(float) / max(float(img.max()), 1.0))).astype(np.uint8)
    return np.ascontiguousarray(img[..., :3])


def camera_view(pattern_rgb: np.ndarray | None, sheet_mm=(60.0, 60.0), size=(640, 480)) -> np.ndarray:
    """Render the nao_bottom camera with `pattern_rgb` covering the sheet and the arm at rest."""
    sheet = make_sheet(sheet_mm)
    model = load_model(sheet)
    renderer = SceneRenderer(model, sheet, *size)
    renderer.set_pattern(pattern_rgb)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("home").id)
    for name, q in zip(("LShoulderRoll", "LElbowRoll"), REST_RAD):
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = q
    mujoco.mj_forward(model, data)
    image = renderer.render(data, "nao_bottom")
    renderer.close()
    return image
