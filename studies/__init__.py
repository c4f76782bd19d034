"""Studies that run many learnings and drawings: `mismatch` (the drawers a NAO owner can choose, on variants
nobody has a model of) and `study` (seeds x methods x robots of learning runs), each variant or run a Dask task.

from cpgdraw.studies import MismatchConfig, mismatch_robot, summarise
robot = mismatch_robot(seed=0, config=MismatchConfig(drawers=("draw_default", "draw_learned")))
"""

from cpgdraw.studies.intervals import interval, slope_interval, summarise
from cpgdraw.studies.mismatch import CONTROLLERS, MismatchConfig, mismatch_robot
from cpgdraw.studies.study import RunSpec, run_study

__all__ = ["CONTROLLERS", "MismatchConfig", "RunSpec", "interval", "mismatch_robot", "run_study", "slope_interval",
           "summarise"]  # fmt: skip
