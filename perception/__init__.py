"""Camera stage: blue markers, homography, ink, thinning, junctions, straight lines; image->joint calibration.

Knows nothing of the CPG.
"""

from perception.lines import Line, LineConfig, make_line
from perception.markers import find_markers, order_corners
from perception.pipeline import Perception, check_lines, extract_lines, perceive, perceive_pattern
from perception.primitives import Arc, ArcConfig, primitive_segments, split_path
from perception.reference import Reference

__all__ = [
    "Arc",
    "ArcConfig",
    "primitive_segments",
    "split_path",
    "Line",
    "LineConfig",
    "Perception",
    "Reference",
    "check_lines",
    "extract_lines",
    "find_markers",
    "make_line",
    "order_corners",
    "perceive",
    "perceive_pattern",
]
