"""Copying a figure: what the robot sees -> lines and arcs -> strokes planned -> drawn by any `Robot`.

from cpgdraw.drawing import Photo, draw_figure
result = draw_figure(image, (60, 60))           # a SimRobot (cpgdraw.robots) copies the figure in `image`
result = draw_figure(Photo(photo), (60, 60))    # a camera photo of a sheet with its 4 markers
result = draw_figure(image, (60, 60), robot=robot)  # any cpgdraw.robots.Robot, e.g. a NaoqiRobot
"""

from cpgdraw.drawing.figure import DrawConfig, Drawer, Drawing, draw_builtin, draw_figure, order_strokes
from cpgdraw.drawing.ik_baseline import IKPlan, ik_line
from cpgdraw.drawing.seeing import OnSheet, Photo, Picture, Primitives

__all__ = [
    "DrawConfig",
    "Drawer",
    "Drawing",
    "IKPlan",
    "OnSheet",
    "Photo",
    "Picture",
    "Primitives",
    "draw_builtin",
    "draw_figure",
    "ik_line",
    "order_strokes",
]
