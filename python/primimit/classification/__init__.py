"""Classification of end-point movement into primitives (Sec. 5.3 and 5.4 of the paper).

The modes share one entry point, `classify` (``_classify``): ``mode="paper"`` is the
paper's sliding-window response and segmentation (Eq. 5 and 6, in Rust), ``mode="decoder"``
the one dynamic programme over the descriptions' states (``decoder``, in Rust;
docs/decoder.md). ``_stream`` runs the decoder live (`Stream`, docs/live.md); ``matching``
labels a pre-cut movement as a whole (`primimit.match`); ``_options`` holds the checks every
mode shares.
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
