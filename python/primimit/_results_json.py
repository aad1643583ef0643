"""Helpers that turn the experiment's result types into JSON data and back.

Shared by :mod:`primimit._motion_results`, :mod:`primimit._sweep_results` and
:mod:`primimit._results` (each type's ``to_dict``/``from_dict``); kept apart so that those
modules import these helpers, not each other. The readers raise ``ValueError``,
``TypeError`` or ``KeyError`` on malformed data, which ``ExperimentResults.from_dict`` turns
into ``TrackingFormatError``.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from ._typing import FloatArray
from .classification import Segment
from .primitives import SegmentRow


def _key(level: float) -> str:
    return f"{level:g}"


def _floats(doc: Mapping[str, Any]) -> dict[str, float]:
    return {str(k): _number(v) for k, v in doc.items()}


def _number(value: Any) -> float:
    return float("nan") if value is None else float(value)


def _finite(doc: Any) -> Any:
    if isinstance(doc, float):
        return doc if np.isfinite(doc) else None
    if isinstance(doc, dict):
        return {k: _finite(v) for k, v in doc.items()}
    if isinstance(doc, list | tuple):
        return [_finite(v) for v in doc]
    return doc


def _row_dict(row: SegmentRow) -> dict[str, Any]:
    return {
        "arm": row.arm,
        "start_frame": row.start_frame,
        "end_frame": row.end_frame,
        "name": row.name,
        "kind": row.kind,
    }


def _segment(doc: Mapping[str, Any]) -> Segment:
    return Segment(
        start=int(doc["start"]),
        end=int(doc["end"]),
        index=int(doc["index"]),
        name=str(doc["name"]),
        kind=str(doc["kind"]),
        arm=str(doc["arm"]),
        length=int(doc["length"]),
        weight=float(doc["weight"]),
        valid=bool(doc["valid"]),
    )


def _array(value: Any, ndim: int) -> FloatArray:
    array = np.asarray(value, dtype=np.float64)
    if array.ndim != ndim and array.size:
        raise ValueError(f"expected a {ndim}-d array, got shape {array.shape}")
    return array
