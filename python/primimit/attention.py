"""Attention: the end-points of both arms in a body frame, and the body's measurements.

The public path of these names; the code is in ``primimit/io/attention.py``.
"""

from .io.attention import (
    Attention,
    BodyFrame,
    BodyMeasurements,
    attend,
)

__all__ = [
    "Attention",
    "BodyFrame",
    "BodyMeasurements",
    "attend",
]
