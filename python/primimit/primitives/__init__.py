"""Primitive sets: the paper's perceptual descriptions ``P_i`` (Sec. 5.3, Eq. 4).

The descriptions are written in Eq. 1's unit gradients: ``encoding`` is Eq. 1
(`primimit.encode`). ``_set`` holds `Primitive` and `PrimitiveSet`, ``_files`` the set's JSON
file format, ``_geometric`` the geometric set's paths and ``_segment_table`` the segment
tables (`SegmentRow`) a truth or a result is written in.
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
