"""Primitive sets: the paper's perceptual descriptions ``P_i`` (Sec. 5.3, Eq. 4).

TODO folder contents.
"""

from ._files import check_gradients
from ._segment_table import read_segment_rows
from ._set import (
    ARMS,
    FORMAT,
    FORMAT_VERSION,
    Primitive,
    PrimitiveSet,
    SegmentRow,
)

__all__ = [
    "ARMS",
    "FORMAT",
    "FORMAT_VERSION",
    "Primitive",
    "PrimitiveSet",
    "SegmentRow",
    "check_gradients",
    "read_segment_rows",
]
