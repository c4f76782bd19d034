"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

import pytest

from cpgdraw.drawing.shipped import WIDE_SHEET_MM, default_calibration, default_map, shipped_sheet
from cpgdraw.transfer.acquisition import default_starts


def test_shipped_data_per_sheet():
    assert shipped_sheet((60, 60)) == (60.0, 60.0) and shipped_sheet((100, 30)) == WIDE_SHEET_MM
    assert shipped_sheet((50, 30)) == (60.0, 60.0)  # the smallest shipped sheet that contains it
    wide = default_map(WIDE_SHEET_MM)
    assert tuple(wide.sheet_mm) == WIDE_SHEET_MM and wide.env_id == "NaoDrawLine-v1"
    assert tuple(default_calibration(WIDE_SHEET_MM).meta["sheet_mm"]) == WIDE_SHEET_MM
    with pytest.raises(ValueError, match="no shipped angle"):
        default_map(WIDE_SHEET_MM, "angle+length")
    assert default_starts(WIDE_SHEET_MM)[0] == (70.0, 20.0) and default_starts((60, 60))[0] == (30.0, 30.0)
