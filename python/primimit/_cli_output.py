"""What the commands write and print: strict JSON and the segment tables.

A leaf of the command line: :mod:`primimit.cli` and the commands kept apart from it
(``imitate``, ``evaluate``) import it, it imports none of them, so no import cycle runs
through the command line.
"""

from __future__ import annotations

import csv
import io
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

from ._recording_frames import FrameMap
from ._results_json import _finite
from .classification import Classification, Segment

__all__ = [
    "NOT_DEFINED",
    "SEGMENT_COLUMNS",
    "cell",
    "segment_csv",
    "segment_table",
    "strict_json",
]

SEGMENT_COLUMNS = (
    "arm",
    "start",
    "end",
    "first_frame",
    "last_frame",
    "index",
    "name",
    "kind",
    "length",
    "weight",
    "valid",
)
"""The columns of ``classify --csv`` and the demo's ``segments.csv``."""


NOT_DEFINED = "n/a"
"""How a table shows a value that is not defined: a rate with nothing to count (recall with
no truth segment), a measure of nothing (no robot). The JSON says null."""


def cell(value: float, spec: str) -> str:
    """``value`` formatted by ``spec`` (``".2f"``), or `NOT_DEFINED` if it is NaN or infinite.

    Examples
    --------
    >>> cell(0.5, ".2f"), cell(float("nan"), ".2f")
    ('0.50', 'n/a')
    """
    return format(value, spec) if math.isfinite(value) else NOT_DEFINED


def strict_json(doc: Any) -> str:
    """JSON that strict readers (jq, browsers) accept: a NaN, "not measured", is null."""
    return json.dumps(_finite(doc), indent=1, allow_nan=False)


def segment_csv(segments: Mapping[str, Sequence[Segment]]) -> str:
    """Each arm's segments as CSV with `SEGMENT_COLUMNS`."""
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(SEGMENT_COLUMNS)
    for arm, rows in segments.items():
        for s in rows:
            d = s.to_dict()
            writer.writerow([arm] + [d[k] for k in SEGMENT_COLUMNS[1:]])
    return buffer.getvalue()


def segment_table(results: dict[str, Classification], frames: FrameMap) -> str:
    """The valid segments and, in calibrated mode, the idle runs (no weight), by file row."""
    lines = [f"{'arm':<6}{'frames':>12}  {'description':<22}{'kind':<8}{'weight':>12}"]
    for arm, c in results.items():
        rows = [(s.first_frame, s.last_frame, s.name, s.kind, f"{s.weight:.4g}") for s in c.valid]
        rows += [(a, b, "(idle)", "idle", "") for a, b in c.idle_runs]
        for first, last, name, kind, weight in sorted(rows, key=lambda r: r[:2]):
            span = f"{frames.row(first)}-{frames.row(last)}"
            lines.append(f"{arm:<6}{span:>12}  {name:<22}{kind:<8}{weight:>12}")
    return "\n".join([*lines, frames.note()] if frames.note() else lines)
