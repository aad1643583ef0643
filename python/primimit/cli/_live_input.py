"""``primimit live``'s input: one JSON line to a frame's joints, and the lines' clock."""

from __future__ import annotations

import json
import math
from typing import Any

import numpy as np

from ..errors import TrackingFormatError

__all__ = ["SampleClock", "joints_object", "parse_frame"]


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


class SampleClock:
    """Each line's sample time, checked: its ``time_s``, or the previous one's plus ``1 / fps``.

    The times go with the samples to `primimit.io.Resampler`, which puts them on the
    stream's grid of ``fps`` rows a second as `clean` puts a recording (interpolated between
    samples, short gaps bridged, a jump in time a gap). A line at the previous line's time
    (a repeated frame) is skipped; one before it, or more than ``max_gap_s`` after it, is a
    `TrackingFormatError` naming the line.
    """

    def __init__(self, fps: float, max_gap_s: float = 3600.0) -> None:
        self._step, self._max_gap = 1.0 / fps, max_gap_s
        self._last: float | None = None

    def time(self, time_s: float | None, number: int) -> float | None:
        """The line's sample time, seconds; None to skip the line."""
        if time_s is None:
            time_s = 0.0 if self._last is None else self._last + self._step
        last = self._last
        if last is not None:
            if time_s < last:
                raise TrackingFormatError(
                    f"line {number}: expected time_s after the previous line's ({last!r}), "
                    f"got {time_s!r}"
                )
            if time_s == last:
                return None
            if time_s - last > self._max_gap:
                raise TrackingFormatError(
                    f"line {number}: time_s {time_s!r} is {time_s - last:.0f} s after the "
                    "previous line's (at most an hour's gap)"
                )
        self._last = time_s
        return time_s
