"""Classification of end-point movement into primitives (Sec. 5.3 and 5.4 of the paper).

TODO folder contents.
"""

from ._classify import (
    DEFAULT_MODE,
    DEFAULT_THRESHOLD,
    KERNELS,
    MODES,
    Classification,
    Responses,
    Segment,
    classify,
    classify_body,
    respond,
)
from ._stream import Decision, Stream, StreamConfig

__all__ = [
    "DEFAULT_MODE",
    "DEFAULT_THRESHOLD",
    "KERNELS",
    "MODES",
    "Classification",
    "Decision",
    "Responses",
    "Segment",
    "Stream",
    "StreamConfig",
    "classify",
    "classify_body",
    "respond",
]
