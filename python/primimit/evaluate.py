"""Evaluation metrics of Sec. 6 of the paper (DESIGN.md section 7).

The public path of these names; the code is in ``primimit/evaluation/metrics.py``.
"""

from .evaluation.metrics import (
    PRIMITIVE_KINDS,
    Validity,
    expected_distortion_rms,
    rms,
    segment_path_rms,
    segment_rms,
    segment_validity,
)

__all__ = [
    "PRIMITIVE_KINDS",
    "Validity",
    "expected_distortion_rms",
    "rms",
    "segment_path_rms",
    "segment_rms",
    "segment_validity",
]
