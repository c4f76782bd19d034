"""Camera stage: blue markers, homography, ink, thinning, junctions, straight lines; image->joint calibration.

Knows nothing of the CPG.
"""

from perception.lines import Line, LineConfig, make_line
from perception.markers import find_markers, order_corners
from perception.pipeline import Perception, extract_lines, perceive

__all__ = [
    "Line",
    "LineConfig",
    "Perception",
    "extract_lines",
    "find_markers",
    "make_line",
    "order_corners",
    "perceive",
]
