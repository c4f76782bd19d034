"""The wide sheet, words in the straight-line font, the paper's GA preset, Figures 4-6 numbers (issue 15)."""

import numpy as np
import pytest

from cpgdraw.drawing.shipped import WIDE_SHEET_MM
from cpgdraw.envs.scene import make_sheet
from cpgdraw.perception.markers import order_corners


def test_wide_sheet_is_reachable_and_its_markers_are_ordered_by_its_aspect():
    make_sheet(WIDE_SHEET_MM)
    with pytest.raises(ValueError, match="not wholly inside"):
        make_sheet((160.0, 50.0))
    # seen obliquely, the wide sheet's short right edge sits lower in the image than its near long edge
    seen = np.array([[102.0, 197.0], [535.0, 349.0], [564.0, 254.0], [177.0, 142.0]])  # BL BR TR TL, 140 x 40
    shuffled = seen[[2, 0, 3, 1]]
    assert np.array_equal(order_corners(shuffled, 140 / 40), seen)
    assert not np.array_equal(order_corners(shuffled), seen)  # the square-sheet rule would take the short edge
