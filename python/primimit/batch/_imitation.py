"""The torso's imitation of one file's reconstruction, as ``primimit imitate`` drives it."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import ParameterError
from ..pipeline import Streams

__all__ = ["imitation_rows"]

_DEPTH_M = 0.1
"""The hand plane in front of the shoulders for 2D input, metres (``imitate``'s default)."""


def imitation_rows(
    streams: Streams, paths: dict[str, np.ndarray], engine: str
) -> list[dict[str, Any]]:
    """Retarget the reconstructions, actuate the torso; one row per arm.

    Raises
    ------
    ParameterError
        The performer's body could not be measured (nothing to retarget from).
    """
    from ..robot.actuation import Torso, actuate
    from ..robot.retarget import RobotProportions, retarget

    if streams.performer is None:
        why = f" ({streams.performer_error})" if streams.performer_error else ""
        raise ParameterError(
            f"trajectory: cannot measure the performer's body{why}: {streams.source}"
        )
    torso = Torso(engine=engine)
    robot = RobotProportions.from_torso(torso)
    via = retarget(paths, streams.performer, robot, depth_m=_DEPTH_M)
    imitation = actuate(via, fps=streams.fps, torso=torso)
    return [
        {
            "arm": arm,
            "engine": torso.engine,
            "tracking_rms_m": imitation.tracking_rms[arm],
            "unreachable_frames": imitation.unreachable_frames[arm],
            "max_saturation_m": imitation.max_saturation_m[arm],
            "gap_frames": imitation.gap_frames[arm],
        }
        for arm in via
    ]
