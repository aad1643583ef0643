"""The fields of a `Tracking` that a plain table carries besides its columns.

`write_table` and `read_table` (:mod:`primimit.io._table`) store ``frame_size`` and
``annotations`` here, so that a table round-trips every field of a recording:

- **CSV**: metadata lines before the header. ``# frame_size: <width> <height>`` (two
  positive integers, pixels), and one ``# annotation: <JSON object>`` line per annotation,
  in order, e.g. ``# annotation: {"frame": 15, "time_s": 0.5, "kind": "action_point",
  "label": "G5  Wind it up"}``. JSON keeps any label exactly: commas, colons, quotes,
  leading or trailing spaces, line breaks and non-ASCII text (written as UTF-8; the three
  characters besides LF and CR that end a line for Python, U+0085, U+2028 and
  U+2029, are escaped).
- **NPZ**: ``frame_size`` (2,) int64; ``annotation_frames`` (n,) int64,
  ``annotation_times_s`` (n,) float64, ``annotation_labels`` (n,) str and
  ``annotation_kinds`` (n,) str, all four or none.

Reading checks every entry and raises `TrackingFormatError` naming the file and the line
(CSV) or the array (NPZ). Writing refuses, with `ParameterError`, what the reader could
not give back: a NUL character in a text (NumPy strings drop trailing NULs), an annotation
frame outside the recording, a non-finite annotation time, a frame size that is not two
positive integers, a confidence outside [0, 1] (the reader clips it), and, in CSV, a joint
name the header cannot hold.
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from .._common.fileio import parse_json
from ..errors import ParameterError
from ._common import fail
from ._model import Annotation, Tracking

__all__ = [
    "check_writable",
    "csv_field_lines",
    "npz_field_arrays",
    "read_csv_fields",
    "read_npz_fields",
]

_ANNOTATION_KEYS = ("frame", "time_s", "kind", "label")
_NPZ_ANNOTATIONS = (
    "annotation_frames",
    "annotation_times_s",
    "annotation_labels",
    "annotation_kinds",
)
# The characters str.splitlines() breaks on that json.dumps(ensure_ascii=False) leaves raw.
_LINE_BREAKS = {"\x85": "\\u0085", "\u2028": "\\u2028", "\u2029": "\\u2029"}


# -- writing --------------------------------------------------------------------------------


def check_writable(tracking: Tracking, *, csv: bool) -> None:
    """Refuse, with `ParameterError`, a field the table could not give back unchanged."""
    for name in tracking.joint_names:
        _check_text(name, "joint_names")
        if csv and (
            not name
            or name != name.strip()
            or any(c in name for c in ',"')
            or name.splitlines() != [name]
        ):
            raise ParameterError(
                "joint_names: expected names without commas, quotes, line breaks or "
                f"surrounding spaces for a CSV table, got {name[:40]!r} (write an .npz)"
            )
    if tracking.frame_size is not None:
        size = tracking.frame_size
        if (
            len(size) != 2
            or any(isinstance(v, bool) or not isinstance(v, int | np.integer) for v in size)
            or min(size) <= 0
        ):
            raise ParameterError(
                f"frame_size: expected (width, height), two integers > 0, got {size!r}"
            )
    if tracking.confidence is not None:
        bad = ~((tracking.confidence >= 0.0) & (tracking.confidence <= 1.0))
        if bad.any():
            frame, joint = (int(v) for v in np.argwhere(bad)[0])
            raise ParameterError(
                "confidence: expected values in [0, 1], got "
                f"{float(tracking.confidence[frame, joint])!r} at frame {frame}, "
                f"joint {tracking.joint_names[joint]!r}"
            )
    for k, note in enumerate(tracking.annotations):
        where = f"annotations[{k}]"
        if isinstance(note.frame, bool) or not isinstance(note.frame, int | np.integer):
            raise ParameterError(f"{where}.frame: expected an integer, got {note.frame!r}")
        if not 0 <= note.frame < tracking.n_frames:
            raise ParameterError(
                f"{where}.frame: expected a frame in [0, {tracking.n_frames}), got {note.frame}"
            )
        if isinstance(note.time_s, bool) or not (
            isinstance(note.time_s, int | float | np.number) and math.isfinite(note.time_s)
        ):
            raise ParameterError(f"{where}.time_s: expected a finite number, got {note.time_s!r}")
        _check_text(note.label, f"{where}.label")
        _check_text(note.kind, f"{where}.kind")


def _check_text(value: object, what: str) -> None:
    if not isinstance(value, str):
        raise ParameterError(f"{what}: expected a string, got {value!r}")
    if "\x00" in value:
        raise ParameterError(f"{what}: expected text without NUL characters, got {value[:40]!r}")
    try:
        value.encode("utf-8")
    except UnicodeEncodeError:
        raise ParameterError(
            f"{what}: expected text that UTF-8 can encode, got {value[:40]!r}"
        ) from None


def csv_field_lines(tracking: Tracking) -> list[str]:
    """The ``frame_size`` and ``annotation`` metadata lines of a CSV table."""
    lines = []
    if tracking.frame_size is not None:
        lines.append(f"# frame_size: {int(tracking.frame_size[0])} {int(tracking.frame_size[1])}")
    for note in tracking.annotations:
        text = json.dumps(
            {
                "frame": int(note.frame),
                "time_s": float(note.time_s),
                "kind": note.kind,
                "label": note.label,
            },
            ensure_ascii=False,
        )
        for char, escaped in _LINE_BREAKS.items():
            text = text.replace(char, escaped)
        lines.append(f"# annotation: {text}")
    return lines


def npz_field_arrays(tracking: Tracking) -> dict[str, np.ndarray]:
    """The ``frame_size`` and ``annotation_*`` arrays of an NPZ table."""
    arrays: dict[str, np.ndarray] = {}
    if tracking.frame_size is not None:
        arrays["frame_size"] = np.asarray(tracking.frame_size, dtype=np.int64)
    notes = tracking.annotations
    if notes:
        arrays["annotation_frames"] = np.asarray([n.frame for n in notes], dtype=np.int64)
        arrays["annotation_times_s"] = np.asarray([n.time_s for n in notes], dtype=np.float64)
        arrays["annotation_labels"] = np.asarray([n.label for n in notes], dtype=str)
        arrays["annotation_kinds"] = np.asarray([n.kind for n in notes], dtype=str)
    return arrays


# -- reading --------------------------------------------------------------------------------


def read_csv_fields(
    entries: Sequence[tuple[int, str, str]], n_frames: int, path: Path
) -> tuple[tuple[int, int] | None, tuple[Annotation, ...]]:
    """Parse the ``frame_size`` and ``annotation`` metadata lines of a CSV table."""
    frame_size = None
    notes = []
    for line, key, value in entries:
        where = f"line {line}"
        if key == "frame_size":
            cells = value.split()
            if len(cells) != 2 or not all(c.isdigit() and int(c) > 0 for c in cells):
                raise fail(
                    "frame_size: expected '<width> <height>', two integers > 0, got "
                    f"{value[:40]!r}",
                    path,
                    where,
                )
            frame_size = (int(cells[0]), int(cells[1]))
        elif key == "annotation":
            try:
                doc = parse_json(value)
            except (json.JSONDecodeError, RecursionError):
                raise fail(
                    f"annotation: expected a JSON object, got {value[:40]!r}", path, where
                ) from None
            notes.append(_annotation(doc, n_frames, path, where))
    return frame_size, tuple(notes)


def _annotation(doc: Any, n_frames: int, path: Path, where: str) -> Annotation:
    if not isinstance(doc, Mapping) or sorted(doc) != sorted(_ANNOTATION_KEYS):
        keys = sorted(doc) if isinstance(doc, Mapping) else type(doc).__name__
        raise fail(
            f"annotation: expected an object with keys {list(_ANNOTATION_KEYS)}, got {keys}",
            path,
            where,
        )
    frame, time_s = doc["frame"], doc["time_s"]
    if type(frame) is not int or not 0 <= frame < n_frames:
        raise fail(
            f"annotation: frame: expected an integer in [0, {n_frames}), got {frame!r}",
            path,
            where,
        )
    if type(time_s) not in (int, float) or not math.isfinite(time_s):
        raise fail(f"annotation: time_s: expected a finite number, got {time_s!r}", path, where)
    for key in ("kind", "label"):
        if not isinstance(doc[key], str):
            raise fail(f"annotation: {key}: expected a string, got {doc[key]!r}", path, where)
    return Annotation(frame, float(time_s), doc["label"], doc["kind"])


def read_npz_fields(
    arrays: Mapping[str, np.ndarray], n_frames: int, path: Path
) -> tuple[tuple[int, int] | None, tuple[Annotation, ...]]:
    """Parse the ``frame_size`` and ``annotation_*`` arrays of an NPZ table."""
    size = arrays.get("frame_size")
    frame_size = None
    if size is not None:
        if size.shape != (2,) or size.dtype.kind not in "iu" or (size <= 0).any():
            raise fail("expected 'frame_size' as two positive integers", path)
        frame_size = (int(size[0]), int(size[1]))
    present = [key for key in _NPZ_ANNOTATIONS if key in arrays]
    if not present:
        return frame_size, ()
    if len(present) != len(_NPZ_ANNOTATIONS):
        missing = [key for key in _NPZ_ANNOTATIONS if key not in arrays]
        raise fail(f"expected the annotation arrays {missing} beside {present}", path)
    frames, times, labels, kinds = (arrays[key] for key in _NPZ_ANNOTATIONS)
    n_notes = frames.shape[0] if frames.ndim == 1 else -1
    for key, array, dtype_kinds in zip(
        _NPZ_ANNOTATIONS, (frames, times, labels, kinds), ("iu", "iuf", "U", "U"), strict=True
    ):
        if array.ndim != 1 or array.shape[0] != n_notes or array.dtype.kind not in dtype_kinds:
            expected = {"iu": "integers", "iuf": "numbers", "U": "strings"}[dtype_kinds]
            raise fail(
                f"expected {key!r} to be {max(n_notes, 0)} {expected}, got dtype "
                f"{array.dtype} and shape {array.shape}",
                path,
            )
    if n_notes and not ((frames >= 0) & (frames < n_frames)).all():
        bad = int(frames[~((frames >= 0) & (frames < n_frames))][0])
        raise fail(f"expected 'annotation_frames' in [0, {n_frames}), got {bad}", path)
    if not np.isfinite(times.astype(np.float64)).all():
        raise fail("expected finite 'annotation_times_s', got NaN or infinity", path)
    return frame_size, tuple(
        Annotation(int(f), float(t), str(label), str(kind))
        for f, t, label, kind in zip(frames, times, labels, kinds, strict=True)
    )
