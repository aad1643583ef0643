"""Helpers that turn the experiment's result types into JSON data and back.

Shared by ``_motion_results``, ``_sweep_results`` and ``_results`` (each type's
``to_dict``/``from_dict``); kept apart so that those modules import these helpers, not each
other.

Reading is strict, since a results file is untrusted input: each value goes through a
``Field`` (:mod:`primimit._common.json_fields`), which knows its key path
(``results.tests[2].streams.left.n_frames``) and checks the JSON type before converting (a
number where a string belongs is refused, not turned into ``"3"``). A wrong value raises
``Malformed``, which each public ``from_dict`` turns into ``TrackingFormatError`` naming
the key path (and ``ExperimentResults.load`` the file).

What may be NaN: metrics that can be "not measured" (RMS values, rates, sweep values,
segment weights) and array entries. JSON ``null`` and ``NaN`` both read as NaN there;
``Infinity`` is refused everywhere (``save`` never writes it). Counts, frames, levels, the
frame rate and the elapsed time must be finite.
"""

from __future__ import annotations

from typing import Any

from .._common.json_fields import Field
from ..classification import Segment
from ..primitives import SegmentRow


def _key(level: float) -> str:
    # "5", "15" as before; but a level that %g would round (12.3456789 -> "12.3457") is
    # written exactly, or the reader would file its RMS under another level.
    short = f"{level:g}"
    return short if float(short) == level else repr(float(level))


def _row_dict(row: SegmentRow) -> dict[str, Any]:
    return {
        "arm": row.arm,
        "start_frame": row.start_frame,
        "end_frame": row.end_frame,
        "name": row.name,
        "kind": row.kind,
    }


def floats(field: Field) -> dict[str, float]:
    """An object of metrics (NaN allowed)."""
    return field.mapping(lambda f: f.as_float())


def segment(field: Field) -> Segment:
    """A `Segment` from its ``to_dict`` form (``first_frame``/``last_frame`` are derived)."""
    for derived in ("first_frame", "last_frame"):
        value = field.get(derived)
        if value is not None:
            value.as_int(minimum=None)
    return Segment(
        start=field["start"].as_int(),
        end=field["end"].as_int(),
        index=field["index"].as_int(),
        name=field["name"].as_str(),
        kind=field["kind"].as_str(),
        arm=field["arm"].as_str(),
        length=field["length"].as_int(),
        weight=field["weight"].as_float(),
        valid=field["valid"].as_bool(),
    )


def segment_row(field: Field) -> SegmentRow:
    """A ground-truth `SegmentRow`."""
    return SegmentRow(
        arm=field["arm"].as_str(),
        start_frame=field["start_frame"].as_int(),
        end_frame=field["end_frame"].as_int(),
        name=field["name"].as_str(),
        kind=field["kind"].as_str(),
    )
