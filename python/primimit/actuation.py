"""The simulated torso and its imitation of via-points (Sec. 5.5 of the paper, DESIGN.md 6).

The public path of these names; the code is in ``primimit/robot/actuation.py``.
"""

from .robot.actuation import (
    Imitation,
    ImpedanceGains,
    Torso,
    actuate,
)
from .robot.live import LiveImitation, Played

__all__ = [
    "Imitation",
    "ImpedanceGains",
    "LiveImitation",
    "Played",
    "Torso",
    "actuate",
]
