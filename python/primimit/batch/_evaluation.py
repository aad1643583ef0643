"""One file's classification against its own labels: truth segments or time tags.

A synthetic motion file carries ground-truth segments: `primimit.evaluate.segment_validity`
per arm (the ``evaluations`` table). A recording with time tags (MSRC-12 action points)
gives one row per tag and arm (the ``events`` table) from
`primimit.event_evaluation.evaluate_events`: the kind of the valid segment covering the
tag and the distance to the nearest segment boundary.
"""

from __future__ import annotations

from typing import Any

from ..classification import Classification
from ..pipeline import Streams

__all__ = ["evaluation_rows", "event_rows"]


def evaluation_rows(streams: Streams, found: dict[str, Classification]) -> list[dict[str, Any]]:
    """Per arm, the valid segments against the file's truth segments (none without truth)."""
    from ..evaluation.metrics import segment_validity

    if not streams.truth:
        return []
    rows = []
    for arm, c in found.items():
        v = segment_validity(c.valid, [t for t in streams.truth if t.arm == arm])
        rows.append(
            {
                "arm": arm,
                "true_positives": v.true_positives,
                "false_positives": v.false_positives,
                "false_negatives": v.false_negatives,
                "precision": v.precision,
                "recall": v.recall,
                "f1": v.f1,
            }
        )
    return rows


def event_rows(streams: Streams, found: dict[str, Classification]) -> list[dict[str, Any]]:
    """Per time tag and arm, the covering kind and the distance to a boundary (seconds)."""
    from ..evaluation.events import evaluate_events

    tags = streams.annotations
    if not tags:
        return []
    result = evaluate_events(
        found, [a.frame for a in tags], fps=streams.fps, labels=[a.label for a in tags]
    )
    return [
        {
            "instance": number,
            "arm": arm,
            "frame": instance.frame,
            "time_s": float(tag.time_s),
            "label": instance.label,
            "kind": instance.kinds[arm],
            "boundary_s": instance.boundary_frames[arm] / streams.fps,
        }
        for number, (instance, tag) in enumerate(zip(result.instances, tags, strict=True))
        for arm in found
    ]
