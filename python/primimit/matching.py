"""Whole-segment matching (the last paragraph of Sec. 5.3): label a pre-cut movement.

The public path of these names; the code is in ``primimit/classification/matching.py``.
"""

from .classification.matching import (
    CALIBRATED_BAND,
    MATCH_MODES,
    Match,
    match,
    match_many,
    resample_path,
)

__all__ = [
    "CALIBRATED_BAND",
    "MATCH_MODES",
    "Match",
    "match",
    "match_many",
    "resample_path",
]
