"""Reconstruction of an end-point trajectory from its valid segments (Sec. 5.5, Eq. 7).

TODO folder contents.
"""

from ._reconstruct import (
    ANCHORS,
    FILLS,
    MODES,
    Reconstruction,
    SegmentReconstruction,
    reconstruct,
    reconstruct_segments,
)

__all__ = [
    "ANCHORS",
    "FILLS",
    "MODES",
    "Reconstruction",
    "SegmentReconstruction",
    "reconstruct",
    "reconstruct_segments",
]
