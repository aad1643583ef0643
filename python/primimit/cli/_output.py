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

import numpy as np

from .._common.json_fields import finite_or_none
from ..classification import Classification, Segment
from ..pipeline import FrameMap

__all__ = [
    "NOT_DEFINED",
    "SEGMENT_COLUMNS",
    "cell",
    "classify_header",
    "classify_summary",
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
    return json.dumps(finite_or_none(doc), indent=1, allow_nan=False)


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
    """The valid segments and, in decoder mode, the idle runs (no weight), by file row."""
    lines = [f"{'arm':<6}{'file rows':>12}  {'description':<22}{'kind':<8}{'weight':>12}"]
    for arm, c in results.items():
        rows = [(s.first_frame, s.last_frame, s.name, s.kind, f"{s.weight:.4g}") for s in c.valid]
        rows += [(a, b, "(idle)", "idle", "") for a, b in c.idle_runs]
        for first, last, name, kind, weight in sorted(rows, key=lambda r: r[:2]):
            span = f"{frames.row(first)}-{frames.row(last)}"
            lines.append(f"{arm:<6}{span:>12}  {name:<22}{kind:<8}{weight:>12}")
    return "\n".join([*lines, frames.note()] if frames.note() else lines)


def classify_header(
    *,
    source: str,
    kind: str,
    n_rows: int,
    n_frames: int,
    fps: float,
    n_gaps: Mapping[str, int],
    classifier: str,
    threshold: float,
) -> str:
    """``classify``'s first two lines: what was read, and how it was classified.

    Examples
    --------
    >>> print(classify_header(source="a.csv", kind="kinect", n_rows=961, n_frames=979,
    ...     fps=30.0, n_gaps={"left": 0, "right": 1}, classifier="paper", threshold=0.02))
    input a.csv: kinect, 961 rows, 979 frames at 30 fps after cleaning
    long gaps: left 0, right 1; classifier paper, threshold 0.02
    """
    frames = f"{n_frames} frames at {fps:g} fps"
    if n_rows != n_frames:
        frames = f"{n_rows} rows, {frames} after cleaning"
    gaps = ", ".join(f"{arm} {n}" for arm, n in n_gaps.items()) if any(n_gaps.values()) else "none"
    return (
        f"input {source}: {kind}, {frames}\n"
        f"long gaps: {gaps}; classifier {classifier}, threshold {threshold:g}"
    )


def classify_summary(results: Mapping[str, Classification], kinds: Sequence[str]) -> str:
    """Per arm: valid segments by kind, and the share of frames each kind covers.

    A frame counts for every kind a valid segment of which covers it (segments overlap), so
    the shares of one arm may add up to more than 100 %; ``idle`` is the
    decoder's resting hand (n/a in paper mode), ``none`` the frames neither covers.
    """
    kinds = list(dict.fromkeys(kinds))
    head = f"{'arm':<6}{'n valid':>8}" + "".join(f"{'n ' + k:>10}" for k in kinds)
    head += "".join(f"{'% ' + k:>10}" for k in [*kinds, "idle", "none"])
    lines = [head]
    for arm, c in results.items():
        n = c.n_frames
        covered = {k: np.zeros(n, dtype=bool) for k in kinds}
        for s in c.valid:
            if s.kind in covered:
                covered[s.kind][s.first_frame : s.last_frame + 1] = True
        idle = np.zeros(n, dtype=bool)
        for first, last in c.idle_runs:
            idle[first : last + 1] = True
        explained = np.logical_or.reduce([idle, *covered.values()])
        counts = "".join(f"{sum(s.kind == k for s in c.valid):>10}" for k in kinds)
        shares = [100 * float(covered[k].mean()) for k in kinds]
        shares.append(100 * float(idle.mean()) if c.idle is not None else float("nan"))
        shares.append(100 * float(1 - explained.mean()))
        lines.append(
            f"{arm:<6}{len(c.valid):>8}{counts}" + "".join(f"{cell(v, '.0f'):>10}" for v in shares)
        )
    lines.append(
        "(n: valid segments; %: of the stream's frames, overlapping segments count for each kind)"
    )
    return "\n".join(lines)
