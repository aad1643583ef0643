"""``primimit live``'s input: one JSON line to a frame's joints, and the lines' clock."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from ..errors import TrackingFormatError

__all__ = ["FrameClock", "joints_object", "parse_frame"]


def parse_frame(
    line: str, number: int, joints: tuple[str, ...], n_dims: int | None
) -> tuple[np.ndarray, float | None]:
    """The ``(len(joints), n_dims)`` positions of one JSON line (NaN rows for missing joints).

    ``n_dims`` None takes it from the line's first joint that has a position (2 or 3); a
    line with none of them then has ``n_dims`` 2. The time is the line's ``time_s`` in
    seconds, or None where the line has none.

    Raises
    ------
    TrackingFormatError
        For a line that is not such an object, naming the line.
    """
    doc = joints_object(line, number)
    if n_dims is None:
        first = next((doc["joints"][k] for k in joints if doc["joints"].get(k) is not None), None)
        n_dims = 3 if isinstance(first, list) and len(first) == 3 else 2
    out = np.full((len(joints), n_dims), np.nan)
    for k, name in enumerate(joints):
        value = doc["joints"].get(name)
        if value is None:
            continue
        if (
            not isinstance(value, list)
            or len(value) != n_dims
            or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        ):
            raise TrackingFormatError(
                f"line {number}: expected {name} as {n_dims} numbers, got {value!r}"[:120]
            )
        row = np.asarray(value, dtype=np.float64)
        if not np.all(np.isfinite(row)):
            raise TrackingFormatError(f"line {number}: expected finite {name}, got {value!r}")
        out[k] = row
    time_s = doc.get("time_s")
    if time_s is None:
        return out, None
    if (
        not isinstance(time_s, int | float)
        or isinstance(time_s, bool)
        or not math.isfinite(time_s)
    ):
        raise TrackingFormatError(
            f"line {number}: expected time_s in seconds, got {time_s!r}"[:120]
        )
    return out, float(time_s)


def joints_object(line: str, number: int) -> dict[str, Any]:
    """The line's JSON object, with a ``joints`` object in it."""
    try:
        doc = json.loads(line)
    except ValueError as exc:
        raise TrackingFormatError(f"line {number}: expected a JSON object, got {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("joints"), dict):
        raise TrackingFormatError(
            f'line {number}: expected an object with "joints", got {line.strip()[:60]!r}'
        )
    return doc


class FrameClock:
    """The stream's frames from the lines' times, on a clock of ``fps`` frames per second.

    A line at ``time_s`` is frame ``round((time_s - t0) * fps)``. The frames a tracker
    dropped (a jump in time) become gaps, NaN rows, as in the batch's cleaning; a line with
    no ``time_s`` is the next frame. A line at a frame already taken (a tracker faster than
    ``--fps``) is skipped, and one more than ``max_gap_s`` after the last, or before it, is
    a `TrackingFormatError` naming the line.
    """

    def __init__(self, fps: float, max_gap_s: float = 3600.0) -> None:
        self._fps, self._max_gap = fps, int(max_gap_s * fps)
        self._t0: float | None = None
        self._next = 0  # the next frame the stream takes

    def frames(self, time_s: float | None, number: int) -> int:
        """How many frames this line advances the stream by: 0 (skip it), 1, or 1 + gaps."""
        if time_s is None:
            self._next += 1
            return 1
        if self._t0 is None:
            self._t0 = time_s - self._next / self._fps
        frame = round((time_s - self._t0) * self._fps)
        if frame < self._next - 1:
            raise TrackingFormatError(
                f"line {number}: expected time_s after the previous frame's, got {time_s!r}"
            )
        if frame < self._next:
            return 0
        if frame - self._next > self._max_gap:
            raise TrackingFormatError(
                f"line {number}: time_s {time_s!r} is {(frame - self._next) / self._fps:.0f} s "
                "after the previous frame (at most an hour's gap)"
            )
        advance = frame - self._next + 1
        self._next = frame + 1
        return advance
