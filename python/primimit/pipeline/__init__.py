"""Glue from inputs to end-point streams: the steps every command and the demo share.

TODO folder contents.
"""

from ._frames import FrameMap
from ._streams import (
    IMITATE_BLEND,
    Streams,
    basic_step,
    motion_streams,
    streams_from_file,
    tracking_streams,
    untracked_runs,
)

__all__ = [
    "IMITATE_BLEND",
    "FrameMap",
    "Streams",
    "basic_step",
    "motion_streams",
    "streams_from_file",
    "tracking_streams",
    "untracked_runs",
]
