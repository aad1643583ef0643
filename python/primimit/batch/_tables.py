"""The result tables' columns, as pyarrow schemas (docs/batch.md describes each column).

Every table starts with ``file_id`` (the input path's digest) and ``result_key`` (its
content's and the settings' digests), so a reader joins any table to ``files`` on both.
Fixed schemas, not inferred ones: a column that is null in one file (a paper-mode
segment's ``confidence``) has the same type as in another, and the files read as one
dataset.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import pyarrow as pa

__all__ = ["SCHEMAS", "TABLES", "table"]

_KEYS = [("file_id", pa.string()), ("result_key", pa.string())]
_F64, _I64, _STR, _BOOL = pa.float64(), pa.int64(), pa.string(), pa.bool_()

_FILES = [
    ("path", _STR),
    ("status", _STR),
    ("error_type", _STR),
    ("error", _STR),
    ("content_sha256", _STR),
    ("settings_sha256", _STR),
    ("classifier", _STR),
    ("format", _STR),
    ("source", _STR),
    ("units", _STR),
    ("fps", _F64),
    ("n_rows", _I64),
    ("n_frames", _I64),
    ("n_segments", _I64),
    ("n_labels", _I64),
    ("labels", pa.list_(_STR)),
    ("left_gaps", _I64),
    ("right_gaps", _I64),
    ("left_endpoint", _STR),
    ("right_endpoint", _STR),
    ("left_rms", _F64),
    ("right_rms", _F64),
    ("cleaning_irregular_steps", _I64),
    ("cleaning_untracked_frames", _I64),
    ("cleaning_missing_samples", _I64),
    ("cleaning_glitches", _I64),
    ("cleaning_short_gaps", _I64),
    ("cleaning_interpolated_samples", _I64),
    ("cleaning_trimmed_leading_frames", _I64),
    ("cleaning_trimmed_trailing_frames", _I64),
    ("cleaning_long_gaps", _I64),
    ("cleaning_resampled", _BOOL),
    ("read_s", _F64),
    ("classify_s", _F64),
    ("reconstruct_s", _F64),
    ("imitate_s", _F64),
    ("evaluate_s", _F64),
    ("total_s", _F64),
    ("cpu_s", _F64),
    ("worker_pid", _I64),
]
_SEGMENTS = [
    ("arm", _STR),
    ("kind", _STR),
    ("name", _STR),
    ("primitive_arm", _STR),
    ("index", _I64),
    ("start", _I64),
    ("end", _I64),
    ("length", _I64),
    ("first_frame", _I64),
    ("last_frame", _I64),
    ("first_row", _I64),
    ("last_row", _I64),
    ("first_s", _F64),
    ("last_s", _F64),
    ("duration_s", _F64),
    ("weight", _F64),
    ("valid", _BOOL),
    ("confidence", _F64),
    ("turns", _F64),
    ("rms", _F64),
    ("units", _STR),
]
_IMITATIONS = [
    ("arm", _STR),
    ("engine", _STR),
    ("tracking_rms_m", _F64),
    ("unreachable_frames", _I64),
    ("max_saturation_m", _F64),
    ("gap_frames", _I64),
]
_EVALUATIONS = [
    ("arm", _STR),
    ("true_positives", _I64),
    ("false_positives", _I64),
    ("false_negatives", _I64),
    ("precision", _F64),
    ("recall", _F64),
    ("f1", _F64),
]
_EVENTS = [
    ("instance", _I64),
    ("arm", _STR),
    ("frame", _I64),
    ("time_s", _F64),
    ("label", _STR),
    ("kind", _STR),
    ("boundary_s", _F64),
]

SCHEMAS: dict[str, pa.Schema] = {
    name: pa.schema(_KEYS + columns)
    for name, columns in (
        ("files", _FILES),
        ("segments", _SEGMENTS),
        ("imitations", _IMITATIONS),
        ("evaluations", _EVALUATIONS),
        ("events", _EVENTS),
    )
}
"""Each table's schema, by table name (the results folder's subfolders)."""

TABLES = tuple(SCHEMAS)
"""The table names; ``files`` first."""


def table(name: str, rows: Sequence[dict[str, Any]], *, file_id: str, result_key: str) -> pa.Table:
    """One file's rows of table ``name`` (missing columns null; unknown keys dropped)."""
    schema = SCHEMAS[name]
    columns = {
        f.name: [row.get(f.name) for row in rows] for f in schema if f.name not in _KEY_NAMES
    }
    columns["file_id"] = [file_id] * len(rows)
    columns["result_key"] = [result_key] * len(rows)
    return pa.table({f.name: columns[f.name] for f in schema}, schema=schema)


_KEY_NAMES = {name for name, _ in _KEYS}
