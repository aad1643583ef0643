"""Retargeting: end-point via-points from the performer's body to the robot's.

The public path of these names; the code is in ``primimit/robot/retarget.py``.
"""

from .robot.retarget import (
    ARMS,
    PerformerProportions,
    RobotProportions,
    retarget,
)

__all__ = [
    "ARMS",
    "PerformerProportions",
    "RobotProportions",
    "retarget",
]
