"""cpgdraw: CPG-based robot drawing (Atoofi, Hamker & Nassour 2018) on a simulated NAO arm, MuJoCo + Gymnasium.

Everything installs under this one namespace; its rooms, from the bottom up (an import only runs down):
`assets` (the shipped data and small shared helpers), `cpg` (the MLMP-CPG, no MuJoCo), `envs` (the MJCF NAO
and the Gymnasium environments), `perception` (image -> lines, no CPG), `transfer` (the GA, SOM and IDW),
`robots` (the `Robot` protocol, the simulated NAO, NAOqi), `robot_learning` (learning on a robot),
`drawing` (copying a figure), `studies` (many robots and drawers), `scripts` (the `cpgdraw` command) and
`web` (the page). The folders sit at the repository's top; `cpgdraw/` holds a link to each.

import gymnasium as gym, cpgdraw   # importing cpgdraw registers the environments
env = gym.make("cpgdraw:NaoDrawLine-v1")   # or without the import: Gymnasium's module:id form imports it
"""

from cpgdraw import envs as envs  # registers NaoDrawLine-v0/-v1, NaoDrawArc-v0 and the goal views

__version__ = "0.1.0"
