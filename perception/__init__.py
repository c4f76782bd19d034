"""Camera stage: blue markers, homography, ink, thinning, junctions, straight lines; image->joint calibration.

Knows nothing of the CPG.
"""

from cpgdraw.perception.lines import Line, LineConfig, make_line
from cpgdraw.perception.markers import find_markers, order_corners
from cpgdraw.perception.pipeline import Perception, check_lines, extract_lines, perceive, perceive_pattern
from cpgdraw.perception.primitives import Arc, ArcConfig, primitive_segments, split_path
from cpgdraw.perception.reference import Reference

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
