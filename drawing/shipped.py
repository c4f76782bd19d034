"""The shipped maps and calibrations, per sheet: which ones `draw`, `write` and `draw_figure` use by default.

Every sheet is centred on the same board point, so a figure on a smaller sheet is drawn with the data of the
smallest shipped sheet that contains it (`drawing.figure.to_frame` shifts between the frames).
"""

from __future__ import annotations

from cpgdraw import assets
from cpgdraw.assets import DEFAULT_SHEET_MM
from cpgdraw.assets.errors import CpgdrawError
from cpgdraw.perception.calibration import Calibration
from cpgdraw.transfer.coordination_map import CoordinationMap

WIDE_SHEET_MM = (140.0, 40.0)  # the landscape sheet over the arm's reachable band (README: the whole workspace)
SHIPPED: dict[tuple[float, float], dict[str, str]] = {
    DEFAULT_SHEET_MM: {
        "straight": "coordination_map.json",  # the default: NaoDrawLine-v1 actions, straight lines
        "angle+length": "coordination_map_angle_length.json",  # NaoDrawLine-v0 actions
        "paper": "coordination_map_paper.json",  # NaoDrawLine-v0, the paper's angle-only refinement
        "calibration": "calibration.json",
    },
    WIDE_SHEET_MM: {
        "straight": "coordination_map_wide.json",
        "paper": "coordination_map_wide_paper.json",
        "calibration": "calibration_wide.json",
    },
}
METHODS = ("straight", "angle+length", "paper")


def shipped_sheet(sheet_mm) -> tuple[float, float]:
    """The smallest shipped sheet that contains a W x H sheet (the 60 x 60 mm one if none does: --fit)."""
    w, h = (float(v) for v in sheet_mm)
    fits = [s for s in SHIPPED if w <= s[0] + 1e-9 and h <= s[1] + 1e-9]
    return min(fits, key=lambda s: s[0] * s[1]) if fits else DEFAULT_SHEET_MM


def default_map(sheet_mm=DEFAULT_SHEET_MM, method: str = "straight") -> CoordinationMap:
    if method not in METHODS:
        raise CpgdrawError(f"unknown method {method!r}; valid: {', '.join(METHODS)}")
    sheet = shipped_sheet(sheet_mm)
    name = SHIPPED[sheet].get(method)
    if name is None:
        raise CpgdrawError(
            f"no shipped {method} map for the {sheet[0]:g} x {sheet[1]:g} mm sheet (shipped: "
            f"{', '.join(m for m in SHIPPED[sheet] if m != 'calibration')}); make one with "
            f"`cpgdraw learn --sheet-mm {sheet[0]:g} {sheet[1]:g} --method {method}` and pass --map"
        )
    return CoordinationMap.load(assets.ASSETS_DIR / name)


def map_for(path, method: str = "straight", sheet_mm=DEFAULT_SHEET_MM) -> CoordinationMap:
    """The map at `path` (a map.json), or with None the shipped map of `method` for the sheet."""
    return CoordinationMap.load(path) if path else default_map(sheet_mm, method)


def default_calibration(sheet_mm=DEFAULT_SHEET_MM) -> Calibration:
    return Calibration.load(assets.ASSETS_DIR / SHIPPED[shipped_sheet(sheet_mm)]["calibration"])
