"""Cleaning as frames arrive: `clean`'s glitch repair and gap bridging, with bounded look-ahead.

`GlitchFilter` is `clean`'s Hampel test on a centred window of ``2 * glitch_window + 1``
frames: a frame leaves once the ``glitch_window`` frames after it have arrived, a glitch as a
gap (NaN). `GapBridge` holds back the frames of a gap until it knows what the gap is: when
the stream comes back within ``max_gap_s`` of its last valid frame the gap is bridged by
linear interpolation, as `clean` bridges it on a regular recording; once it has lasted
longer it is long, and its frames go out as NaN (a tracker gap) without waiting. A frame
is held at most ``max_gap_s``, so the look-ahead, and the delay the bridge adds, are
bounded by it.
"""

from __future__ import annotations

import math

import numpy as np

from .._common.arrays import ArrayLike, FloatArray
from .._common.validate import check_count, check_nonnegative, check_positive
from ..errors import ShapeError

__all__ = ["GapBridge", "GlitchFilter"]


class GapBridge:
    """Bridge the short gaps of several streams of frames as they arrive, frame-aligned.

    Parameters
    ----------
    fps : float
        The frames' rate.
    max_gap_s : float
        Longest gap bridged, seconds: a gap whose bracketing valid frames are at most this
        far apart (`clean`'s ``max_gap_s``, default 0.2 s).
    n_streams : int
        How many streams each frame holds (2: both hands), each ``n_dims`` coordinates; a
        stream's gap is its NaN rows. The frames go out whole, so every stream's gap is
        resolved before a frame leaves.

    Examples
    --------
    >>> import numpy as np
    >>> bridge = GapBridge(10.0, max_gap_s=0.2, n_streams=1)
    >>> bridge.push([[[0.0, 0.0]], [[np.nan, np.nan]]]).shape  # the gap is held
    (1, 1, 2)
    >>> bridge.push([[[2.0, 2.0]]])[:, 0, 0].tolist()  # back within 0.2 s: bridged
    [1.0, 2.0]
    """

    def __init__(self, fps: float, max_gap_s: float = 0.2, *, n_streams: int = 2) -> None:
        rate = check_positive(fps, "fps")
        gap = check_nonnegative(max_gap_s, "max_gap_s")
        self._streams = check_count(n_streams, "n_streams", minimum=1)
        # a gap of k missing frames has its valid frames (k + 1) / fps apart
        self._limit = max(0, math.floor(gap * rate + 1e-9) - 1)
        self._queue: list[FloatArray] = []  # frames not yet out, oldest first
        self._last: list[FloatArray | None] = [None] * self._streams  # last valid row
        self._open = [0] * self._streams  # the open gap's first queued frame (or len)
        self._long = [False] * self._streams  # the open gap is past the limit
        self._n_dims: int | None = None

    def push(self, frames: ArrayLike) -> FloatArray:
        """Take ``(n, n_streams, n_dims)`` frames; the frames now final, in order."""
        rows = _frames(frames, self._streams, self._n_dims)
        self._n_dims = rows.shape[2]
        for frame in rows:
            self._take(frame.copy())
        return self._out(self._ready())

    def flush(self) -> FloatArray:
        """Every frame held, its open gaps left NaN (the end of the stream)."""
        return self._out(len(self._queue))

    def _take(self, frame: FloatArray) -> None:
        self._queue.append(frame)
        now = len(self._queue) - 1
        for s in range(self._streams):
            if np.isfinite(frame[s]).all():
                self._close(s, now)
            else:
                frame[s] = np.nan
                if now - self._open[s] + 1 > self._limit:
                    self._long[s] = True  # too long to bridge: its frames may leave

    def _close(self, s: int, now: int) -> None:
        """Stream ``s`` is valid at queued frame ``now``: bridge its open gap if short."""
        start, last = self._open[s], self._last[s]
        if now > start and not self._long[s] and last is not None:
            end = self._queue[now][s]
            k = now - start + 1  # steps from the last valid frame to this one
            for j in range(start, now):
                w = (j - start + 1) / k
                self._queue[j][s] = (1.0 - w) * last + w * end
        self._last[s] = self._queue[now][s].copy()
        self._open[s], self._long[s] = now + 1, False

    def _ready(self) -> int:
        """How many queued frames are final for every stream."""
        held = [
            len(self._queue) if self._long[s] or self._last[s] is None else self._open[s]
            for s in range(self._streams)
        ]
        return min(held)

    def _out(self, n: int) -> FloatArray:
        out = np.array(self._queue[:n]).reshape(n, self._streams, self._n_dims or 0)
        del self._queue[:n]
        self._open = [max(0, o - n) for o in self._open]
        return out


class GlitchFilter:
    """`clean`'s glitch repair on streams of frames as they arrive: the same frames flagged.

    A joint's sample is a glitch when it lies farther than ``threshold`` from the per-axis
    median of its centred window of ``2 * half + 1`` frames (windows holding a NaN are
    skipped; the first and last frames' windows repeat them), and goes out as NaN. A frame is
    final once ``half`` frames after it have arrived, so the filter delays the stream by
    ``half`` frames; `flush` ends the stream.

    Parameters
    ----------
    threshold : float
        The distance, in the data's units (`clean`'s ``glitch_threshold``: by default half
        the median shoulder width).
    half : int
        `clean`'s ``glitch_window`` (default 3: excursions of up to 3 frames are caught).
    n_streams : int
        How many streams each frame holds (2: both hands).
    """

    def __init__(self, threshold: float, half: int = 3, *, n_streams: int = 2) -> None:
        self._threshold = check_positive(threshold, "threshold")
        self._half = check_count(half, "half", minimum=1)
        self._streams = check_count(n_streams, "n_streams", minimum=1)
        self._window: list[FloatArray] = []  # the last 2 half + 1 raw frames, oldest first
        self._first: FloatArray | None = None  # frame 0, the start's padding
        self._next = 0  # the next frame to go out
        self._received = 0
        self._n_dims: int | None = None

    def push(self, frames: ArrayLike) -> FloatArray:
        """Take ``(n, n_streams, n_dims)`` frames; the frames now final, glitches as NaN."""
        rows = _frames(frames, self._streams, self._n_dims)
        self._n_dims = rows.shape[2]
        out = []
        for frame in rows:
            if self._first is None:
                self._first = frame.copy()
            self._window.append(frame.copy())
            self._received += 1
            if self._received - 1 - self._next >= self._half:
                out.append(self._judge(self._window[-1]))
            del self._window[: max(0, len(self._window) - (2 * self._half + 1))]
        return self._stack(out)

    def flush(self) -> FloatArray:
        """The frames still waiting, their windows padded with the last frame."""
        out = []
        while self._next < self._received:
            out.append(self._judge(self._window[-1]))
        self._window, self._first = [], None
        self._next = self._received = 0
        return self._stack(out)

    def _judge(self, last: FloatArray) -> FloatArray:
        """Frame ``_next`` with its glitches NaN; the window padded with frame 0 and ``last``."""
        h, i = self._half, self._next
        first = self._first if self._first is not None else last
        # window frames i - h .. i + h, as stream indices; the kept raw frames start at
        # stream frame received - len(window)
        base = self._received - len(self._window)
        window = np.stack(
            [
                first if j < 0 else (self._window[j - base] if j < self._received else last)
                for j in range(i - h, i + h + 1)
            ]
        )
        frame: FloatArray = window[h].copy()
        with np.errstate(invalid="ignore"):
            median = np.median(window, axis=0)
            distance = np.linalg.norm(frame - median, axis=1)
        finite = np.isfinite(window).all(axis=(0, 2))
        frame[finite & (distance > self._threshold)] = np.nan
        self._next += 1
        return frame

    def _stack(self, frames: list[FloatArray]) -> FloatArray:
        shape = (len(frames), self._streams, self._n_dims or 0)
        return np.asarray(np.array(frames, dtype=np.float64).reshape(shape))


def _frames(frames: ArrayLike, n_streams: int, n_dims: int | None) -> FloatArray:
    """``frames`` as an ``(n, n_streams, n_dims)`` float array, or a ShapeError."""
    rows = np.asarray(frames, dtype=np.float64)
    if rows.ndim != 3 or rows.shape[1] != n_streams or n_dims not in (None, rows.shape[2]):
        raise ShapeError(
            f"frames: expected shape (n, {n_streams}, {n_dims or 'n_dims'}), got {rows.shape}"
        )
    return rows
