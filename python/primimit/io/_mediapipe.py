"""MediaPipe Pose landmarks saved as CSV, JSON or NPZ (33 landmarks per frame).

MediaPipe gives each landmark ``x``, ``y`` normalized by the frame width and height (origin
top-left, y down), a relative depth ``z`` and a ``visibility`` in [0, 1]. This reader turns
``x, y`` into pixels with the frame size (``x * width, y * height``), keeps ``visibility`` as
confidence and drops ``z``, which MediaPipe itself calls much less reliable than x and y.

Layouts read (names compared case-insensitively; ``NOSE`` ... ``RIGHT_FOOT_INDEX`` are
MediaPipe's `LANDMARKS`, and an index 0-32 may stand for a name):

- **CSV, wide**: one row per frame, columns ``<landmark>_x``, ``<landmark>_y`` and optionally
  ``<landmark>_z``, ``<landmark>_visibility``; optional ``frame`` and ``timestamp_s`` or
  ``timestamp_ms`` columns. Empty cells mean no detection.
- **CSV, long**: one row per landmark, columns ``frame``, ``landmark``, ``x``, ``y`` and
  optionally ``z``, ``visibility``, ``timestamp_s`` or ``timestamp_ms``.
- **JSON**: a list of frames, or ``{"fps": ..., "width": ..., "height": ..., "frames": [...]}``.
  A frame is ``{"landmarks": [{"x": ..., "y": ..., "z": ..., "visibility": ...} x 33],
  "timestamp_ms": ...}`` (``landmarks`` null or empty when nothing was detected), or just
  the list of 33 landmarks.
- **NPZ** as written for ``data/video/``: ``landmarks`` (T, 33, 4) ``x y z visibility``, NaN
  rows where nothing was detected, with ``fps``, ``width``, ``height``.

CSV files may carry ``# fps: 30``, ``# width: 640``, ``# height: 480`` comment lines.
"""

from __future__ import annotations

import math
import os
from pathlib import Path
from typing import Any

import numpy as np

from .._common.arrays import FloatArray
from .._common.validate import check_positive
from ..errors import ParameterError
from ._common import (
    check_timestamps,
    check_values,
    estimate_fps,
    fail,
    finish,
    frame_clock,
    load_json,
    load_npz,
    read_csv,
)
from ._model import Tracking

__all__ = ["LANDMARKS", "read_mediapipe"]

LANDMARKS = (
    "NOSE", "LEFT_EYE_INNER", "LEFT_EYE", "LEFT_EYE_OUTER", "RIGHT_EYE_INNER", "RIGHT_EYE",
    "RIGHT_EYE_OUTER", "LEFT_EAR", "RIGHT_EAR", "MOUTH_LEFT", "MOUTH_RIGHT", "LEFT_SHOULDER",
    "RIGHT_SHOULDER", "LEFT_ELBOW", "RIGHT_ELBOW", "LEFT_WRIST", "RIGHT_WRIST", "LEFT_PINKY",
    "RIGHT_PINKY", "LEFT_INDEX", "RIGHT_INDEX", "LEFT_THUMB", "RIGHT_THUMB", "LEFT_HIP",
    "RIGHT_HIP", "LEFT_KNEE", "RIGHT_KNEE", "LEFT_ANKLE", "RIGHT_ANKLE", "LEFT_HEEL",
    "RIGHT_HEEL", "LEFT_FOOT_INDEX", "RIGHT_FOOT_INDEX",
)  # fmt: skip
"""MediaPipe Pose landmark order (``mediapipe.solutions.pose.PoseLandmark``)."""

_INDEX = {name.lower(): i for i, name in enumerate(LANDMARKS)} | {
    str(i): i for i in range(len(LANDMARKS))
}
_TIME_COLUMNS = {"timestamp_s": 1.0, "time_s": 1.0, "timestamp_ms": 1e-3, "time_ms": 1e-3}


def _landmark(name: str) -> int | None:
    return _INDEX.get(name.strip().lower())


def _wide(header: list[str], values: FloatArray, path: Path) -> tuple[FloatArray, FloatArray]:
    n = len(values)
    xyzv = np.full((n, len(LANDMARKS), 4), np.nan)
    xyzv[:, :, 3] = 1.0
    seen = set()
    for column, name in enumerate(header):
        base, _, field = name.rpartition("_")
        index = _landmark(base)
        slot = {"x": 0, "y": 1, "z": 2, "visibility": 3, "v": 3}.get(field.lower())
        if index is None or slot is None:
            continue
        xyzv[:, index, slot] = values[:, column]
        seen.add((index, slot))
    for index in {i for i, _ in seen}:
        if (index, 0) not in seen or (index, 1) not in seen:
            raise fail(f"landmark {LANDMARKS[index]} needs both _x and _y columns", path, "line 1")
    if not seen:
        raise fail("expected MediaPipe landmark columns such as LEFT_WRIST_x", path, "the header")
    return xyzv[:, :, :2], xyzv[:, :, 3]


def _long(
    header: list[str], values: FloatArray, numbers: list[int], path: Path
) -> tuple[FloatArray, FloatArray, FloatArray]:
    col = {h.lower(): i for i, h in enumerate(header)}
    frames = values[:, col["frame"]]
    marks = values[:, col["landmark"]]
    bad = (
        ~np.isfinite(frames)
        | (frames < 0)
        | (frames != np.round(frames))
        | (
            ~np.isfinite(marks)
            | (marks < 0)
            | (marks >= len(LANDMARKS))
            | (marks != np.round(marks))
        )
    )
    if bad.any():
        row = int(np.flatnonzero(bad)[0])
        raise fail(
            "expected integer 'frame' >= 0 and 'landmark' in 0-32", path, f"line {numbers[row]}"
        )
    timed = any(name in col for name in _TIME_COLUMNS)
    if timed:  # the timestamps carry the gaps between the frames present
        frame_ids, frame_of_row = np.unique(frames.astype(np.int64), return_inverse=True)
        n_frames = len(frame_ids)
    else:
        # Without timestamps the frame numbers are the clock: a number missing is a frame
        # without a detection, not a frame that never was (0 and 1e15 became neighbours).
        first = float(frames.min())
        span = float(frames.max()) - first + 1.0
        check_values(int(min(span, 2.0**62)) * len(LANDMARKS) * 3, path, "the frame column")
        frame_of_row = (frames - first).astype(np.int64)
        n_frames = int(span)
    check_values(n_frames * len(LANDMARKS) * 3, path)
    xy = np.full((n_frames, len(LANDMARKS), 2), np.nan)
    visibility = np.ones((n_frames, len(LANDMARKS)))
    lm = marks.astype(np.int64)
    xy[frame_of_row, lm, 0] = values[:, col["x"]]
    xy[frame_of_row, lm, 1] = values[:, col["y"]]
    if "visibility" in col:
        visibility[frame_of_row, lm] = values[:, col["visibility"]]
    times = np.full(n_frames, np.nan)
    for name, scale in _TIME_COLUMNS.items():
        if name in col:
            times[frame_of_row] = values[:, col[name]] * scale
    return xy, visibility, times


def _read_csv(path: Path) -> tuple[FloatArray, FloatArray, FloatArray, dict[str, Any], Any]:
    header, values, numbers, meta = read_csv(path)
    lower = [h.lower() for h in header]
    times = np.full(len(values), np.nan)
    if "landmark" in lower and "x" in lower and "y" in lower and "frame" in lower:
        xy, visibility, times = _long(header, values, numbers, path)
        line_of = None
    else:
        xy, visibility = _wide(header, values, path)
        for name, scale in _TIME_COLUMNS.items():
            if name in lower:
                times = values[:, lower.index(name)] * scale
        line_of = lambda frame: f"line {numbers[frame]}"  # noqa: E731
    return xy, visibility, times, dict(meta), line_of


def _json_landmarks(
    frame: object, path: Path, where: str
) -> tuple[FloatArray | None, float | None]:
    stamp = None
    marks = frame
    if isinstance(frame, dict):
        marks = frame.get("landmarks")
        for name, scale in _TIME_COLUMNS.items():
            value = frame.get(name)
            if value is not None:
                if isinstance(value, bool) or not isinstance(value, int | float):
                    raise fail(f"expected '{name}' to be a number", path, where)
                stamp = float(value) * scale
    if marks is None or marks == []:
        return None, stamp
    if not isinstance(marks, list) or len(marks) != len(LANDMARKS):
        raise fail(f"expected {len(LANDMARKS)} landmarks per frame", path, where)
    out = np.ones((len(LANDMARKS), 3))
    for i, mark in enumerate(marks):
        if isinstance(mark, dict):
            cells = [mark.get("x"), mark.get("y"), mark.get("visibility", 1.0)]
        elif isinstance(mark, list) and len(mark) >= 2:
            cells = [mark[0], mark[1], mark[3] if len(mark) > 3 else 1.0]
        else:
            raise fail(f"expected landmark {i} to be an object or a list", path, where)
        for cell in cells:
            # NaN is a landmark the tracker did not place; an infinity is a broken file.
            if (
                isinstance(cell, bool)
                or not isinstance(cell, int | float)
                or abs(cell) == math.inf
            ):
                raise fail(
                    f"expected finite numbers in landmark {i}, got {cell!r}"[:80], path, where
                )
        out[i] = cells
    return out, stamp


def _read_json(path: Path) -> tuple[FloatArray, FloatArray, FloatArray, dict[str, Any], Any]:
    data = load_json(path)
    meta: dict[str, Any] = {}
    frames = data
    if isinstance(data, dict):
        meta = {k: v for k, v in data.items() if k != "frames"}
        frames = data.get("frames")
    if not isinstance(frames, list):
        raise fail("expected MediaPipe JSON: a list of frames or an object with 'frames'", path)
    check_values(len(frames) * len(LANDMARKS) * 3, path)
    xy = np.full((len(frames), len(LANDMARKS), 2), np.nan)
    visibility = np.zeros((len(frames), len(LANDMARKS)))
    times = np.full(len(frames), np.nan)
    for i, frame in enumerate(frames):
        marks, stamp = _json_landmarks(frame, path, f"frame {i}")
        if stamp is not None:
            times[i] = stamp
        if marks is not None:
            xy[i], visibility[i] = marks[:, :2], marks[:, 2]
    return xy, visibility, times, meta, None


def _read_npz(path: Path) -> tuple[FloatArray, FloatArray, FloatArray, dict[str, Any], Any]:
    arrays = load_npz(path)
    marks = arrays.get("landmarks")
    if marks is None or marks.ndim != 3 or marks.shape[1:] != (len(LANDMARKS), 4):
        raise fail("expected a 'landmarks' array of shape (n_frames, 33, 4)", path)
    if marks.dtype.kind != "f":
        raise fail(f"expected float landmarks, got dtype {marks.dtype}", path)
    marks = marks.astype(np.float64)
    meta: dict[str, Any] = {}
    for key in ("fps", "width", "height"):
        if key in arrays and arrays[key].size == 1 and arrays[key].dtype.kind in "iuf":
            meta[key] = float(arrays[key].reshape(-1)[0])
    visibility = np.asarray(np.nan_to_num(marks[:, :, 3]), dtype=np.float64)
    return marks[:, :, :2], visibility, np.full(len(marks), np.nan), meta, None


def _meta(meta: dict[str, Any], key: str, path: Path) -> float | None:
    value = meta.get(key)
    if value is None:
        return None
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise fail(f"expected '{key}' to be a number, got {value!r}"[:80], path) from None
    if isinstance(value, bool) or not (np.isfinite(number) and number > 0):
        raise fail(f"expected '{key}' to be a positive number, got {value!r}"[:80], path)
    return number


def read_mediapipe(
    path: str | os.PathLike[str],
    *,
    frame_size: tuple[int, int] | None = None,
    fps: float | None = None,
    normalized: bool = True,
    require_hands: bool = True,
) -> Tracking:
    r"""Read MediaPipe Pose landmarks (CSV, JSON or NPZ) into pixels.

    Parameters
    ----------
    path : str or path-like
        The landmark file.
    frame_size : tuple of (int, int), optional
        ``(width, height)`` of the video in pixels; needed to turn normalized coordinates
        into pixels unless the file stores it.
    fps : float, optional
        Frame rate, if the file has neither timestamps nor an fps entry (default 30).
    normalized : bool
        True (default) if ``x, y`` are MediaPipe's normalized coordinates; False if the file
        already holds pixels.
    require_hands : bool
        Refuse a recording whose wrists are never detected (default True).

    Returns
    -------
    Tracking
        33 landmarks in pixels (y down), visibility as ``confidence``; frames without a
        detection are NaN.

    Raises
    ------
    TrackingFormatError
        A malformed file; the message names the file and the line or frame.
    ParameterError
        Normalized coordinates and no frame size in the file or the arguments.

    Examples
    --------
    >>> import tempfile, pathlib
    >>> header = ",".join(f"{n}_{c}" for n in LANDMARKS for c in "xy")
    >>> row = ",".join(["0.5"] * 66)
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "pose.csv"
    >>> _ = path.write_text(header + "\n" + row + "\n" + row + "\n")
    >>> rec = read_mediapipe(path, frame_size=(640, 480), fps=30)
    >>> rec.joint("LEFT_WRIST")[0].tolist()
    [320.0, 240.0]
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix == ".npz":
        xy, visibility, times, meta, line_of = _read_npz(path)
    elif suffix == ".json":
        xy, visibility, times, meta, line_of = _read_json(path)
    else:
        xy, visibility, times, meta, line_of = _read_csv(path)
    if len(xy) == 0:
        raise fail("expected at least one frame, got none", path)
    width, height = _meta(meta, "width", path), _meta(meta, "height", path)
    size = frame_size or ((int(width), int(height)) if width and height else None)
    if normalized:
        if size is None:
            raise ParameterError(
                "frame_size: expected (width, height) in pixels to scale normalized MediaPipe "
                f"coordinates, got None (the file does not store it): {os.fspath(path)}"
            )
        xy = xy * np.array(
            [check_positive(size[0], "frame_size"), check_positive(size[1], "frame_size")]
        )
    has_times = np.isfinite(times)
    rate = check_positive(fps, "fps") if fps is not None else _meta(meta, "fps", path)
    if has_times.any():
        if not has_times.all():
            frame = int(np.flatnonzero(~has_times)[0])
            raise fail("expected a timestamp in every frame or in none", path, f"frame {frame}")
        check_timestamps(times, path, line_of)
        rate = rate or estimate_fps(times)
    else:
        rate = rate or 30.0
        times = frame_clock(len(xy), rate, path)
    visibility = np.clip(np.nan_to_num(visibility, nan=0.0), 0.0, 1.0)
    xy[~np.isfinite(xy).all(axis=2)] = np.nan
    tracking = Tracking(
        positions=xy,
        timestamps_s=times,
        fps=float(rate),
        joint_names=LANDMARKS,
        units="px",
        source=os.fspath(path),
        format="mediapipe",
        confidence=visibility,
        frame_size=size,
    )
    return finish(tracking, path, require_hands=require_hands, joints_where="the header")
