"""The motion file format: one JSON file, or NPZ arrays plus the same metadata as JSON.

JSON (``.json``), human-editable::

    {
      "format": "primimit.motion",
      "version": 1,
      "name": "training",
      "fps": 30.0,
      "units": "px",
      "y_axis": "down",
      "image_size": [320, 240],
      "joint_names": ["head", "neck", "left_shoulder", ...],
      "figure": [[[x, y], [x, y], ...], ...],       # frames x joints x 2; null = dropped
      "truth": [{"arm": "left", "start_frame": 0, "end_frame": 19,
                 "name": "hold", "kind": "rest"}, ...],
      "meta": {...}                                  # provenance, free-form JSON
    }

NPZ (``.npz``): an array ``figure`` (float64, frames x joints x 2, NaN = dropped) and an
array ``meta`` holding one string: the JSON document above without ``figure``.

Both are read as untrusted input: only a regular file is opened, its size is checked
before reading and NPZ members' declared sizes before decompressing (`primimit._common.limits`),
``allow_pickle=False``, every field's type and range is checked, and anything wrong raises
:class:`~primimit.errors.TrackingFormatError` naming the field and, last, the file. Files
are written as `primimit._common.fileio.write_atomic` promises.
"""

from __future__ import annotations

import io
import json
import math
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np

from .._common import limits as _limits
from .._common.arrays import FloatArray
from .._common.fileio import load_npz, parse_json, read_bytes, write_atomic
from ..errors import PrimimitError, TrackingFormatError
from ._truth import TruthSegment


# What the file format reads of a motion. The class is `primimit.synth.Motion`, which saves
# and loads itself through this module (its constructor is passed in to `load_motion`), so
# it is named here only by this shape.
class _Motion(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def fps(self) -> float: ...
    @property
    def image_size(self) -> tuple[int, int]: ...
    @property
    def joint_names(self) -> tuple[str, ...]: ...
    @property
    def figure(self) -> FloatArray: ...
    @property
    def truth(self) -> tuple[TruthSegment, ...]: ...
    @property
    def meta(self) -> Mapping[str, Any]: ...


_M = TypeVar("_M")

__all__ = ["FORMAT", "VERSION", "load_motion", "save_motion"]

FORMAT = "primimit.motion"
"""The ``format`` field of every motion file."""

VERSION = 1
"""The current format version."""

_SUFFIXES = (".json", ".npz")


def _header(motion: _Motion) -> dict[str, Any]:
    return {
        "format": FORMAT,
        "version": VERSION,
        "name": motion.name,
        "fps": motion.fps,
        "units": "px",
        "y_axis": "down",
        "image_size": list(motion.image_size),
        "joint_names": list(motion.joint_names),
    }


def _truth_json(motion: _Motion) -> list[dict[str, Any]]:
    return [
        {
            "arm": s.arm,
            "start_frame": s.start_frame,
            "end_frame": s.end_frame,
            "name": s.name,
            "kind": s.kind,
        }
        for s in motion.truth
    ]


def save_motion(motion: _Motion, path: str | os.PathLike[str]) -> Path:
    """Write ``motion`` to ``path`` (``.json`` or ``.npz``, chosen by the suffix).

    Raises
    ------
    ParameterError
        Unknown suffix or metadata that is not JSON-serialisable.
    """
    from ..errors import ParameterError

    target = Path(path)
    suffix = target.suffix.lower()
    if suffix not in _SUFFIXES:
        raise ParameterError(f"path: expected a .json or .npz file, got {os.fspath(path)!r}")
    doc = _header(motion)
    try:
        meta_text = json.dumps(motion.meta, allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        raise ParameterError(f"meta: expected JSON-serialisable values, got {exc}") from None
    if suffix == ".json":
        figure = motion.figure
        values = figure.astype(object)
        values[np.isnan(figure)] = None  # JSON has no NaN: a dropped coordinate is null
        doc["figure"] = values.tolist()
        doc["truth"] = _truth_json(motion)
        doc["meta"] = json.loads(meta_text)
        data = json.dumps(doc, allow_nan=False).encode("utf-8")
    else:
        doc["truth"] = _truth_json(motion)
        doc["meta"] = json.loads(meta_text)
        buffer = io.BytesIO()
        np.savez_compressed(
            buffer, figure=np.asarray(motion.figure), meta=np.array(json.dumps(doc))
        )
        data = buffer.getvalue()
    return write_atomic(target, data)


def load_motion(path: str | os.PathLike[str], kind: Callable[..., _M]) -> _M:
    """Read a motion file written by :func:`save_motion`, validating everything.

    ``kind`` is the class to build (:class:`~primimit.synth.Motion`).

    Raises
    ------
    TrackingFormatError
        Missing, not a regular file, too large (`primimit._common.limits`), unknown suffix, or
        malformed content (the message names the field, then the file).
    """
    source = Path(path)
    where = os.fspath(path)
    suffix = source.suffix.lower()
    if suffix not in _SUFFIXES:
        raise TrackingFormatError(f"path: expected a .json or .npz motion file, got {where}")
    if suffix == ".json":
        # Read before the try below: its errors already end with the path.
        data = read_bytes(source, max_bytes=_limits.TEXT_BYTES)
    else:
        arrays = load_npz(source, max_bytes=_limits.FILE_BYTES, max_values=_limits.VALUES)
    try:
        if suffix == ".json":
            doc, figure = _read_json(data)
        else:
            doc, figure = _read_npz(arrays)
        return _build(doc, figure, kind)
    except PrimimitError as exc:  # ours, and Motion's own checks (shapes, names, truth)
        raise TrackingFormatError(f"{exc}: {where}") from None


def _read_json(data: bytes) -> tuple[dict[str, Any], FloatArray]:
    try:
        doc = parse_json(data.decode("utf-8"), parse_constant=_no_constant)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError) as exc:
        raise TrackingFormatError(f"expected a JSON motion file, got {exc}") from None
    if not isinstance(doc, dict):
        raise TrackingFormatError(f"expected a JSON object, got {type(doc).__name__}")
    raw = doc.get("figure")
    if not isinstance(raw, list) or not raw:
        raise TrackingFormatError("figure: expected a non-empty list of frames")
    n_frames = len(raw)
    first = raw[0]
    n_joints = len(first) if isinstance(first, list) else -1
    if n_joints < 1:
        raise TrackingFormatError("figure: expected frames of 1 or more [x, y] joints")
    if n_frames * n_joints * 2 > _limits.VALUES:
        raise TrackingFormatError(
            _limits.too_large("figure", n_frames * n_joints * 2, _limits.VALUES)
        )
    figure = np.empty((n_frames, n_joints, 2))
    for k, frame in enumerate(raw):
        if not isinstance(frame, list) or len(frame) != n_joints:
            raise TrackingFormatError(f"figure: frame {k}: expected {n_joints} joints")
        for j, point in enumerate(frame):
            figure[k, j] = _coordinate(point, k, j)
    return doc, figure


def _no_constant(name: str) -> float:
    raise TrackingFormatError(f"expected finite numbers or null, got {name}")


def _coordinate(point: object, frame: int, joint: int) -> tuple[float, float]:
    if isinstance(point, list) and len(point) == 2:
        x, y = point
        if x is None and y is None:
            return (math.nan, math.nan)
        if _is_number(x) and _is_number(y):
            return (float(x), float(y))
    raise TrackingFormatError(
        f"figure: frame {frame} joint {joint}: expected [x, y] numbers or [null, null], "
        f"got {point!r}"[:200]
    )


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _read_npz(arrays: dict[str, np.ndarray]) -> tuple[dict[str, Any], FloatArray]:
    if set(arrays) != {"figure", "meta"}:
        raise TrackingFormatError(
            f"expected exactly the arrays figure and meta, got {sorted(arrays)}"
        )
    meta = arrays["meta"]
    figure = arrays["figure"]
    if meta.shape != () or meta.dtype.kind != "U":
        raise TrackingFormatError(f"meta: expected one string, got {meta.dtype} {meta.shape}")
    if figure.dtype != np.float64 or figure.ndim != 3:
        raise TrackingFormatError(
            f"figure: expected float64 of shape (n_frames, n_joints, 2), "
            f"got {figure.dtype} {figure.shape}"
        )
    try:
        doc = parse_json(str(meta), parse_constant=_no_constant)
    except (json.JSONDecodeError, RecursionError) as exc:
        raise TrackingFormatError(f"meta: expected JSON, got {exc}") from None
    if not isinstance(doc, dict):
        raise TrackingFormatError(f"meta: expected a JSON object, got {type(doc).__name__}")
    return doc, np.asarray(figure, dtype=np.float64)


def _build(doc: dict[str, Any], figure: FloatArray, kind: Callable[..., _M]) -> _M:
    if doc.get("format") != FORMAT:
        raise TrackingFormatError(f"format: expected {FORMAT!r}, got {doc.get('format')!r}")
    if type(doc.get("version")) is not int or doc.get("version") != VERSION:  # true == 1
        raise TrackingFormatError(f"version: expected {VERSION}, got {doc.get('version')!r}")
    for key, value in (("units", "px"), ("y_axis", "down")):
        if doc.get(key, value) != value:
            raise TrackingFormatError(f"{key}: expected {value!r}, got {doc.get(key)!r}")
    fps = doc.get("fps")
    if not isinstance(fps, int | float) or isinstance(fps, bool):
        raise TrackingFormatError(f"fps: expected a number, got {fps!r}")
    names = doc.get("joint_names")
    if not isinstance(names, list) or not all(isinstance(n, str) for n in names):
        raise TrackingFormatError("joint_names: expected a list of strings")
    size = doc.get("image_size", [320, 240])
    if not (isinstance(size, list) and len(size) == 2 and all(_is_int(v) for v in size)):
        raise TrackingFormatError(f"image_size: expected [width, height], got {size!r}")
    name = doc.get("name", "motion")
    if not isinstance(name, str):
        raise TrackingFormatError(f"name: expected a string, got {name!r}")
    meta = doc.get("meta", {})
    if not isinstance(meta, dict):
        raise TrackingFormatError(f"meta: expected an object, got {type(meta).__name__}")
    truth = _truth(doc.get("truth", []))
    return kind(
        figure=figure,
        joint_names=tuple(names),
        fps=float(fps),
        truth=truth,
        name=name,
        image_size=(int(size[0]), int(size[1])),
        meta=meta,
    )


def _is_int(value: object) -> bool:
    return isinstance(value, int) and not isinstance(value, bool) and value > 0


def _truth(raw: object) -> tuple[TruthSegment, ...]:
    if not isinstance(raw, list):
        raise TrackingFormatError("truth: expected a list of segments")
    out = []
    keys = ("arm", "start_frame", "end_frame", "name", "kind")
    for k, item in enumerate(raw):
        if not isinstance(item, dict) or set(item) != set(keys):
            raise TrackingFormatError(f"truth: segment {k}: expected exactly the keys {keys}")
        ok = (
            isinstance(item["arm"], str)
            and isinstance(item["name"], str)
            and isinstance(item["kind"], str)
            and isinstance(item["start_frame"], int)
            and isinstance(item["end_frame"], int)
            and not isinstance(item["start_frame"], bool)
            and not isinstance(item["end_frame"], bool)
        )
        if not ok:
            raise TrackingFormatError(f"truth: segment {k}: wrong field types, got {item!r}"[:200])
        try:
            out.append(TruthSegment(**item))
        except PrimimitError as exc:
            raise TrackingFormatError(f"truth: segment {k}: {exc}") from None
    return tuple(out)
