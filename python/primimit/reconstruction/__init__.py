"""Reconstruction of an end-point trajectory from its valid segments (Sec. 5.5, Eq. 7).

``_reconstruct`` checks the options and assembles the public results, ``_kernels`` holds the
array kernels (basic overlay, positioned and scaled Eq. 7, time-warped descriptions) and
``_aligned`` lays each decoder segment's description along its alignment (its `eq7_scale` and
`blend_weights` also lay a live stream's segments, `primimit.LiveImitation`).
"""

from ._aligned import blend_weights, eq7_scale
from ._reconstruct import (
    ANCHORS,
    FILLS,
    IMITATE_BLEND,
    MODES,
    Reconstruction,
    SegmentReconstruction,
    reconstruct,
    reconstruct_segments,
)

__all__ = [
    "ANCHORS",
    "FILLS",
    "IMITATE_BLEND",
    "MODES",
    "Reconstruction",
    "SegmentReconstruction",
    "blend_weights",
    "eq7_scale",
    "reconstruct",
    "reconstruct_segments",
]
