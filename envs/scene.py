"""The drawing scene: loading the MJCF, the sheet frame, and named physics queries (dm_control style)."""

from __future__ import annotations

import os
from dataclasses import dataclass

from cpgdraw.assets.errors import CpgdrawError

os.environ.setdefault("MUJOCO_GL", "egl")  # offscreen rendering on the CPU through Mesa

import mujoco
import numpy as np

from cpgdraw import assets
from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.envs.kinematics import ROLL_HIGH, ROLL_JOINTS, ROLL_LOW, planar_fk, planar_ik, reachable

SCENE_XML = "scene.xml"
SHEET_CENTRE_TORSO = np.array([0.175, 0.090])  # metres; the board body's position in scene.xml
MARGIN_MM = 10.0  # random starts keep this far from the sheet's edges (the paper's 1 cm)
MARKER_NAMES = ("marker_bl", "marker_br", "marker_tr", "marker_tl")


@dataclass(frozen=True)
class SheetFrame:
    """The sheet's placement: sheet mm <-> torso metres. x_sheet = -y_torso, y_sheet = +x_torso."""

    width_mm: float
    height_mm: float
    origin_torso: tuple[float, float]  # metres, the bottom-left corner

    def to_torso(self, p_mm: np.ndarray) -> np.ndarray:
        p_mm = np.asarray(p_mm, dtype=float)
        x = self.origin_torso[0] + p_mm[..., 1] / 1000.0
        y = self.origin_torso[1] - p_mm[..., 0] / 1000.0
        return np.stack([x, y], axis=-1)

    def to_sheet(self, p_torso: np.ndarray) -> np.ndarray:
        p_torso = np.asarray(p_torso, dtype=float)
        sx = (self.origin_torso[1] - p_torso[..., 1]) * 1000.0
        sy = (p_torso[..., 0] - self.origin_torso[0]) * 1000.0
        return np.stack([sx, sy], axis=-1)

    def contains(self, p_mm: np.ndarray, margin_mm: float = 0.0) -> np.ndarray:
        p_mm = np.asarray(p_mm, dtype=float)
        return (
            (p_mm[..., 0] >= margin_mm)
            & (p_mm[..., 0] <= self.width_mm - margin_mm)
            & (p_mm[..., 1] >= margin_mm)
            & (p_mm[..., 1] <= self.height_mm - margin_mm)
        )

    @property
    def centre_mm(self) -> np.ndarray:
        return np.array([self.width_mm / 2, self.height_mm / 2])

    def region(self) -> str:
        return f"the sheet [0, {self.width_mm:g}] x [0, {self.height_mm:g}] mm"

    def joints_for(self, p_mm: np.ndarray) -> np.ndarray:
        """Roll angles (LShoulderRoll, LElbowRoll) that put the pen tip at sheet point p (mm)."""
        return planar_ik(self.to_torso(p_mm))

    def pen_mm(self, q_roll: np.ndarray) -> np.ndarray:
        """Sheet position (mm) of the pen tip for roll angles q_roll."""
        return self.to_sheet(planar_fk(q_roll))


def to_frame(p_mm, from_sheet, to_sheet) -> np.ndarray:
    """Sheets are centred on the same board point: shift a point between two sheets' frames."""
    return np.asarray(p_mm, float) + (np.subtract(to_sheet, from_sheet) / 2.0)


def make_sheet(sheet_mm: tuple[float, float] = DEFAULT_SHEET_MM) -> SheetFrame:
    """Sheet of W x H mm centred on the board; ValueError if any of it is out of the pen's reach."""
    w, h = (float(v) for v in sheet_mm)
    if not (np.isfinite(w) and np.isfinite(h) and w > 0 and h > 0):
        raise CpgdrawError(f"sheet_mm must be two positive numbers, got {sheet_mm}")
    origin = (SHEET_CENTRE_TORSO[0] - h / 2000.0, SHEET_CENTRE_TORSO[1] + w / 2000.0)
    sheet = SheetFrame(w, h, origin)
    # the whole rectangle must be reachable: sample its boundary and interior densely
    u = np.linspace(0.0, 1.0, 61)
    grid = np.stack(np.meshgrid(u * w, u * h), axis=-1).reshape(-1, 2)
    if not np.all(reachable(sheet.to_torso(grid))):
        raise CpgdrawError(
            f"sheet {w:g} x {h:g} mm is not wholly inside the pen's reachable region; the largest "
            "square sheet centred on the board is about 70 x 70 mm"
        )
    return sheet


PAPER_PX = 640  # the scene's paper texture, square (assets/scene.xml): 4 texels a mm on the 160 mm board


def load_model(sheet: SheetFrame | None = None, robot=None, paper_px: int | None = None) -> mujoco.MjModel:
    """The scene model with `sheet_origin` and the corner markers placed for `sheet`; with a `RobotSpec`
    (envs.robot_spec) that is not nominal, the variant's model built with mujoco.MjSpec. paper_px: the paper
    texture's side in texels (None: the scene's, PAPER_PX), e.g. a smaller one for a film's wide shot, which
    sees the board at ~150 px (its uploads cost a sixth); the paper is still placed for PAPER_PX texels."""
    sheet = sheet or make_sheet()
    if (robot is None or robot.is_nominal) and paper_px is None:
        model = mujoco.MjModel.from_xml_path(str(assets.path(SCENE_XML)))
    else:
        spec = mujoco.MjSpec.from_file(str(assets.path(SCENE_XML)))
        if robot is not None and not robot.is_nominal:
            from cpgdraw.envs.robot_spec import apply

            apply(spec, robot)
        if paper_px is not None:
            paper = spec.texture("paper")
            paper.width = paper.height = int(paper_px)
        model = spec.compile()
    board = model.body("board").id
    board_pos = model.body_pos[board]
    corners_mm = np.array([[0, 0], [sheet.width_mm, 0], [sheet.width_mm, sheet.height_mm], [0, sheet.height_mm]])
    corners = sheet.to_torso(corners_mm) - board_pos[:2]
    model.site_pos[model.site("sheet_origin").id, :2] = corners[0]
    for name, c in zip(MARKER_NAMES, corners):
        model.geom_pos[model.geom(name).id, :2] = c
    _centre_texels(model)
    return model


def _centre_texels(model: mujoco.MjModel) -> None:
    """MuJoCo shows the paper texture half a texel along its u axis from where texel (k + 1/2) / W would put it:
    the camera saw every printed figure and all ink 0.125 mm to the sheet's +x of the corner markers (which are
    geoms). Moving the paper geom back by half a texel puts a square's printed sides where they belong (16.00 mm
    to the 1/100, measured through perception)."""
    paper = model.geom("paper").id
    texel_m = 2 * model.geom_size[paper, 1] / PAPER_PX  # the texels pictures and ink are painted in
    model.geom_pos[paper, 1] += texel_m / 2


class Physics:
    """Named queries on one MjModel (ids looked up once), and posing an MjData by name."""

    def __init__(self, model: mujoco.MjModel):
        self.model = model
        self.roll_qpos = np.array([model.jnt_qposadr[model.joint(j).id] for j in ROLL_JOINTS])
        # a variant with gear play has a rotor per roll joint (envs.robot_spec); it rests where its link is
        rotors = [i for i in range(model.njnt) if model.joint(i).name in {f"{j}_rotor" for j in ROLL_JOINTS}]
        self.rotor_qpos = (
            np.array([model.jnt_qposadr[model.joint(f"{j}_rotor").id] for j in ROLL_JOINTS]) if rotors else None
        )
        self.pen_qpos = model.jnt_qposadr[model.joint("pen_slide").id]
        self.home_key = model.key("home").id
        self.sensor = {
            name: slice(model.sensor_adr[i], model.sensor_adr[i] + model.sensor_dim[i])
            for i, name in ((i, model.sensor(i).name) for i in range(model.nsensor))
        }
        self.ctrl_low, self.ctrl_high = model.actuator_ctrlrange[:, 0].copy(), model.actuator_ctrlrange[:, 1].copy()
        assert np.allclose(self.ctrl_low, ROLL_LOW) and np.allclose(self.ctrl_high, ROLL_HIGH)

    @property
    def home_roll(self) -> np.ndarray:
        """(LShoulderRoll, LElbowRoll) of the `home` keyframe: the authors' start posture."""
        return self.model.key_qpos[self.home_key][self.roll_qpos].copy()

    def pose(self, data: mujoco.MjData, q_roll, pen_lift_mm: float = 0.0, forward: bool = True, link_lag=None) -> None:
        """Reset `data` to the home keyframe with the roll joints at q_roll and the pen slid up by
        pen_lift_mm in the hand (0: the tip just touches the board); at rest, kinematics computed.
        link_lag (2,) rad: with gear play, the links rest this far from their rotors (which sit at q_roll)."""
        mujoco.mj_resetDataKeyframe(self.model, data, self.home_key)
        data.qpos[self.roll_qpos] = q_roll
        if self.rotor_qpos is not None:
            data.qpos[self.rotor_qpos] = q_roll
            if link_lag is not None:
                data.qpos[self.roll_qpos] = np.asarray(q_roll) + link_lag
        data.qpos[self.pen_qpos] = pen_lift_mm / 1000.0
        if forward:
            mujoco.mj_forward(self.model, data)
