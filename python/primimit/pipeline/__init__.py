"""Glue from inputs to end-point streams: the steps every command and the demo share.

``_streams`` reads a file or a synthetic motion, cleans it, attends to the arms and gives the
`Streams` each classifier reads; ``_frames`` maps stream frames back to the file's own rows
(`FrameMap`), the one frame numbering of every command's output.
"""

from ._frames import FrameMap
from ._streams import (
    Streams,
    basic_step,
    motion_streams,
    streams_from_file,
    tracking_streams,
    untracked_runs,
)

__all__ = [
    "FrameMap",
    "Streams",
    "basic_step",
    "motion_streams",
    "streams_from_file",
    "tracking_streams",
    "untracked_runs",
]
