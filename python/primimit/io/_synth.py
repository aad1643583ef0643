"""The synthetic performer's saved motions, read as a `Tracking`.

The file format belongs to `primimit.synth` (``Motion.save`` / ``Motion.load``, in
``primimit.synth._file``); this module only converts a loaded ``Motion``. The import is
lazy so that reading other formats never loads the performer.
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Protocol, runtime_checkable

import numpy as np

from .._common.arrays import ArrayLike
from ._common import finish
from ._model import Tracking

__all__ = ["MotionLike", "motion_to_tracking", "read_synth"]


@runtime_checkable
class MotionLike(Protocol):
    """What a synthetic-performer ``Motion`` offers that a `Tracking` is built from."""

    @property
    def figure(self) -> ArrayLike:
        """Joint positions (n_frames, n_joints, 2) in pixels."""

    @property
    def joint_names(self) -> tuple[str, ...]:
        """One name per joint."""

    @property
    def fps(self) -> float:
        """Frame rate."""

    @property
    def image_size(self) -> tuple[int, int]:
        """Camera width and height in pixels."""


def motion_to_tracking(motion: MotionLike, source: str = "synth") -> Tracking:
    """Convert a synthetic-performer ``Motion`` to a `Tracking` (pixels, y down)."""
    figure = np.asarray(motion.figure, dtype=np.float64)
    fps = float(motion.fps)
    return Tracking(
        positions=figure.copy(),
        timestamps_s=np.arange(len(figure)) / fps,
        fps=fps,
        joint_names=tuple(motion.joint_names),
        units="px",
        source=source,
        format="synth",
        frame_size=(int(motion.image_size[0]), int(motion.image_size[1])),
    )


def read_synth(path: str | os.PathLike[str], *, require_hands: bool = True) -> Tracking:
    """Read a motion saved by ``primimit.synth.Motion.save`` (``.json`` or ``.npz``).

    Raises
    ------
    TrackingFormatError
        The file is missing or malformed (raised by the synth loader).
    """
    from ..synth import Motion  # lazy: the performer is a separate module

    path = Path(path)
    motion = Motion.load(path)
    return finish(motion_to_tracking(motion, os.fspath(path)), path, require_hands=require_hands)
