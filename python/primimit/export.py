"""Exports of an imitation that a person can look at.

The public path of these names; the code is in ``primimit/robot/export.py``.
"""

from .robot.export import (
    joint_positions,
    torso_bones,
    upper_arm_error,
    write_bvh,
    write_joint_csv,
)

__all__ = [
    "joint_positions",
    "torso_bones",
    "upper_arm_error",
    "write_bvh",
    "write_joint_csv",
]
