"""Segment tables: `SegmentRow` and the reader of a table's rows (CSV, rows or mappings).

A leaf module (it imports nothing of the package but its errors and the text reader), so
`primimit.primitives` and the ``evaluate`` command read truth tables through one reader
without importing each other.
"""

from __future__ import annotations

import csv
import math
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._common.text import read_text
from ..errors import ParameterError, TrackingFormatError

__all__ = ["TABLE_COLUMNS", "SegmentRow", "read_segment_rows"]

TABLE_COLUMNS = ("arm", "start_frame", "end_frame", "name", "kind")
"""A segment table's columns, as its CSV header names them."""


@dataclass(frozen=True, slots=True)
class SegmentRow:
    """One labelled interval of a training recording (a row of a segment table).

    ``start_frame`` and ``end_frame`` are inclusive position frames; the description has
    ``end_frame - start_frame`` gradients.
    """

    arm: str
    start_frame: int
    end_frame: int
    name: str
    kind: str


def read_segment_rows(table: str | os.PathLike[str] | Iterable[Any]) -> Iterator[SegmentRow]:
    """The rows of a segment table: a CSV file's path, or rows, tuples or mappings.

    Raises
    ------
    TrackingFormatError
        A CSV file without the columns `TABLE_COLUMNS` or with a malformed row.
    ParameterError
        A given row without a column or with frames that are no integers.
    """
    if isinstance(table, str | os.PathLike):
        yield from _read_table_csv(Path(table))
        return
    for number, row in enumerate(table, start=1):
        if isinstance(row, SegmentRow):
            yield row
            continue
        if isinstance(row, tuple | list) and len(row) == len(TABLE_COLUMNS):
            row = dict(zip(TABLE_COLUMNS, row, strict=True))
        get = row.get if isinstance(row, Mapping) else lambda key, r=row: getattr(r, key, None)
        values = {key: get(key) for key in TABLE_COLUMNS}
        missing = [k for k, v in values.items() if v is None]
        if missing:
            raise ParameterError(f"table row {number}: missing {', '.join(missing)}")
        yield _row(values, f"table row {number}")


def _read_table_csv(path: Path) -> Iterator[SegmentRow]:
    text = read_text(path)
    reader = csv.DictReader(text.splitlines())
    header = tuple(reader.fieldnames or ())
    if not set(TABLE_COLUMNS) <= set(header):
        raise TrackingFormatError(
            f"expected header with columns {','.join(TABLE_COLUMNS)},"
            f" got {','.join(header) or 'nothing'} at line 1: {path}"
        )
    for row in reader:
        try:
            yield _row(row, "segment row")
        except ParameterError as exc:
            raise TrackingFormatError(f"{exc} at line {reader.line_num}: {path}") from None


def _row(values: Mapping[str, Any], where: str) -> SegmentRow:
    try:
        start = _as_int(values["start_frame"])
        end = _as_int(values["end_frame"])
    except (TypeError, ValueError):
        raise ParameterError(
            f"{where}: start_frame, end_frame: expected integers, got"
            f" {values['start_frame']!r}, {values['end_frame']!r}"
        ) from None
    # a short CSV row has None (not "") in its missing cells: not the label "None"
    arm, name, kind = (str(values[k] or "").strip() for k in ("arm", "name", "kind"))
    if not name or not kind or not arm:
        raise ParameterError(f"{where}: arm, name, kind: expected non-empty strings")
    return SegmentRow(arm, start, end, name, kind)


def _as_int(value: Any) -> int:
    if isinstance(value, bool):
        raise TypeError("bool")
    number = float(value) if isinstance(value, str) else value
    if isinstance(number, float):
        if not math.isfinite(number) or number != int(number):
            raise ValueError(value)
        return int(number)
    return int(number)
