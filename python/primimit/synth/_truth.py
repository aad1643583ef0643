"""Ground truth: what each arm is doing in each frame, as segments and as per-frame labels.

A :class:`TruthSegment` covers the inclusive *position* frames ``start_frame ..
end_frame`` of one arm. For each arm the segments partition the frames: every frame
belongs to exactly one segment, and a segment's kind is a primitive (``line``,
``circle``, ``arc``) or ``rest`` (holding still) or ``transition`` (moving between two
primitives). A segment of ``l + 1`` frames defines a description of ``l`` gradients
(Eq. 4).

The CSV form is the segment-table format that ``PrimitiveSet.from_segments`` reads: a
header ``arm,start_frame,end_frame,name,kind`` and one row per segment.
"""

from __future__ import annotations

import csv
import io
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np

from .._common.arrays import IntArray
from ..errors import ParameterError
from ._figure import ARMS

__all__ = [
    "KINDS",
    "PRIMITIVE_KINDS",
    "SEGMENT_TABLE_HEADER",
    "SegmentRow",
    "TruthSegment",
    "frame_labels",
    "segment_rows",
    "segment_table_csv",
]

PRIMITIVE_KINDS = ("line", "circle", "arc")
"""Kinds that are primitives of the paper's set."""

KINDS = (*PRIMITIVE_KINDS, "rest", "transition")
"""Every kind a truth segment can have."""

SEGMENT_TABLE_HEADER = ("arm", "start_frame", "end_frame", "name", "kind")
"""Column names of a segment table."""

SegmentRow = tuple[str, int, int, str, str]
"""One segment-table row: ``(arm, start_frame, end_frame, name, kind)``."""


@dataclass(frozen=True, slots=True)
class TruthSegment:
    """One ground-truth segment of one arm.

    Parameters
    ----------
    arm : {"left", "right"}
        The performer's own arm.
    start_frame, end_frame : int
        First and last position frame, inclusive.
    name : str
        What is performed, e.g. ``"up"``, ``"circle_large"``, ``"arc_3"``, ``"hold"``.
    kind : str
        One of :data:`KINDS`.

    Examples
    --------
    >>> seg = TruthSegment("left", 10, 40, "up", "line")
    >>> seg.n_frames, seg.is_primitive
    (31, True)
    """

    arm: str
    start_frame: int
    end_frame: int
    name: str
    kind: str

    def __post_init__(self) -> None:
        if self.arm not in ARMS:
            raise ParameterError(f"arm: expected 'left' or 'right', got {self.arm!r}")
        if self.kind not in KINDS:
            listed = ", ".join(repr(k) for k in KINDS)
            raise ParameterError(f"kind: expected one of {listed}, got {self.kind!r}")
        if not 0 <= self.start_frame <= self.end_frame:
            raise ParameterError(
                "start_frame, end_frame: expected 0 <= start_frame <= end_frame, "
                f"got {self.start_frame}, {self.end_frame}"
            )
        if not self.name or any(c in self.name for c in ',\n\r"'):
            raise ParameterError(
                f"name: expected a non-empty name without commas, quotes or newlines, "
                f"got {self.name!r}"
            )

    @property
    def n_frames(self) -> int:
        """Number of position frames covered."""
        return self.end_frame - self.start_frame + 1

    @property
    def is_primitive(self) -> bool:
        """True for line, circle and arc segments."""
        return self.kind in PRIMITIVE_KINDS

    def row(self) -> SegmentRow:
        """Return the segment as a segment-table row."""
        return (self.arm, self.start_frame, self.end_frame, self.name, self.kind)


def frame_labels(truth: Sequence[TruthSegment], arm: str, n_frames: int) -> IntArray:
    """Index into ``truth`` of the segment covering each frame of ``arm`` (-1 if none)."""
    labels = np.full(n_frames, -1, dtype=np.int64)
    for index, seg in enumerate(truth):
        if seg.arm == arm:
            labels[seg.start_frame : seg.end_frame + 1] = index
    return labels


def segment_rows(
    truth: Iterable[TruthSegment], *, kinds: Iterable[str] | None = None
) -> list[SegmentRow]:
    """Segment-table rows of the segments whose kind is in ``kinds`` (all if None)."""
    wanted = KINDS if kinds is None else tuple(kinds)
    return [seg.row() for seg in truth if seg.kind in wanted]


def segment_table_csv(rows: Iterable[SegmentRow]) -> str:
    """Render segment-table rows as CSV text with the standard header.

    Examples
    --------
    >>> print(segment_table_csv([("left", 3, 20, "up", "line")]), end="")
    arm,start_frame,end_frame,name,kind
    left,3,20,up,line
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SEGMENT_TABLE_HEADER)
    writer.writerows(rows)
    return buffer.getvalue()
