"""Names of learned descriptions: the kind by total turning, the direction by mean heading.

In 2-D (image coordinates, y down, DESIGN.md section 2) the turning is signed: the sum of
the heading changes between consecutive gradients, positive clockwise as drawn on the
screen. In 3-D it is the sum of the angles between consecutive gradients, unsigned. A
path turning less than ``line_turn_rad`` is a line, at least ``circle_turn_rad`` a circle,
else an arc. The direction is the mean gradient's heading: one of eight compass words in
2-D (``up_right``), the dominant signed axis in 3-D (``plus_z``); a circle is named by its
sense (``cw``, ``ccw``) in 2-D instead.
"""

from __future__ import annotations

import numpy as np

from .._common.arrays import FloatArray
from ._config import LearnConfig

__all__ = ["describe", "turning", "unique"]

_COMPASS = ("right", "down_right", "down", "down_left", "left", "up_left", "up", "up_right")
_AXES = ("x", "y", "z")


def turning(gradients: FloatArray) -> float:
    """Total turning of a gradient sequence, radians (signed in 2-D, clockwise on screen)."""
    moving = gradients[np.linalg.norm(gradients, axis=1) > 0]
    if moving.shape[0] < 2:
        return 0.0
    a, b = moving[:-1], moving[1:]
    if gradients.shape[1] == 2:
        # y down: a positive cross product turns clockwise as seen on the screen
        cross = a[:, 0] * b[:, 1] - a[:, 1] * b[:, 0]
        dot = np.sum(a * b, axis=1)
        return float(np.sum(np.arctan2(cross, dot)))
    cosines = np.clip(np.sum(a * b, axis=1), -1.0, 1.0)
    return float(np.sum(np.arccos(cosines)))


def _direction(gradients: FloatArray) -> str:
    mean = gradients.mean(axis=0)
    if float(np.linalg.norm(mean)) < 1e-9:
        return "closed"
    if gradients.shape[1] == 2:
        # on screen (y down): 0 is right, a quarter turn clockwise is down
        angle = float(np.arctan2(mean[1], mean[0]))
        return _COMPASS[round(angle / (np.pi / 4)) % 8]
    axis = int(np.argmax(np.abs(mean)))
    return f"{'plus' if mean[axis] > 0 else 'minus'}_{_AXES[axis]}"


def describe(gradients: FloatArray, config: LearnConfig) -> tuple[str, str]:
    """The kind and the (not yet unique) name of a description."""
    turn = turning(gradients)
    size = abs(turn)
    sense = "cw" if turn > 0 else "ccw"
    planar = gradients.shape[1] == 2
    if size < config.line_turn_rad:
        return "line", f"line_{_direction(gradients)}"
    if size >= config.circle_turn_rad:
        return "circle", f"circle_{sense}" if planar else "circle"
    suffix = f"_{sense}" if planar else ""
    return "arc", f"arc_{_direction(gradients)}{suffix}"


def unique(names: list[str]) -> list[str]:
    """``names`` with a repeated name numbered from its second use (``line_up_2``)."""
    seen: dict[str, int] = {}
    out = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        out.append(name if seen[name] == 1 else f"{name}_{seen[name]}")
    return out
